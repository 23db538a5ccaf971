//! What a solve returns, the same shape for both solvers: named response points with their
//! acceleration histories, the on-structure window as time intervals, per-pedestrian results,
//! the recorded series and the work counters. Metrics and output read these types; the
//! solver reads nothing of theirs.

use super::error::SolverError;
use std::ops::Range;

/// Time histories of one run in wide form: one time vector and named channels of equal length.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Sample times, s.
    pub t_s: Vec<f64>,
    /// (channel name with unit suffix, e.g. `a_midspan_mps2`, samples).
    pub channels: Vec<(String, Vec<f64>)>,
}

/// Where a solve puts its time histories, sample by sample as it goes, so a long run need not
/// keep them whole: [`Series`] keeps them in memory; the runner streams them to disk.
pub trait SeriesSink {
    /// The channel names (with unit suffix, e.g. `a_midspan_mps2`), in the order of every
    /// later sample's values; called once, before the first sample.
    fn channels(&mut self, names: Vec<String>);
    /// One sample at `t_s`: one value per channel.
    fn sample(&mut self, t_s: f64, values: &[f64]);
}

impl SeriesSink for Series {
    fn channels(&mut self, names: Vec<String>) {
        self.channels = names.into_iter().map(|n| (n, Vec::new())).collect();
    }

    fn sample(&mut self, t_s: f64, values: &[f64]) {
        self.t_s.push(t_s);
        for ((_, c), v) in self.channels.iter_mut().zip(values) {
            c.push(*v);
        }
    }
}

/// Run `solve` with a [`Series`] as its sink when `record` asks, and keep it in the response:
/// the in-memory form of a solver's `*_into` function.
pub fn keeping_series<P>(
    record: bool,
    solve: impl FnOnce(Option<&mut dyn SeriesSink>) -> Result<Response<P>, SolverError>,
) -> Result<Response<P>, SolverError> {
    let mut series = record.then(Series::default);
    let response = solve(series.as_mut().map(|s| s as &mut dyn SeriesSink))?;
    Ok(Response { series, ..response })
}

/// Acceleration history at one response point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointResponse {
    /// Response point name (as in the structure).
    pub name: String,
    /// Vertical acceleration Σ_i φ_i(x_r) ÿ_i at t = n·dt, n = 0, 1, …, m/s².
    pub acceleration_mps2: Vec<f64>,
}

/// A span of time within a record, s: where a pedestrian is on the structure. Its ends are
/// exact times, not samples, so that a metric over it (the RMS) can weigh the samples at its
/// edges by how much of their step lies inside and not move with where the samples fall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Start, s.
    pub start_s: f64,
    /// End, s (≥ start).
    pub end_s: f64,
}

impl Interval {
    /// The samples at n·`dt_s` (n < `len`) that lie in the interval, its ends included (to
    /// within 1e-9 of a step, so an end on a sample counts it).
    pub fn samples(&self, dt_s: f64, len: usize) -> Range<usize> {
        let first = (self.start_s / dt_s - 1e-9).ceil();
        let last = (self.end_s / dt_s + 1e-9).floor() + 1.0;
        let clamp = |n: f64| (n.max(0.0) as usize).min(len);
        let end = clamp(last);
        clamp(first).min(end)..end
    }
}

/// Result of one solve, `P` per pedestrian.
#[derive(Clone, Debug)]
pub struct Response<P> {
    /// Sampling interval of `points` and `series` (the time step), s; samples at n·dt from 0.
    pub dt_s: f64,
    /// Intervals during which a pedestrian is on the structure (sorted, disjoint, within the
    /// record): the window of a_max and a_rms. Empty without a structure.
    pub window: Vec<Interval>,
    /// One history per response point, in structure order (empty without a structure).
    pub points: Vec<PointResponse>,
    /// One entry per pedestrian (or group), in input order.
    pub pedestrians: Vec<P>,
    /// Time histories, when the settings ask for them.
    pub series: Option<Series>,
    /// The work the solve did.
    pub counters: Counters,
}

