//! Coupled modal integrator for MF/SMD pedestrians: all modes and all pedestrian DOFs of the
//! Pfeil et al. (2014) system, Eqs. 11–17, integrated together at a fixed step.
//!
//! Per mode i and SMD group p, with z and y upward (docs/models.md "Axes and signs"), so the
//! structure carries −F(t):
//!
//! - structure: m_i ÿ_i + c_i ẏ_i + k_i y_i = Σ_p φ_i(x_p) [c_p (u̇_p − u̇_s) + k_p (u_p − u_s) − F_p(t)]
//!   (Eqs. 14–15 with F_int of Eq. 11),
//! - body: m_p ü_p + c_p (u̇_p − u̇_s) + k_p (u_p − u_s) = 0 (Eq. 12), u_s = Σ_i φ_i(x_p) y_i (Eq. 13).
//!
//! An MF group has null body parameters (Sec. 3.1) and no DOF. Off the structure a group has
//! φ = 0: it neither loads nor couples, so the step loops ([`rk4`], [`exact`]) only visit the
//! groups on the structure during the step (an active set ordered by entry time, [`groups`];
//! for the exact scheme held as columns over the walkers, [`crowd`]), and specialise the loops over modes at compile time for one to three modes ([`vector`]).

mod coupling;
pub mod crest;
mod crowd;
mod exact;
mod groups;
mod lanes;
mod lanesample;
mod lanevec;
mod record;
mod rk4;
pub mod rule;
mod spare;
mod vector;

use super::error::SolverError;
use super::response::{Counters, Interval, PointResponse, Response, SeriesSink, keeping_series};
use crate::pedestrian::linear::{Body, HarmonicSum, LinearPedestrian, Pacing};
use crate::structure::{ShapeTable, Structure};

pub use lanes::Isa;
pub use spare::recycle;

/// Time-stepping scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Classical 4th-order Runge–Kutta; the load and the shapes are sampled at t, t + h/2 and
    /// t + h. Stable for ω h < 2.8; the solver refuses ω h ≥ 2.
    Rk4,
    /// Each mode and each SMD body as its own damped oscillator, advanced exactly over the
    /// step (matrix exponential), with everything that couples or loads them (the walking
    /// load and F_int of Eq. 11 through φ(x_p(t))) taken linear over the step and implicit at
    /// its end (Nigam & Jennings 1969 for piecewise-linear loads). Second order, one sample
    /// per step, and a much shorter dependency chain than RK4; within 0.1 % of RK4 at
    /// dt/10 on the thesis crossings (tests/suite/linear_exact.rs). The same ω h < 2 limit applies,
    /// for accuracy rather than stability.
    Exact,
    /// [`Integrator::Exact`] with the walking load held quadratic over the step, through its
    /// samples at t, t + h/2 and t + h, and with SMD bodies on the coupling too (each mode's
    /// and each body's forcing, the middle and end values implicit): the errors fall to fourth
    /// order, so a step several times larger holds RK4's accuracy (docs/models.md "Default
    /// step"). The default for MF/SMD runs.
    ExactQuadratic,
}

/// How to integrate one run.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    /// Fixed time step h, s (1e-3 reproduces the thesis figures, docs/findings.md).
    pub dt_s: f64,
    /// Time-stepping scheme.
    pub integrator: Integrator,
    /// Extra time after the last group has left the path, s (free decay, as in Fig. 41).
    pub tail_s: f64,
    /// Fixed simulated time from t = 0, s, instead of "until the last group has left + tail";
    /// required when a group stands still.
    pub duration_s: Option<f64>,
    /// Also return the full time histories as a [`Series`](super::response::Series).
    pub record_series: bool,
}

impl Default for SolverSettings {
    /// RK4 at 1 ms, no tail, no fixed duration, no series.
    fn default() -> Self {
        Self {
            dt_s: 1e-3,
            integrator: Integrator::Rk4,
            tail_s: 0.0,
            duration_s: None,
            record_series: false,
        }
    }
}

