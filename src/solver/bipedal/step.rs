//! The generic step of a run: the derivative of the whole system, the RK4 pass (per walker
//! without modes, over the whole state on a structure), the Adams–Bashforth 4 step between
//! events, and the step with its located events.

use super::biped::{Biped, Legs};
use super::ground::Ground;
use super::run::Run;
use super::state::{PED_DOFS, State};
use crate::pedestrian::bipedal::Dof;

/// Events handled within one time step at most (guards against event chattering).
const MAX_EVENTS_PER_STEP: usize = 8;
/// Event-free steps after which a frame carried by rotation is recomputed exactly.
pub(super) const REANCHOR_STEPS: usize = 1024;

/// dy/dt at `y` with the ground in state `frame`; fills per-walker `legs` when given.
pub(super) fn derivative<Gr: Ground>(
    g: &Gr,
    walkers: &[Biped<Gr::Spot>],
    frame: Gr::Frame,
    y: &State,
    dy: &mut State,
    mut legs: Option<&mut [Legs]>,
) {
    g.modal_derivative(&y.modes, &mut dy.modes);
    for (wi, (w, s)) in walkers.iter().zip(&y.peds).enumerate() {
        if !w.active {
            dy.peds[wi] = [0.0; PED_DOFS];
            continue;
        }
        let l = w.legs(g, frame, &y.modes, s);
        dy.peds[wi] = w.rate(s, &l);
        w.load(g, &l, &mut dy.modes);
        if let Some(out) = legs.as_deref_mut() {
            out[wi] = l;
        }
    }
}

/// Adams–Bashforth 4 bookkeeping of a run: the control-free rates at the current sample and
/// at the three before it, of which `filled` lie on the current event-free stretch.
pub(super) struct Multistep {
    pub(super) weights: [f64; 4],
    pub(super) now: State,
    pub(super) past: [State; 3],
    pub(super) filled: usize,
}

impl Multistep {
    /// All four rates are on one smooth stretch: the next step may be an AB4 step.
    pub(super) fn ready(&self) -> bool {
        self.filled == 3
    }

    /// After an event-free step: the current rates become the newest past ones.
    pub(super) fn advance(&mut self) {
        let [p0, p1, p2] = &mut self.past;
        std::mem::swap(p2, p1);
        std::mem::swap(p1, p0);
        std::mem::swap(p0, &mut self.now);
        self.filled = (self.filled + 1).min(3);
    }

    /// After an event, an activation or a stop: the past rates belong to another stretch.
    pub(super) fn restart(&mut self) {
        self.filled = 0;
    }
}

/// RK4 stage buffers.
pub(super) struct Stages {
    pub(super) k2: State,
    pub(super) k3: State,
    pub(super) k4: State,
    pub(super) tmp: State,
}

/// Derivative and trial buffers of a step.
pub(super) struct Scratch {
    pub(super) k1: State,
    pub(super) stages: Stages,
    pub(super) trial: State,
    pub(super) next: State,
}

/// The fixed start of an integration pass: RK4 sub-steps of any length from (t, y) with
/// k1 = f(t, y).
pub(super) struct Pass<'a, Gr: Ground> {
    pub(super) g: &'a Gr,
    pub(super) walkers: &'a [Biped<Gr::Spot>],
    pub(super) t: f64,
    pub(super) frame: Gr::Frame,
    pub(super) y: &'a State,
    pub(super) k1: &'a State,
}

impl<Gr: Ground> Pass<'_, Gr> {
    /// One RK4 step of length h into `out`; returns the ground's frame at t + h. Without
    /// modes each walker is stepped on its own; a structure couples them, so its stages run
    /// over the whole state.
    #[inline]
    pub(super) fn rk4(&self, h: f64, s: &mut Stages, out: &mut State) -> Gr::Frame {
        let (g, w) = (self.g, self.walkers);
        let (mid, end) = g.stage_frames(self.frame, self.t, h);
        if g.n_modes() == 0 {
            for (wi, walker) in w.iter().enumerate() {
                let y = &self.y.peds[wi];
                out.peds[wi] = if walker.active {
                    walker.rk4_uncoupled(walker.stage(), g, (mid, end), y, &self.k1.peds[wi], h)
                } else {
                    *y
                };
            }
            return end;
        }
        let half = 0.5 * h;
        s.tmp.set_axpy(self.y, half, self.k1);
        derivative(g, w, mid, &s.tmp, &mut s.k2, None);
        s.tmp.set_axpy(self.y, half, &s.k2);
        derivative(g, w, mid, &s.tmp, &mut s.k3, None);
        s.tmp.set_axpy(self.y, h, &s.k3);
        derivative(g, w, end, &s.tmp, &mut s.k4, None);
        out.set_rk4(self.y, h / 6.0, [self.k1, &s.k2, &s.k3, &s.k4]);
        end
    }
}

