//! The lone-walker fast path: a lone pedestrian on rigid ground or a platform, stepped between
//! its events by a loop of its own. It exists for speed only (a lone walker is the gait
//! benchmark's and the tables' case: its parameters, feet and state stay in registers, and
//! single and double support get code of their own, `benches/gait.rs`); it calls the
//! generic step's stage, leg, rate and event code ([`Biped::rk4_uncoupled`],
//! [`Biped::legs_on`], [`Biped::rate_as`], [`Biped::event_value`], [`Biped::status_at`]), and
//! the bit-identity test (`tests/suite/bipedal_rigid.rs`, a lone walker against the same walker
//! beside a late one, which takes the generic path) guards that both give the same bits.

use super::biped::{Biped, Legs, Stage, Trail};
use super::ground::Ground;
use super::run::Run;
use super::state::{Integrated, PED_DOFS, PedState};
use super::step::REANCHOR_STEPS;
use crate::pedestrian::bipedal::Dof;

/// Where the run loop resumes after [`Run::quiet_steps`].
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Resume {
    /// At the start of a sample: activation, control, k1 and record still to do.
    Top,
    /// With the current sample prepared: its step (or the end check) still to do.
    Step,
}

/// A lone walker between the samples of [`quiet_run`]: sample n at time t, the ground's frame
/// and the state there; the control force, k1 and the control-free rate `now` once the sample
/// is prepared; for Adams–Bashforth 4 the control-free rates of the three samples before, of
/// which `filled` are on the current stretch (as in [`Multistep`]); the current step's largest
/// leg GRF and smallest axial force so far.
#[derive(Clone, Copy)]
struct Quiet<F> {
    n: usize,
    t: f64,
    frame: F,
    s: PedState,
    f_ctrl: f64,
    k1: PedState,
    now: PedState,
    past: [PedState; 3],
    filled: usize,
    max_grf: f64,
    min_axial: f64,
}

/// Why [`quiet_run`] returned.
#[derive(Clone, Copy, PartialEq, Eq)]
enum QuietStop {
    /// The sample is prepared and its step holds an event, or the run ends at it.
    Pending,
    /// At a new sample the walker has passed its leading foot or stopped walking.
    Changed,
}

/// How far [`quiet_run`] may go: the end sample, the time step, whether samples are recorded;
/// the Adams–Bashforth 4 weights when that is the scheme.
#[derive(Clone, Copy)]
struct QuietRun {
    end_n: Option<usize>,
    dt: f64,
    record: bool,
    ab4: Option<[f64; 4]>,
}

/// Samples and steps of a lone walker on a ground without modes (BM2 when `TWO`, with
/// Adams–Bashforth 4 when `AB4`) for as long as the walker itself does not change: the control
/// force, k1, the GRF sample (into `grf` when recording), the step, the event test on the legs
/// of the next sample (its trailing-leg length is the toe-off test), the foot-passed and status
/// tests. The walker is only read, so its parameters and feet stay in registers; W is not
/// integrated (no series). Single and double support get code of their own.
#[inline(never)]
fn quiet_run<Gr: Ground, const TWO: bool, const AB4: bool>(
    g: &Gr,
    w: &Biped<Gr::Spot>,
    grf: &mut Vec<f64>,
    q: &mut Quiet<Gr::Frame>,
    run: QuietRun,
) -> QuietStop {
    match &w.trail {
        Some(t) => quiet_loop::<Gr, TWO, AB4>(g, w, Some(t), grf, q, run),
        None => quiet_loop::<Gr, TWO, AB4>(g, w, None, grf, q, run),
    }
}

/// [`quiet_run`] with the walker's trailing foot `trail`.
#[inline(always)]
fn quiet_loop<Gr: Ground, const TWO: bool, const AB4: bool>(
    g: &Gr,
    w: &Biped<Gr::Spot>,
    trail: Option<&Trail<Gr::Spot>>,
    grf: &mut Vec<f64>,
    q: &mut Quiet<Gr::Frame>,
    run: QuietRun,
) -> QuietStop {
    let QuietRun {
        end_n,
        dt,
        record,
        ab4,
    } = run;
    let b = ab4.unwrap_or_default();
    let m = Integrated {
        two: TWO,
        work: false,
    };
    let grf_from = w.entry_step + w.grf_skip;
    let Quiet {
        mut n,
        mut t,
        mut frame,
        mut s,
        mut past,
        mut filled,
        mut max_grf,
        mut min_axial,
        ..
    } = *q;
    // Sample n from the legs there: the control force, k1, the control-free rate and the gait
    // records.
    let mut prepare = |n: usize, s: &PedState, legs: &Legs| {
        let f_ctrl = if TWO {
            w.control_force(s, &legs.lengths(w.p.rest_length_m), dt)
        } else {
            0.0
        };
        if record {
            if n >= grf_from {
                grf.push(legs.total_fz());
            }
            legs.extremes(&mut max_grf, &mut min_axial);
        }
        let k1 = w.rate_as(m, s, legs, f_ctrl);
        let now = if AB4 && TWO {
            w.rate_as(m, s, legs, 0.0)
        } else {
            k1
        };
        (f_ctrl, k1, now)
    };
    let legs_at = |frame, s: &PedState| w.legs_on(trail, g, frame, &[], s);
    // n as f64, counted in floating point (exact up to 2^53).
    let mut n_f = n as f64;
    let (mut f_ctrl, mut k1, mut now) = prepare(n, &s, &legs_at(frame, &s));
    let stop = loop {
        if end_n.is_some_and(|e| n >= e) {
            break QuietStop::Pending;
        }
        let (mid, end) = g.stage_frames(frame, t, dt);
        let next = if AB4 && filled == 3 {
            let [p0, p1, p2] = &past;
            w.with_control(m, &s, m.ab4(&s, &b, [&now, p0, p1, p2]), f_ctrl, dt)
        } else {
            let st = Stage { m, f_ctrl, trail };
            w.rk4_uncoupled(st, g, ((mid, end), [&[], &[]]), &s, &k1, dt)
        };
        let mut legs = legs_at(end, &next);
        if w.event_value(g, end, &next, &[], Some(&legs))
            .is_some_and(|v| v >= 0.0)
        {
            break QuietStop::Pending;
        }
        if AB4 {
            past = [now, past[0], past[1]];
            filled = (filled + 1).min(3);
        }
        n += 1;
        n_f += 1.0;
        t = n_f * dt;
        s = next;
        frame = end;
        if n.is_multiple_of(REANCHOR_STEPS) {
            frame = g.frame(t);
            legs = legs_at(frame, &s);
        }
        if (!w.passed && s[0] >= w.lead.x_m) || !w.status_at(g, frame, &s, &[], t).is_walking() {
            break QuietStop::Changed;
        }
        (f_ctrl, k1, now) = prepare(n, &s, &legs);
    };
    *q = Quiet {
        n,
        t,
        frame,
        s,
        f_ctrl,
        k1,
        now,
        past,
        filled,
        max_grf,
        min_axial,
    };
    stop
}

