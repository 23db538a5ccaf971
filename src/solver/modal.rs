//! Coupled modal integrator for MF/SMD pedestrians: all modes and all pedestrian DOFs of the
//! Pfeil et al. (2014) system, Eqs. 11–17, integrated together at a fixed step.
//!
//! Per mode i and SMD group p, with z and y upward (MODELS.md "Axes and signs"), so the
//! structure carries −F(t):
//!
//! - structure: m_i ÿ_i + c_i ẏ_i + k_i y_i = Σ_p φ_i(x_p) [c_p (u̇_p − u̇_s) + k_p (u_p − u_s) − F_p(t)]
//!   (Eqs. 14–15 with F_int of Eq. 11),
//! - body: m_p ü_p + c_p (u̇_p − u̇_s) + k_p (u_p − u_s) = 0 (Eq. 12), u_s = Σ_i φ_i(x_p) y_i (Eq. 13).
//!
//! An MF group has null body parameters (Sec. 3.1) and no DOF. Off the structure a group has
//! φ = 0: it neither loads nor couples.

use crate::metrics::Series;
use crate::pedestrian::linear::{Body, HarmonicSum, LinearPedestrian, Pacing};
use crate::structure::{ShapeTable, Structure};
use std::ops::Range;

/// Time-stepping scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Classical 4th-order Runge–Kutta; the load and the shapes are sampled at t, t + h/2 and
    /// t + h. Stable for ω h < 2.8; the solver refuses ω h ≥ 2.
    Rk4,
}

/// How to integrate one run.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    /// Fixed time step h, s (1e-3 reproduces the thesis figures, MODELS.md).
    pub dt_s: f64,
    /// Time-stepping scheme.
    pub integrator: Integrator,
    /// Extra time after the last group has left the path, s (free decay, as in Fig. 41).
    pub tail_s: f64,
    /// Fixed simulated time from t = 0, s, instead of "until the last group has left + tail";
    /// required when a group stands still.
    pub duration_s: Option<f64>,
    /// Also return the full time histories as a [`Series`].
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

/// Acceleration history at one response point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointResponse {
    /// Response point name (as in the structure).
    pub name: String,
    /// Vertical acceleration Σ_i φ_i(x_r) ÿ_i at t = n·dt, n = 0..=steps, m/s².
    pub acceleration_mps2: Vec<f64>,
}

/// What a group experienced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PedestrianResponse {
    /// Largest |ü_p| of the SMD body while on the structure, m/s²; None for MF. u_p of Eq. 12
    /// is the body's own (absolute) interaction displacement, so ü_p is its acceleration.
    pub body_acceleration_max_mps2: Option<f64>,
}

/// Result of one crossing.
#[derive(Clone, Debug)]
pub struct ModalResponse {
    /// Sample interval (the step), s.
    pub dt_s: f64,
    /// Sample ranges during which at least one group is on the structure (sorted, disjoint):
    /// the window of a_max and a_rms.
    pub window: Vec<Range<usize>>,
    /// One history per response point, in structure order.
    pub points: Vec<PointResponse>,
    /// One entry per group, in input order.
    pub pedestrians: Vec<PedestrianResponse>,
    /// t, then per point `a_<name>_mps2` and `y_<name>_m`, then per mode `y_mode<i>_m`
    /// (1-based), when [`SolverSettings::record_series`] is set.
    pub series: Option<Series>,
}

/// Most samples a run may produce per channel (≈ 1.6 GB of f64), to fail early on a typo.
const MAX_SAMPLES: f64 = 2e8;

/// Largest ω h accepted for RK4 (its stability limit on the imaginary axis is 2.83).
const MAX_OMEGA_DT: f64 = 2.0;

/// Half-steps between exact re-evaluations of sin φ, cos φ for a constant pacing rate; in
/// between they advance by rotation (rounding drift stays below 1e-13).
const RESYNC_HALF_STEPS: u64 = 1024;

