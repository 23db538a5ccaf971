//! Figures computed from solver output: structural response (accelerations, RMS, comfort
//! classes) and gait figures (step frequency, DLFs, forces).

pub mod gait;
pub mod structural;

/// Time histories of one run in wide form: one time vector and named channels of equal length.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Sample times, s.
    pub t_s: Vec<f64>,
    /// (channel name with unit suffix, e.g. `a_midspan_mps2`, samples).
    pub channels: Vec<(String, Vec<f64>)>,
}
