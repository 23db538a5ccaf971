//! Gait events: the event function of each pedestrian, their location inside a step (regula
//! falsi on RK4 sub-steps), and the touch-down and toe-off they trigger.

use super::biped::{Biped, Contact, Legs, Trail, norm};
use super::ground::Ground;
use super::run::Run;
use super::state::{PedState, State};
use super::step::{Pass, Stages};
use super::{EventKind, Foot, GaitEvent};
use crate::pedestrian::bipedal::{DampingTransition, FootPlacement};
use crate::solver::response::StepRecord;

impl<S> Biped<S> {
    /// Event function, an event when it reaches ≥ 0: toe-off L_t − L_p in double support;
    /// after the CoM passed the leading foot, the touch-down condition of the foot rule.
    /// `legs`, when given, are the leg forces at `s`: the toe-off test then takes their
    /// trailing-leg length (the same value, without a second square root).
    #[inline(always)]
    pub(super) fn event_value<Gr: Ground<Spot = S>>(
        &self,
        g: &Gr,
        frame: Gr::Frame,
        s: &PedState,
        modes: &[f64],
        legs: Option<&Legs>,
    ) -> Option<f64> {
        let lp = self.p.rest_length_m;
        let trail_length = match legs {
            Some(l) => l.trail.map(|f| f.length_m),
            None => self.trail.as_ref().map(|t| {
                let (h, _) = g.motion(frame, &t.contact.spot, modes);
                norm(s[0] - t.contact.x_m, s[1] - h)
            }),
        };
        if let Some(length) = trail_length {
            return Some(length - lp);
        }
        if !self.passed {
            return None;
        }
        Some(match self.p.foot_placement {
            FootPlacement::FixedStepLength => {
                let xn = self.lead.x_m + self.p.step_length_m;
                lp - norm(
                    xn - s[0],
                    s[1] - g.height_at(frame, xn, self.direction, modes),
                )
            }
            FootPlacement::FixedAttackAngle => {
                let xn = s[0] + lp * self.rule_cos;
                lp * self.rule_sin - (s[1] - g.height_at(frame, xn, self.direction, modes))
            }
        })
    }
}

impl<Gr: Ground> Pass<'_, Gr> {
    /// Earliest event within (t, t + h] given the full-step result `next` (frame `end`): its
    /// offset from t (regula falsi, Illinois variant, on RK4 sub-steps) and the walker, with the
    /// number of RK4 sub-steps the location took.
    pub(super) fn first_event(
        &self,
        h: f64,
        dt: f64,
        end: Gr::Frame,
        next: &State,
        s: &mut Stages,
        trial: &mut State,
    ) -> (Option<(f64, usize)>, u64) {
        let (g, y) = (self.g, self.y);
        let mut first: Option<(f64, usize)> = None;
        let mut iterations = 0;
        for (wi, w) in self.walkers.iter().enumerate().filter(|(_, w)| w.active) {
            let Some(g1) = w.event_value(g, end, &next.peds[wi], &next.modes, None) else {
                continue;
            };
            if g1 < 0.0 {
                continue;
            }
            let g0 = w
                .event_value(g, self.frame, &y.peds[wi], &y.modes, None)
                .unwrap_or(-1.0);
            let (tau, n) = locate(h, dt, g0, g1, |mid| {
                let frame = self.rk4(mid, s, trial);
                w.event_value(g, frame, &trial.peds[wi], &trial.modes, None)
                    .unwrap_or(-1.0)
            });
            iterations += n;
            if first.is_none_or(|(best, _)| tau < best) {
                first = Some((tau, wi));
            }
        }
        (first, iterations)
    }
}