/// What a group experienced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PedestrianResponse {
    /// Largest |ü_p| of the SMD body while on the structure, m/s²; None for MF. u_p of Eq. 12
    /// is the body's own (absolute) interaction displacement, so ü_p is its acceleration.
    pub body_acceleration_max_mps2: Option<f64>,
}

/// Result of one crossing: the window is the union of the groups' on-structure intervals; the
/// series (when [`SolverSettings::record_series`] is set) holds per point `a_<name>_mps2` and
/// `y_<name>_m`, then per mode `y_mode<i>_m` (1-based).
pub type ModalResponse = Response<PedestrianResponse>;

/// Most samples a run may produce per channel (≈ 1.6 GB of f64), to fail early on a typo.
const MAX_SAMPLES: f64 = 2e8;

/// Largest ω h accepted for RK4 (its stability limit on the imaginary axis is 2.83).
const MAX_OMEGA_DT: f64 = 2.0;

/// Integrate `pedestrians` crossing `structure` from t = 0, everything at rest.
pub fn solve(
    structure: &Structure,
    pedestrians: &[LinearPedestrian],
    settings: &SolverSettings,
) -> Result<ModalResponse, SolverError> {
    keeping_series(settings.record_series, |sink| {
        solve_into(structure, pedestrians, settings, sink)
    })
}

/// [`solve`], handing the series sample by sample to `sink` when given (whatever
/// [`SolverSettings::record_series`] says) instead of keeping them: the response's `series`
/// is None.
pub fn solve_into(
    structure: &Structure,
    pedestrians: &[LinearPedestrian],
    settings: &SolverSettings,
    sink: Option<&mut dyn SeriesSink>,
) -> Result<ModalResponse, SolverError> {
    Prepared::new(structure, pedestrians, settings)?.solve(settings.integrator, sink)
}

/// Lane widths [`solve_batch`] takes besides 1 (scalar).
pub const LANE_WIDTHS: [usize; 2] = [4, 8];

/// One run's inputs for [`solve_batch`].
pub type Job<'a> = (&'a Structure, &'a [LinearPedestrian], &'a SolverSettings);

