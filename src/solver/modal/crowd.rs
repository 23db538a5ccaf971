//! The exact scheme's active set as columns over the walkers on the structure, in entry
//! order (a structure of arrays).
//!
//! A crowd puts a hundred walkers on the structure at once, so the cost of a step is the cost
//! per walker. Each walker's own arithmetic (phase clock, position, shape lookups, harmonic
//! sum, SMD body) runs in loops over the walkers with no per-walker indirection, the harmonic
//! sums [`CHUNK`] walkers at a time in fixed-size arrays that the compiler vectorises. The sums
//! over the walkers (modal loads, load curvature, coupling) stay one addition per walker in
//! entry order: the operations and the order of [`ActiveSet`](super::groups::ActiveSet), so
//! every value is the same to the bit. Entries and exits rebuild nothing but the columns they
//! touch.
//!
//! Padding is exact: an MF walker among SMD bodies carries a body of zeros and a walker with
//! fewer harmonics zero terms. Each then adds ±0 where the other walkers add their terms, and
//! a sum that starts at +0 (or at 1, a load's static part) keeps its bits when ±0 is added.

use super::coupling::{self, BodyHold, Held};
use super::crest::Crest;
use super::exact::BodyPropagator;
use super::groups::{feed, phase_at, resyncs, rotate, rotation};
use super::vector::{ModeVector, dot};
use super::{Group, LinearSystem, ModeCoefficients};
use std::ops::Range;

/// Walkers per block of the harmonic sums.
const CHUNK: usize = 4;

/// The SMD bodies, one per walker (all zero for an MF walker): coefficients N c_p, N k_p,
/// 1/(N m_p), the state (u_p, u̇_p), its free-motion predictor, the forcing at the step start,
/// the peak |ü_p| and the propagator.
#[derive(Default)]
struct Bodies {
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    inv_mass: Vec<f64>,
    u: Vec<f64>,
    w: Vec<f64>,
    stage_u: Vec<f64>,
    stage_w: Vec<f64>,
    /// (c_p u̇_s + k_p u_s)/m_p at the step start, m/s².
    forcing: Vec<f64>,
    /// Largest |ü_p| while on the structure, read between the samples, m/s².
    max: Vec<Crest>,
    /// E, row-major, then g0 and g1 (u, u̇), then α and β of [`BodyPropagator`].
    propagator: [Vec<f64>; 10],
    /// The quadratic hold's constants ([`coupling`]), and its κ per walker and mode; empty
    /// unless [`Crowd::holding`] gave the modes' held steps.
    hold: Vec<BodyHold<f64>>,
    kappa: Vec<[f64; 4]>,
}

impl Bodies {
    /// Every column, in the order [`Self::push`] fills them.
    fn columns(&mut self) -> impl Iterator<Item = &mut Vec<f64>> {
        [
            &mut self.damping,
            &mut self.stiffness,
            &mut self.inv_mass,
            &mut self.u,
            &mut self.w,
            &mut self.stage_u,
            &mut self.stage_w,
            &mut self.forcing,
        ]
        .into_iter()
        .chain(self.propagator.iter_mut())
    }

    /// Add a body at rest: `body`'s, or zeros for an MF walker.
    fn push(&mut self, body: Option<(&super::BodyCoefficients, BodyPropagator)>) {
        let (c, k, inv_m, p) = match body {
            Some((b, p)) => {
                let [[e00, e01], [e10, e11]] = p.step.e;
                let [g0u, g0w] = p.step.g0;
                let [g1u, g1w] = p.step.g1;
                let p = [
                    e00,
                    e01,
                    e10,
                    e11,
                    g0u,
                    g0w,
                    g1u,
                    g1w,
                    p.alpha_n_s_per_m,
                    p.beta_n_per_m,
                ];
                (b.damping_n_s_per_m, b.stiffness_n_per_m, 1.0 / b.mass_kg, p)
            }
            None => (0.0, 0.0, 0.0, [0.0; 10]),
        };
        let at_rest = [c, k, inv_m, 0.0, 0.0, 0.0, 0.0, 0.0];
        for (col, v) in self.columns().zip(at_rest.into_iter().chain(p)) {
            col.push(v);
        }
        self.max.push(Crest::default());
    }
}