impl<Gr: Ground> Run<'_, Gr> {
    /// Step a lone walker on a ground without modes with [`quiet_run`] for as long as nothing
    /// but its state changes. The stages, events, samples and checks are those of
    /// [`Self::step`], [`Self::record`] (when `record`) and [`Self::check_walkers`]. Returns
    /// where the generic loop resumes: at a sample boundary once the walker is done, or with
    /// the current sample prepared (control, k1, record) when its step holds an event or the
    /// run ends there.
    pub(super) fn quiet_steps(&mut self, record: bool) -> Resume {
        let lone = self.walkers.len() == 1 && self.walkers[0].active;
        if !(lone && self.ground.n_modes() == 0 && self.recorder.is_none()) {
            return Resume::Top;
        }
        let (g, w) = (&self.ground, &mut self.walkers[0]);
        let (max_grf, min_axial) = w
            .steps
            .last()
            .map_or((0.0, f64::INFINITY), |s| (s.max_leg_grf_n, s.min_axial_n));
        let ms = self.multistep.as_ref();
        let mut q = Quiet {
            n: self.n,
            t: self.t,
            frame: self.frame,
            s: self.y.peds[0],
            f_ctrl: w.f_ctrl,
            k1: [0.0; PED_DOFS],
            now: [0.0; PED_DOFS],
            past: ms.map_or([[0.0; PED_DOFS]; 3], |ms| {
                ms.past.each_ref().map(|p| p.peds[0])
            }),
            filled: ms.map_or(0, |ms| ms.filled[0]),
            max_grf,
            min_axial,
        };
        let mut grf = std::mem::take(&mut w.grf);
        let run = QuietRun {
            end_n: self.end_n,
            dt: self.dt,
            record,
            ab4: ms.map(|ms| ms.weights),
        };
        let resume = loop {
            let w = &self.walkers[0];
            let (n0, filled0) = (q.n, q.filled);
            let stop = match (w.p.dof == Dof::Two, run.ab4.is_some()) {
                (true, true) => quiet_run::<Gr, true, true>(g, w, &mut grf, &mut q, run),
                (true, false) => quiet_run::<Gr, true, false>(g, w, &mut grf, &mut q, run),
                (false, true) => quiet_run::<Gr, false, true>(g, w, &mut grf, &mut q, run),
                (false, false) => quiet_run::<Gr, false, false>(g, w, &mut grf, &mut q, run),
            };
            let taken = (q.n - n0) as u64;
            self.counters.walker_steps += taken;
            if run.ab4.is_some() {
                // Counted here, off the loop: its first 3 − `filled` steps are RK4, the rest AB4.
                let ab4 = taken.saturating_sub(3 - filled0 as u64);
                self.counters.ab4_steps += ab4;
                self.counters.walker_ab4_steps += ab4;
            }
            if stop == QuietStop::Pending {
                break Resume::Step;
            }
            let w = &mut self.walkers[0];
            if !w.passed {
                w.passed = q.s[0] >= w.lead.x_m;
            }
            if w.check(g, q.frame, &q.s, &[], q.t, None) {
                break Resume::Top;
            }
        };
        let w = &mut self.walkers[0];
        w.grf = grf;
        w.f_ctrl = q.f_ctrl;
        if let Some(step) = w.steps.last_mut() {
            (step.max_leg_grf_n, step.min_axial_n) = (q.max_grf, q.min_axial);
        }
        (self.n, self.t, self.frame) = (q.n, q.t, q.frame);
        self.y.peds[0] = q.s;
        self.scratch.k1.peds[0] = q.k1;
        if let Some(ms) = &mut self.multistep {
            ms.now.peds[0] = q.now;
            for (p, qp) in ms.past.iter_mut().zip(q.past) {
                p.peds[0] = qp;
            }
            ms.filled[0] = q.filled;
            if resume == Resume::Top {
                ms.restart_walker(0);
            }
        }
        if resume == Resume::Top {
            self.end_if_all_done();
        }
        resume
    }
}
