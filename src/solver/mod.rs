//! Time integrators: the linear modal system of MF/SMD pedestrians (Eq. 17) and the
//! event-driven bipedal gait (Eqs. 22–43), alone or coupled to a structure.

pub mod bipedal;
pub mod modal;
