//! Coupled modal integrator for MF/SMD pedestrians (under construction).
