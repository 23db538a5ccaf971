//! The RK4 step loop of the coupled modal system (Eqs. 12–16).
//!
//! Built for speed on the common case (one mode, a few groups, constant pacing) without a
//! second code path:
//! - vectors over modes are `[f64; N]` for one to three modes, so every loop over modes is
//!   unrolled at compile time; more modes use a heap vector ([`ModeVector`]);
//! - only the groups on the structure during a step are visited (an active set fed in entry
//!   order and pruned after exit), so a crowd costs what is on the structure, not what was
//!   created;
//! - the load phase advances by rotation (resynchronised every [`RESYNC_HALF_STEPS`]), each
//!   group's inputs at the end of a step are reused at the start of the next, and nothing is
//!   allocated per step.

use super::exact::{self, BodyPropagator};
use super::{BodyCoefficients, Group, Integrator, ModalResponse, ModeCoefficients, Model};
use super::{PedestrianResponse, PointResponse};
use crate::metrics::Series;
use crate::pedestrian::linear::Pacing;
use std::ops::Range;

/// Half-steps between exact re-evaluations of sin φ, cos φ for a constant pacing rate; in
/// between they advance by rotation (rounding drift stays below 1e-13).
const RESYNC_HALF_STEPS: u64 = 1024;

/// A vector over the modes. Fixed-size arrays let the compiler unroll the mode loops; the
/// heap vector serves any other count.
pub(super) trait ModeVector: Clone {
    /// The vector with `f(i)` for mode i of `modes`.
    fn from_fn(modes: usize, f: impl FnMut(usize) -> f64) -> Self;
    fn values(&self) -> &[f64];
    fn values_mut(&mut self) -> &mut [f64];
}

impl<const N: usize> ModeVector for [f64; N] {
    fn from_fn(_modes: usize, f: impl FnMut(usize) -> f64) -> Self {
        std::array::from_fn(f)
    }

    #[inline(always)]
    fn values(&self) -> &[f64] {
        self
    }

    #[inline(always)]
    fn values_mut(&mut self) -> &mut [f64] {
        self
    }
}

impl ModeVector for Vec<f64> {
    fn from_fn(modes: usize, f: impl FnMut(usize) -> f64) -> Self {
        (0..modes).map(f).collect()
    }

    #[inline(always)]
    fn values(&self) -> &[f64] {
        self
    }

    #[inline(always)]
    fn values_mut(&mut self) -> &mut [f64] {
        self
    }
}

/// Σ_i a_i b_i (e.g. u_s = Σ_i φ_i y_i, Eq. 13).
#[inline(always)]
pub(super) fn dot<V: ModeVector>(a: &V, b: &V) -> f64 {
    a.values().iter().zip(b.values()).map(|(x, y)| x * y).sum()
}

/// out = x + a·d, element-wise.
#[inline(always)]
fn axpy<V: ModeVector>(out: &mut V, x: &V, a: f64, d: &V) {
    for ((o, x), d) in out.values_mut().iter_mut().zip(x.values()).zip(d.values()) {
        *o = x + a * d;
    }
}

/// acc += a·d, element-wise.
#[inline(always)]
fn add_scaled<V: ModeVector>(acc: &mut V, a: f64, d: &V) {
    for (o, d) in acc.values_mut().iter_mut().zip(d.values()) {
        *o += a * d;
    }
}

/// sin φ, cos φ of one group's load phase at successive half steps, t = k h/2.
pub(super) struct PhaseClock {
    k: u64,
    sin: f64,
    cos: f64,
    /// Rotation by 2π f_s h/2 for a constant rate, None for a history.
    rotation: Option<(f64, f64)>,
}

impl PhaseClock {
    /// The clock of `group` at half step `k`.
    fn at(group: &Group, k: u64, half_dt_s: f64) -> Self {
        let rotation = match &group.pacing {
            Pacing::Constant { fs_hz } => {
                Some((std::f64::consts::TAU * fs_hz * half_dt_s).sin_cos())
            }
            Pacing::History(_) => None,
        };
        let mut clock = Self {
            k,
            sin: 0.0,
            cos: 1.0,
            rotation,
        };
        clock.resync(group, half_dt_s);
        clock
    }

    /// sin φ, cos φ evaluated exactly at the current half step.
    fn resync(&mut self, group: &Group, half_dt_s: f64) {
        let tau = self.k as f64 * half_dt_s - group.enter_at_s;
        (self.sin, self.cos) = group.pacing.phase_rad(tau).sin_cos();
    }