/// Integrate `pedestrians` crossing `structure` from t = 0, everything at rest.
pub fn solve(
    structure: &Structure,
    pedestrians: &[LinearPedestrian],
    settings: &SolverSettings,
) -> Result<ModalResponse, String> {
    let model = Model::new(structure, pedestrians, settings)?;
    let end_s = run_end_s(structure.length_m, pedestrians, settings)?;
    let steps = (end_s / settings.dt_s - 1e-9).ceil().max(1.0);
    if steps > MAX_SAMPLES {
        return Err(format!(
            "{steps:.0} steps of {} s exceed the limit of {MAX_SAMPLES:.0}",
            settings.dt_s
        ));
    }
    let window = window(
        structure.length_m,
        pedestrians,
        settings.dt_s,
        steps as usize,
    );
    match settings.integrator {
        Integrator::Rk4 => model.run_rk4(steps as usize, window, settings.record_series),
    }
}

fn run_end_s(
    length_m: f64,
    pedestrians: &[LinearPedestrian],
    settings: &SolverSettings,
) -> Result<f64, String> {
    if let Some(d) = settings.duration_s {
        return if d.is_finite() && d > 0.0 {
            Ok(d)
        } else {
            Err(format!("duration must be positive, got {d} s"))
        };
    }
    if !(settings.tail_s.is_finite() && settings.tail_s >= 0.0) {
        return Err(format!("tail must be ≥ 0 s, got {} s", settings.tail_s));
    }
    let last_off = pedestrians
        .iter()
        .map(|p| p.on_interval_s(length_m).1)
        .fold(f64::NEG_INFINITY, f64::max);
    if last_off == f64::INFINITY {
        Err("a pedestrian stands still (speed 0) and never leaves: set a duration".into())
    } else if last_off == f64::NEG_INFINITY {
        Err("no pedestrians: set a duration to simulate the structure alone".into())
    } else {
        Ok(last_off + settings.tail_s)
    }
}

/// Union of the groups' on-structure intervals as sample ranges within 0..=steps.
fn window(
    length_m: f64,
    pedestrians: &[LinearPedestrian],
    dt_s: f64,
    steps: usize,
) -> Vec<Range<usize>> {
    let mut ranges: Vec<Range<usize>> = pedestrians
        .iter()
        .filter_map(|p| {
            let (on, off) = p.on_interval_s(length_m);
            let start = (on / dt_s - 1e-9).ceil() as usize;
            let end = ((off / dt_s + 1e-9).floor().min(steps as f64) as usize) + 1;
            (start < end).then_some(start..end)
        })
        .collect();
    ranges.sort_by_key(|r| r.start);
    let mut merged: Vec<Range<usize>> = Vec::with_capacity(ranges.len());
    for r in ranges {
        match merged.last_mut() {
            Some(last) if r.start <= last.end => last.end = last.end.max(r.end),
            _ => merged.push(r),
        }
    }
    merged
}

/// sin φ, cos φ of one group's load phase at successive half steps.
struct PhaseClock {
    pacing: Pacing,
    enter_at_s: f64,
    half_dt_s: f64,
    /// Index k of the current half step, t = k h/2.
    k: u64,
    sin: f64,
    cos: f64,
    /// Rotation by 2π f_s h/2 for a constant rate, None for a history.
    rotation: Option<(f64, f64)>,
}

impl PhaseClock {
    fn new(pacing: &Pacing, enter_at_s: f64, dt_s: f64) -> Self {
        let half_dt_s = 0.5 * dt_s;
        let rotation = match pacing {
            Pacing::Constant { fs_hz } => {
                Some((std::f64::consts::TAU * fs_hz * half_dt_s).sin_cos())
            }
            Pacing::History(_) => None,
        };
        let (sin, cos) = pacing.phase_rad(-enter_at_s).sin_cos();
        Self {
            pacing: pacing.clone(),
            enter_at_s,
            half_dt_s,
            k: 0,
            sin,
            cos,
            rotation,
        }
    }

    /// Move to the next half step.
    #[inline]
    fn advance(&mut self) {
        self.k += 1;
        match self.rotation {
            Some((rs, rc)) if !self.k.is_multiple_of(RESYNC_HALF_STEPS) => {
                (self.sin, self.cos) =
                    (self.sin * rc + self.cos * rs, self.cos * rc - self.sin * rs);
            }
            _ => {
                let tau = self.k as f64 * self.half_dt_s - self.enter_at_s;
                (self.sin, self.cos) = self.pacing.phase_rad(tau).sin_cos();
            }
        }
    }
}

