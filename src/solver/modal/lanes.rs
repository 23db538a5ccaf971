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

use super::coupling::{self, BodyHold, Held};
use super::crest::Crest;
use super::exact::{BodyPropagator, Propagator, mode_curvature, solve_near_identity};
use super::groups::{PhaseClock, activation_order, sample_at};
use super::lanesample::{LaneSample, LaneSampler};
use super::lanevec::{Lanes, Mask, dot};
use super::record::Outputs;
use super::spare;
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

/// Advance `runs` (1 to W runs of one [`LaneKey`]) in lanes of width `W` with `M` modes, by
/// the step loop compiled for `isa`; the outputs of each run, in order.
pub(super) fn solve<const M: usize, const W: usize>(
    runs: &[LaneRun<'_>],
    quadratic: bool,
    isa: Isa,
) -> Vec<Result<Outputs, SolverError>> {
    let lanes: [&LaneRun<'_>; W] = std::array::from_fn(|l| &runs[l.min(runs.len() - 1)]);
    let wide = isa == Isa::Avx2 && Isa::Avx2.available();
    let mut out = match (quadratic, wide) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `available` has found AVX2 on this CPU.
        (true, true) => unsafe { step_loop_avx2::<M, W, true>(lanes) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        (false, true) => unsafe { step_loop_avx2::<M, W, false>(lanes) },
        (true, _) => step_loop::<M, W, true>(lanes),
        (false, _) => step_loop::<M, W, false>(lanes),
    };
    out.truncate(runs.len());
    out
}

/// The instruction set the lanes' step loop is compiled for. Both do the same IEEE
/// operations in the same order, so they give the same bits; AVX2's 256-bit registers hold
/// four lanes and its instructions take three operands, where the baseline x86-64 build
/// has SSE2's two lanes (docs/performance.md "Lanes").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// The build's own target (SSE2 on x86-64).
    Baseline,
    /// AVX2 where the CPU has it (found at run time), else the baseline.
    Avx2,
}

impl Isa {
    /// The fastest this CPU runs: AVX2 where it has it.
    pub fn detect() -> Self {
        if Isa::Avx2.available() {
            Isa::Avx2
        } else {
            Isa::Baseline
        }
    }

    /// Whether this CPU runs code compiled for `self` (one check, cached by the standard
    /// library).
    pub fn available(self) -> bool {
        match self {
            Isa::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            Isa::Avx2 => false,
        }
    }
}

/// [`step_loop`] compiled for AVX2 (with everything it inlines): the same IEEE operations
/// in the same order, so the same bits, in wider registers and three-operand instructions
/// (docs/performance.md "Lanes").
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn step_loop_avx2<const M: usize, const W: usize, const QUADRATIC: bool>(
    lanes: [&LaneRun<'_>; W],
) -> Vec<Result<Outputs, SolverError>> {
    step_loop::<M, W, QUADRATIC>(lanes)
}

type ModeLanes<const M: usize, const W: usize> = [Lanes<W>; M];

/// Most steps advanced between two bookkeeping passes: the inputs of a block's steps are
/// sampled ahead into arrays of this length per group slot.
const BLOCK: usize = 64;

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
    /// The quadratic hold's constants and κ per mode ([`coupling`], [`Slot::hold_coupling`]).
    hold: BodyHold<Lanes<W>>,
    kappa: Vec<[Lanes<W>; 4]>,
}

/// The k-th group to enter in each lane, with its inputs over the current block.
struct Slot<'a, const M: usize, const W: usize> {
    group: [&'a Group; W],
    /// Position of the group in its run's input.
    index: [usize; W],
    sampler: LaneSampler<'a, M, W>,
    /// Whether the group is in its lane's active set.
    present: Mask<W>,
    /// φ per mode, the load and whether the group is on, at the block's samples (0 its start,
    /// j + 1 the end of its step j); zero where the group is not in its lane's active set, so
    /// that it adds exactly nothing to that lane's sums.
    phi: Vec<ModeLanes<M, W>>,
    force: Vec<Lanes<W>>,
    on: Vec<Mask<W>>,
    body: Option<Bodies<W>>,
    /// φ and the load at the middle of the block's step j (quadratic hold), zero where
    /// `phi` is.
    mid_phi: Vec<ModeLanes<M, W>>,
    mid_force: Vec<Lanes<W>>,
}

impl<'a, const M: usize, const W: usize> Slot<'a, M, W> {
    fn new(
        lanes: &[&'a LaneRun<'_>; W],
        models: &[&'a LinearSystem; W],
        orders: &[Vec<usize>],
        at: usize,
        h: f64,
    ) -> Self {
        let index: [usize; W] = std::array::from_fn(|l| orders[l][at]);
        let group: [&Group; W] = std::array::from_fn(|l| &lanes[l].model.groups[index[l]]);
        let half = 0.5 * h;
        let coefficients: [Option<super::BodyCoefficients>; W] =
            std::array::from_fn(|l| group[l].body);
        let props: [Option<BodyPropagator>; W] =
            std::array::from_fn(|l| coefficients[l].map(|c| BodyPropagator::new(&c, h)));
        let coefficient = |f: fn(&super::BodyCoefficients) -> f64| -> Lanes<W> {
            Lanes::from_fn(|l| coefficients[l].as_ref().map_or(0.0, f))
        };
        let bp = |f: fn(&BodyPropagator) -> f64| -> Lanes<W> {
            Lanes::from_fn(|l| props[l].as_ref().map_or(0.0, f))
        };
        let zero = Lanes::splat(0.0);
        let body = group[0].body.map(|_| Bodies {
            c: coefficient(|b| b.damping_n_s_per_m),
            k: coefficient(|b| b.stiffness_n_per_m),
            inv_m: coefficient(|b| 1.0 / b.mass_kg),
            u: zero,
            w: zero,
            su: zero,
            sw: zero,
            forcing: zero,
            max: [Crest::default(); W],
            e: [
                [bp(|p| p.step.e[0][0]), bp(|p| p.step.e[0][1])],
                [bp(|p| p.step.e[1][0]), bp(|p| p.step.e[1][1])],
            ],
            g0: [bp(|p| p.step.g0[0]), bp(|p| p.step.g0[1])],
            g1: [bp(|p| p.step.g1[0]), bp(|p| p.step.g1[1])],
            alpha: bp(|p| p.alpha_n_s_per_m),
            beta: bp(|p| p.beta_n_per_m),
            hold: BodyHold::gather([&BodyHold::zero(); W]),
            kappa: Vec::new(),
        });
        Slot {
            group,
            index,
            sampler: LaneSampler::new(group, models, half),
            present: [false; W],
            phi: vec![[zero; M]; BLOCK + 1],
            force: vec![zero; BLOCK + 1],
            on: vec![[false; W]; BLOCK + 1],
            body,
            mid_phi: Vec::new(),
            mid_force: Vec::new(),
        }
    }

    /// Ready the slot for the coupling held quadratic: its bodies' constants among each
    /// lane's modes (`held[l]`, their held steps) and room for the middle samples.
    fn hold_coupling(&mut self, held: &[Vec<Held<f64>>], h: f64) {
        self.mid_phi = vec![[Lanes::splat(0.0); M]; BLOCK];
        self.mid_force = vec![Lanes::splat(0.0); BLOCK];
        let Some(b) = &mut self.body else {
            return;
        };
        let coefficients = self.group.map(|g| g.body);
        let holds: [BodyHold<f64>; W] = std::array::from_fn(|l| {
            coefficients[l].map_or_else(BodyHold::zero, |c| BodyHold::new(&c, h))
        });
        b.hold = BodyHold::gather(std::array::from_fn(|l| &holds[l]));
        let kappa: Vec<Vec<[f64; 4]>> = (0..W)
            .map(|l| coupling::kappa(coefficients[l].as_ref(), &held[l]).collect())
            .collect();
        b.kappa = (0..M)
            .map(|i| std::array::from_fn(|r| Lanes::from_fn(|l| kappa[l][i][r])))
            .collect();
    }

    /// The group enters lane `l`'s active set at half step `k` (a block's start), its body at
    /// rest, its inputs sampled there.
    fn enter(&mut self, l: usize, k: u64, half: f64, model: &LinearSystem) {
        let g = self.group[l];
        self.present[l] = true;
        self.sampler.enter(l, k, half);
        if let Some(b) = &mut self.body {
            for x in [&mut b.u, &mut b.w, &mut b.su, &mut b.sw, &mut b.forcing] {
                x.0[l] = 0.0;
            }
            b.max[l] = Crest::default();
        }
        let mut phi = [0.0; M];
        let clock = PhaseClock::at(g, k, half);
        let (on, force) = sample_at(g, &clock, half, &model.modes, &mut phi);
        self.store(0, l, &phi, force, on);
    }

    /// The group leaves lane `l`'s active set at a block's start: its inputs there become
    /// zero.
    fn retire(&mut self, l: usize) {
        self.present[l] = false;
        self.store(0, l, &[0.0; M], 0.0, false);
    }

    #[inline(always)]
    fn store(&mut self, at: usize, l: usize, phi: &[f64; M], force: f64, on: bool) {
        for (p, v) in self.phi[at].iter_mut().zip(phi) {
            p.0[l] = *v;
        }
        self.force[at].0[l] = force;
        self.on[at][l] = on;
    }

    /// Sample the ends of the next `n` steps from half step `k` (and, with `QUADRATIC`, their
    /// middles), as the scalar loop's active group does step by step, in the lanes where the
    /// group is in the active set of a `live` lane (zero elsewhere); add its load curvature
    /// over each step to `delta`. All lanes at once ([`LaneSampler`]), so that the lanes'
    /// clocks and table lookups run side by side.
    #[inline(always)]
    fn sample_block<const QUADRATIC: bool>(
        &mut self,
        live: &Mask<W>,
        k: u64,
        n: usize,
        half: f64,
        delta: &mut [ModeLanes<M, W>],
    ) {
        let hold = !self.mid_force.is_empty();
        let mut used = [false; W];
        for l in 0..W {
            used[l] = self.present[l] && live[l];
        }
        let zero = Lanes::splat(0.0);
        let mut p0: ModeLanes<M, W> = self.phi[0].map(|p| zero.select(&used, p));
        let mut f0 = zero.select(&used, self.force[0]);
        let sampler = &mut self.sampler;
        for (j, d) in delta[..n].iter_mut().enumerate() {
            let mid = k + 2 * j as u64 + 1;
            sampler.advance(mid, half, &used);
            let middle = QUADRATIC.then(|| sampler.sample(mid as f64 * half, &used));
            sampler.advance(mid + 1, half, &used);
            let LaneSample { phi, force, on } = sampler.sample((mid + 1) as f64 * half, &used);
            if let Some(LaneSample {
                phi: pm, force: fm, ..
            }) = middle
            {
                if hold {
                    self.mid_phi[j] = pm;
                    self.mid_force[j] = fm;
                }
                let a_half = Lanes::splat(0.5);
                for i in 0..M {
                    d[i] += pm[i] * fm - a_half * (p0[i] * f0 + phi[i] * force);
                }
            }
            self.phi[j + 1] = phi;
            self.force[j + 1] = force;
            self.on[j + 1] = on;
            (p0, f0) = (phi, force);
        }
    }

    /// The block's last samples become the next block's first.
    fn carry(&mut self, n: usize) {
        self.phi[0] = self.phi[n];
        self.force[0] = self.force[n];
        self.on[0] = self.on[n];
    }

    fn body_max(&self, l: usize) -> Option<f64> {
        self.body.as_ref().map(|b| b.max[l].peak())
    }
}

/// A lane's own bookkeeping: its run, its active set's feed, its outputs.
struct Lane<'a> {
    model: &'a LinearSystem,
    steps: usize,
    /// Slots not yet entered start here.
    next: usize,
    retire_after_s: f64,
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
    /// Every lane's held steps per mode when the coupling is held quadratic ([`coupling`]):
    /// per lane as the slots' κ take them, and as lanes.
    held: Option<LaneHelds<M, W>>,
}

/// The modes' held steps of every lane, per lane and as lanes.
type LaneHelds<const M: usize, const W: usize> = (Vec<Vec<Held<f64>>>, [Held<Lanes<W>>; M]);

impl<const M: usize, const W: usize> Modes<M, W> {
    fn new(lanes: &[&LaneRun<'_>; W], h: f64, quadratic: bool) -> Self {
        let props: [[Propagator; M]; W] = std::array::from_fn(|l| {
            std::array::from_fn(|i| Propagator::of_mode(&lanes[l].model.modes[i], h))
        });
        let curvature: [[[f64; 2]; M]; W] = std::array::from_fn(|l| {
            std::array::from_fn(|i| mode_curvature(&lanes[l].model.modes[i], quadratic, h))
        });
        let of = |f: &dyn Fn(&Propagator) -> f64| -> ModeLanes<M, W> {
            std::array::from_fn(|i| Lanes::from_fn(|l| f(&props[l][i])))
        };
        let mode = |f: &dyn Fn(&super::ModeCoefficients) -> f64| -> ModeLanes<M, W> {
            std::array::from_fn(|i| Lanes::from_fn(|l| f(&lanes[l].model.modes[i])))
        };
        // Runs share lanes only with the same kinds of groups: lane 0 says whether any has a
        // body.
        let bodies = lanes[0].model.groups.iter().any(|g| g.body.is_some());
        let held = (quadratic && bodies).then(|| {
            let per_lane: Vec<Vec<Held<f64>>> = lanes
                .iter()
                .map(|r| {
                    r.model
                        .modes
                        .iter()
                        .map(|md| Held::of_mode(md, h))
                        .collect()
                })
                .collect();
            let lanes =
                std::array::from_fn(|i| Held::gather(std::array::from_fn(|l| &per_lane[l][i])));
            (per_lane, lanes)
        });
        Modes {
            e00: of(&|p| p.e[0][0]),
            e01: of(&|p| p.e[0][1]),
            e10: of(&|p| p.e[1][0]),
            e11: of(&|p| p.e[1][1]),
            g0y: of(&|p| p.g0[0]),
            g0v: of(&|p| p.g0[1]),
            g1y: of(&|p| p.g1[0]),
            g1v: of(&|p| p.g1[1]),
            cy: std::array::from_fn(|i| Lanes::from_fn(|l| curvature[l][i][0])),
            cv: std::array::from_fn(|i| Lanes::from_fn(|l| curvature[l][i][1])),
            inv_mass: mode(&|m| 1.0 / m.mass_kg),
            damping: mode(&|m| m.damping_n_s_per_m / m.mass_kg),
            stiffness: mode(&|m| m.stiffness_n_per_m / m.mass_kg),
            held,
        }
    }
}

/// The modal state of every lane.
struct State<const M: usize, const W: usize> {
    y: ModeLanes<M, W>,
    v: ModeLanes<M, W>,
}

/// What the step recurrence of one block reads besides the slots: the response points'
/// shapes (zero past a lane's own points), the walking load's curvature response per step
/// (quadratic hold), and which lanes have a body in their active set.
struct BlockInputs<'b, const M: usize, const W: usize> {
    point_phi: &'b [ModeLanes<M, W>],
    bend_y: &'b [ModeLanes<M, W>],
    bend_v: &'b [ModeLanes<M, W>],
    coupled: Mask<W>,
}

/// The lane form of the exact step loop (module docs), a block of steps at a time: the
/// active sets change only between blocks, so a block's inputs are sampled ahead and its
/// step recurrence runs branch-free over the lanes.
#[inline(always)]
fn step_loop<const M: usize, const W: usize, const QUADRATIC: bool>(
    lanes: [&LaneRun<'_>; W],
) -> Vec<Result<Outputs, SolverError>> {
    let h = lanes[0].model.dt_s;
    let half = 0.5 * h;
    let md = Modes::<M, W>::new(&lanes, h, QUADRATIC);
    let models: [&LinearSystem; W] = std::array::from_fn(|l| lanes[l].model);
    let orders: Vec<Vec<usize>> = lanes
        .iter()
        .map(|r| activation_order(&r.model.groups))
        .collect();
    let mut slots: Vec<Slot<'_, M, W>> = (0..orders[0].len())
        .map(|at| Slot::new(&lanes, &models, &orders, at, h))
        .collect();
    if let Some((held, _)) = &md.held {
        for slot in &mut slots {
            slot.hold_coupling(held, h);
        }
    }
    let mut book: Vec<Lane<'_>> = lanes
        .iter()
        .map(|r| Lane {
            model: r.model,
            steps: r.steps,
            next: 0,
            retire_after_s: f64::INFINITY,
            accelerations: (0..r.model.point_names.len())
                .map(|_| spare::buffer(r.steps + 1))
                .collect(),
            body_max: r.model.groups.iter().map(|g| g.body.map(|_| 0.0)).collect(),
            done: false,
            error: None,
        })
        .collect();
    let points = lanes
        .iter()
        .map(|r| r.model.point_phi.len())
        .max()
        .unwrap_or(0);
    let point_phi: Vec<ModeLanes<M, W>> = (0..points)
        .map(|p| {
            std::array::from_fn(|i| {
                Lanes::from_fn(|l| lanes[l].model.point_phi.get(p).map_or(0.0, |v| v[i]))
            })
        })
        .collect();
    let zeros = [Lanes::splat(0.0); M];
    let mut state = State { y: zeros, v: zeros };
    let mut delta = vec![zeros; BLOCK];
    let mut bend_v = vec![zeros; BLOCK];
    let mut recorded = vec![Lanes::splat(0.0); BLOCK * points];
    let mut lo = 0;
    let mut s0 = 0;
    loop {
        let live: Mask<W> = std::array::from_fn(|l| !book[l].done);
        if !live.contains(&true) {
            break;
        }
        let k = 2 * s0 as u64;
        let mut s1 = s0 + BLOCK;
        for (l, lane) in book.iter_mut().enumerate() {
            if lane.done {
                continue;
            }
            update(lane, &mut slots, l, k, half);
            s1 = s1.min(next_change(lane, &slots, l, s0, s1, half));
        }
        let n = s1 - s0;
        let hi = book
            .iter()
            .filter(|b| !b.done)
            .map(|b| b.next)
            .max()
            .unwrap_or(0);
        while lo < hi
            && book
                .iter()
                .enumerate()
                .all(|(l, b)| b.done || (lo < b.next && !slots[lo].present[l]))
        {
            lo += 1;
        }
        let active = &mut slots[lo..hi.max(lo)];
        let coupled: Mask<W> = std::array::from_fn(|l| {
            live[l] && active.iter().any(|s| s.body.is_some() && s.present[l])
        });
        if QUADRATIC {
            delta[..n].fill(zeros);
        }
        for slot in active.iter_mut() {
            slot.sample_block::<QUADRATIC>(&live, k, n, half, &mut delta);
        }
        if QUADRATIC {
            for (d, bv) in delta[..n].iter_mut().zip(&mut bend_v[..n]) {
                for i in 0..M {
                    let scaled = d[i] * md.inv_mass[i];
                    bv[i] = md.cv[i] * scaled;
                    d[i] = md.cy[i] * scaled;
                }
            }
        }
        let inputs = BlockInputs {
            point_phi: &point_phi,
            bend_y: &delta,
            bend_v: &bend_v,
            coupled,
        };
        let finite =
            advance_block::<M, W, QUADRATIC>(active, &md, &inputs, &mut state, n, &mut recorded);
        for (l, lane) in book.iter_mut().enumerate() {
            if lane.done {
                continue;
            }
            let checked = n.min(lane.steps - s0);
            if finite[l] < checked {
                let at = 2 * (s0 + finite[l]) as u64;
                lane.error = Some(SolverError::BlewUp {
                    t_s: at as f64 * half + h,
                });
                lane.done = true;
                continue;
            }
            let written = n.min(lane.steps + 1 - s0);
            for (p, acc) in lane.accelerations.iter_mut().enumerate() {
                acc.extend((0..written).map(|j| recorded[j * points + p].0[l]));
            }
            if s1 > lane.steps {
                lane.done = true;
                for slot in active.iter() {
                    if slot.present[l] {
                        lane.body_max[slot.index[l]] = slot.body_max(l);
                    }
                }
            }
        }
        for slot in active.iter_mut() {
            slot.carry(n);
        }
        s0 = s1;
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

/// Advance every lane `n` steps from `state`, as the scalar exact loop steps its run: the
/// slots' inputs are those of [`Slot::sample_block`]. Each step's accelerations at the
/// points go to `recorded` (`points` per step); returns, per lane, how many steps in a row
/// from the block's start ended with a finite state (a non-finite state stays non-finite,
/// since it meets only additions and multiplications).
#[inline(always)]
fn advance_block<const M: usize, const W: usize, const QUADRATIC: bool>(
    slots: &mut [Slot<'_, M, W>],
    md: &Modes<M, W>,
    inputs: &BlockInputs<'_, M, W>,
    state: &mut State<M, W>,
    n: usize,
    recorded: &mut [Lanes<W>],
) -> [usize; W] {
    let zeros = [Lanes::splat(0.0); M];
    let points = inputs.point_phi.len();
    let State { y, v } = state;
    let mut finite = [0usize; W];
    for j in 0..n {
        let mut q = zeros;
        for slot in slots.iter_mut() {
            let (phi, force) = (&slot.phi[j], slot.force[j]);
            match &mut slot.body {
                Some(b) => {
                    let us = dot(phi, y);
                    let vs = dot(phi, v);
                    let f_int = b.c * (b.w - vs) + b.k * (b.u - us);
                    let a = (f_int * b.inv_m).0;
                    for (l, crest) in b.max.iter_mut().enumerate() {
                        if slot.on[j][l] {
                            crest.push(-a[l]);
                        }
                    }
                    b.forcing = (b.c * vs + b.k * us) * b.inv_m;
                    let f_n = force + f_int;
                    for i in 0..M {
                        q[i] += phi[i] * f_n;
                    }
                }
                None => {
                    for i in 0..M {
                        q[i] += phi[i] * force;
                    }
                }
            }
        }
        let mut ydd = zeros;
        for i in 0..M {
            q[i] *= md.inv_mass[i];
            ydd[i] = q[i] - md.damping[i] * v[i] - md.stiffness[i] * y[i];
        }
        for (p, phi) in inputs.point_phi.iter().enumerate() {
            recorded[j * points + p] = dot(phi, &ydd);
        }
        // The lanes with a body on take the coupling held quadratic (the scalar loop's branch
        // for them), the others the step below.
        let by_hold = match &md.held {
            Some((_, held)) if inputs.coupled.contains(&true) => {
                Some(held_step(slots, held, &md.inv_mass, j, y, v, &q))
            }
            _ => None,
        };
        if by_hold.is_some() && inputs.coupled.iter().all(|&c| c) {
            (*y, *v) = by_hold.unwrap_or((*y, *v));
            count_finite(y, v, &mut finite);
            continue;
        }
        let (mut ys, mut vs) = (zeros, zeros);
        for i in 0..M {
            ys[i] = md.e00[i] * y[i] + md.e01[i] * v[i] + md.g0y[i] * q[i];
            vs[i] = md.e10[i] * y[i] + md.e11[i] * v[i] + md.g0v[i] * q[i];
            if QUADRATIC {
                ys[i] += inputs.bend_y[j][i];
                vs[i] += inputs.bend_v[j][i];
            }
        }
        let mut q = zeros;
        let mut coupling = [zeros; M];
        for slot in slots.iter_mut() {
            let (phi, force) = (&slot.phi[j + 1], slot.force[j + 1]);
            match &mut slot.body {
                Some(b) => {
                    // After a held step (`by_hold`), b.u and b.w are already the step's end in
                    // every lane, so su and sw below are not the linear step's. They reach q
                    // only through φ, zero in the lanes this step serves (no body on), and the
                    // body update after the modes is skipped.
                    let q0 = b.forcing;
                    b.su = b.e[0][0] * b.u + b.e[0][1] * b.w + b.g0[0] * q0;
                    b.sw = b.e[1][0] * b.u + b.e[1][1] * b.w + b.g0[1] * q0;
                    let f_n = force
                        + (b.c * b.sw
                            + b.k * b.su
                            + b.alpha * dot(phi, &vs)
                            + b.beta * dot(phi, &ys));
                    for i in 0..M {
                        for kk in 0..M {
                            coupling[i][kk] +=
                                phi[i] * phi[kk] * (b.alpha * md.g1v[kk] + b.beta * md.g1y[kk]);
                        }
                        q[i] += phi[i] * f_n;
                    }
                }
                None => {
                    for i in 0..M {
                        q[i] += phi[i] * force;
                    }
                }
            }
        }
        for i in 0..M {
            q[i] *= md.inv_mass[i];
            for c in &mut coupling[i] {
                *c *= md.inv_mass[i];
            }
        }
        if M == 1 {
            let solved = q[0] * (Lanes::splat(1.0) - coupling[0][0]).recip();
            q[0] = q[0].select(&inputs.coupled, solved);
        } else {
            for l in 0..W {
                if !inputs.coupled[l] {
                    continue;
                }
                let mut a = [0.0; 9];
                for (at, a) in a.iter_mut().take(M * M).enumerate() {
                    *a = coupling[at / M][at % M].0[l];
                }
                let mut b = [0.0; M];
                for (b, q) in b.iter_mut().zip(&q) {
                    *b = q.0[l];
                }
                solve_near_identity(&mut a[..M * M], &mut b);
                for (q, b) in q.iter_mut().zip(b) {
                    q.0[l] = b;
                }
            }
        }
        for i in 0..M {
            y[i] = ys[i] + md.g1y[i] * q[i];
            v[i] = vs[i] + md.g1v[i] * q[i];
        }
        match by_hold {
            Some((yh, vh)) => {
                for i in 0..M {
                    y[i] = y[i].select(&inputs.coupled, yh[i]);
                    v[i] = v[i].select(&inputs.coupled, vh[i]);
                }
            }
            None => {
                for slot in slots.iter_mut() {
                    if let Some(b) = &mut slot.body {
                        let phi = &slot.phi[j + 1];
                        let q1 = (b.c * dot(phi, v) + b.k * dot(phi, y)) * b.inv_m;
                        b.u = b.su + b.g1[0] * q1;
                        b.w = b.sw + b.g1[1] * q1;
                    }
                }
            }
        }
        count_finite(y, v, &mut finite);
    }
    finite
}

/// Count one more finite step in the lanes whose state (y, v) is finite: 0 x is ±0 for a
/// finite x and NaN for ±∞ and NaN, so the lanes' sums of it are zero exactly where every
/// component is finite (packed arithmetic, not a branch per component).
#[inline(always)]
fn count_finite<const M: usize, const W: usize>(
    y: &ModeLanes<M, W>,
    v: &ModeLanes<M, W>,
    finite: &mut [usize; W],
) {
    let zero = Lanes::splat(0.0);
    let mut z = zero;
    for i in 0..M {
        z += y[i] * zero + v[i] * zero;
    }
    for (finite, z) in finite.iter_mut().zip(z.0) {
        *finite += usize::from(z == 0.0);
    }
}

/// Most modes the lanes take, for the collocation system's fixed-size storage.
const MAX_MODES: usize = 3;

/// One step of the coupling held quadratic ([`coupling`]) in every lane, as the scalar loop
/// takes it with a body on: from the start state (y, v) and the scaled start forcings `q`,
/// the modal state at the step end; the bodies move to theirs. Meaningful in the lanes with a
/// body in their active set.
#[inline(always)]
fn held_step<const M: usize, const W: usize>(
    slots: &mut [Slot<'_, M, W>],
    held: &[Held<Lanes<W>>; M],
    inv_mass: &ModeLanes<M, W>,
    j: usize,
    y: &ModeLanes<M, W>,
    v: &ModeLanes<M, W>,
    q: &ModeLanes<M, W>,
) -> (ModeLanes<M, W>, ModeLanes<M, W>) {
    let zero = Lanes::splat(0.0);
    // Loops, not `array::from_fn`, here and below: a closure is not inlined into
    // `step_loop_avx2` and would run at the baseline's width.
    let mut nodes = [[zero; 4]; M];
    for i in 0..M {
        nodes[i] = held[i].predict(y[i], v[i], q[i]);
    }
    let (mut z, mut system) = ([zero; 2 * MAX_MODES], [zero; 4 * MAX_MODES * MAX_MODES]);
    let (z, system) = (&mut z[..2 * M], &mut system[..4 * M * M]);
    for slot in slots.iter_mut() {
        let (pm, p1) = (&slot.mid_phi[j], &slot.phi[j + 1]);
        let (fm, f1) = (slot.mid_force[j], slot.force[j + 1]);
        match &mut slot.body {
            Some(b) => {
                let at = b.hold.held.predict(b.u, b.w, b.forcing);
                (b.su, b.sw) = (at[2], at[3]);
                coupling::assemble(&b.hold, &b.kappa, at, [fm, f1], pm, p1, &nodes, z, system);
            }
            None => {
                for i in 0..M {
                    z[i] += pm[i] * fm;
                    z[M + i] += p1[i] * f1;
                }
            }
        }
    }
    for (i, im) in inv_mass.iter().enumerate() {
        for row in [i, M + i] {
            z[row] *= *im;
            for c in &mut system[row * 2 * M..(row + 1) * 2 * M] {
                *c *= *im;
            }
        }
    }
    coupling::solve(system, z);
    for (i, (node, held)) in nodes.iter_mut().zip(held).enumerate() {
        *node = held.complete(*node, z[i], z[M + i]);
    }
    for slot in slots.iter_mut() {
        if let Some(b) = &mut slot.body {
            [b.u, b.w] = coupling::finish_body(
                &b.hold,
                [b.su, b.sw],
                &slot.mid_phi[j],
                &slot.phi[j + 1],
                &nodes,
            );
        }
    }
    let (mut y, mut v) = ([zero; M], [zero; M]);
    for i in 0..M {
        (y[i], v[i]) = (nodes[i][2], nodes[i][3]);
    }
    (y, v)
}

/// Make lane `l`'s active set that of the step starting at half step `k`, as
/// [`ActiveSet::update`](super::groups::ActiveSet::update) does: retire the groups that left
/// before its start, let in those that enter by its end.
fn update<const M: usize, const W: usize>(
    lane: &mut Lane<'_>,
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
                lane.body_max[slot.index[l]] = slot.body_max(l);
                slot.retire(l);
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

/// The first step after `s0`, and before `limit`, at which [`update`] would change lane `l`'s
/// active set, or at which the lane has recorded its last sample; `limit` if none.
fn next_change<const M: usize, const W: usize>(
    lane: &Lane<'_>,
    slots: &[Slot<'_, M, W>],
    l: usize,
    s0: usize,
    limit: usize,
    half: f64,
) -> usize {
    let mut end = limit.min(lane.steps + 1);
    if let Some(slot) = slots.get(lane.next) {
        let on_s = slot.group[l].on_s;
        end = first(s0 + 1, end, |s| on_s <= (2 * s as u64 + 2) as f64 * half);
    }
    let retire_after_s = lane.retire_after_s;
    first(s0 + 1, end, |s| {
        retire_after_s < (2 * s as u64) as f64 * half
    })
}

/// The first step in `from..to` at which `holds` (false, then true from some step on), else
/// `to`.
fn first(from: usize, to: usize, holds: impl Fn(usize) -> bool) -> usize {
    let (mut a, mut b) = (from, to);
    while a < b {
        let m = a + (b - a) / 2;
        if holds(m) { b = m } else { a = m + 1 }
    }
    a
}
