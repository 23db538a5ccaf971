//! Event-driven bipedal gait integrator (Figs. 21 and 37): BM1/BM2 pedestrians on rigid ground,
//! on a prescribed moving surface (Eqs. 34–38) or coupled to a modal structure (Eqs. 39–43).
//!
//! The state (modal coordinates, then per pedestrian x, z, ẋ, ż and the work W of the BM1 speed
//! constraint or of the BM2 control force, integrated only when time series are recorded) is
//! advanced at a fixed dt by classic RK4 or, on request, by Adams–Bashforth 4 between events
//! ([`GaitIntegrator`]). Toe-off and touch-down are located inside the step (regula falsi on
//! RK4 sub-steps), so samples stay on the uniform grid t_n = n·dt while the feet change exactly
//! at the events. A lone pedestrian on rigid ground or a platform is stepped between its events
//! by a kernel of its own, with the same stage code.

mod converge;
mod ground;
mod system;

pub use converge::converge_start;

use crate::metrics::Series;
use crate::metrics::gait::{DEFAULT_TRANSIENT_S, GaitMetrics, GaitStatus, StepRecord};
use crate::pedestrian::bipedal::BipedalParams;
use crate::structure::Surface;

/// Integration and run-length settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitSettings {
    /// Time step, s (events are located inside it; dt ≤ 1e-3 s reproduces the tables).
    pub dt_s: f64,
    /// Run length, s: required on rigid and prescribed surfaces; on a structure an upper bound
    /// (the run otherwise ends `tail_s` after the last pedestrian has left the path).
    pub duration_s: Option<f64>,
    /// Time simulated after the last pedestrian has left a structure, s.
    pub tail_s: f64,
    /// Steps whose touch-down is earlier than entry + transient are excluded from gait figures, s.
    pub transient_s: f64,
    /// Criteria for [`InitialConditions::Converged`].
    pub convergence: Convergence,
    /// Scheme between events.
    pub integrator: GaitIntegrator,
}

/// The time-stepping scheme of a gait.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GaitIntegrator {
    /// Classic RK4, four derivative evaluations a step: the thesis' scheme (Section 3.4).
    #[default]
    Rk4,
    /// Adams–Bashforth 4 between events, one evaluation a step from the rates of the last four
    /// samples. A step that holds an event, and the three steps after a start or an event
    /// (whose rates are not yet on one smooth stretch), are RK4 steps. The held BM2 control
    /// force enters each step's ẋ exactly (Δẋ = a h). Stable for ω·dt below ≈ 0.43
    /// on an undamped leg or mode (≈ 0.375 at 30 % damping), against ≈ 2.8 for RK4: ample at
    /// the tables' dt ≤ 1e-3 s, where the legs have ω·dt ≈ 0.02–0.03. A run beyond
    /// [`AB4_MAX_OMEGA_DT`] is refused rather than let diverge into what would look like a fall.
    Ab4,
}

/// Largest ω·dt of the stiffest oscillation (both legs on the ground, √(2 k_leg / m), or a
/// mode, 2π f) accepted with [`GaitIntegrator::Ab4`]: below its stability limit (≈ 0.43
/// undamped) with a margin.
pub const AB4_MAX_OMEGA_DT: f64 = 0.3;

impl Default for GaitSettings {
    fn default() -> Self {
        Self {
            dt_s: 1e-3,
            duration_s: None,
            tail_s: 0.0,
            transient_s: DEFAULT_TRANSIENT_S,
            convergence: Convergence::default(),
            integrator: GaitIntegrator::Rk4,
        }
    }
}

/// When the touch-down state counts as repeating (the thesis' "post-convergence step cycles").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Convergence {
    /// Steps walked at most before giving up.
    pub max_steps: usize,
    /// Largest change of the touch-down angle between successive steps, degrees.
    pub angle_tol_deg: f64,
    /// Largest change of ż and ẋ at touch-down between successive steps, m/s.
    pub velocity_tol_mps: f64,
    /// Largest change of the step length between successive steps, m.
    pub length_tol_m: f64,
}

impl Default for Convergence {
    fn default() -> Self {
        Self {
            max_steps: 400,
            angle_tol_deg: 1e-4,
            velocity_tol_mps: 1e-5,
            length_tol_m: 1e-6,
        }
    }
}

/// Where the first touch-down state comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitialConditions {
    /// θ0, ż0 (and ẋ0 for BM2) exactly as in the parameters.
    Given,
    /// Walk on rigid ground from the given state until the touch-down state repeats, and start
    /// from that state (Section 4.2.1.1, "optimal initial conditions").
    Converged,
}