    /// Move to the next half step.
    #[inline(always)]
    fn advance(&mut self, group: &Group, half_dt_s: f64) {
        self.k += 1;
        match self.rotation {
            Some((rs, rc)) if !self.k.is_multiple_of(RESYNC_HALF_STEPS) => {
                (self.sin, self.cos) =
                    (self.sin * rc + self.cos * rs, self.cos * rc - self.sin * rs);
            }
            _ => self.resync(group, half_dt_s),
        }
    }
}

/// SMD body state of an active group: the state (u_p, u̇_p) of Eq. 12, the state of the
/// current RK4 stage (the free-motion predictor in the exact scheme) and the weighted sum of
/// the stage derivatives.
pub(super) struct BodyState {
    pub(super) coefficients: BodyCoefficients,
    pub(super) damping_n_s_per_m: f64,
    pub(super) stiffness_n_per_m: f64,
    pub(super) inv_mass_per_kg: f64,
    pub(super) u_m: f64,
    pub(super) w_mps: f64,
    pub(super) stage_u_m: f64,
    pub(super) stage_w_mps: f64,
    sum_du_mps: f64,
    sum_dw_mps2: f64,
    /// Exact scheme: the body's forcing (c_p u̇_s + k_p u_s)/m_p at the step start, m/s².
    pub(super) forcing_mps2: f64,
    /// Exact scheme: the body's step propagator, made on first use.
    pub(super) propagator: Option<BodyPropagator>,
    /// Largest |ü_p| at the samples while on the structure, m/s².
    pub(super) max_acceleration_mps2: f64,
}

impl BodyState {
    fn at_rest(b: BodyCoefficients) -> Self {
        Self {
            coefficients: b,
            damping_n_s_per_m: b.damping_n_s_per_m,
            stiffness_n_per_m: b.stiffness_n_per_m,
            inv_mass_per_kg: 1.0 / b.mass_kg,
            u_m: 0.0,
            w_mps: 0.0,
            stage_u_m: 0.0,
            stage_w_mps: 0.0,
            sum_du_mps: 0.0,
            sum_dw_mps2: 0.0,
            forcing_mps2: 0.0,
            propagator: None,
            max_acceleration_mps2: 0.0,
        }
    }
}

/// A group on the structure during the current step.
pub(super) struct Walker<'a, V> {
    /// Position of the group in the input.
    index: usize,
    group: &'a Group,
    clock: PhaseClock,
    /// φ_i(x_p) at the step's start, middle and end; zero where the group is off.
    pub(super) phi: [V; 3],
    /// Load on the structure −N F_p(t) at the same instants (Eq. 3), N; zero where off.
    pub(super) force_n: [f64; 3],
    pub(super) on_at_start: bool,
    on_at_end: bool,
    pub(super) body: Option<BodyState>,
}

impl<'a, V: ModeVector> Walker<'a, V> {
    /// `group` entering the active set at half step `k` (a step start), body at rest.
    fn new(
        index: usize,
        group: &'a Group,
        k: u64,
        half_dt_s: f64,
        modes: &[ModeCoefficients],
    ) -> Self {
        let zeros = V::from_fn(modes.len(), |_| 0.0);
        let mut walker = Self {
            index,
            group,
            clock: PhaseClock::at(group, k, half_dt_s),
            phi: [zeros.clone(), zeros.clone(), zeros],
            force_n: [0.0; 3],
            on_at_start: false,
            on_at_end: false,
            body: group.body.map(BodyState::at_rest),
        };
        walker.on_at_start = walker.sample(0, half_dt_s, modes);
        walker
    }

    /// Fill input `slot` at the clock's half step; returns whether the group is on.
    #[inline(always)]
    fn sample(&mut self, slot: usize, half_dt_s: f64, modes: &[ModeCoefficients]) -> bool {
        let g = self.group;
        let t_s = self.clock.k as f64 * half_dt_s;
        let on = t_s >= g.on_s && t_s <= g.off_s;
        let phi = self.phi[slot].values_mut();
        if on {
            let x_m = g.x0_m + g.speed_mps * (t_s - g.on_s);
            for (v, mode) in phi.iter_mut().zip(modes) {
                *v = mode.table.value(x_m);
            }
            self.force_n[slot] = -g.weight_n * g.load.factor(self.clock.sin, self.clock.cos);
        } else {
            phi.fill(0.0);
            self.force_n[slot] = 0.0;
        }
        on
    }

