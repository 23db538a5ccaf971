//! The generic step of a run: the derivative of the whole system, the RK4 pass (per walker
//! without modes, over the whole state on a structure), the Adams–Bashforth 4 step between
//! events, and the step with its located events.
//!
//! Each walker keeps its own Adams–Bashforth 4 history, and the modes theirs: a walker's event
//! restarts that walker only. In a step where some walkers take AB4 and others cannot (an
//! event in the step, or fewer than four rates since their last one), the others step alone by
//! RK4 with their events located, standing on the modal motion that AB4 predicts over the step
//! (on ground without modes walkers are independent anyway). When no walker can take AB4 on a
//! structure, the whole state takes one coupled RK4 step instead (docs/models.md "Time
//! integration").

use super::GaitEvent;
use super::biped::{Biped, Legs};
use super::events::{apply_event, locate};
use super::ground::Ground;
use super::run::Run;
use super::state::{PED_DOFS, PedState, State};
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
/// at the three before it, of which `modes_filled` lie on the modes' current smooth stretch and
/// `filled[w]` on walker w's.
pub(super) struct Multistep {
    pub(super) weights: [f64; 4],
    pub(super) now: State,
    pub(super) past: [State; 3],
    pub(super) modes_filled: usize,
    pub(super) filled: Vec<usize>,
}

impl Multistep {
    /// The modal rates are on one smooth stretch (always, without modes).
    pub(super) fn modes_ready(&self) -> bool {
        self.modes_filled == 3
    }

    /// All four rates of walker `wi` are on one smooth stretch: its next step may be AB4.
    pub(super) fn ready(&self, wi: usize) -> bool {
        self.filled[wi] == 3
    }

    /// After a step: the current rates become the newest past ones; the walkers with an
    /// `event` in the step start a new stretch.
    pub(super) fn advance(&mut self, event: &[bool]) {
        let [p0, p1, p2] = &mut self.past;
        std::mem::swap(p2, p1);
        std::mem::swap(p1, p0);
        std::mem::swap(p0, &mut self.now);
        self.modes_filled = (self.modes_filled + 1).min(3);
        for (f, &e) in self.filled.iter_mut().zip(event) {
            *f = if e { 0 } else { (*f + 1).min(3) };
        }
    }

    /// Walker `wi` starts a new stretch at the current sample (it entered, left or stopped).
    pub(super) fn restart_walker(&mut self, wi: usize) {
        self.filled[wi] = 0;
    }

    /// Everything starts a new stretch: a load that appears or vanishes at once on a structure
    /// (a walker enters or stops) jumps the modal rates, and through them every walker's.
    pub(super) fn restart(&mut self) {
        self.modes_filled = 0;
        self.filled.fill(0);
    }
}

/// RK4 stage buffers.
pub(super) struct Stages {
    pub(super) k2: State,
    pub(super) k3: State,
    pub(super) k4: State,
    pub(super) tmp: State,
}

/// Derivative and trial buffers of a step; per walker, whether it takes AB4 in this step and
/// whether it had an event; the modal states a walker stepping alone stands on.
pub(super) struct Scratch {
    pub(super) k1: State,
    pub(super) stages: Stages,
    pub(super) trial: State,
    pub(super) next: State,
    pub(super) on_ab4: Vec<bool>,
    pub(super) event: Vec<bool>,
    pub(super) path: [Vec<f64>; 3],
}

/// The modal state over one step as Adams–Bashforth 4 predicts it: y_n plus the integral of the
/// cubic through the rates at samples n … n − 3 (at the step's end, the AB4 step itself).
/// A walker that steps alone by RK4 inside an AB4 step of the modes stands on it, as on a
/// prescribed surface. Empty without modes.
struct ModalPath<'a> {
    y: &'a [f64],
    f: [&'a [f64]; 4],
    dt: f64,
}