/// One bipedal pedestrian of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BipedalPedestrian {
    /// Model parameters and initial conditions.
    pub params: BipedalParams,
    /// CoM position at its first touch-down, m along the path.
    pub x0_m: f64,
    /// Time of the first touch-down, s (rounded up to the time grid).
    pub entry_time_s: f64,
    /// Given or converged initial conditions.
    pub initial: InitialConditions,
}

/// The state a pedestrian starts from at its first touch-down.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartState {
    /// θ0, degrees from the horizontal.
    pub attack_angle_deg: f64,
    /// ż(0), m/s.
    pub vertical_velocity_mps: f64,
    /// ẋ(0), m/s.
    pub forward_velocity_mps: f64,
    /// Trailing foot distance behind the leading foot, m.
    pub step_length_m: f64,
    /// E0 of the BM2 control, J (`None` for BM1).
    pub energy_j: Option<f64>,
    /// Rigid-ground steps walked to converge (`None` for given initial conditions).
    pub converged_after_steps: Option<usize>,
}

/// Which physical foot (touch-downs alternate; the first leading foot is the right one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Foot {
    /// Leading foot at t = 0.
    Right,
    /// Trailing foot at t = 0.
    Left,
}

/// Kind of gait event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// A foot lands (start of double support, Eq. 18).
    TouchDown,
    /// The trailing foot leaves (L_t ≥ L_p).
    ToeOff,
}

/// A touch-down or toe-off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitEvent {
    /// Pedestrian index.
    pub pedestrian: usize,
    /// Touch-down or toe-off.
    pub kind: EventKind,
    /// Event time, s.
    pub t_s: f64,
    /// Foot that lands or leaves.
    pub foot: Foot,
    /// Its position along the path, m.
    pub foot_x_m: f64,
}

/// Result for one pedestrian.
#[derive(Clone, Debug, PartialEq)]
pub struct PedestrianOutcome {
    /// Walking, or how it failed.
    pub status: GaitStatus,
    /// The first touch-down state used (converged values when asked).
    pub start: StartState,
    /// Every step, with touch-down positions and surface phases.
    pub steps: Vec<StepRecord>,
    /// Gait figures over the steady steps, or why there are none.
    pub metrics: Result<GaitMetrics, String>,
}

/// Output of [`simulate`].
#[derive(Clone, Debug)]
pub struct GaitResponse {
    /// Sampling interval of `points` and `series`, s (samples at n·dt from 0).
    pub dt_s: f64,
    /// Per pedestrian, in input order.
    pub pedestrians: Vec<PedestrianOutcome>,
    /// Vertical acceleration per response point of a modal structure, m/s² (empty otherwise).
    pub points: Vec<Vec<f64>>,
    /// From the first entry until the last CoM leaves the path, s (modal structures only).
    pub window: Option<(f64, f64)>,
    /// Touch-downs and toe-offs of all pedestrians in time order.
    pub events: Vec<GaitEvent>,
    /// Time histories when recording was asked: per pedestrian `p{i}_x_m`, `p{i}_z_m`,
    /// `p{i}_grf_right_n`, `p{i}_grf_left_n`, `p{i}_grf_total_n`, `p{i}_y_right_m`,
    /// `p{i}_y_left_m` (surface under each foot's last contact point), `p{i}_energy_j`
    /// (Eq. 30) and `p{i}_work_j` (work of the BM1 constraint or BM2 control); per modal
    /// response point `a_{name}_mps2`.
    pub series: Option<Series>,
}

/// Why a run could not be made.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GaitError {
    /// Inputs that cannot describe a run.
    #[error("invalid bipedal run: {0}")]
    Invalid(String),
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
}