/// The walkers on the structure, one entry per column, in entry order.
struct Columns<V> {
    /// Position of the walker in the input.
    index: Vec<usize>,
    on_s: Vec<f64>,
    off_s: Vec<f64>,
    x_start_m: Vec<f64>,
    velocity_mps: Vec<f64>,
    /// −N M g, N: the load on the structure is this times the load shape.
    neg_weight_n: Vec<f64>,
    /// The load shape's static part (1, or 0 for a code's zero-mean load).
    mean: Vec<f64>,
    /// sin φ, cos φ at the set's half step.
    sin: Vec<f64>,
    cos: Vec<f64>,
    /// The half-step rotation of a constant rate ((0, 1) for a history, which resyncs).
    rot_sin: Vec<f64>,
    rot_cos: Vec<f64>,
    /// The load terms (DLF cos θ, DLF sin θ), `harmonics` per walker, zero-padded.
    terms: Vec<(f64, f64)>,
    /// A pacing history (its phase is evaluated at every half step).
    history: Vec<bool>,
    /// A code load applied through |φ|.
    mode_sign: Vec<bool>,
    /// An SMD body.
    smd: Vec<bool>,
    /// φ(x) at the step's start, middle and end; zero where off.
    phi: [Vec<V>; 3],
    /// Load on the structure −N F(t) at the same instants, N; zero where off.
    force: [Vec<f64>; 3],
    /// On the structure at the same instants.
    on: [Vec<bool>; 3],
    body: Bodies,
}

impl Bodies {
    /// Add the quadratic hold's constants of a body (zeros for an MF walker) among modes
    /// held so (none when `held` is empty).
    fn push_hold(&mut self, body: Option<&super::BodyCoefficients>, held: &[Held<f64>], h: f64) {
        if held.is_empty() {
            return;
        }
        self.hold
            .push(body.map_or_else(BodyHold::zero, |b| BodyHold::new(b, h)));
        self.kappa.extend(coupling::kappa(body, held));
    }

    /// Keep the quadratic hold's constants of the walkers whose `keep` is true.
    fn retain_hold(&mut self, keep: &[bool]) {
        keep_marked(&mut self.hold, keep);
        if !self.kappa.is_empty() {
            let modes = self.kappa.len() / keep.len();
            let mut at = 0;
            self.kappa.retain(|_| {
                let kept = keep[at / modes];
                at += 1;
                kept
            });
        }
    }
}

impl<V> Default for Columns<V> {
    fn default() -> Self {
        Self {
            index: Vec::new(),
            on_s: Vec::new(),
            off_s: Vec::new(),
            x_start_m: Vec::new(),
            velocity_mps: Vec::new(),
            neg_weight_n: Vec::new(),
            mean: Vec::new(),
            sin: Vec::new(),
            cos: Vec::new(),
            rot_sin: Vec::new(),
            rot_cos: Vec::new(),
            terms: Vec::new(),
            history: Vec::new(),
            mode_sign: Vec::new(),
            smd: Vec::new(),
            phi: [Vec::new(), Vec::new(), Vec::new()],
            force: [Vec::new(), Vec::new(), Vec::new()],
            on: [Vec::new(), Vec::new(), Vec::new()],
            body: Bodies::default(),
        }
    }
}

/// Keep the entries of `v` whose `keep` is true, in order.
fn keep_marked<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut marks = keep.iter();
    v.retain(|_| *marks.next().unwrap_or(&false));
}