impl ModalPath<'_> {
    /// The modal state `offset` s into the step, into `out`.
    fn at(&self, offset: f64, out: &mut Vec<f64>) {
        let u = offset / self.dt;
        let (u2, u3) = (u * u, u * u * u);
        let u4 = u2 * u2 / 4.0;
        let h = self.dt;
        let c = [
            h * (u4 + 2.0 * u3 + 5.5 * u2 + 6.0 * u) / 6.0,
            -h * (u4 + 5.0 / 3.0 * u3 + 3.0 * u2) / 2.0,
            h * (u4 + 4.0 / 3.0 * u3 + 1.5 * u2) / 2.0,
            -h * (u4 + u3 + u2) / 6.0,
        ];
        let [f0, f1, f2, f3] = self.f;
        out.clear();
        out.extend(
            self.y
                .iter()
                .enumerate()
                .map(|(i, y)| y + (c[3] * f3[i] + c[2] * f2[i] + c[1] * f1[i]) + c[0] * f0[i]),
        );
    }
}

/// A walker stepping alone over one step from (t0, frame0) to t_end on the modal `path`.
struct Alone<'a, Gr: Ground> {
    g: &'a Gr,
    t0: f64,
    frame0: Gr::Frame,
    t_end: f64,
    dt: f64,
    path: ModalPath<'a>,
}