/// Simulate bipedal pedestrians on `surface`; `record` adds time series to the response.
pub fn simulate(
    surface: &Surface,
    pedestrians: &[BipedalPedestrian],
    settings: &GaitSettings,
    record: bool,
) -> Result<GaitResponse, GaitError> {
    validate(surface, pedestrians, settings)?;
    let starts = pedestrians
        .iter()
        .enumerate()
        .map(|(i, p)| match p.initial {
            InitialConditions::Given => Ok(StartState::given(&p.params)),
            InitialConditions::Converged => {
                converge_start(&p.params, settings).map_err(|e| match e {
                    GaitError::NotConverged { reason, .. } => GaitError::NotConverged {
                        pedestrian: i,
                        reason,
                    },
                    other => other,
                })
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(system::run_on(
        surface,
        pedestrians,
        &starts,
        settings,
        record,
    ))
}

impl StartState {
    /// The initial conditions written in the parameters.
    pub fn given(p: &BipedalParams) -> Self {
        Self {
            attack_angle_deg: p.attack_angle_deg,
            vertical_velocity_mps: p.vertical_velocity_mps,
            forward_velocity_mps: p.forward_velocity_mps,
            step_length_m: p.step_length_m,
            energy_j: None,
            converged_after_steps: None,
        }
    }
}

fn validate(
    surface: &Surface,
    pedestrians: &[BipedalPedestrian],
    settings: &GaitSettings,
) -> Result<(), GaitError> {
    let bad = |m: String| Err(GaitError::Invalid(m));
    if !(settings.dt_s.is_finite() && settings.dt_s > 0.0 && settings.dt_s <= 0.01) {
        return bad(format!(
            "dt_s must lie in (0, 0.01] s, got {}",
            settings.dt_s
        ));
    }
    if !(settings.tail_s.is_finite() && settings.tail_s >= 0.0 && settings.transient_s.is_finite())
    {
        return bad(format!(
            "tail_s ({}) and transient_s ({}) must be finite, tail_s ≥ 0",
            settings.tail_s, settings.transient_s
        ));
    }
    match settings.duration_s {
        Some(d) if !(d.is_finite() && d > 0.0) => {
            return bad(format!("duration_s must be positive, got {d}"));
        }
        None if !matches!(surface, Surface::Modal(_)) => {
            return bad(
                "duration_s is required on rigid ground and prescribed surfaces".to_string(),
            );
        }
        _ => {}
    }
    if let Surface::Prescribed(m) = surface
        && !(m.frequency_hz > 0.0
            && m.frequency_hz.is_finite()
            && m.acceleration_mps2.is_finite()
            && m.phase_deg.is_finite())
    {
        return bad(format!(
            "prescribed motion needs a positive frequency and finite amplitude and phase: {m:?}"
        ));
    }
    if pedestrians.is_empty() {
        return bad("no pedestrians".to_string());
    }
    for (i, p) in pedestrians.iter().enumerate() {
        p.params
            .validate()
            .map_err(|e| GaitError::Invalid(format!("pedestrian {i}: {e}")))?;
        if !(p.entry_time_s.is_finite() && p.entry_time_s >= 0.0 && p.x0_m.is_finite()) {
            return bad(format!(
                "pedestrian {i}: entry_time_s must be ≥ 0 and x0_m finite"
            ));
        }
    }
    if settings.integrator == GaitIntegrator::Ab4 {
        ab4_stable(surface, pedestrians, settings.dt_s)?;
    }
    if let Surface::Modal(s) = surface {
        if !(s.length_m.is_finite() && s.length_m > 0.0) {
            return bad(format!(
                "structure length must be positive, got {}",
                s.length_m
            ));
        }
        for (i, m) in s.modes.iter().enumerate() {
            if !(m.mass_kg > 0.0 && m.frequency_hz > 0.0 && m.damping_ratio >= 0.0) {
                return bad(format!(
                    "mode {i}: mass and frequency must be positive, damping ≥ 0"
                ));
            }
        }
        if s.shape_tables().iter().any(|t| t.has_non_finite()) {
            return bad("a mode shape is not finite on the path".to_string());
        }
    }
    Ok(())
}

/// [`GaitIntegrator::Ab4`] is stable for this run: ω·dt ≤ [`AB4_MAX_OMEGA_DT`] for every
/// walker's legs in double support and every mode.
fn ab4_stable(
    surface: &Surface,
    pedestrians: &[BipedalPedestrian],
    dt_s: f64,
) -> Result<(), GaitError> {
    let legs = pedestrians.iter().enumerate().map(|(i, p)| {
        let k = p.params.leg_stiffness_n_per_m;
        (
            format!("the legs of pedestrian {i} (√(2 k_leg / m))"),
            (2.0 * k / p.params.mass_kg).sqrt(),
        )
    });
    let modes: Vec<(String, f64)> = match surface {
        Surface::Modal(s) => s
            .modes
            .iter()
            .enumerate()
            .map(|(i, m)| {
                (
                    format!("mode {i} (2π f)"),
                    2.0 * std::f64::consts::PI * m.frequency_hz,
                )
            })
            .collect(),
        _ => Vec::new(),
    };
    match legs
        .chain(modes)
        .find(|(_, omega)| omega * dt_s > AB4_MAX_OMEGA_DT)
    {
        Some((what, omega)) => Err(GaitError::Invalid(format!(
            "ab4 would be unstable: ω·dt = {:.3} for {what} at dt {dt_s} s (ab4 needs ≤ {AB4_MAX_OMEGA_DT}); use dt ≤ {:.1e} s or integrator rk4",
            omega * dt_s,
            AB4_MAX_OMEGA_DT / omega
        ))),
        None => Ok(()),
    }
}