impl<Gr: Ground> Run<'_, Gr> {
    /// BM2 control force F = (E0 − E)/(ẋ dt) when E < E0, held over the step (Eqs. 29–31, 42).
    pub(super) fn control(&mut self) {
        for (w, s) in self.walkers.iter_mut().zip(&self.y.peds) {
            if !(w.active && w.p.dof == Dof::Two) {
                continue;
            }
            let lengths = w.leg_lengths(&self.ground, self.frame, s, &self.y.modes);
            w.f_ctrl = w.control_force(s, &lengths, self.dt);
        }
    }

    /// k1 = f(t_n, y_n) into the scratch buffer, with the per-walker samples when asked (and
    /// always for Adams–Bashforth 4, whose control-free rates are taken from them).
    pub(super) fn first_stage(&mut self, with_legs: bool) {
        let with_legs = with_legs || self.multistep.is_some();
        derivative(
            &self.ground,
            &self.walkers,
            self.frame,
            &self.y,
            &mut self.scratch.k1,
            with_legs.then_some(&mut self.legs[..]),
        );
        if let Some(ms) = &mut self.multistep {
            ms.now.modes.copy_from_slice(&self.scratch.k1.modes);
            let walkers = self.walkers.iter().zip(&self.y.peds).zip(&self.legs);
            for (((w, s), legs), now) in walkers.zip(&mut ms.now.peds) {
                *now = if w.active {
                    w.rate_as(w.model(), s, legs, 0.0)
                } else {
                    [0.0; PED_DOFS]
                };
            }
        }
    }

    /// An Adams–Bashforth 4 step from sample n when the rates allow one and its result holds
    /// no event; false, with nothing changed, otherwise (RK4 then takes the step).
    pub(super) fn multistep(&mut self, t_end: f64) -> bool {
        let Some(ms) = &mut self.multistep else {
            return false;
        };
        if !ms.ready() {
            return false;
        }
        let (g, y, next) = (&self.ground, &self.y, &mut self.scratch.next);
        let (_, end) = g.stage_frames(self.frame, self.t, self.dt);
        let [p0, p1, p2] = &ms.past;
        next.set_ab4_modes(y, &ms.weights, [&ms.now, p0, p1, p2]);
        for (wi, w) in self.walkers.iter().enumerate() {
            let s = &y.peds[wi];
            if !w.active {
                next.peds[wi] = *s;
                continue;
            }
            let m = w.model();
            let rates = [&ms.now, p0, p1, p2].map(|f| &f.peds[wi]);
            next.peds[wi] = w.with_control(m, s, m.ab4(s, &ms.weights, rates), w.f_ctrl, self.dt);
            if w.event_value(g, end, &next.peds[wi], &next.modes, None)
                .is_some_and(|v| v >= 0.0)
            {
                return false;
            }
        }
        std::mem::swap(&mut self.y, next);
        ms.advance();
        self.counters.ab4_steps += 1;
        self.finish_step(t_end, Some(end));
        true
    }

    /// Advance one dt from sample n, handling events; k1 = f(t_n, y_n) in the scratch buffer.
    pub(super) fn step(&mut self) {
        let t_end = (self.n + 1) as f64 * self.dt;
        if self.multistep(t_end) {
            return;
        }
        let mut t = self.t;
        let mut frame = self.frame;
        let mut rem = self.dt;
        let mut carried = None;
        for pass in 0..=MAX_EVENTS_PER_STEP {
            let sc = &mut self.scratch;
            let p = Pass {
                g: &self.ground,
                walkers: &self.walkers,
                t,
                frame,
                y: &self.y,
                k1: &sc.k1,
            };
            let end = p.rk4(rem, &mut sc.stages, &mut sc.next);
            let (found, iterations) =
                p.first_event(rem, self.dt, end, &sc.next, &mut sc.stages, &mut sc.trial);
            self.counters.root_iterations += iterations;
            let Some((tau, wi)) = found else {
                std::mem::swap(&mut self.y, &mut sc.next);
                if pass == 0 {
                    carried = Some(end);
                }
                break;
            };
            if tau > 0.0 {
                frame = p.rk4(tau, &mut sc.stages, &mut sc.trial);
                std::mem::swap(&mut self.y, &mut sc.trial);
            }
            t += tau;
            rem = t_end - t;
            self.update_passed();
            self.apply_event(wi, t, frame);
            if rem <= 1e-9 * self.dt {
                break;
            }
            derivative(
                &self.ground,
                &self.walkers,
                frame,
                &self.y,
                &mut self.scratch.k1,
                None,
            );
        }
        if let Some(ms) = &mut self.multistep {
            if carried.is_some() {
                ms.advance();
            } else {
                ms.restart();
            }
        }
        self.finish_step(t_end, carried);
    }

    /// Move to sample n + 1 at `t_end`, with the ground's frame `carried` over the step unless
    /// it is due to be recomputed (or was not carried: an event split the step).
    pub(super) fn finish_step(&mut self, t_end: f64, carried: Option<Gr::Frame>) {
        self.n += 1;
        self.t = t_end;
        self.frame = match carried {
            Some(f) if !self.n.is_multiple_of(REANCHOR_STEPS) => f,
            _ => self.ground.frame(t_end),
        };
        self.update_passed();
    }
}
