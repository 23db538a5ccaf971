//! Why a solve could not be made: one error type for both solvers, each variant with the
//! numbers that caused it, so that a caller can act on them and the message can show them.

/// A run the solvers refuse or could not finish.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// The time step is not a positive number.
    #[error("time step must be positive, got {dt_s} s")]
    TimeStep {
        /// The time step, s.
        dt_s: f64,
    },
    /// The bipedal gait needs a time step of at most 10 ms to locate its events.
    #[error("invalid bipedal run: the time step dt must lie in (0, {max_s}] s, got {dt_s}")]
    GaitTimeStep {
        /// The time step, s.
        dt_s: f64,
        /// Largest accepted time step, s.
        max_s: f64,
    },
    /// RK4 (and the exact scheme's accuracy) need ω·dt below a limit for the fastest oscillator.
    #[error(
        "time step {dt_s} s is too large for the fastest oscillator ({frequency_hz:.3} Hz): need dt < {max_dt_s:.3e} s"
    )]
    StepTooLarge {
        /// The time step, s.
        dt_s: f64,
        /// Frequency of the fastest mode or SMD body, Hz.
        frequency_hz: f64,
        /// Largest time step that would be accepted, s.
        max_dt_s: f64,
    },
    /// Adams–Bashforth 4 would be unstable for the stiffest oscillation of the run.
    #[error(
        "invalid bipedal run: ab4 would be unstable: ω·dt = {omega_dt:.3} for {what} at dt {dt_s} s (ab4 needs ≤ {limit}); use dt ≤ {max_dt_s:.1e} s or integrator rk4"
    )]
    Ab4Unstable {
        /// ω·dt of the offending oscillation.
        omega_dt: f64,
        /// Which oscillation: the legs of a pedestrian or a mode.
        what: String,
        /// The time step, s.
        dt_s: f64,
        /// Largest accepted ω·dt.
        limit: f64,
        /// Largest time step that would be accepted, s.
        max_dt_s: f64,
    },
    /// More samples than a run may hold per channel.
    #[error("{steps:.0} steps of {dt_s} s exceed the limit of {limit:.0}")]
    TooManySteps {
        /// Steps the run would take.
        steps: f64,
        /// The time step, s.
        dt_s: f64,
        /// Most steps accepted.
        limit: f64,
    },
    /// A fixed run length that is not a positive number.
    #[error("duration must be positive, got {duration_s} s")]
    Duration {
        /// The run length, s.
        duration_s: f64,
    },
    /// A bipedal run off a structure has no exit to end it.
    #[error("invalid bipedal run: a duration is required on rigid ground and prescribed surfaces")]
    DurationRequired,
    /// A negative or non-finite tail.
    #[error("tail must be ≥ 0 s, got {tail_s} s")]
    Tail {
        /// The tail after the last exit, s.
        tail_s: f64,
    },
    /// A non-finite transient.
    #[error("invalid bipedal run: the transient must be finite, got {transient_s} s")]
    Transient {
        /// The transient skipped before the steady steps, s.
        transient_s: f64,
    },
    /// A group standing still never leaves the structure.
    #[error("a pedestrian stands still (speed 0) and never leaves: set a duration")]
    StandsStill,
    /// No groups and no duration: nothing tells when to stop.
    #[error("no pedestrians: set a duration to simulate the structure alone")]
    NoPedestriansNoDuration,
    /// A bipedal run without pedestrians.
    #[error("invalid bipedal run: no pedestrians")]
    NoPedestrians,
    /// A structure length that is not a positive number.
    #[error("structure length must be positive, got {length_m} m")]
    Length {
        /// The structure length, m.
        length_m: f64,
    },
    /// A mode with a non-positive mass or frequency, or negative damping.
    #[error(
        "mode {mode}: mass and frequency must be positive and damping ≥ 0, got {mass_kg} kg, {frequency_hz} Hz, {damping_ratio}"
    )]
    Mode {
        /// Mode number, 1-based.
        mode: usize,
        /// Modal mass, kg.
        mass_kg: f64,
        /// Frequency, Hz.
        frequency_hz: f64,
        /// Damping ratio.
        damping_ratio: f64,
    },
    /// A mode shape with a non-finite value on the path.
    #[error("mode {mode}: the shape is not finite somewhere on 0–{length_m} m")]
    Shape {
        /// Mode number, 1-based.
        mode: usize,
        /// The structure length, m.
        length_m: f64,
    },
    /// A response point off the path.
    #[error("response point {name} at {x_m} m is outside the path 0–{length_m} m")]
    PointOutside {
        /// Response point name.
        name: String,
        /// Its position, m.
        x_m: f64,
        /// The structure length, m.
        length_m: f64,
    },
    /// A prescribed surface motion that cannot be evaluated.
    #[error(
        "invalid bipedal run: prescribed motion needs a positive frequency and finite amplitude and phase, got {frequency_hz} Hz, {acceleration_mps2} m/s², {phase_deg}°"
    )]
    Prescribed {
        /// Frequency, Hz.
        frequency_hz: f64,
        /// Acceleration amplitude, m/s².
        acceleration_mps2: f64,
        /// Phase, degrees.
        phase_deg: f64,
    },
    /// A bipedal pedestrian's entry time or start position that cannot be used.
    #[error(
        "invalid bipedal run: pedestrian {pedestrian}: the entry time must be ≥ 0 s and the start position finite, got {entry_time_s} s, {x0_m} m"
    )]
    Entry {
        /// Pedestrian index.
        pedestrian: usize,
        /// Entry time, s.
        entry_time_s: f64,
        /// Start position, m.
        x0_m: f64,
    },
    /// A pedestrian's model parameters fail their own checks.
    #[error("pedestrian {pedestrian}: {reason}")]
    Pedestrian {
        /// Pedestrian (or group) index.
        pedestrian: usize,
        /// The parameter check's message.
        reason: String,
    },
    /// The rigid-ground walk used to converge the initial conditions did not settle.
    #[error(
        "pedestrian {pedestrian}: initial conditions did not converge on rigid ground: {reason}"
    )]
    NotConverged {
        /// Pedestrian index.
        pedestrian: usize,
        /// What happened.
        reason: String,
    },
    /// The modal state became non-finite.
    #[error("the solution blew up (non-finite state) at t = {t_s:.4} s")]
    BlewUp {
        /// Time of the first non-finite state, s.
        t_s: f64,
    },
}