/// One group prepared for the step loop.
struct Group {
    weight_n: f64,
    load: HarmonicSum,
    clock: PhaseClock,
    x0_m: f64,
    speed_mps: f64,
    on_s: f64,
    off_s: f64,
    /// (N m_p, N c_p, N k_p, DOF index) for an SMD group.
    body: Option<(f64, f64, f64, usize)>,
}

/// The loads of all groups at one instant.
#[derive(Clone)]
struct Inputs {
    /// φ_i(x_p) for group p and mode i at p·modes + i; 0 off the structure.
    phi: Vec<f64>,
    /// Load on the structure −N F_p(t), N; 0 off the structure.
    force: Vec<f64>,
    /// Whether group p is on the structure.
    on: Vec<bool>,
}

/// The linear system ready to integrate.
struct Model {
    dt_s: f64,
    modes: usize,
    /// Number of SMD DOFs.
    bodies: usize,
    inv_mass: Vec<f64>,
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    tables: Vec<ShapeTable>,
    groups: Vec<Group>,
    /// φ_i(x_r) for point r and mode i at r·modes + i.
    point_phi: Vec<f64>,
    point_names: Vec<String>,
}

impl Model {
    fn new(
        structure: &Structure,
        pedestrians: &[LinearPedestrian],
        settings: &SolverSettings,
    ) -> Result<Self, String> {
        let dt_s = settings.dt_s;
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(format!("time step must be positive, got {dt_s} s"));
        }
        let length = structure.length_m;
        if !(length.is_finite() && length > 0.0) {
            return Err(format!("structure length must be positive, got {length} m"));
        }
        let mut omega_max: f64 = 0.0;
        for (i, m) in structure.modes.iter().enumerate() {
            let ok = m.mass_kg > 0.0 && m.frequency_hz > 0.0 && m.damping_ratio >= 0.0;
            if !(ok
                && m.mass_kg.is_finite()
                && m.frequency_hz.is_finite()
                && m.damping_ratio.is_finite())
            {
                return Err(format!(
                    "mode {}: mass and frequency must be positive and damping ≥ 0, got {} kg, {} Hz, {}",
                    i + 1,
                    m.mass_kg,
                    m.frequency_hz,
                    m.damping_ratio
                ));
            }
            omega_max = omega_max.max(m.omega());
        }
        let tables = structure.shape_tables();
        if let Some(i) = tables.iter().position(ShapeTable::has_non_finite) {
            return Err(format!(
                "mode {}: the shape is not finite somewhere on 0–{length} m",
                i + 1
            ));
        }
        if let Some(p) = structure
            .points
            .iter()
            .find(|p| !(p.x_m >= 0.0 && p.x_m <= length))
        {
            return Err(format!(
                "response point {} at {} m is outside the path 0–{length} m",
                p.name, p.x_m
            ));
        }
        let mut bodies = 0;
        let mut groups = Vec::with_capacity(pedestrians.len());
        for (i, p) in pedestrians.iter().enumerate() {
            p.validate(length)
                .map_err(|e| format!("pedestrian {i}: {e}"))?;
            let n = f64::from(p.count);
            let body = match p.body {
                Body::Force => None,
                Body::Smd(b) => {
                    omega_max = omega_max.max((b.stiffness_n_per_m / b.mass_kg).sqrt());
                    bodies += 1;
                    Some((
                        n * b.mass_kg,
                        n * b.damping_n_s_per_m,
                        n * b.stiffness_n_per_m,
                        bodies - 1,
                    ))
                }
            };
            let (on_s, off_s) = p.on_interval_s(length);
            groups.push(Group {
                weight_n: p.weight_n(),
                load: HarmonicSum::new(&p.harmonics),
                clock: PhaseClock::new(&p.pacing, p.enter_at_s, dt_s),
                x0_m: p.x0_m,
                speed_mps: p.speed_mps,
                on_s,
                off_s,
                body,
            });
        }
        if omega_max * dt_s >= MAX_OMEGA_DT {
            return Err(format!(
                "time step {dt_s} s is too large for the fastest oscillator ({:.3} Hz): need dt < {:.3e} s",
                omega_max / std::f64::consts::TAU,
                MAX_OMEGA_DT / omega_max
            ));
        }
        let point_phi = structure
            .points
            .iter()
            .flat_map(|p| tables.iter().map(|t| t.value(p.x_m)))
            .collect();
        Ok(Self {
            dt_s,
            modes: structure.modes.len(),
            bodies,
            inv_mass: structure.modes.iter().map(|m| 1.0 / m.mass_kg).collect(),
            damping: structure
                .modes
                .iter()
                .map(|m| m.damping_n_s_per_m())
                .collect(),
            stiffness: structure
                .modes
                .iter()
                .map(|m| m.stiffness_n_per_m())
                .collect(),
            tables,
            groups,
            point_phi,
            point_names: structure.points.iter().map(|p| p.name.clone()).collect(),
        })
    }

    fn state_len(&self) -> usize {
        2 * (self.modes + self.bodies)
    }

    fn new_inputs(&self) -> Inputs {
        let groups = self.groups.len();
        Inputs {
            phi: vec![0.0; groups * self.modes],
            force: vec![0.0; groups],
            on: vec![false; groups],
        }
    }

    /// Fill `inputs` at time t from each group's current clock.
    fn sample_inputs(&self, t_s: f64, inputs: &mut Inputs) {
        let m = self.modes;
        for (p, g) in self.groups.iter().enumerate() {
            let phi = &mut inputs.phi[p * m..(p + 1) * m];
            inputs.on[p] = t_s >= g.on_s && t_s <= g.off_s;
            if inputs.on[p] {
                let x = g.x0_m + g.speed_mps * (t_s - g.on_s);
                for (v, table) in phi.iter_mut().zip(&self.tables) {
                    *v = table.value(x);
                }
                inputs.force[p] = -g.weight_n * g.load.factor(g.clock.sin, g.clock.cos);
            } else {
                phi.fill(0.0);
                inputs.force[p] = 0.0;
            }
        }
    }

    /// Time derivative of the state [y, ẏ, u, u̇] under `inputs` (Eqs. 12–16).
    #[inline]
    fn derivative(&self, state: &[f64], inputs: &Inputs, out: &mut [f64]) {
        let (m, b) = (self.modes, self.bodies);
        let (y, rest) = state.split_at(m);
        let (yd, rest) = rest.split_at(m);
        let (u, ud) = rest.split_at(b);
        let (out_y, rest) = out.split_at_mut(m);
        let (out_yd, rest) = rest.split_at_mut(m);
        let (out_u, out_ud) = rest.split_at_mut(b);
        out_y.copy_from_slice(yd);
        out_yd.fill(0.0);
        for (p, g) in self.groups.iter().enumerate() {
            let phi = &inputs.phi[p * m..(p + 1) * m];
            let mut load = inputs.force[p];
            if let Some((mass, c, k, j)) = g.body {
                let us: f64 = phi.iter().zip(y).map(|(a, b)| a * b).sum();
                let vs: f64 = phi.iter().zip(yd).map(|(a, b)| a * b).sum();
                let f_int = c * (ud[j] - vs) + k * (u[j] - us);
                out_u[j] = ud[j];
                out_ud[j] = -f_int / mass;
                load += f_int;
            }
            for (o, f) in out_yd.iter_mut().zip(phi) {
                *o += f * load;
            }
        }
        for i in 0..m {
            out_yd[i] =
                (out_yd[i] - self.damping[i] * yd[i] - self.stiffness[i] * y[i]) * self.inv_mass[i];
        }
    }

    fn run_rk4(
        mut self,
        steps: usize,
        window: Vec<Range<usize>>,
        record_series: bool,
    ) -> Result<ModalResponse, String> {
        let n = self.state_len();
        let h = self.dt_s;
        let mut recorder = Recorder::new(&self, steps, record_series);
        let mut state = vec![0.0; n];
        let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
        );
        let (mut start, mut mid, mut end) =
            (self.new_inputs(), self.new_inputs(), self.new_inputs());
        self.sample_inputs(0.0, &mut start);
        for step in 0..steps {
            let t = step as f64 * h;
            self.derivative(&state, &start, &mut k1);
            recorder.record(&self, step, &state, &k1, &start);
            self.advance_clocks();
            self.sample_inputs(t + 0.5 * h, &mut mid);
            self.advance_clocks();
            self.sample_inputs(t + h, &mut end);
            axpy(&mut tmp, &state, 0.5 * h, &k1);
            self.derivative(&tmp, &mid, &mut k2);
            axpy(&mut tmp, &state, 0.5 * h, &k2);
            self.derivative(&tmp, &mid, &mut k3);
            axpy(&mut tmp, &state, h, &k3);
            self.derivative(&tmp, &end, &mut k4);
            for i in 0..n {
                state[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
            }
            if !state.iter().all(|v| v.is_finite()) {
                return Err(format!(
                    "the solution blew up (non-finite state) at t = {:.4} s",
                    t + h
                ));
            }
            std::mem::swap(&mut start, &mut end);
        }
        self.derivative(&state, &start, &mut k1);
        recorder.record(&self, steps, &state, &k1, &start);
        Ok(recorder.finish(&self, window))
    }

    fn advance_clocks(&mut self) {
        for g in &mut self.groups {
            g.clock.advance();
        }
    }
}