/// Where in [0, h] an event function, g0 at the start and g1 ≥ 0 at h, reaches 0 (regula
/// falsi, Illinois variant, to 1e-12 dt; 0 when g0 ≥ 0): `at(τ)` is its value after a
/// sub-step of length τ. With the number of sub-steps taken.
pub(super) fn locate(
    h: f64,
    dt: f64,
    g0: f64,
    g1: f64,
    mut at: impl FnMut(f64) -> f64,
) -> (f64, u64) {
    if g0 >= 0.0 {
        return (0.0, 0);
    }
    let (mut lo, mut hi, mut glo, mut ghi) = (0.0, h, g0, g1);
    let mut side = 0i8;
    let mut iterations = 0;
    for _ in 0..40 {
        if hi - lo <= 1e-12 * dt {
            break;
        }
        let mid = (lo * ghi - hi * glo) / (ghi - glo);
        let mid = if mid > lo && mid < hi {
            mid
        } else {
            0.5 * (lo + hi)
        };
        iterations += 1;
        let gm = at(mid);
        if gm >= 0.0 {
            hi = mid;
            ghi = gm;
            if side == 1 {
                glo *= 0.5;
            }
            side = 1;
        } else {
            lo = mid;
            glo = gm;
            if side == -1 {
                ghi *= 0.5;
            }
            side = -1;
        }
        if ghi.abs() < 1e-13 {
            break;
        }
    }
    (hi, iterations)
}

impl<Gr: Ground> Run<'_, Gr> {
    pub(super) fn update_passed(&mut self) {
        for (w, s) in self.walkers.iter_mut().zip(&self.y.peds) {
            if w.active && !w.passed {
                w.passed = s[0] >= w.lead.x_m;
            }
        }
    }

    /// The event of walker `wi` at time t (frame `frame`), at the run's current state.
    pub(super) fn apply_event(&mut self, wi: usize, t: f64, frame: Gr::Frame) {
        let at = (t, frame, &self.y.peds[wi], &self.y.modes[..]);
        apply_event(
            &self.ground,
            &mut self.walkers[wi],
            wi,
            at,
            &mut self.events,
        );
    }
}

/// The event of walker `w` (index `wi`) at (t, frame, its state, the modal state): toe-off in
/// double support, else touch-down of the foot ahead (and toe-off with it when the trailing
/// leg is already at its rest length).
pub(super) fn apply_event<Gr: Ground>(
    g: &Gr,
    w: &mut Biped<Gr::Spot>,
    wi: usize,
    (t, frame, s, modes): (f64, Gr::Frame, &PedState, &[f64]),
    events: &mut Vec<GaitEvent>,
) {
    if w.trail.is_some() {
        toe_off(w, wi, t, events);
        return;
    }
    let s = *s;
    let x_new = w.foot_ahead(&s);
    let spot = g.spot(x_new, w.direction);
    let (y_new, _) = g.motion(frame, &spot, modes);
    let (yl, _) = g.motion(frame, &w.lead.spot, modes);
    let (x, z) = (s[0], s[1]);
    let lt0 = norm(x - w.lead.x_m, z - yl);
    let foot = match w.lead.foot {
        Foot::Right => Foot::Left,
        Foot::Left => Foot::Right,
    };
    let phase = g.phase_deg(t, frame, &spot, modes);
    let old_lead = std::mem::replace(
        &mut w.lead,
        Contact {
            x_m: x_new,
            foot,
            spot,
        },
    );
    w.steps.push(StepRecord {
        td_time_s: t,
        td_com_x_m: x,
        foot_x_m: x_new,
        foot_y_m: y_new,
        attack_angle_deg: (z - y_new).atan2(x_new - x).to_degrees(),
        td_vertical_velocity_mps: s[3],
        td_forward_velocity_mps: s[2],
        step_length_m: x_new - old_lead.x_m,
        surface_phase_deg: phase,
        to_time_s: None,
        max_leg_grf_n: 0.0,
        min_axial_n: f64::INFINITY,
    });
    w.trail = Some(Trail {
        contact: old_lead,
        transition: DampingTransition::new(lt0, w.p.rest_length_m),
    });
    w.passed = false;
    w.last_td_s = t;
    events.push(GaitEvent {
        pedestrian: wi,
        kind: EventKind::TouchDown,
        t_s: t,
        foot,
        foot_x_m: x_new,
    });
    if lt0 >= w.p.rest_length_m {
        toe_off(w, wi, t, events);
    }
}

pub(super) fn toe_off<S>(w: &mut Biped<S>, wi: usize, t: f64, events: &mut Vec<GaitEvent>) {
    if let Some(trail) = w.trail.take() {
        if let Some(step) = w.steps.last_mut() {
            step.to_time_s = Some(t);
        }
        events.push(GaitEvent {
            pedestrian: wi,
            kind: EventKind::ToeOff,
            t_s: t,
            foot: trail.contact.foot,
            foot_x_m: trail.contact.x_m,
        });
    }
}