    /// Sample the end of the step only (the exact scheme needs no middle).
    #[inline(always)]
    pub(super) fn sample_end(&mut self, half_dt_s: f64, modes: &[ModeCoefficients]) {
        self.clock.advance(self.group, half_dt_s);
        self.clock.advance(self.group, half_dt_s);
        self.on_at_end = self.sample(2, half_dt_s, modes);
    }

    /// Sample the middle and the end of the step.
    #[inline(always)]
    fn sample_step(&mut self, half_dt_s: f64, modes: &[ModeCoefficients]) {
        self.clock.advance(self.group, half_dt_s);
        self.sample(1, half_dt_s, modes);
        self.clock.advance(self.group, half_dt_s);
        self.on_at_end = self.sample(2, half_dt_s, modes);
    }

    /// Add this group's load under input `slot` at the structure's stage state (ys, vs) to
    /// `load` (Eq. 15 with F_int of Eq. 11); for an SMD body also take its derivative
    /// (Eq. 12) into the step sums with `weight` and move it to the next stage state,
    /// `next_dt_s` past the step start. `record` keeps |ü_p| at a step start.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn stage(
        &mut self,
        slot: usize,
        ys: &V,
        vs: &V,
        next_dt_s: f64,
        weight: f64,
        record: bool,
        load: &mut V,
    ) {
        let phi = &self.phi[slot];
        let mut f_n = self.force_n[slot];
        if let Some(b) = &mut self.body {
            let us = dot(phi, ys);
            let vs = dot(phi, vs);
            let f_int = b.damping_n_s_per_m * (b.stage_w_mps - vs)
                + b.stiffness_n_per_m * (b.stage_u_m - us);
            let dw = -f_int * b.inv_mass_per_kg;
            if record && self.on_at_start {
                b.max_acceleration_mps2 = b.max_acceleration_mps2.max(dw.abs());
            }
            b.sum_du_mps += weight * b.stage_w_mps;
            b.sum_dw_mps2 += weight * dw;
            b.stage_u_m = b.u_m + next_dt_s * b.stage_w_mps;
            b.stage_w_mps = b.w_mps + next_dt_s * dw;
            f_n += f_int;
        }
        for (l, p) in load.values_mut().iter_mut().zip(phi.values()) {
            *l += p * f_n;
        }
    }

    /// Complete the step: the body moves by `h6` (h/6) times its weighted sums, and the end
    /// inputs become the next step's start inputs.
    #[inline(always)]
    fn finish_step(&mut self, h6: f64) {
        if let Some(b) = &mut self.body {
            b.u_m += h6 * b.sum_du_mps;
            b.w_mps += h6 * b.sum_dw_mps2;
            (b.stage_u_m, b.stage_w_mps) = (b.u_m, b.w_mps);
            (b.sum_du_mps, b.sum_dw_mps2) = (0.0, 0.0);
        }
        self.next_step();
    }

    /// The end inputs become the next step's start inputs.
    #[inline(always)]
    pub(super) fn next_step(&mut self) {
        self.phi.swap(0, 2);
        self.force_n.swap(0, 2);
        self.on_at_start = self.on_at_end;
    }

    fn body_max(&self) -> Option<f64> {
        self.body.as_ref().map(|b| b.max_acceleration_mps2)
    }
}

/// What the step loop produces, before it is named.
pub(super) struct Outputs {
    accelerations: Vec<Vec<f64>>,
    body_max: Vec<Option<f64>>,
    series: Option<Series>,
}

