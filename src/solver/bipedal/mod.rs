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

mod biped;
mod converge;
mod events;
mod ground;
mod quiet;
mod record;
mod run;
mod state;
mod step;

pub use converge::converge_start;

use super::error::SolverError;
use super::response::{Counters, GaitStatus, Response, SeriesSink, StepRecord, keeping_series};
use crate::pedestrian::bipedal::BipedalParams;
use crate::structure::{Direction, Surface};

/// Default transient skipped before the steady steps, s (docs/models.md "Gait figures").
pub const DEFAULT_TRANSIENT_S: f64 = 5.0;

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
    /// Also return the time histories as a [`Series`](super::response::Series).
    pub record_series: bool,
}

/// The time-stepping scheme of a gait.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GaitIntegrator {
    /// Classic RK4, four derivative evaluations a step: the thesis' scheme (Section 3.4).
    #[default]
    Rk4,
    /// Adams–Bashforth 4 between events, one evaluation a step from the rates of the last four
    /// samples. A walker's step that holds its event, and its three steps after its start or an
    /// event (whose rates are not yet on one smooth stretch), are RK4 steps of that walker; the
    /// other walkers and the modes keep their histories (`step.rs`). The held BM2 control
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
            record_series: false,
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
    /// CoM position at its first touch-down, m along its own path (0 = its entrance).
    pub x0_m: f64,
    /// The end it enters at: positions of the run (CoM, feet, events) are along its own
    /// path, mapped to the structure's x = s or L − s where mode shapes are read.
    pub direction: Direction,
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

/// What one pedestrian's walk left: how it ended, where it started, its steps and events, and
/// the total vertical GRF that the gait figures are computed from (by `metrics::gait`).
#[derive(Clone, Debug, PartialEq)]
pub struct PedestrianOutcome {
    /// Walking, or how it failed.
    pub status: GaitStatus,
    /// The first touch-down state used (converged values when asked).
    pub start: StartState,
    /// Every step, with touch-down positions and surface phases; the last one is unfinished.
    pub steps: Vec<StepRecord>,
    /// Its touch-downs and toe-offs in time order.
    pub events: Vec<GaitEvent>,
    /// Total vertical GRF of both legs every dt from `grf_t0_s` on, N (one sample before the
    /// first possible steady touch-down; earlier samples are transient).
    pub grf_total_n: Vec<f64>,
    /// Time of `grf_total_n[0]`, s.
    pub grf_t0_s: f64,
    /// m_h g, N.
    pub weight_n: f64,
    /// Entry time + transient: steps that touch down earlier are excluded from gait figures, s.
    pub steady_from_s: f64,
}

/// Output of [`simulate`]: on a modal structure the response points and the window from the
/// first entry until the last CoM leaves the path; the series when recorded: per pedestrian
/// `p{i}_x_m`, `p{i}_z_m`, `p{i}_grf_right_n`, `p{i}_grf_left_n`, `p{i}_grf_total_n`,
/// `p{i}_y_right_m`, `p{i}_y_left_m` (surface under each foot's last contact point),
/// `p{i}_energy_j` (Eq. 30) and `p{i}_work_j` (work of the BM1 constraint or BM2 control); per
/// modal response point `a_{name}_mps2`.
pub type GaitResponse = Response<PedestrianOutcome>;

/// Simulate bipedal pedestrians on `surface`.
pub fn simulate(
    surface: &Surface,
    pedestrians: &[BipedalPedestrian],
    settings: &GaitSettings,
) -> Result<GaitResponse, SolverError> {
    keeping_series(settings.record_series, |sink| {
        simulate_into(surface, pedestrians, settings, sink)
    })
}