/// [`solve`] each of `jobs` (without series: `record_series` is ignored), advancing runs in
/// lanes of `lanes` (one of [`LANE_WIDTHS`]; any other value solves each run alone):
/// consecutive runs that share their scheme, step and layout (docs/performance.md "Lanes")
/// step together, one per lane, those of like length side by side (a lane that is done idles
/// to its batch's end). Each response is the one [`solve`] gives, to the bit, in `jobs`' order.
pub fn solve_batch(jobs: &[Job<'_>], lanes: usize) -> Vec<Result<ModalResponse, SolverError>> {
    solve_batch_on(jobs, lanes, Isa::detect())
}

/// [`solve_batch`] with the lanes' step loop compiled for `isa` (the same bits on each; tests
/// run both).
pub fn solve_batch_on(
    jobs: &[Job<'_>],
    lanes: usize,
    isa: Isa,
) -> Vec<Result<ModalResponse, SolverError>> {
    let prepared: Vec<Result<Prepared, SolverError>> = jobs
        .iter()
        .map(|&(structure, pedestrians, settings)| {
            Prepared::new(
                structure,
                pedestrians,
                &SolverSettings {
                    record_series: false,
                    ..settings.clone()
                },
            )
        })
        .collect();
    let keys = lane_keys(&prepared, jobs);
    let steps = step_counts(&prepared);
    let mut out: Vec<Option<Result<ModalResponse, SolverError>>> =
        (0..jobs.len()).map(|_| None).collect();
    let mut prepared: Vec<Option<Result<Prepared, SolverError>>> =
        prepared.into_iter().map(Some).collect();
    for batch in batches(&keys, &steps, lanes) {
        let i = batch[0];
        if batch.len() == 1 {
            out[i] = prepared[i]
                .take()
                .map(|p| p.and_then(|p| p.solve(jobs[i].2.integrator, None)));
            continue;
        }
        let runs: Vec<Prepared> = batch
            .iter()
            .filter_map(|&j| prepared[j].take().and_then(Result::ok))
            .collect();
        let lane_runs: Vec<lanes::LaneRun<'_>> = runs
            .iter()
            .map(|p| lanes::LaneRun {
                model: &p.model,
                steps: p.steps,
            })
            .collect();
        let integrator = jobs[i].2.integrator;
        let quadratic = integrator == Integrator::ExactQuadratic;
        let outputs = match (runs[0].model.modes.len(), lanes) {
            (1, 8) => lanes::solve::<1, 8>(&lane_runs, quadratic, isa),
            (2, 8) => lanes::solve::<2, 8>(&lane_runs, quadratic, isa),
            (3, 8) => lanes::solve::<3, 8>(&lane_runs, quadratic, isa),
            (1, _) => lanes::solve::<1, 4>(&lane_runs, quadratic, isa),
            (2, _) => lanes::solve::<2, 4>(&lane_runs, quadratic, isa),
            _ => lanes::solve::<3, 4>(&lane_runs, quadratic, isa),
        };
        drop(lane_runs);
        for ((&j, run), o) in batch.iter().zip(runs).zip(outputs) {
            out[j] = Some(o.map(|o| run.respond(o, integrator)));
        }
    }
    out.into_iter().flatten().collect()
}

/// How [`solve_batch`] groups `jobs` at lane width `lanes`: the number of runs in each
/// batch, 1 for a run solved alone (benches and tests report it).
pub fn lane_batches(jobs: &[Job<'_>], lanes: usize) -> Vec<usize> {
    let prepared: Vec<Result<Prepared, SolverError>> = jobs
        .iter()
        .map(|&(structure, pedestrians, settings)| Prepared::new(structure, pedestrians, settings))
        .collect();
    batches(&lane_keys(&prepared, jobs), &step_counts(&prepared), lanes)
        .into_iter()
        .map(|b| b.len())
        .collect()
}

/// Each job's [`lanes::LaneKey`]; None for a run that lanes do not take (or that fails).
fn lane_keys(
    prepared: &[Result<Prepared, SolverError>],
    jobs: &[Job<'_>],
) -> Vec<Option<lanes::LaneKey>> {
    prepared
        .iter()
        .zip(jobs)
        .map(|(p, job)| {
            p.as_ref()
                .ok()
                .and_then(|p| lanes::LaneKey::of(&p.model, job.2.integrator))
        })
        .collect()
}

/// Each job's step count (0 for one that fails).
fn step_counts(prepared: &[Result<Prepared, SolverError>]) -> Vec<usize> {
    prepared
        .iter()
        .map(|p| p.as_ref().map_or(0, |p| p.steps))
        .collect()
}

/// The batches of [`solve_batch`], as job indices: each stretch of consecutive runs of one
/// key, ordered by step count (ties in job order), cut into batches of `lanes` (one of
/// [`LANE_WIDTHS`], else 1), so that lanes of a batch end close together.
fn batches<K: PartialEq>(keys: &[Option<K>], steps: &[usize], lanes: usize) -> Vec<Vec<usize>> {
    let width = if LANE_WIDTHS.contains(&lanes) {
        lanes
    } else {
        1
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < keys.len() {
        let mut end = i + 1;
        while width > 1 && end < keys.len() && keys[i].is_some() && keys[end] == keys[i] {
            end += 1;
        }
        let mut stretch: Vec<usize> = (i..end).collect();
        stretch.sort_by_key(|&j| steps[j]);
        out.extend(stretch.chunks(width).map(<[usize]>::to_vec));
        i = end;
    }
    out
}

/// A run ready for its step loop: the validated system, its step count and its window.
struct Prepared {
    model: LinearSystem,
    steps: usize,
    window: Vec<Interval>,
}

impl Prepared {
    fn new(
        structure: &Structure,
        pedestrians: &[LinearPedestrian],
        settings: &SolverSettings,
    ) -> Result<Self, SolverError> {
        let model = LinearSystem::new(structure, pedestrians, settings)?;
        let end_s = run_end_s(structure.length_m, pedestrians, settings)?;
        let steps = (end_s / settings.dt_s - 1e-9).ceil().max(1.0);
        if steps > MAX_SAMPLES {
            return Err(SolverError::TooManySteps {
                steps,
                dt_s: settings.dt_s,
                limit: MAX_SAMPLES,
            });
        }
        let steps = steps as usize;
        let window = window(
            structure.length_m,
            pedestrians,
            steps as f64 * settings.dt_s,
        );
        Ok(Self {
            model,
            steps,
            window,
        })
    }

    /// Run the scalar step loop of `integrator`.
    fn solve(
        self,
        integrator: Integrator,
        sink: Option<&mut dyn SeriesSink>,
    ) -> Result<ModalResponse, SolverError> {
        let (model, steps) = (&self.model, self.steps);
        let out = match (integrator, model.modes.len()) {
            (Integrator::Rk4, 1) => rk4::step_loop::<[f64; 1]>(model, steps, sink),
            (Integrator::Rk4, 2) => rk4::step_loop::<[f64; 2]>(model, steps, sink),
            (Integrator::Rk4, 3) => rk4::step_loop::<[f64; 3]>(model, steps, sink),
            (Integrator::Rk4, _) => rk4::step_loop::<Vec<f64>>(model, steps, sink),
            (Integrator::Exact, 1) => exact::step_loop::<[f64; 1], false>(model, steps, sink),
            (Integrator::Exact, 2) => exact::step_loop::<[f64; 2], false>(model, steps, sink),
            (Integrator::Exact, 3) => exact::step_loop::<[f64; 3], false>(model, steps, sink),
            (Integrator::Exact, _) => exact::step_loop::<Vec<f64>, false>(model, steps, sink),
            (Integrator::ExactQuadratic, 1) => {
                exact::step_loop::<[f64; 1], true>(model, steps, sink)
            }
            (Integrator::ExactQuadratic, 2) => {
                exact::step_loop::<[f64; 2], true>(model, steps, sink)
            }
            (Integrator::ExactQuadratic, 3) => {
                exact::step_loop::<[f64; 3], true>(model, steps, sink)
            }
            (Integrator::ExactQuadratic, _) => {
                exact::step_loop::<Vec<f64>, true>(model, steps, sink)
            }
        }?;
        Ok(self.respond(out, integrator))
    }

    /// The response from the step loop's outputs.
    fn respond(self, out: record::Outputs, integrator: Integrator) -> ModalResponse {
        let scheme_steps = self.steps as u64;
        let counters = match integrator {
            Integrator::Rk4 => Counters {
                steps: scheme_steps,
                rk4_steps: scheme_steps,
                ..Counters::default()
            },
            Integrator::Exact | Integrator::ExactQuadratic => Counters {
                steps: scheme_steps,
                exact_steps: scheme_steps,
                ..Counters::default()
            },
        };
        Response {
            dt_s: self.model.dt_s,
            window: self.window,
            points: self
                .model
                .point_names
                .into_iter()
                .zip(out.accelerations)
                .map(|(name, acceleration_mps2)| PointResponse {
                    name,
                    acceleration_mps2,
                })
                .collect(),
            pedestrians: out
                .body_max
                .into_iter()
                .map(|body_acceleration_max_mps2| PedestrianResponse {
                    body_acceleration_max_mps2,
                })
                .collect(),
            series: None,
            counters,
        }
    }
}

fn run_end_s(
    length_m: f64,
    pedestrians: &[LinearPedestrian],
    settings: &SolverSettings,
) -> Result<f64, SolverError> {
    if let Some(d) = settings.duration_s {
        return if d.is_finite() && d > 0.0 {
            Ok(d)
        } else {
            Err(SolverError::Duration { duration_s: d })
        };
    }
    if !(settings.tail_s.is_finite() && settings.tail_s >= 0.0) {
        return Err(SolverError::Tail {
            tail_s: settings.tail_s,
        });
    }
    let last_off = pedestrians
        .iter()
        .map(|p| p.on_interval_s(length_m).1)
        .fold(f64::NEG_INFINITY, f64::max);
    if last_off == f64::INFINITY {
        Err(SolverError::StandsStill)
    } else if last_off == f64::NEG_INFINITY {
        Err(SolverError::NoPedestriansNoDuration)
    } else {
        Ok(last_off + settings.tail_s)
    }
}

/// Checks the structure both solvers need: a positive length, modes with positive mass and
/// frequency and damping ≥ 0, and mode shapes finite along the path; returns the shapes
/// tabulated along the path (built once, used by the step loop).
pub(crate) fn validate_structure(structure: &Structure) -> Result<Vec<ShapeTable>, SolverError> {
    let length_m = structure.length_m;
    if !(length_m.is_finite() && length_m > 0.0) {
        return Err(SolverError::Length { length_m });
    }
    for (i, m) in structure.modes.iter().enumerate() {
        let ok = m.mass_kg > 0.0 && m.frequency_hz > 0.0 && m.damping_ratio >= 0.0;
        if !(ok
            && m.mass_kg.is_finite()
            && m.frequency_hz.is_finite()
            && m.damping_ratio.is_finite())
        {
            return Err(SolverError::Mode {
                mode: i + 1,
                mass_kg: m.mass_kg,
                frequency_hz: m.frequency_hz,
                damping_ratio: m.damping_ratio,
            });
        }
    }
    let tables = structure.shape_tables();
    if let Some(i) = tables.iter().position(ShapeTable::has_non_finite) {
        return Err(SolverError::Shape {
            mode: i + 1,
            length_m,
        });
    }
    Ok(tables)
}

/// Union of the groups' on-structure intervals within the record, 0 to `end_s`.
fn window(length_m: f64, pedestrians: &[LinearPedestrian], end_s: f64) -> Vec<Interval> {
    let mut intervals: Vec<Interval> = pedestrians
        .iter()
        .filter_map(|p| {
            let (on, off) = p.on_interval_s(length_m);
            let (start_s, end_s) = (on.max(0.0), off.min(end_s));
            (start_s <= end_s).then_some(Interval { start_s, end_s })
        })
        .collect();
    intervals.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
    let mut merged: Vec<Interval> = Vec::with_capacity(intervals.len());
    for r in intervals {
        match merged.last_mut() {
            Some(last) if r.start_s <= last.end_s => last.end_s = last.end_s.max(r.end_s),
            _ => merged.push(r),
        }
    }
    merged
}

/// SMD body of a group as the step loop needs it: N m_p, N c_p, N k_p (Eq. 12).
#[derive(Clone, Copy, Debug)]
struct BodyCoefficients {
    mass_kg: f64,
    damping_n_s_per_m: f64,
    stiffness_n_per_m: f64,
}

/// One validated group, with its on-structure interval.
struct Group {
    /// N M g, N.
    weight_n: f64,
    load: HarmonicSum,
    /// Load through |φ_i(x_p)| (a code load in the sign of the mode; MF only, so φ here
    /// carries nothing but the load).
    mode_sign: bool,
    pacing: Pacing,
    enter_at_s: f64,
    /// Structure coordinate x at entry, m: x0 forward, L − x0 backward.
    x_start_m: f64,
    /// dx/dt in structure coordinates, m/s: ±v by direction, so that the step loop maps the
    /// walker's path to x with no branch.
    velocity_mps: f64,
    on_s: f64,
    off_s: f64,
    /// None for MF.
    body: Option<BodyCoefficients>,
}

/// One validated mode: m_i, c_i, k_i of Eq. 14 and its shape sampled along the path.
struct ModeCoefficients {
    mass_kg: f64,
    damping_n_s_per_m: f64,
    stiffness_n_per_m: f64,
    table: ShapeTable,
}

/// The validated linear system (Eqs. 12–16), ready for the step loop.
struct LinearSystem {
    dt_s: f64,
    modes: Vec<ModeCoefficients>,
    groups: Vec<Group>,
    /// Per response point, φ_i(x_r) for each mode i.
    point_phi: Vec<Vec<f64>>,
    point_names: Vec<String>,
}

impl LinearSystem {
    fn new(
        structure: &Structure,
        pedestrians: &[LinearPedestrian],
        settings: &SolverSettings,
    ) -> Result<Self, SolverError> {
        let dt_s = settings.dt_s;
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(SolverError::TimeStep { dt_s });
        }
        let tables = validate_structure(structure)?;
        let length = structure.length_m;
        let mut omega_max = structure
            .modes
            .iter()
            .map(|m| m.omega())
            .fold(0.0, f64::max);
        if let Some(p) = structure
            .points
            .iter()
            .find(|p| !(p.x_m >= 0.0 && p.x_m <= length))
        {
            return Err(SolverError::PointOutside {
                name: p.name.clone(),
                x_m: p.x_m,
                length_m: length,
            });
        }
        let mut groups = Vec::with_capacity(pedestrians.len());
        for (i, p) in pedestrians.iter().enumerate() {
            p.validate(length)
                .map_err(|reason| SolverError::Pedestrian {
                    pedestrian: i,
                    reason,
                })?;
            let n = f64::from(p.count);
            let body = match p.body {
                Body::Force | Body::CodeForce(_) => None,
                Body::Smd(b) => {
                    omega_max = omega_max.max((b.stiffness_n_per_m / b.mass_kg).sqrt());
                    Some(BodyCoefficients {
                        mass_kg: n * b.mass_kg,
                        damping_n_s_per_m: n * b.damping_n_s_per_m,
                        stiffness_n_per_m: n * b.stiffness_n_per_m,
                    })
                }
            };
            let (on_s, off_s) = p.on_interval_s(length);
            groups.push(Group {
                weight_n: p.weight_n(),
                load: p.load(),
                mode_sign: p.in_mode_sign(),
                pacing: p.pacing.clone(),
                enter_at_s: p.enter_at_s,
                x_start_m: p.direction.to_structure_m(p.x0_m, length),
                velocity_mps: p.direction.sign() * p.speed_mps,
                on_s,
                off_s,
                body,
            });
        }
        if omega_max * dt_s >= MAX_OMEGA_DT {
            return Err(SolverError::StepTooLarge {
                dt_s,
                frequency_hz: omega_max / std::f64::consts::TAU,
                max_dt_s: MAX_OMEGA_DT / omega_max,
            });
        }
        let point_phi = structure
            .points
            .iter()
            .map(|p| tables.iter().map(|t| t.value(p.x_m)).collect())
            .collect();
        let modes = structure
            .modes
            .iter()
            .zip(tables)
            .map(|(m, table)| ModeCoefficients {
                mass_kg: m.mass_kg,
                damping_n_s_per_m: m.damping_n_s_per_m(),
                stiffness_n_per_m: m.stiffness_n_per_m(),
                table,
            })
            .collect();
        Ok(Self {
            dt_s,
            modes,
            groups,
            point_phi,
            point_names: structure.points.iter().map(|p| p.name.clone()).collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::batches;

    /// A stretch of one key goes in batches of like length, every job once; a job of another
    /// key, or one the lanes do not take, breaks the stretch.
    #[test]
    fn batches_pair_runs_of_like_length() {
        let keys = [
            Some(1),
            Some(1),
            Some(1),
            Some(1),
            Some(1),
            None,
            Some(1),
            Some(2),
        ];
        let steps = [50, 10, 40, 20, 30, 5, 60, 70];
        assert_eq!(
            batches(&keys, &steps, 4),
            vec![vec![1, 3, 4, 2], vec![0], vec![5], vec![6], vec![7]]
        );
        assert_eq!(
            batches(&keys, &steps, 8),
            vec![vec![1, 3, 4, 2, 0], vec![5], vec![6], vec![7]]
        );
        // A width the lanes do not take solves each run alone, in order.
        let alone: Vec<Vec<usize>> = (0..8).map(|i| vec![i]).collect();
        assert_eq!(batches(&keys, &steps, 1), alone);
    }
}
