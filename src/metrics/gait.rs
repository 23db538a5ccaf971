//! Gait metrics (under construction).
