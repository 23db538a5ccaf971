//! Time integrators: the linear modal system of MF/SMD pedestrians (Eq. 17) and the
//! event-driven bipedal gait (Eqs. 22–43), alone or coupled to a structure. Both return a
//! [`response::Response`] and fail with a [`error::SolverError`]; neither reads metrics or
//! output.

pub mod bipedal;
pub mod error;
pub mod modal;
pub mod response;

pub use error::SolverError;
pub use response::{
    Counters, GaitStatus, Interval, PointResponse, Response, Series, SeriesSink, StepRecord,
};