/// Integrate `model` over `steps` steps with `integrator` and name the outputs.
pub(super) fn run(
    model: &Model,
    integrator: Integrator,
    steps: usize,
    window: Vec<Range<usize>>,
    record_series: bool,
) -> Result<ModalResponse, String> {
    let out = match (integrator, model.modes.len()) {
        (Integrator::Rk4, 1) => step_loop::<[f64; 1]>(model, steps, record_series),
        (Integrator::Rk4, 2) => step_loop::<[f64; 2]>(model, steps, record_series),
        (Integrator::Rk4, 3) => step_loop::<[f64; 3]>(model, steps, record_series),
        (Integrator::Rk4, _) => step_loop::<Vec<f64>>(model, steps, record_series),
        (Integrator::Exact, 1) => exact::step_loop::<[f64; 1]>(model, steps, record_series),
        (Integrator::Exact, 2) => exact::step_loop::<[f64; 2]>(model, steps, record_series),
        (Integrator::Exact, 3) => exact::step_loop::<[f64; 3]>(model, steps, record_series),
        (Integrator::Exact, _) => exact::step_loop::<Vec<f64>>(model, steps, record_series),
    }?;
    Ok(ModalResponse {
        dt_s: model.dt_s,
        window,
        points: model
            .point_names
            .iter()
            .zip(out.accelerations)
            .map(|(name, acceleration_mps2)| PointResponse {
                name: name.clone(),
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
        series: out.series,
    })
}

/// The structure's modal coefficients as mode vectors.
struct Modal<V> {
    inv_mass: V,
    damping: V,
    stiffness: V,
}

impl<V: ModeVector> Modal<V> {
    /// One RK4 stage for the whole system at the stage state (ys, vs) under input `slot`:
    /// every active group adds its load (see [`Walker::stage`]), then `ydd` gets
    /// ÿ_i = (load_i − c_i ẏ_i − k_i y_i) / m_i (Eq. 14).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn stage(
        &self,
        walkers: &mut [Walker<'_, V>],
        slot: usize,
        ys: &V,
        vs: &V,
        next_dt_s: f64,
        weight: f64,
        record: bool,
        ydd: &mut V,
    ) {
        ydd.values_mut().fill(0.0);
        for w in walkers.iter_mut() {
            w.stage(slot, ys, vs, next_dt_s, weight, record, ydd);
        }
        for ((((a, m), c), k), (y, v)) in ydd
            .values_mut()
            .iter_mut()
            .zip(self.inv_mass.values())
            .zip(self.damping.values())
            .zip(self.stiffness.values())
            .zip(ys.values().iter().zip(vs.values()))
        {
            *a = (*a - c * v - k * y) * m;
        }
    }
}

/// RK4 with loads and shapes sampled at t, t + h/2 and t + h.
fn step_loop<V: ModeVector>(
    model: &Model,
    steps: usize,
    record_series: bool,
) -> Result<Outputs, String> {
    let modes = &model.modes;
    let m = modes.len();
    let h = model.dt_s;
    let half = 0.5 * h;
    let modal = Modal::<V> {
        inv_mass: V::from_fn(m, |i| 1.0 / modes[i].mass_kg),
        damping: V::from_fn(m, |i| modes[i].damping_n_s_per_m),
        stiffness: V::from_fn(m, |i| modes[i].stiffness_n_per_m),
    };
    let mut recorder = Recorder::<V>::new(model, steps, record_series);
    let mut set = ActiveSet::new(model);
    let zeros = V::from_fn(m, |_| 0.0);
    let (mut y, mut v) = (zeros.clone(), zeros.clone());
    let (mut ys, mut vs, mut ydd) = (zeros.clone(), zeros.clone(), zeros.clone());
    let (mut sum_y, mut sum_v, mut next) = (zeros.clone(), zeros.clone(), zeros);
    for step in 0..=steps {
        let k = 2 * step as u64;
        let t_s = k as f64 * half;
        let step_end_s = (k + 2) as f64 * half;
        set.update(k, half, modes);
        let active = &mut set.active;
        modal.stage(active, 0, &y, &v, half, 1.0, true, &mut ydd);
        recorder.record(t_s, &y, &ydd);
        if step == steps {
            break;
        }
        for w in active.iter_mut() {
            w.sample_step(half, modes);
        }
        sum_y.clone_from(&v);
        sum_v.clone_from(&ydd);
        axpy(&mut ys, &y, half, &v);
        axpy(&mut vs, &v, half, &ydd);
        // Stages 2–4: (input slot, RK4 weight, offset of the following stage).
        for (slot, weight, next_dt_s) in [(1, 2.0, half), (1, 2.0, h), (2, 1.0, 0.0)] {
            modal.stage(active, slot, &ys, &vs, next_dt_s, weight, false, &mut ydd);
            add_scaled(&mut sum_y, weight, &vs);
            add_scaled(&mut sum_v, weight, &ydd);
            axpy(&mut next, &y, next_dt_s, &vs);
            axpy(&mut vs, &v, next_dt_s, &ydd);
            std::mem::swap(&mut ys, &mut next);
        }
        let h6 = h / 6.0;
        add_scaled(&mut y, h6, &sum_y);
        add_scaled(&mut v, h6, &sum_v);
        for w in active.iter_mut() {
            w.finish_step(h6);
        }
        if !y.values().iter().chain(v.values()).all(|x| x.is_finite()) {
            return Err(format!(
                "the solution blew up (non-finite state) at t = {:.4} s",
                step_end_s
            ));
        }
    }
    Ok(recorder.finish(set))
}

/// The groups on the structure during the current step: fed from the groups not yet on, in
/// entry order, and pruned once a group has left, keeping its body peak.
pub(super) struct ActiveSet<'a, V> {
    groups: &'a [Group],
    /// Groups not yet on, latest entry first so the next one to enter is last.
    pending: Vec<usize>,
    pub(super) active: Vec<Walker<'a, V>>,
    /// Earliest exit among the active groups, s.
    retire_after_s: f64,
    body_max: Vec<Option<f64>>,
}

impl<'a, V: ModeVector> ActiveSet<'a, V> {
    pub(super) fn new(model: &'a Model) -> Self {
        let groups = &model.groups[..];
        let mut pending: Vec<usize> = (0..groups.len()).collect();
        pending.sort_by(|&a, &b| groups[b].on_s.total_cmp(&groups[a].on_s));
        Self {
            groups,
            pending,
            active: Vec::new(),
            retire_after_s: f64::INFINITY,
            body_max: groups.iter().map(|g| g.body.map(|_| 0.0)).collect(),
        }
    }

    /// Make the set that of the step starting at half step `k`: drop the groups that left
    /// before its start, add those that enter by its end (inputs sampled at its start).
    #[inline(always)]
    pub(super) fn update(&mut self, k: u64, half_dt_s: f64, modes: &[ModeCoefficients]) {
        let t_s = k as f64 * half_dt_s;
        if self.retire_after_s < t_s {
            let body_max = &mut self.body_max;
            self.active.retain(|w| {
                let on = w.group.off_s >= t_s;
                if !on {
                    body_max[w.index] = w.body_max();
                }
                on
            });
            self.retire_after_s = self
                .active
                .iter()
                .map(|w| w.group.off_s)
                .fold(f64::INFINITY, f64::min);
        }
        let step_end_s = (k + 2) as f64 * half_dt_s;
        while let Some(&i) = self.pending.last()
            && self.groups[i].on_s <= step_end_s
        {
            self.pending.pop();
            let group = &self.groups[i];
            self.active.push(Walker::new(i, group, k, half_dt_s, modes));
            self.retire_after_s = self.retire_after_s.min(group.off_s);
        }
    }

    /// Largest |ü_p| of every group (None for MF), in input order.
    fn body_max(mut self) -> Vec<Option<f64>> {
        for w in &self.active {
            self.body_max[w.index] = w.body_max();
        }
        self.body_max
    }
}

/// Collects the outputs sample by sample.
pub(super) struct Recorder<V> {
    /// Per response point, φ_i(x_r).
    point_phi: Vec<V>,
    accelerations: Vec<Vec<f64>>,
    series: Option<Series>,
}

impl<V: ModeVector> Recorder<V> {
    pub(super) fn new(model: &Model, steps: usize, record_series: bool) -> Self {
        let samples = steps + 1;
        let m = model.modes.len();
        let series = record_series.then(|| {
            let mut channels = Vec::new();
            for name in &model.point_names {
                channels.push((format!("a_{name}_mps2"), Vec::with_capacity(samples)));
                channels.push((format!("y_{name}_m"), Vec::with_capacity(samples)));
            }
            for i in 0..m {
                channels.push((format!("y_mode{}_m", i + 1), Vec::with_capacity(samples)));
            }
            Series {
                t_s: Vec::with_capacity(samples),
                channels,
            }
        });
        Self {
            point_phi: model
                .point_phi
                .iter()
                .map(|phi| V::from_fn(m, |i| phi[i]))
                .collect(),
            accelerations: vec![Vec::with_capacity(samples); model.point_names.len()],
            series,
        }
    }

    /// The outputs, with the body peaks of `set`.
    pub(super) fn finish(self, set: ActiveSet<'_, V>) -> Outputs {
        Outputs {
            accelerations: self.accelerations,
            body_max: set.body_max(),
            series: self.series,
        }
    }

    /// Record the sample at `t_s` from the modal displacements and accelerations.
    #[inline(always)]
    pub(super) fn record(&mut self, t_s: f64, y: &V, ydd: &V) {
        for (acc, phi) in self.accelerations.iter_mut().zip(&self.point_phi) {
            acc.push(dot(phi, ydd));
        }
        if let Some(series) = &mut self.series {
            series.t_s.push(t_s);
            let (per_point, per_mode) = series.channels.split_at_mut(2 * self.point_phi.len());
            for ((pair, acc), phi) in per_point
                .chunks_mut(2)
                .zip(&self.accelerations)
                .zip(&self.point_phi)
            {
                pair[0].1.push(acc[acc.len() - 1]);
                pair[1].1.push(dot(phi, y));
            }
            for (c, yi) in per_mode.iter_mut().zip(y.values()) {
                c.1.push(*yi);
            }
        }
    }
}