impl<V: ModeVector> Columns<V> {
    /// The load shape of `walkers` at their clocks into `out` (`h` terms each): the operations of
    /// [`HarmonicSum::factor`](crate::pedestrian::linear::HarmonicSum::factor), [`CHUNK`]
    /// walkers side by side.
    #[inline(always)]
    fn harmonic_sums(&self, h: usize, walkers: Range<usize>, out: &mut [f64]) {
        let c = self;
        let mut start = walkers.start;
        while start < walkers.end {
            let len = (walkers.end - start).min(CHUNK);
            let lane = |col: &[f64], pad: f64| -> [f64; CHUNK] {
                std::array::from_fn(|l| if l < len { col[start + l] } else { pad })
            };
            let cos_phi = lane(&c.cos, 1.0);
            let mut s = lane(&c.sin, 0.0);
            let mut co = cos_phi;
            let mut sum = lane(&c.mean, 0.0);
            let (mut s_prev, mut c_prev) = ([0.0; CHUNK], [1.0; CHUNK]);
            for j in 0..h {
                let term = |l: usize| {
                    if l < len {
                        c.terms[(start + l) * h + j]
                    } else {
                        (0.0, 0.0)
                    }
                };
                let a: [f64; CHUNK] = std::array::from_fn(|l| term(l).0);
                let b: [f64; CHUNK] = std::array::from_fn(|l| term(l).1);
                for l in 0..CHUNK {
                    sum[l] += a[l] * s[l] - b[l] * co[l];
                    let (s_next, c_next) = (
                        2.0 * cos_phi[l] * s[l] - s_prev[l],
                        2.0 * cos_phi[l] * co[l] - c_prev[l],
                    );
                    (s_prev[l], c_prev[l], s[l], co[l]) = (s[l], co[l], s_next, c_next);
                }
            }
            // Element by element: a copy of a run-time length calls memcpy.
            for (o, s) in out[start..start + len].iter_mut().zip(sum) {
                *o = s;
            }
            start += len;
        }
    }

    /// Drop the walkers whose `keep` is false.
    fn retain(&mut self, keep: &[bool], harmonics: usize) {
        keep_marked(&mut self.index, keep);
        for col in [
            &mut self.on_s,
            &mut self.off_s,
            &mut self.x_start_m,
            &mut self.velocity_mps,
            &mut self.neg_weight_n,
            &mut self.mean,
            &mut self.sin,
            &mut self.cos,
            &mut self.rot_sin,
            &mut self.rot_cos,
        ]
        .into_iter()
        .chain(&mut self.force)
        .chain(self.body.columns())
        {
            keep_marked(col, keep);
        }
        for col in [&mut self.history, &mut self.mode_sign, &mut self.smd]
            .into_iter()
            .chain(&mut self.on)
        {
            keep_marked(col, keep);
        }
        for col in &mut self.phi {
            keep_marked(col, keep);
        }
        keep_marked(&mut self.body.max, keep);
        self.body.retain_hold(keep);
        if harmonics > 0 {
            let mut term = 0;
            self.terms.retain(|_| {
                let kept = keep[term / harmonics];
                term += 1;
                kept
            });
        }
    }
}

/// The walkers on the structure during the current step, as columns ([module docs](self)):
/// fed from the walkers not yet on in entry order and pruned once one has left, keeping its
/// body peak, exactly as [`ActiveSet`](super::groups::ActiveSet) does.
pub(super) struct Crowd<'a, V> {
    groups: &'a [Group],
    /// Groups not yet on, latest entry first so the next one to enter is last.
    pending: Vec<usize>,
    /// Earliest exit among the walkers on, s.
    retire_after_s: f64,
    /// Largest |ü_p| of every group that has left (None for MF), in input order.
    body_max: Vec<Option<f64>>,
    /// Load terms per walker: the most any group has.
    harmonics: usize,
    /// Every mode's shape table on one grid: a walker's point is located once for all.
    same_grid: bool,
    dt_s: f64,
    half_dt_s: f64,
    /// The half step every clock is at.
    k: u64,
    cols: Columns<V>,
    /// Walkers on with a pacing history, with a mode-sign load, with an SMD body.
    histories: usize,
    signed: usize,
    bodies: usize,
    /// Per walker: position, harmonic sum, load at a step end (scratch).
    x_m: Vec<f64>,
    sum: Vec<f64>,
    load_n: Vec<f64>,
    /// Per walker and mode, α g1u̇ + β g1u: how its end load depends on the modal forcings.
    gain: Vec<V>,
    keep: Vec<bool>,
    /// The modes' held steps when the coupling is held quadratic ([`Self::holding`]).
    held: Vec<Held<f64>>,
}

