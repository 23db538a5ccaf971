//! Figures computed from solver output: structural response (accelerations, RMS, comfort
//! classes) and gait figures (step frequency, DLFs, forces).

pub mod gait;
pub mod structural;