/// Work counters of a solve, to make performance visible from inside a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Time steps taken (each sample interval once).
    pub steps: u64,
    /// Steps taken by classic RK4.
    pub rk4_steps: u64,
    /// Steps taken by Adams–Bashforth 4.
    pub ab4_steps: u64,
    /// Steps taken by the exact (matrix-exponential) modal scheme.
    pub exact_steps: u64,
    /// Gait events (touch-downs and toe-offs).
    pub gait_events: u64,
    /// RK4 sub-steps spent locating gait events (regula falsi iterations).
    pub root_iterations: u64,
    /// Bipedal walker-steps: each time step once per walker on the move.
    pub walker_steps: u64,
    /// Of [`Self::walker_steps`], those a walker took by Adams–Bashforth 4 (in a crowd, the
    /// share that shows whether one walker's event sends the others back to RK4).
    pub walker_ab4_steps: u64,
}

impl Counters {
    /// Add `other`'s counts to these (to sum runs).
    pub fn add(&mut self, other: &Counters) {
        self.steps += other.steps;
        self.rk4_steps += other.rk4_steps;
        self.ab4_steps += other.ab4_steps;
        self.exact_steps += other.exact_steps;
        self.gait_events += other.gait_events;
        self.root_iterations += other.root_iterations;
        self.walker_steps += other.walker_steps;
        self.walker_ab4_steps += other.walker_ab4_steps;
    }

    /// Each count with its name (the names of the manifest's `counters`).
    pub fn named(&self) -> [(&'static str, u64); 8] {
        [
            ("steps", self.steps),
            ("rk4_steps", self.rk4_steps),
            ("ab4_steps", self.ab4_steps),
            ("exact_steps", self.exact_steps),
            ("gait_events", self.gait_events),
            ("root_iterations", self.root_iterations),
            ("walker_steps", self.walker_steps),
            ("walker_ab4_steps", self.walker_ab4_steps),
        ]
    }
}

/// How a bipedal pedestrian's walk ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GaitStatus {
    /// Walked until the end of the run.
    Walking,
    /// The CoM fell to half the rest length above the surface (the "z → 0" failure), at t_s.
    Fell {
        /// Time of the fall, s.
        t_s: f64,
    },
    /// BM2's forward speed became negative, at t_s.
    Backwards {
        /// Time the speed changed sign, s.
        t_s: f64,
    },
    /// No touch-down for so long that the walker is stuck, since t_s.
    Stalled {
        /// Time of the last touch-down (or of the start), s.
        t_s: f64,
    },
}

impl GaitStatus {
    /// True for a walk that did not fail.
    pub fn is_walking(&self) -> bool {
        matches!(self, GaitStatus::Walking)
    }
}

/// One bipedal step: from its touch-down to the next one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    /// Touch-down time, s.
    pub td_time_s: f64,
    /// CoM position at touch-down, m along the path.
    pub td_com_x_m: f64,
    /// New foot point, m along the path.
    pub foot_x_m: f64,
    /// Surface height under the new foot at touch-down, m.
    pub foot_y_m: f64,
    /// Angle of the new leg at touch-down, degrees from the horizontal (θ0 after convergence).
    pub attack_angle_deg: f64,
    /// ż at touch-down, m/s.
    pub td_vertical_velocity_mps: f64,
    /// ẋ at touch-down, m/s.
    pub td_forward_velocity_mps: f64,
    /// Distance from the trailing foot to the new foot, m.
    pub step_length_m: f64,
    /// Phase of the surface motion under the new foot at touch-down, degrees in [0, 360);
    /// `None` on rigid ground.
    pub surface_phase_deg: Option<f64>,
    /// Toe-off of the trailing leg that ended this step's double support, s.
    pub to_time_s: Option<f64>,
    /// Largest single-leg vertical GRF during the step, N.
    pub max_leg_grf_n: f64,
    /// Smallest axial force of a leg in contact during the step, N (negative = tension).
    pub min_axial_n: f64,
}