impl<'a, V: ModeVector> Crowd<'a, V> {
    /// The empty set of `model`'s groups.
    pub(super) fn new(model: &'a LinearSystem) -> Self {
        let groups = &model.groups[..];
        let (pending, body_max) = feed(groups);
        Self {
            groups,
            pending,
            retire_after_s: f64::INFINITY,
            body_max,
            harmonics: groups
                .iter()
                .map(|g| g.load.parts().1.len())
                .max()
                .unwrap_or(0),
            same_grid: model
                .modes
                .windows(2)
                .all(|m| m[0].table.same_grid(&m[1].table)),
            dt_s: model.dt_s,
            half_dt_s: 0.5 * model.dt_s,
            k: 0,
            cols: Columns::default(),
            histories: 0,
            signed: 0,
            bodies: 0,
            x_m: Vec::new(),
            sum: Vec::new(),
            load_n: Vec::new(),
            gain: Vec::new(),
            keep: Vec::new(),
            held: Vec::new(),
        }
    }

    /// The set for the coupling held quadratic ([`coupling`]) with the modes' held steps
    /// `held`: every walker then carries the hold's constants.
    pub(super) fn holding(mut self, held: Vec<Held<f64>>) -> Self {
        self.held = held;
        self
    }

    /// Whether an SMD body is on (the modal forcings then depend on the state).
    pub(super) fn coupled(&self) -> bool {
        self.bodies > 0
    }

    /// Make the set that of the step starting at half step `k`: drop the walkers that left
    /// before its start, add those that enter by its end (inputs sampled at its start).
    /// Returns whether the set changed.
    pub(super) fn update(&mut self, k: u64, modes: &[ModeCoefficients]) -> bool {
        self.k = k;
        let half = self.half_dt_s;
        let t_s = k as f64 * half;
        let mut changed = false;
        if self.retire_after_s < t_s {
            self.keep.clear();
            self.keep
                .extend(self.cols.off_s.iter().map(|&off| off >= t_s));
            for (w, &kept) in self.keep.iter().enumerate() {
                if !kept && self.cols.smd[w] {
                    self.body_max[self.cols.index[w]] = Some(self.cols.body.max[w].peak());
                }
            }
            self.cols.retain(&self.keep, self.harmonics);
            self.count();
            self.retire_after_s = self
                .cols
                .off_s
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            changed = true;
        }
        let first = self.cols.index.len();
        let step_end_s = (k + 2) as f64 * half;
        while let Some(&i) = self.pending.last()
            && self.groups[i].on_s <= step_end_s
        {
            self.pending.pop();
            self.push(i, modes.len());
            self.retire_after_s = self.retire_after_s.min(self.groups[i].off_s);
        }
        let n = self.cols.index.len();
        if first < n {
            self.count();
            self.sample(0, first..n, modes);
            changed = true;
        }
        changed
    }

    /// Recount the walkers on with a history, a mode-sign load, a body.
    fn count(&mut self) {
        let c = &self.cols;
        self.histories = c.history.iter().filter(|&&h| h).count();
        self.signed = c.mode_sign.iter().filter(|&&s| s).count();
        self.bodies = c.smd.iter().filter(|&&s| s).count();
    }

