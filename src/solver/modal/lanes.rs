//! Lanes: W runs of one scenario advanced together by the exact scheme, one run per lane,
//! each with its own modes, groups, entry times and pacing, so that the step's dependency
//! chain of one run overlaps those of the others and the compiler can vectorise the
//! arithmetic over the lanes (`[f64; W]` per state component).
//!
//! Every lane does exactly what [`exact::step_loop`](super::exact) does for its run, the same
//! operations in the same order (Rust contracts no multiply-add into FMA), so each lane's
//! outputs are the scalar run's to the bit (tests/suite/fast_lanes.rs). Runs share lanes when
//! they have the same scheme, step, number of modes (one to three) and the same kinds of
//! groups in the order they enter (MF or SMD); their step counts may differ (a lane that is
//! done idles to the batch's end). A group that is not on the structure in a lane's scalar
//! run (not yet entered, or retired) is masked out of the sums there, as the scalar active set
//! leaves it out.

use super::crest::Crest;
use super::exact::{BodyPropagator, Propagator, mode_curvature, solve_near_identity};
use super::groups::{PhaseClock, activation_order, sample_at};
use super::record::Outputs;
use super::{Group, Integrator, LinearSystem};
use crate::solver::error::SolverError;

/// What runs must share to share lanes (module docs).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct LaneKey {
    quadratic: bool,
    dt_bits: u64,
    modes: usize,
    /// Per group in entry order: whether it has an SMD body.
    bodies: Vec<bool>,
}

impl LaneKey {
    /// The key of `model` under `integrator`; None when lanes do not take it (RK4, or more
    /// than three modes).
    pub(super) fn of(model: &LinearSystem, integrator: Integrator) -> Option<Self> {
        let quadratic = match integrator {
            Integrator::Rk4 => return None,
            Integrator::Exact => false,
            Integrator::ExactQuadratic => true,
        };
        let modes = model.modes.len();
        (1..=3).contains(&modes).then(|| LaneKey {
            quadratic,
            dt_bits: model.dt_s.to_bits(),
            modes,
            bodies: activation_order(&model.groups)
                .into_iter()
                .map(|i| model.groups[i].body.is_some())
                .collect(),
        })
    }
}

/// One run of a lane batch: its validated system and step count.
pub(super) struct LaneRun<'a> {
    pub(super) model: &'a LinearSystem,
    pub(super) steps: usize,
}

