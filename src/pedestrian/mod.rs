//! Pedestrian models: moving force (Eqs. 3–6), spring–mass–damper (Eqs. 9–17) and the damped
//! bipedal inverted pendulum (BM1/BM2, Eqs. 18–43), with their parameter laws (Tables 10, 12–16).

pub mod bipedal;
pub mod crowd;
pub mod linear;

/// Acceleration due to gravity, m/s² (W = m_h g, Eq. 3).
pub const G: f64 = 9.81;