    /// Add group `i` at the set's half step, body at rest.
    fn push(&mut self, i: usize, modes: usize) {
        let g = &self.groups[i];
        let c = &mut self.cols;
        let (sin, cos) = phase_at(g, self.k, self.half_dt_s);
        let (rs, rc) = rotation(g, self.half_dt_s).unwrap_or((0.0, 1.0));
        let (mean, terms) = g.load.parts();
        c.index.push(i);
        for (col, v) in [
            (&mut c.on_s, g.on_s),
            (&mut c.off_s, g.off_s),
            (&mut c.x_start_m, g.x_start_m),
            (&mut c.velocity_mps, g.velocity_mps),
            (&mut c.neg_weight_n, -g.weight_n),
            (&mut c.mean, mean),
            (&mut c.sin, sin),
            (&mut c.cos, cos),
            (&mut c.rot_sin, rs),
            (&mut c.rot_cos, rc),
        ] {
            col.push(v);
        }
        c.terms.extend_from_slice(terms);
        c.terms.extend(std::iter::repeat_n(
            (0.0, 0.0),
            self.harmonics - terms.len(),
        ));
        c.history.push(rotation(g, self.half_dt_s).is_none());
        c.mode_sign.push(g.mode_sign);
        c.smd.push(g.body.is_some());
        for slot in 0..3 {
            c.phi[slot].push(V::from_fn(modes, |_| 0.0));
            c.force[slot].push(0.0);
            c.on[slot].push(false);
        }
        let dt_s = self.dt_s;
        c.body
            .push(g.body.as_ref().map(|b| (b, BodyPropagator::new(b, dt_s))));
        c.body.push_hold(g.body.as_ref(), &self.held, dt_s);
    }

    /// Move every clock to the next half step.
    #[inline(always)]
    fn advance(&mut self) {
        self.k += 1;
        if resyncs(self.k) {
            self.resync(|_| true);
            return;
        }
        let c = &mut self.cols;
        for (((s, co), rs), rc) in c
            .sin
            .iter_mut()
            .zip(c.cos.iter_mut())
            .zip(&c.rot_sin)
            .zip(&c.rot_cos)
        {
            (*s, *co) = rotate(*s, *co, (*rs, *rc));
        }
        if self.histories > 0 {
            self.resync(|w| w);
        }
    }

    /// Evaluate the phase exactly at the set's half step for the walkers `which` picks from
    /// their history flag.
    fn resync(&mut self, which: impl Fn(bool) -> bool) {
        let c = &mut self.cols;
        for w in 0..c.index.len() {
            if which(c.history[w]) {
                (c.sin[w], c.cos[w]) = phase_at(&self.groups[c.index[w]], self.k, self.half_dt_s);
            }
        }
    }

    /// Fill input `slot` of `walkers` at the set's half step: on or off, φ(x), the load.
    #[inline(always)]
    fn sample(&mut self, slot: usize, walkers: Range<usize>, modes: &[ModeCoefficients]) {
        let t_s = self.k as f64 * self.half_dt_s;
        let n = self.cols.index.len();
        self.x_m.resize(n, 0.0);
        self.sum.resize(n, 0.0);
        let c = &mut self.cols;
        let grid = modes.first().filter(|_| self.same_grid);
        let r = walkers.clone();
        let on = &mut c.on[slot][r.clone()];
        let x_m = &mut self.x_m[r.clone()];
        let times = c.on_s[r.clone()].iter().zip(&c.off_s[r.clone()]);
        let paths = c.x_start_m[r.clone()]
            .iter()
            .zip(&c.velocity_mps[r.clone()]);
        for (((on, x), (&on_s, &off_s)), (&x0, &v)) in
            on.iter_mut().zip(x_m.iter_mut()).zip(times).zip(paths)
        {
            *on = t_s >= on_s && t_s <= off_s;
            *x = x0 + v * (t_s - on_s);
        }
        for ((phi, &on), &x) in c.phi[slot][r.clone()].iter_mut().zip(&*on).zip(&*x_m) {
            let phi = phi.values_mut();
            if on {
                let shared = grid.map(|m| m.table.locate(x));
                for (v, mode) in phi.iter_mut().zip(modes) {
                    *v = mode
                        .table
                        .value_at(shared.unwrap_or_else(|| mode.table.locate(x)));
                }
            } else {
                phi.fill(0.0);
            }
        }
        if self.signed > 0 {
            for (phi, &signed) in c.phi[slot][r.clone()]
                .iter_mut()
                .zip(&c.mode_sign[r.clone()])
            {
                if signed {
                    phi.values_mut().iter_mut().for_each(|v| *v = v.abs());
                }
            }
        }
        c.harmonic_sums(self.harmonics, r.clone(), &mut self.sum);
        let loads = c.neg_weight_n[r.clone()].iter().zip(&self.sum[r.clone()]);
        for ((f, &on), (&neg_w, &sum)) in c.force[slot][r.clone()]
            .iter_mut()
            .zip(&c.on[slot][r.clone()])
            .zip(loads)
        {
            *f = if on { neg_w * sum } else { 0.0 };
        }
    }