/// out = x + a·d, element-wise.
#[inline]
fn axpy(out: &mut [f64], x: &[f64], a: f64, d: &[f64]) {
    for ((o, x), d) in out.iter_mut().zip(x).zip(d) {
        *o = x + a * d;
    }
}

/// Collects the outputs sample by sample.
struct Recorder {
    accelerations: Vec<Vec<f64>>,
    body_max: Vec<Option<f64>>,
    series: Option<Series>,
}

impl Recorder {
    fn new(model: &Model, steps: usize, record_series: bool) -> Self {
        let samples = steps + 1;
        let series = record_series.then(|| {
            let mut channels = Vec::new();
            for name in &model.point_names {
                channels.push((format!("a_{name}_mps2"), Vec::with_capacity(samples)));
                channels.push((format!("y_{name}_m"), Vec::with_capacity(samples)));
            }
            for i in 0..model.modes {
                channels.push((format!("y_mode{}_m", i + 1), Vec::with_capacity(samples)));
            }
            Series {
                t_s: Vec::with_capacity(samples),
                channels,
            }
        });
        Self {
            accelerations: vec![Vec::with_capacity(samples); model.point_names.len()],
            body_max: model.groups.iter().map(|g| g.body.map(|_| 0.0)).collect(),
            series,
        }
    }