impl<Gr: Ground> Alone<'_, Gr> {
    /// One RK4 sub-step of `w`, length h from (t, frame, state s, rate k1): the frame at
    /// t + h and the state there (the modal states of its stages into `mid`, `end`).
    fn sub(
        &self,
        w: &Biped<Gr::Spot>,
        (t, frame, s, k1): (f64, Gr::Frame, &PedState, &PedState),
        h: f64,
        mid: &mut Vec<f64>,
        end: &mut Vec<f64>,
    ) -> (Gr::Frame, PedState) {
        let g = self.g;
        let (fm, fe) = g.stage_frames(frame, t, h);
        let o = t - self.t0;
        self.path.at(o + 0.5 * h, mid);
        self.path.at(o + h, end);
        let next = w.rk4_uncoupled(w.stage(), g, ((fm, fe), [&mid[..], &end[..]]), s, k1, h);
        (fe, next)
    }

    /// Walker `w` (index `wi`) over the step by RK4 from its state `s` and rate `k1` at t0,
    /// with its events located (as [`Pass::first_event`] does) and applied: `s` becomes its
    /// state at t_end. Whether it had an event, and the sub-steps the location took.
    fn step(
        &self,
        (w, wi): (&mut Biped<Gr::Spot>, usize),
        s: &mut PedState,
        mut k1: PedState,
        events: &mut Vec<GaitEvent>,
        [at_t, mid, end]: &mut [Vec<f64>; 3],
    ) -> (bool, u64) {
        let (g, dt) = (self.g, self.dt);
        let (mut t, mut frame, mut rem) = (self.t0, self.frame0, dt);
        let (mut had_event, mut iterations) = (false, 0);
        self.path.at(0.0, at_t);
        for _ in 0..=MAX_EVENTS_PER_STEP {
            let (f1, next) = self.sub(w, (t, frame, s, &k1), rem, mid, end);
            let g1 = match w.event_value(g, f1, &next, end, None) {
                Some(v) if v >= 0.0 || v.is_nan() => v,
                _ => {
                    *s = next;
                    break;
                }
            };
            let g0 = w.event_value(g, frame, s, at_t, None).unwrap_or(-1.0);
            let (tau, n) = locate(rem, dt, g0, g1, |h| {
                let (f, y) = self.sub(w, (t, frame, s, &k1), h, mid, end);
                w.event_value(g, f, &y, end, None).unwrap_or(-1.0)
            });
            iterations += n;
            if tau > 0.0 {
                (frame, *s) = self.sub(w, (t, frame, s, &k1), tau, mid, end);
            }
            t += tau;
            rem = self.t_end - t;
            self.path.at(t - self.t0, at_t);
            had_event = true;
            if !w.passed {
                w.passed = s[0] >= w.lead.x_m;
            }
            apply_event(g, w, wi, (t, frame, s, at_t), events);
            if rem <= 1e-9 * dt {
                break;
            }
            k1 = w.rate(s, &w.legs(g, frame, at_t, s));
        }
        (had_event, iterations)
    }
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
                    walker.rk4_uncoupled(
                        walker.stage(),
                        g,
                        ((mid, end), [&[], &[]]),
                        y,
                        &self.k1.peds[wi],
                        h,
                    )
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

    /// The Adams–Bashforth 4 candidates of a step from sample n: the modes (when their rates
    /// allow) and each active walker whose rates allow and whose result holds no event, into
    /// `scratch.next` (the others keep their state there) and `scratch.on_ab4`. The number of
    /// walkers on AB4 and of active walkers.
    fn ab4_candidates(&mut self) -> (usize, usize) {
        let sc = &mut self.scratch;
        sc.on_ab4.fill(false);
        let active = self.walkers.iter().filter(|w| w.active).count();
        let Some(ms) = &self.multistep else {
            return (0, active);
        };
        if !ms.modes_ready() {
            return (0, active);
        }
        let (g, y, next) = (&self.ground, &self.y, &mut sc.next);
        let (_, end) = g.stage_frames(self.frame, self.t, self.dt);
        let [p0, p1, p2] = &ms.past;
        next.set_ab4_modes(y, &ms.weights, [&ms.now, p0, p1, p2]);
        let mut on = 0;
        for (wi, w) in self.walkers.iter().enumerate() {
            let s = &y.peds[wi];
            next.peds[wi] = *s;
            if !(w.active && ms.ready(wi)) {
                continue;
            }
            let m = w.model();
            let rates = [&ms.now, p0, p1, p2].map(|f| &f.peds[wi]);
            let ab4 = w.with_control(m, s, m.ab4(s, &ms.weights, rates), w.f_ctrl, self.dt);
            if w.event_value(g, end, &ab4, &next.modes, None)
                .is_some_and(|v| v >= 0.0)
            {
                continue;
            }
            next.peds[wi] = ab4;
            sc.on_ab4[wi] = true;
            on += 1;
        }
        (on, active)
    }

    /// Advance one dt from sample n, handling events; k1 = f(t_n, y_n) in the scratch buffer.
    /// Walkers whose rates allow take AB4; on a structure the modes take AB4 once a walker
    /// does, and the one coupled RK4 step of the whole state otherwise.
    pub(super) fn step(&mut self) {
        let t_end = (self.n + 1) as f64 * self.dt;
        let (on_ab4, active) = self.ab4_candidates();
        let coupled = match &self.multistep {
            None => true,
            Some(ms) => {
                self.ground.n_modes() > 0 && (!ms.modes_ready() || (active > 0 && on_ab4 == 0))
            }
        };
        if coupled {
            self.coupled_step(t_end);
        } else {
            self.partitioned_step(t_end, on_ab4, active);
        }
    }

    /// The step with the whole state by RK4 (coupled through the modes), events located over
    /// all walkers; each event splits the step for everyone.
    fn coupled_step(&mut self, t_end: f64) {
        let mut t = self.t;
        let mut frame = self.frame;
        let mut rem = self.dt;
        let mut carried = None;
        self.scratch.event.fill(false);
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
            sc.event[wi] = true;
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
            ms.advance(&self.scratch.event);
        }
        self.finish_step(t_end, carried);
    }

    /// The step with the AB4 candidates of [`Self::ab4_candidates`] (`on_ab4` of `active`
    /// walkers) taken, the modes by AB4, and every other active walker stepped alone by RK4 on
    /// the modal motion AB4 predicts, its events located.
    fn partitioned_step(&mut self, t_end: f64, on_ab4: usize, active: usize) {
        let Some(ms) = &mut self.multistep else {
            unreachable!("a partitioned step is an AB4 step");
        };
        let (_, end) = self.ground.stage_frames(self.frame, self.t, self.dt);
        let sc = &mut self.scratch;
        sc.event.fill(false);
        if on_ab4 < active {
            let [p0, p1, p2] = &ms.past;
            let alone = Alone {
                g: &self.ground,
                t0: self.t,
                frame0: self.frame,
                t_end,
                dt: self.dt,
                path: ModalPath {
                    y: &self.y.modes,
                    f: [&ms.now.modes, &p0.modes, &p1.modes, &p2.modes],
                    dt: self.dt,
                },
            };
            for (wi, w) in self.walkers.iter_mut().enumerate() {
                if !w.active || sc.on_ab4[wi] {
                    continue;
                }
                let (s, k1) = (&mut sc.next.peds[wi], sc.k1.peds[wi]);
                let (had, n) = alone.step((w, wi), s, k1, &mut self.events, &mut sc.path);
                sc.event[wi] = had;
                self.counters.root_iterations += n;
            }
        }
        std::mem::swap(&mut self.y, &mut sc.next);
        ms.advance(&sc.event);
        self.counters.walker_ab4_steps += on_ab4 as u64;
        if on_ab4 == active {
            self.counters.ab4_steps += 1;
        }
        let carried = (!sc.event.contains(&true)).then_some(end);
        self.finish_step(t_end, carried);
    }

    /// Move to sample n + 1 at `t_end`, with the ground's frame `carried` over the step unless
    /// it is due to be recomputed (or was not carried: an event split the step).
    pub(super) fn finish_step(&mut self, t_end: f64, carried: Option<Gr::Frame>) {
        self.counters.walker_steps += self.walkers.iter().filter(|w| w.active).count() as u64;
        self.n += 1;
        self.t = t_end;
        self.frame = match carried {
            Some(f) if !self.n.is_multiple_of(REANCHOR_STEPS) => f,
            _ => self.ground.frame(t_end),
        };
        self.update_passed();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::bipedal::state::{ab4_combine, ab4_weights};

    /// The predicted modal path starts at y_n, ends at the AB4 step, and integrates a cubic
    /// rate exactly in between (the rates at n … n − 3 of ṁ = t³ − 2t, from y(0) = 0).
    #[test]
    fn modal_path_is_the_ab4_interpolant() {
        let dt = 1e-2;
        let rate = |t: f64| t * t * t - 2.0 * t;
        let exact = |t: f64| t.powi(4) / 4.0 - t * t;
        let f: Vec<[f64; 1]> = (0..4).map(|j| [rate(-(j as f64) * dt)]).collect();
        let path = ModalPath {
            y: &[0.0],
            f: [&f[0], &f[1], &f[2], &f[3]],
            dt,
        };
        let mut out = Vec::new();
        path.at(0.0, &mut out);
        assert_eq!(out, [0.0]);
        path.at(dt, &mut out);
        let ab4 = ab4_combine(0.0, &ab4_weights(dt), [f[0][0], f[1][0], f[2][0], f[3][0]]);
        assert!((out[0] - ab4).abs() <= 1e-18, "{} vs {ab4}", out[0]);
        for s in [0.25, 0.5, 0.8] {
            path.at(s * dt, &mut out);
            assert!(
                (out[0] - exact(s * dt)).abs() <= 1e-17,
                "at {s}: {}",
                out[0]
            );
        }
    }

    /// An event restarts the walker that had it, not the others; a restart of everything
    /// (a walker entering a structure) restarts the modes too.
    #[test]
    fn an_event_restarts_its_walker_only() {
        let mut ms = Multistep {
            weights: ab4_weights(1e-3),
            now: State::zeros(1, 3),
            past: [State::zeros(1, 3), State::zeros(1, 3), State::zeros(1, 3)],
            modes_filled: 0,
            filled: vec![0; 3],
        };
        for _ in 0..3 {
            ms.advance(&[false; 3]);
        }
        assert!(ms.modes_ready() && (0..3).all(|w| ms.ready(w)));
        ms.advance(&[false, true, false]);
        assert!(ms.modes_ready() && ms.ready(0) && !ms.ready(1) && ms.ready(2));
        for _ in 0..3 {
            ms.advance(&[false; 3]);
        }
        assert!(ms.ready(1));
        ms.restart();
        assert!(!ms.modes_ready() && (0..3).all(|w| !ms.ready(w)));
    }
}