    /// Sample the end of the step only (the linear hold needs no middle).
    pub(super) fn sample_end(&mut self, modes: &[ModeCoefficients]) {
        self.advance();
        self.advance();
        self.sample(2, 0..self.cols.index.len(), modes);
    }

    /// Sample the middle and the end of the step.
    pub(super) fn sample_step(&mut self, modes: &[ModeCoefficients]) {
        let n = self.cols.index.len();
        self.advance();
        self.sample(1, 0..n, modes);
        self.advance();
        self.sample(2, 0..n, modes);
    }

    /// Add the forcing at the step start to `load` (N, per mode) from the state (y, v): each
    /// walker's load, and for an SMD body its F_int of Eq. 11 (keeping the body's own forcing
    /// and its |ü_p|).
    #[inline(always)]
    pub(super) fn start_forcing(&mut self, y: &V, v: &V, load: &mut V) {
        let c = &mut self.cols;
        if self.bodies == 0 {
            add_loads(&c.phi[0], &c.force[0], load);
            return;
        }
        let n = c.index.len();
        self.load_n.resize(n, 0.0);
        let b = &mut c.body;
        let (phi, on, force) = (&c.phi[0][..n], &c.on[0][..n], &c.force[0][..n]);
        let (damping, stiffness, inv_mass) = (&b.damping[..n], &b.stiffness[..n], &b.inv_mass[..n]);
        let (u, w_mps) = (&b.u[..n], &b.w[..n]);
        let (max, forcing, load_n) = (&mut b.max[..n], &mut b.forcing[..n], &mut self.load_n[..n]);
        for w in 0..n {
            let us = dot(&phi[w], y);
            let vs = dot(&phi[w], v);
            let f_int = damping[w] * (w_mps[w] - vs) + stiffness[w] * (u[w] - us);
            if on[w] {
                max[w].push(-f_int * inv_mass[w]);
            }
            forcing[w] = (damping[w] * vs + stiffness[w] * us) * inv_mass[w];
            load_n[w] = force[w] + f_int;
        }
        add_loads(phi, load_n, load);
    }

    /// Add the load curvature over the step, φ(x_m) F_m − (φ(x_0) F_0 + φ(x_1) F_1)/2 (N, per
    /// mode), to `delta`: the walking load, in the steps with no body on (with one, the step is
    /// the collocation of [`coupling`]).
    #[inline(always)]
    pub(super) fn load_curvature(&self, delta: &mut V) {
        let c = &self.cols;
        let [p0, pm, p1] = &c.phi;
        let [f0, fm, f1] = &c.force;
        let shapes = p0.iter().zip(pm).zip(p1);
        let terms = shapes.zip(f0.iter().zip(fm).zip(f1));
        accumulate(delta, terms, |(((p0, pm), p1), ((f0, fm), f1)), i| {
            let (p0, pm, p1) = (p0.values()[i], pm.values()[i], p1.values()[i]);
            pm * fm - 0.5 * (p0 * f0 + p1 * f1)
        });
    }