    /// Record sample `n` from the state and its derivative at t = n·dt.
    #[inline]
    fn record(&mut self, model: &Model, n: usize, state: &[f64], deriv: &[f64], inputs: &Inputs) {
        let m = model.modes;
        let ydd = &deriv[m..2 * m];
        for (r, acc) in self.accelerations.iter_mut().enumerate() {
            let phi = &model.point_phi[r * m..(r + 1) * m];
            acc.push(phi.iter().zip(ydd).map(|(a, b)| a * b).sum());
        }
        let t = n as f64 * model.dt_s;
        for ((g, best), on) in model.groups.iter().zip(&mut self.body_max).zip(&inputs.on) {
            if let (Some((_, _, _, j)), Some(best), true) = (g.body, best, *on) {
                *best = best.max(deriv[2 * m + model.bodies + j].abs());
            }
        }
        if let Some(series) = &mut self.series {
            series.t_s.push(t);
            let y = &state[..m];
            let (per_point, per_mode) = series.channels.split_at_mut(2 * self.accelerations.len());
            for (r, (pair, acc)) in per_point.chunks_mut(2).zip(&self.accelerations).enumerate() {
                let phi = &model.point_phi[r * m..(r + 1) * m];
                pair[0].1.push(acc[n]);
                pair[1].1.push(phi.iter().zip(y).map(|(a, b)| a * b).sum());
            }
            for (c, yi) in per_mode.iter_mut().zip(y) {
                c.1.push(*yi);
            }
        }
    }

    fn finish(self, model: &Model, window: Vec<Range<usize>>) -> ModalResponse {
        ModalResponse {
            dt_s: model.dt_s,
            window,
            points: model
                .point_names
                .iter()
                .zip(self.accelerations)
                .map(|(name, acceleration_mps2)| PointResponse {
                    name: name.clone(),
                    acceleration_mps2,
                })
                .collect(),
            pedestrians: self
                .body_max
                .into_iter()
                .map(|body_acceleration_max_mps2| PedestrianResponse {
                    body_acceleration_max_mps2,
                })
                .collect(),
            series: self.series,
        }
    }
}
