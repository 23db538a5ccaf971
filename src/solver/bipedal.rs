//! Bipedal gait integrator (under construction).