    /// Add the end-of-step load to `load` as far as it is known from the modes' predictors
    /// (ys, vs), and its dependence on the end modal forcings to `coupling` (row-major,
    /// modes × modes, N per m/s²; `g1y`, `g1v` the modes' end gains). The bodies move to
    /// their own predictors.
    #[inline(always)]
    pub(super) fn end_forcing(
        &mut self,
        ys: &V,
        vs: &V,
        (g1y, g1v): (&V, &V),
        load: &mut V,
        coupling: &mut [f64],
    ) {
        let c = &mut self.cols;
        if self.bodies == 0 {
            add_loads(&c.phi[2], &c.force[2], load);
            return;
        }
        let n = c.index.len();
        self.load_n.resize(n, 0.0);
        if self.gain.len() < n {
            // Only the first n are read, each written first: grow, and clone ys only then.
            self.gain.resize(n, ys.clone());
        }
        let b = &mut c.body;
        let [e00, e01, e10, e11, g0u, g0w, _, _, alpha, beta] = &b.propagator;
        let (e00, e01, e10, e11) = (&e00[..n], &e01[..n], &e10[..n], &e11[..n]);
        let (g0u, g0w, alpha, beta) = (&g0u[..n], &g0w[..n], &alpha[..n], &beta[..n]);
        let (phi, force) = (&c.phi[2][..n], &c.force[2][..n]);
        let (damping, stiffness) = (&b.damping[..n], &b.stiffness[..n]);
        let (u, w_mps, forcing) = (&b.u[..n], &b.w[..n], &b.forcing[..n]);
        let (stage_u, stage_w) = (&mut b.stage_u[..n], &mut b.stage_w[..n]);
        let (load_n, gain) = (&mut self.load_n[..n], &mut self.gain[..n]);
        for w in 0..n {
            let q0 = forcing[w];
            stage_u[w] = e00[w] * u[w] + e01[w] * w_mps[w] + g0u[w] * q0;
            stage_w[w] = e10[w] * u[w] + e11[w] * w_mps[w] + g0w[w] * q0;
            load_n[w] = force[w]
                + (damping[w] * stage_w[w]
                    + stiffness[w] * stage_u[w]
                    + alpha[w] * dot(&phi[w], vs)
                    + beta[w] * dot(&phi[w], ys));
            for ((g, g1y), g1v) in gain[w]
                .values_mut()
                .iter_mut()
                .zip(g1y.values())
                .zip(g1v.values())
            {
                *g = alpha[w] * g1v + beta[w] * g1y;
            }
        }
        let m = ys.values().len();
        for (i, row) in coupling.chunks_exact_mut(m).enumerate() {
            let mut acc = V::from_fn(m, |k| row[k]);
            for (phi, gain) in phi.iter().zip(&*gain) {
                let phi = phi.values();
                let pi = phi[i];
                for ((q, pk), g) in acc.values_mut().iter_mut().zip(phi).zip(gain.values()) {
                    *q += pi * pk * g;
                }
            }
            row.copy_from_slice(acc.values());
        }
        add_loads(phi, load_n, load);
    }

    /// Complete the step from the modes' end state (y, v): each body adds its response to its
    /// end forcing, and the end inputs become the next step's start inputs.
    #[inline(always)]
    pub(super) fn finish(&mut self, y: &V, v: &V) {
        let c = &mut self.cols;
        if self.bodies > 0 {
            let n = c.index.len();
            let b = &mut c.body;
            let [.., g1u, g1w, _, _] = &b.propagator;
            let (g1u, g1w, phi) = (&g1u[..n], &g1w[..n], &c.phi[2][..n]);
            let (damping, stiffness, inv_mass) =
                (&b.damping[..n], &b.stiffness[..n], &b.inv_mass[..n]);
            let (stage_u, stage_w) = (&b.stage_u[..n], &b.stage_w[..n]);
            let (u, w_mps) = (&mut b.u[..n], &mut b.w[..n]);
            for w in 0..n {
                let q1 =
                    (damping[w] * dot(&phi[w], v) + stiffness[w] * dot(&phi[w], y)) * inv_mass[w];
                u[w] = stage_u[w] + g1u[w] * q1;
                w_mps[w] = stage_w[w] + g1w[w] * q1;
            }
        }
        self.roll();
    }