/// [`simulate`], handing the series sample by sample to `sink` when given (whatever
/// [`GaitSettings::record_series`] says) instead of keeping them: the response's `series` is
/// None.
pub fn simulate_into(
    surface: &Surface,
    pedestrians: &[BipedalPedestrian],
    settings: &GaitSettings,
    sink: Option<&mut dyn SeriesSink>,
) -> Result<GaitResponse, SolverError> {
    validate(surface, pedestrians, settings)?;
    let mut converging = Counters::default();
    let mut starts = Vec::with_capacity(pedestrians.len());
    for (i, p) in pedestrians.iter().enumerate() {
        starts.push(match p.initial {
            InitialConditions::Given => StartState::given(&p.params),
            InitialConditions::Converged => {
                let (start, counters) =
                    converge::converge(&p.params, settings).map_err(|e| match e {
                        SolverError::NotConverged { reason, .. } => SolverError::NotConverged {
                            pedestrian: i,
                            reason,
                        },
                        other => other,
                    })?;
                converging.add(&counters);
                start
            }
        });
    }
    let mut response = run::run_on(surface, pedestrians, &starts, settings, sink);
    response.counters.add(&converging);
    Ok(response)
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

/// Largest time step of a bipedal run, s: the gait events need it to be located.
pub const MAX_GAIT_DT_S: f64 = 0.01;

fn validate(
    surface: &Surface,
    pedestrians: &[BipedalPedestrian],
    settings: &GaitSettings,
) -> Result<(), SolverError> {
    let dt_s = settings.dt_s;
    if !(dt_s.is_finite() && dt_s > 0.0 && dt_s <= MAX_GAIT_DT_S) {
        return Err(SolverError::GaitTimeStep {
            dt_s,
            max_s: MAX_GAIT_DT_S,
        });
    }
    if !(settings.tail_s.is_finite() && settings.tail_s >= 0.0) {
        return Err(SolverError::Tail {
            tail_s: settings.tail_s,
        });
    }
    if !settings.transient_s.is_finite() {
        return Err(SolverError::Transient {
            transient_s: settings.transient_s,
        });
    }
    match settings.duration_s {
        Some(d) if !(d.is_finite() && d > 0.0) => {
            return Err(SolverError::Duration { duration_s: d });
        }
        None if !matches!(surface, Surface::Modal(_)) => {
            return Err(SolverError::DurationRequired);
        }
        _ => {}
    }
    if let Surface::Prescribed(m) = surface
        && !(m.frequency_hz > 0.0
            && m.frequency_hz.is_finite()
            && m.acceleration_mps2.is_finite()
            && m.phase_deg.is_finite())
    {
        return Err(SolverError::Prescribed {
            frequency_hz: m.frequency_hz,
            acceleration_mps2: m.acceleration_mps2,
            phase_deg: m.phase_deg,
        });
    }
    if pedestrians.is_empty() {
        return Err(SolverError::NoPedestrians);
    }
    for (i, p) in pedestrians.iter().enumerate() {
        p.params
            .validate()
            .map_err(|reason| SolverError::Pedestrian {
                pedestrian: i,
                reason,
            })?;
        if !(p.entry_time_s.is_finite() && p.entry_time_s >= 0.0 && p.x0_m.is_finite()) {
            return Err(SolverError::Entry {
                pedestrian: i,
                entry_time_s: p.entry_time_s,
                x0_m: p.x0_m,
            });
        }
    }
    if settings.integrator == GaitIntegrator::Ab4 {
        ab4_stable(surface, pedestrians, dt_s)?;
    }
    if let Surface::Modal(s) = surface {
        super::modal::validate_structure(s)?;
    }
    Ok(())
}

/// [`GaitIntegrator::Ab4`] is stable for this run: ω·dt ≤ [`AB4_MAX_OMEGA_DT`] for every
/// walker's legs in double support and every mode.
fn ab4_stable(
    surface: &Surface,
    pedestrians: &[BipedalPedestrian],
    dt_s: f64,
) -> Result<(), SolverError> {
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
        Some((what, omega)) => Err(SolverError::Ab4Unstable {
            omega_dt: omega * dt_s,
            what,
            dt_s,
            limit: AB4_MAX_OMEGA_DT,
            max_dt_s: AB4_MAX_OMEGA_DT / omega,
        }),
        None => Ok(()),
    }
}