/// Advance `runs` (1 to W runs of one [`LaneKey`]) in lanes of width `W` with `M` modes; the
/// outputs of each run, in order.
pub(super) fn solve<const M: usize, const W: usize>(
    runs: &[LaneRun<'_>],
    quadratic: bool,
) -> Vec<Result<Outputs, SolverError>> {
    let lanes: [&LaneRun<'_>; W] = std::array::from_fn(|l| &runs[l.min(runs.len() - 1)]);
    let mut out = if quadratic {
        step_loop::<M, W, true>(lanes)
    } else {
        step_loop::<M, W, false>(lanes)
    };
    out.truncate(runs.len());
    out
}

type Lanes<const W: usize> = [f64; W];
type ModeLanes<const M: usize, const W: usize> = [Lanes<W>; M];

/// Σ_i a_i b_i in lane `l`, summed as [`dot`](super::vector::dot) sums.
#[inline(always)]
fn dot<const M: usize, const W: usize>(a: &ModeLanes<M, W>, b: &ModeLanes<M, W>, l: usize) -> f64 {
    (0..M).map(|i| a[i][l] * b[i][l]).sum()
}

/// The SMD bodies of one group slot, one per lane, with their propagators.
struct Bodies<const W: usize> {
    c: Lanes<W>,
    k: Lanes<W>,
    inv_m: Lanes<W>,
    u: Lanes<W>,
    w: Lanes<W>,
    su: Lanes<W>,
    sw: Lanes<W>,
    forcing: Lanes<W>,
    max: [Crest; W],
    e: [[Lanes<W>; 2]; 2],
    g0: [Lanes<W>; 2],
    g1: [Lanes<W>; 2],
    alpha: Lanes<W>,
    beta: Lanes<W>,
}

/// The k-th group to enter in each lane.
struct Slot<'a, const M: usize, const W: usize> {
    group: [&'a Group; W],
    /// Position of the group in its run's input.
    index: [usize; W],
    clock: [PhaseClock; W],
    /// Whether the group is in its lane's active set.
    present: [bool; W],
    phi: [ModeLanes<M, W>; 3],
    force: [Lanes<W>; 3],
    on_start: [bool; W],
    on_end: [bool; W],
    body: Option<Bodies<W>>,
}

impl<'a, const M: usize, const W: usize> Slot<'a, M, W> {
    fn new(lanes: &[&'a LaneRun<'_>; W], orders: &[Vec<usize>], at: usize, h: f64) -> Self {
        let index: [usize; W] = std::array::from_fn(|l| orders[l][at]);
        let group: [&Group; W] = std::array::from_fn(|l| &lanes[l].model.groups[index[l]]);
        let half = 0.5 * h;
        let coefficients: [Option<super::BodyCoefficients>; W] =
            std::array::from_fn(|l| group[l].body);
        let props: [Option<BodyPropagator>; W] =
            std::array::from_fn(|l| coefficients[l].map(|c| BodyPropagator::new(&c, h)));
        let coefficient = |f: fn(&super::BodyCoefficients) -> f64| -> Lanes<W> {
            std::array::from_fn(|l| coefficients[l].as_ref().map_or(0.0, f))
        };
        let bp = |f: fn(&BodyPropagator) -> f64| -> Lanes<W> {
            std::array::from_fn(|l| props[l].as_ref().map_or(0.0, f))
        };
        let body = group[0].body.map(|_| Bodies {
            c: coefficient(|b| b.damping_n_s_per_m),
            k: coefficient(|b| b.stiffness_n_per_m),
            inv_m: coefficient(|b| 1.0 / b.mass_kg),
            u: [0.0; W],
            w: [0.0; W],
            su: [0.0; W],
            sw: [0.0; W],
            forcing: [0.0; W],
            max: [Crest::default(); W],
            e: [
                [bp(|p| p.step.e[0][0]), bp(|p| p.step.e[0][1])],
                [bp(|p| p.step.e[1][0]), bp(|p| p.step.e[1][1])],
            ],
            g0: [bp(|p| p.step.g0[0]), bp(|p| p.step.g0[1])],
            g1: [bp(|p| p.step.g1[0]), bp(|p| p.step.g1[1])],
            alpha: bp(|p| p.alpha_n_s_per_m),
            beta: bp(|p| p.beta_n_per_m),
        });
        Slot {
            group,
            index,
            clock: std::array::from_fn(|l| PhaseClock::at(group[l], 0, half)),
            present: [false; W],
            phi: [[[0.0; W]; M]; 3],
            force: [[0.0; W]; 3],
            on_start: [false; W],
            on_end: [false; W],
            body,
        }
    }

    /// The group enters lane `l`'s active set at half step `k`, its body at rest, its inputs
    /// sampled at the step start.
    fn enter(&mut self, l: usize, k: u64, half: f64, model: &LinearSystem) {
        let g = self.group[l];
        self.present[l] = true;
        self.clock[l] = PhaseClock::at(g, k, half);
        for phi in &mut self.phi {
            for p in phi.iter_mut() {
                p[l] = 0.0;
            }
        }
        for f in &mut self.force {
            f[l] = 0.0;
        }
        if let Some(b) = &mut self.body {
            for x in [&mut b.u, &mut b.w, &mut b.su, &mut b.sw, &mut b.forcing] {
                x[l] = 0.0;
            }
            b.max[l] = Crest::default();
        }
        self.on_start[l] = self.sample(0, l, half, model);
        self.on_end[l] = false;
    }

    /// Fill input `slot` of lane `l` at its clock's half step; whether the group is on.
    #[inline(always)]
    fn sample(&mut self, slot: usize, l: usize, half: f64, model: &LinearSystem) -> bool {
        let mut phi = [0.0; M];
        let (on, force) = sample_at(self.group[l], &self.clock[l], half, &model.modes, &mut phi);
        for (p, v) in self.phi[slot].iter_mut().zip(phi) {
            p[l] = v;
        }
        self.force[slot][l] = force;
        on
    }

    fn body_max(&self, l: usize) -> Option<f64> {
        self.body.as_ref().map(|b| b.max[l].peak())
    }
}

/// A lane's own bookkeeping: its run, its active set's feed, its outputs.
struct Lane<'a, const M: usize> {
    model: &'a LinearSystem,
    steps: usize,
    /// Slots not yet entered start here.
    next: usize,
    retire_after_s: f64,
    point_phi: Vec<[f64; M]>,
    accelerations: Vec<Vec<f64>>,
    body_max: Vec<Option<f64>>,
    done: bool,
    error: Option<SolverError>,
}

/// The mode coefficients and propagators of every lane.
struct Modes<const M: usize, const W: usize> {
    e00: ModeLanes<M, W>,
    e01: ModeLanes<M, W>,
    e10: ModeLanes<M, W>,
    e11: ModeLanes<M, W>,
    g0y: ModeLanes<M, W>,
    g0v: ModeLanes<M, W>,
    g1y: ModeLanes<M, W>,
    g1v: ModeLanes<M, W>,
    cy: ModeLanes<M, W>,
    cv: ModeLanes<M, W>,
    inv_mass: ModeLanes<M, W>,
    damping: ModeLanes<M, W>,
    stiffness: ModeLanes<M, W>,
}

impl<const M: usize, const W: usize> Modes<M, W> {
    fn new(lanes: &[&LaneRun<'_>; W], h: f64, quadratic: bool) -> Self {
        let props: [[Propagator; M]; W] = std::array::from_fn(|l| {
            std::array::from_fn(|i| Propagator::of_mode(&lanes[l].model.modes[i], h))
        });
        let curvature: [[[f64; 2]; M]; W] = std::array::from_fn(|l| {
            std::array::from_fn(|i| mode_curvature(&lanes[l].model.modes[i], quadratic, h))
        });
        let of = |f: &dyn Fn(&Propagator) -> f64| -> ModeLanes<M, W> {
            std::array::from_fn(|i| std::array::from_fn(|l| f(&props[l][i])))
        };
        let mode = |f: &dyn Fn(&super::ModeCoefficients) -> f64| -> ModeLanes<M, W> {
            std::array::from_fn(|i| std::array::from_fn(|l| f(&lanes[l].model.modes[i])))
        };
        Modes {
            e00: of(&|p| p.e[0][0]),
            e01: of(&|p| p.e[0][1]),
            e10: of(&|p| p.e[1][0]),
            e11: of(&|p| p.e[1][1]),
            g0y: of(&|p| p.g0[0]),
            g0v: of(&|p| p.g0[1]),
            g1y: of(&|p| p.g1[0]),
            g1v: of(&|p| p.g1[1]),
            cy: std::array::from_fn(|i| std::array::from_fn(|l| curvature[l][i][0])),
            cv: std::array::from_fn(|i| std::array::from_fn(|l| curvature[l][i][1])),
            inv_mass: mode(&|m| 1.0 / m.mass_kg),
            damping: mode(&|m| m.damping_n_s_per_m / m.mass_kg),
            stiffness: mode(&|m| m.stiffness_n_per_m / m.mass_kg),
        }
    }
}

/// The lane form of the exact step loop (module docs).
fn step_loop<const M: usize, const W: usize, const QUADRATIC: bool>(
    lanes: [&LaneRun<'_>; W],
) -> Vec<Result<Outputs, SolverError>> {
    let h = lanes[0].model.dt_s;
    let half = 0.5 * h;
    let md = Modes::<M, W>::new(&lanes, h, QUADRATIC);
    let orders: Vec<Vec<usize>> = lanes
        .iter()
        .map(|r| activation_order(&r.model.groups))
        .collect();
    let slots_n = orders[0].len();
    let mut slots: Vec<Slot<'_, M, W>> = (0..slots_n)
        .map(|at| Slot::new(&lanes, &orders, at, h))
        .collect();
    let mut book: Vec<Lane<'_, M>> = lanes
        .iter()
        .map(|r| Lane {
            model: r.model,
            steps: r.steps,
            next: 0,
            retire_after_s: f64::INFINITY,
            point_phi: r
                .model
                .point_phi
                .iter()
                .map(|phi| std::array::from_fn(|i| phi[i]))
                .collect(),
            accelerations: vec![Vec::with_capacity(r.steps + 1); r.model.point_names.len()],
            body_max: r.model.groups.iter().map(|g| g.body.map(|_| 0.0)).collect(),
            done: false,
            error: None,
        })
        .collect();
    let steps_max = lanes.iter().map(|r| r.steps).max().unwrap_or(0);
    let zeros = [[0.0; W]; M];
    let (mut y, mut v, mut ydd) = (zeros, zeros, zeros);
    let (mut ys, mut vs) = (zeros, zeros);
    for step in 0..=steps_max {
        let k = 2 * step as u64;
        let t_s = k as f64 * half;
        for (l, lane) in book.iter_mut().enumerate() {
            if lane.done {
                continue;
            }
            update(lane, &mut slots, l, k, half);
        }
        let mut q = zeros;
        for slot in &mut slots {
            for l in 0..W {
                let mut f_n = slot.force[0][l];
                if let Some(b) = &mut slot.body {
                    let us = dot(&slot.phi[0], &y, l);
                    let vs = dot(&slot.phi[0], &v, l);
                    let f_int = b.c[l] * (b.w[l] - vs) + b.k[l] * (b.u[l] - us);
                    if slot.on_start[l] {
                        b.max[l].push(-f_int * b.inv_m[l]);
                    }
                    b.forcing[l] = (b.c[l] * vs + b.k[l] * us) * b.inv_m[l];
                    f_n += f_int;
                }
                if slot.present[l] {
                    for (q, p) in q.iter_mut().zip(&slot.phi[0]) {
                        q[l] += p[l] * f_n;
                    }
                }
            }
        }
        for i in 0..M {
            for l in 0..W {
                q[i][l] *= md.inv_mass[i][l];
                ydd[i][l] = q[i][l] - md.damping[i][l] * v[i][l] - md.stiffness[i][l] * y[i][l];
            }
        }
        for (l, lane) in book.iter_mut().enumerate() {
            if lane.done {
                continue;
            }
            for (acc, phi) in lane.accelerations.iter_mut().zip(&lane.point_phi) {
                acc.push((0..M).map(|i| phi[i] * ydd[i][l]).sum());
            }
            if step == lane.steps {
                lane.done = true;
                for slot in &slots {
                    if slot.present[l] {
                        lane.body_max[slot.index[l]] = slot.body_max(l);
                    }
                }
            }
        }
        if step == steps_max {
            break;
        }
        for i in 0..M {
            for l in 0..W {
                ys[i][l] = md.e00[i][l] * y[i][l] + md.e01[i][l] * v[i][l] + md.g0y[i][l] * q[i][l];
                vs[i][l] = md.e10[i][l] * y[i][l] + md.e11[i][l] * v[i][l] + md.g0v[i][l] * q[i][l];
            }
        }
        q = zeros;
        let mut coupling = [[[0.0; W]; M]; M];
        let mut coupled = [false; W];
        if QUADRATIC {
            let mut delta = zeros;
            for slot in &mut slots {
                for (l, lane) in book.iter().enumerate() {
                    if !slot.present[l] || lane.done {
                        continue;
                    }
                    let g = slot.group[l];
                    slot.clock[l].advance(g, half);
                    slot.sample(1, l, half, lane.model);
                    slot.clock[l].advance(g, half);
                    slot.on_end[l] = slot.sample(2, l, half, lane.model);
                    let [p0, pm, p1] = &slot.phi;
                    let [f0, fm, f1] = &slot.force;
                    for i in 0..M {
                        delta[i][l] +=
                            pm[i][l] * fm[l] - 0.5 * (p0[i][l] * f0[l] + p1[i][l] * f1[l]);
                    }
                }
            }
            for i in 0..M {
                for l in 0..W {
                    delta[i][l] *= md.inv_mass[i][l];
                    ys[i][l] += md.cy[i][l] * delta[i][l];
                    vs[i][l] += md.cv[i][l] * delta[i][l];
                }
            }
        }
        for slot in &mut slots {
            if !QUADRATIC {
                for (l, lane) in book.iter().enumerate() {
                    if !slot.present[l] || lane.done {
                        continue;
                    }
                    let g = slot.group[l];
                    slot.clock[l].advance(g, half);
                    slot.clock[l].advance(g, half);
                    slot.on_end[l] = slot.sample(2, l, half, lane.model);
                }
            }
            for l in 0..W {
                let phi = &slot.phi[2];
                let mut f_n = slot.force[2][l];
                if let Some(b) = &mut slot.body {
                    coupled[l] |= slot.present[l];
                    let q0 = b.forcing[l];
                    b.su[l] = b.e[0][0][l] * b.u[l] + b.e[0][1][l] * b.w[l] + b.g0[0][l] * q0;
                    b.sw[l] = b.e[1][0][l] * b.u[l] + b.e[1][1][l] * b.w[l] + b.g0[1][l] * q0;
                    f_n += b.c[l] * b.sw[l]
                        + b.k[l] * b.su[l]
                        + b.alpha[l] * dot(phi, &vs, l)
                        + b.beta[l] * dot(phi, &ys, l);
                    if slot.present[l] {
                        for i in 0..M {
                            for kk in 0..M {
                                coupling[i][kk][l] += phi[i][l]
                                    * phi[kk][l]
                                    * (b.alpha[l] * md.g1v[kk][l] + b.beta[l] * md.g1y[kk][l]);
                            }
                        }
                    }
                }
                if slot.present[l] {
                    for (q, p) in q.iter_mut().zip(phi) {
                        q[l] += p[l] * f_n;
                    }
                }
            }
        }
        for i in 0..M {
            for l in 0..W {
                q[i][l] *= md.inv_mass[i][l];
                for c in &mut coupling[i] {
                    c[l] *= md.inv_mass[i][l];
                }
            }
        }
        for l in 0..W {
            if !coupled[l] {
                continue;
            }
            if M == 1 {
                q[0][l] *= 1.0 / (1.0 - coupling[0][0][l]);
            } else {
                let mut a = [0.0; 9];
                for (at, a) in a.iter_mut().take(M * M).enumerate() {
                    *a = coupling[at / M][at % M][l];
                }
                let mut b: [f64; M] = std::array::from_fn(|i| q[i][l]);
                solve_near_identity(&mut a[..M * M], &mut b);
                for (q, b) in q.iter_mut().zip(b) {
                    q[l] = b;
                }
            }
        }
        for i in 0..M {
            for l in 0..W {
                y[i][l] = ys[i][l] + md.g1y[i][l] * q[i][l];
                v[i][l] = vs[i][l] + md.g1v[i][l] * q[i][l];
            }
        }
        for slot in &mut slots {
            if let Some(b) = &mut slot.body {
                let phi = &slot.phi[2];
                for l in 0..W {
                    let q1 = (b.c[l] * dot(phi, &v, l) + b.k[l] * dot(phi, &y, l)) * b.inv_m[l];
                    b.u[l] = b.su[l] + b.g1[0][l] * q1;
                    b.w[l] = b.sw[l] + b.g1[1][l] * q1;
                }
            }
            slot.phi.swap(0, 2);
            slot.force.swap(0, 2);
            slot.on_start = slot.on_end;
        }
        for (l, lane) in book.iter_mut().enumerate() {
            if lane.done {
                continue;
            }
            if !(0..M).all(|i| y[i][l].is_finite()) || !(0..M).all(|i| v[i][l].is_finite()) {
                lane.error = Some(SolverError::BlewUp { t_s: t_s + h });
                lane.done = true;
            }
        }
    }
    book.into_iter()
        .map(|lane| match lane.error {
            Some(e) => Err(e),
            None => Ok(Outputs {
                accelerations: lane.accelerations,
                body_max: lane.body_max,
            }),
        })
        .collect()
}

/// Make lane `l`'s active set that of the step starting at half step `k`, as
/// [`ActiveSet::update`](super::groups::ActiveSet::update) does: retire the groups that left
/// before its start, let in those that enter by its end.
fn update<const M: usize, const W: usize>(
    lane: &mut Lane<'_, M>,
    slots: &mut [Slot<'_, M, W>],
    l: usize,
    k: u64,
    half: f64,
) {
    let t_s = k as f64 * half;
    if lane.retire_after_s < t_s {
        let mut retire_after_s = f64::INFINITY;
        for slot in slots.iter_mut().take(lane.next) {
            if !slot.present[l] {
                continue;
            }
            if slot.group[l].off_s >= t_s {
                retire_after_s = retire_after_s.min(slot.group[l].off_s);
            } else {
                slot.present[l] = false;
                lane.body_max[slot.index[l]] = slot.body_max(l);
            }
        }
        lane.retire_after_s = retire_after_s;
    }
    let step_end_s = (k + 2) as f64 * half;
    while let Some(slot) = slots.get_mut(lane.next)
        && slot.group[l].on_s <= step_end_s
    {
        slot.enter(l, k, half, lane.model);
        lane.retire_after_s = lane.retire_after_s.min(slot.group[l].off_s);
        lane.next += 1;
    }
}