    /// The end inputs become the next step's start inputs.
    fn roll(&mut self) {
        let c = &mut self.cols;
        c.phi.swap(0, 2);
        c.force.swap(0, 2);
        c.on.swap(0, 2);
    }

    /// The collocation system of the coupling held quadratic ([`coupling::assemble`]), walker
    /// by walker in entry order, into `b` and `q` (zeroed by the caller), from the modes'
    /// predictors `modes` ([y_m, ẏ_m, y_1, ẏ_1] per mode); each body keeps its predictor at
    /// the end.
    #[inline(always)]
    pub(super) fn assemble(&mut self, modes: &[[f64; 4]], b: &mut [f64], q: &mut [f64]) {
        let c = &mut self.cols;
        let m = modes.len();
        let bd = &mut c.body;
        for w in 0..c.index.len() {
            let hold = &bd.hold[w];
            let at = hold.held.predict(bd.u[w], bd.w[w], bd.forcing[w]);
            (bd.stage_u[w], bd.stage_w[w]) = (at[2], at[3]);
            coupling::assemble(
                hold,
                &bd.kappa[w * m..(w + 1) * m],
                at,
                [c.force[1][w], c.force[2][w]],
                c.phi[1][w].values(),
                c.phi[2][w].values(),
                modes,
                b,
                q,
            );
        }
    }

    /// Complete a step of the coupling held quadratic from the modes' states at its middle
    /// and end (`modes`, [y_m, ẏ_m, y_1, ẏ_1] per mode): each body moves to its end state,
    /// and the end inputs become the next step's start inputs.
    #[inline(always)]
    pub(super) fn finish_held(&mut self, modes: &[[f64; 4]]) {
        let c = &mut self.cols;
        let bd = &mut c.body;
        for w in 0..c.index.len() {
            [bd.u[w], bd.w[w]] = coupling::finish_body(
                &bd.hold[w],
                [bd.stage_u[w], bd.stage_w[w]],
                c.phi[1][w].values(),
                c.phi[2][w].values(),
                modes,
            );
        }
        self.roll();
    }

    /// Largest |ü_p| of every group (None for MF), in input order.
    pub(super) fn body_max(mut self) -> Vec<Option<f64>> {
        let c = &self.cols;
        for (w, &i) in c.index.iter().enumerate() {
            if c.smd[w] {
                self.body_max[i] = Some(c.body.max[w].peak());
            }
        }
        self.body_max
    }
}

/// load += Σ_w φ_w F_w over the walkers in entry order, one addition per walker and mode.
#[inline(always)]
fn add_loads<V: ModeVector>(phi: &[V], force_n: &[f64], load: &mut V) {
    accumulate(load, phi.iter().zip(force_n), |(phi, f), i| {
        phi.values()[i] * f
    });
}

/// out_i += Σ_t term(t, i) over `terms` in order, one addition per term and mode i: in a
/// local for one to three modes (kept in registers), mode by mode for more (no copy of
/// `out`, so no allocation with the heap vectors).
#[inline(always)]
fn accumulate<V: ModeVector, T: Copy>(
    out: &mut V,
    terms: impl Iterator<Item = T> + Clone,
    term: impl Fn(T, usize) -> f64,
) {
    let out = out.values_mut();
    let m = out.len();
    if m <= 3 {
        let mut acc = [0.0; 3];
        acc[..m].copy_from_slice(out);
        for t in terms {
            for (i, a) in acc[..m].iter_mut().enumerate() {
                *a += term(t, i);
            }
        }
        out.copy_from_slice(&acc[..m]);
    } else {
        for (i, o) in out.iter_mut().enumerate() {
            for t in terms.clone() {
                *o += term(t, i);
            }
        }
    }
}
