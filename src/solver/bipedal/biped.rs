//! One bipedal pedestrian as the integrator sees it: its feet, its leg forces (Eqs. 19–28,
//! 36–41), its rates (Eqs. 22, 32, 39, 42), the BM2 control (Eqs. 29–31), its gait samples and
//! its fall, backwards and stall checks.

use super::ground::Ground;
use super::state::{Integrated, PedState};
use super::{BipedalPedestrian, Foot, GaitSettings, StartState};
use crate::pedestrian::G;
use crate::pedestrian::bipedal::{
    BipedalParams, DampingTransition, Dof, FootPlacement, LegForce, LegSpring, LegVector, energy_j,
};
use crate::solver::response::{GaitStatus, StepRecord};
use crate::structure::Direction;

/// A walker without a touch-down for this long is stuck, s.
const STALL_S: f64 = 3.0;
/// The CoM below this fraction of L_p above the surface has fallen.
const FALL_FRACTION: f64 = 0.5;

/// A foot in contact: where it is, which one, and the ground's data there.
pub(super) struct Contact<S> {
    pub(super) x_m: f64,
    pub(super) foot: Foot,
    pub(super) spot: S,
}

/// The trailing foot in double support and its damping transition (Eq. 20).
pub(super) struct Trail<S> {
    pub(super) contact: Contact<S>,
    pub(super) transition: DampingTransition,
}

/// Leg forces of a walker at one state, and the surface height under each foot.
#[derive(Clone, Copy, Default)]
pub(super) struct Legs {
    pub(super) lead: LegForce,
    pub(super) trail: Option<LegForce>,
    pub(super) y_lead: f64,
    pub(super) y_trail: f64,
}

impl Legs {
    /// Total vertical GRF, N.
    #[inline(always)]
    pub(super) fn total_fz(&self) -> f64 {
        self.lead.fz_n + self.trail.map_or(0.0, |f| f.fz_n)
    }

    /// Fold the legs into a step's largest leg GRF and smallest axial force (as `f64::max`
    /// and `min` for the never-NaN running values: a NaN force is passed over).
    #[inline(always)]
    pub(super) fn extremes(&self, max_grf_n: &mut f64, min_axial_n: &mut f64) {
        let mut fold = |f: &LegForce| {
            if f.fz_n > *max_grf_n {
                *max_grf_n = f.fz_n;
            }
            if f.axial_n < *min_axial_n {
                *min_axial_n = f.axial_n;
            }
        };
        fold(&self.lead);
        if let Some(f) = &self.trail {
            fold(f);
        }
    }

    /// Lengths of the legs, L_p for a foot in the air.
    #[inline(always)]
    pub(super) fn lengths(&self, rest_length_m: f64) -> [f64; 2] {
        [
            self.lead.length_m,
            self.trail.map_or(rest_length_m, |f| f.length_m),
        ]
    }
}

/// The inputs of a walker's stages besides the state (see [`Biped::rk4_uncoupled`]).
#[derive(Clone, Copy)]
pub(super) struct Stage<'a, S> {
    pub(super) m: Integrated,
    pub(super) f_ctrl: f64,
    /// The trailing foot in double support.
    pub(super) trail: Option<&'a Trail<S>>,
}

/// The ground at the stages t + h/2 and t + h of an RK4 step: its frames and its modal states
/// there (empty without modes).
pub(super) type AtStages<'a, F> = ((F, F), [&'a [f64]; 2]);

/// One pedestrian: parameters, feet and records.
pub(super) struct Biped<S> {
    pub(super) p: BipedalParams,
    pub(super) c_leg: f64,
    /// 1 / m_h, 1/kg (a division on the stages' critical path otherwise).
    pub(super) inv_mass: f64,
    /// The work W is integrated (only the recorded series read it).
    pub(super) work: bool,
    pub(super) rule_cos: f64,
    pub(super) rule_sin: f64,
    pub(super) entry_step: usize,
    pub(super) entry_time_s: f64,
    pub(super) x0_m: f64,
    pub(super) direction: Direction,
    pub(super) start: StartState,
    pub(super) active: bool,
    pub(super) done: bool,
    pub(super) exited_at: Option<f64>,
    pub(super) lead: Contact<S>,
    pub(super) trail: Option<Trail<S>>,
    pub(super) passed: bool,
    pub(super) e0: f64,
    pub(super) f_ctrl: f64,
    pub(super) status: GaitStatus,
    pub(super) last_td_s: f64,
    pub(super) steps: Vec<StepRecord>,
    /// Total vertical GRF from sample `entry_step + grf_skip` on (earlier samples are transient).
    pub(super) grf: Vec<f64>,
    pub(super) grf_skip: usize,
    pub(super) grf_t0_s: f64,
}

impl<S> Biped<S> {
    pub(super) fn new(
        ped: &BipedalPedestrian,
        start: StartState,
        settings: &GaitSettings,
        work: bool,
        spot: S,
    ) -> Self {
        let p = ped.params;
        let dt = settings.dt_s;
        let (rule_sin, rule_cos) = p.attack_angle_deg.to_radians().sin_cos();
        let entry_step = (ped.entry_time_s / dt - 1e-9).ceil().max(0.0) as usize;
        // One sample of slack before the first possible steady touch-down.
        let grf_skip = ((settings.transient_s / dt).floor() - 1.0).max(0.0) as usize;
        Self {
            p,
            c_leg: p.leg_damping_n_s_per_m(),
            inv_mass: 1.0 / p.mass_kg,
            work,
            rule_cos,
            rule_sin,
            entry_step,
            entry_time_s: entry_step as f64 * dt,
            x0_m: ped.x0_m,
            direction: ped.direction,
            start,
            active: false,
            done: false,
            exited_at: None,
            lead: Contact {
                x_m: 0.0,
                foot: Foot::Right,
                spot,
            },
            trail: None,
            passed: false,
            e0: 0.0,
            f_ctrl: 0.0,
            status: GaitStatus::Walking,
            last_td_s: 0.0,
            steps: Vec::new(),
            grf: Vec::new(),
            grf_skip,
            grf_t0_s: (entry_step + grf_skip) as f64 * dt,
        }
    }

    #[inline]
    pub(super) fn spring(&self, damping: f64) -> LegSpring {
        LegSpring {
            rest_length_m: self.p.rest_length_m,
            stiffness_n_per_m: self.p.leg_stiffness_n_per_m,
            damping_n_s_per_m: damping,
        }
    }

    /// Leg forces at state `s` (Eqs. 19–28 and 36–41).
    #[inline(always)]
    pub(super) fn legs<Gr: Ground<Spot = S>>(
        &self,
        g: &Gr,
        frame: Gr::Frame,
        modes: &[f64],
        s: &PedState,
    ) -> Legs {
        self.legs_on(self.trail.as_ref(), g, frame, modes, s)
    }

    /// [`Self::legs`] with the trailing foot `trail` (the walker's own, passed on so that a
    /// caller that knows whether there is one gets code without the test).
    #[inline(always)]
    pub(super) fn legs_on<Gr: Ground<Spot = S>>(
        &self,
        trail: Option<&Trail<S>>,
        g: &Gr,
        frame: Gr::Frame,
        modes: &[f64],
        s: &PedState,
    ) -> Legs {
        let com = [s[0], s[1]];
        let vel = [s[2], s[3]];
        let force = |leg: LegVector, foot_vz, damping| {
            let spring = self.spring(damping);
            if Gr::STILL {
                leg.force_still(vel, spring)
            } else {
                leg.force(vel, foot_vz, spring)
            }
        };
        let (yl, vl) = g.motion(frame, &self.lead.spot, modes);
        let mut alpha = 1.0;
        let mut trail_force = None;
        let mut y_trail = 0.0;
        if let Some(t) = trail {
            let (yt, vt) = g.motion(frame, &t.contact.spot, modes);
            let leg = LegVector::new(com, [t.contact.x_m, yt]);
            alpha = t.transition.alpha(leg.length_m);
            trail_force = Some(force(leg, vt, (1.0 - alpha) * self.c_leg));
            y_trail = yt;
        }
        let lead = force(
            LegVector::new(com, [self.lead.x_m, yl]),
            vl,
            alpha * self.c_leg,
        );
        Legs {
            lead,
            trail: trail_force,
            y_lead: yl,
            y_trail,
        }
    }

    /// d(x, z, ẋ, ż, W)/dt from the leg forces with the walker's model and control force.
    #[inline(always)]
    pub(super) fn rate(&self, s: &PedState, legs: &Legs) -> PedState {
        self.rate_as(self.model(), s, legs, self.f_ctrl)
    }

    /// BM2 or BM1, and whether the work W is integrated (see [`Integrated`]).
    #[inline(always)]
    pub(super) fn model(&self) -> Integrated {
        Integrated {
            two: self.p.dof == Dof::Two,
            work: self.work,
        }
    }

    /// d(x, z, ẋ, ż, W)/dt from the leg forces for model `m`: BM1 holds ẋ and accumulates the
    /// constraint's work, BM2 adds the control force `f_ctrl` (Eqs. 22, 32, 39, 42).
    #[inline(always)]
    pub(super) fn rate_as(
        &self,
        m: Integrated,
        s: &PedState,
        legs: &Legs,
        f_ctrl: f64,
    ) -> PedState {
        let (mut fx, mut fz) = (legs.lead.fx_n, legs.lead.fz_n);
        if let Some(f) = &legs.trail {
            fx += f.fx_n;
            fz += f.fz_n;
        }
        let xd = s[2];
        let zdd = fz * self.inv_mass - G;
        let (xdd, wd) = if m.two {
            ((fx + f_ctrl) * self.inv_mass, f_ctrl * xd)
        } else {
            (0.0, -fx * xd)
        };
        [xd, s[3], xdd, zdd, if m.work { wd } else { 0.0 }]
    }

    /// `next`, an AB4 step of length h from `s` with control-free rates, with the held BM2
    /// control force `f_ctrl` added: Δẋ = a h exactly, and its work f_ctrl·Δx. x takes nothing
    /// more: its rate is ẋ, whose history already carries the control's increments, so the
    /// step's Δx holds the a h²/2 (adding it again would make BM2 first order).
    #[inline(always)]
    pub(super) fn with_control(
        &self,
        m: Integrated,
        s: &PedState,
        mut next: PedState,
        f_ctrl: f64,
        h: f64,
    ) -> PedState {
        if m.two && f_ctrl != 0.0 {
            next[2] += f_ctrl * self.inv_mass * h;
            if m.work {
                next[4] += f_ctrl * (next[0] - s[0]);
            }
        }
        next
    }

    /// Load the modes with the reactions of the feet (Eq. 43).
    #[inline(always)]
    pub(super) fn load<Gr: Ground<Spot = S>>(&self, g: &Gr, legs: &Legs, d_modes: &mut [f64]) {
        g.load(&self.lead.spot, legs.lead.fz_n, d_modes);
        if let (Some(f), Some(t)) = (&legs.trail, &self.trail) {
            g.load(&t.contact.spot, f.fz_n, d_modes);
        }
    }

    /// What the stages take besides the state: the walker's own model, control force and
    /// trailing foot.
    #[inline(always)]
    pub(super) fn stage(&self) -> Stage<'_, S> {
        Stage {
            m: self.model(),
            f_ctrl: self.f_ctrl,
            trail: self.trail.as_ref(),
        }
    }

    /// One RK4 step of length h from `s` with k1 given, with the stage inputs `st`, on a ground
    /// whose modal state at t + h/2 and t + h is given (`modes`; empty without modes): the
    /// walker is then independent of the others and its stages stay in registers. `frames`
    /// are the ground's frames at t + h/2 and t + h.
    #[inline(always)]
    pub(super) fn rk4_uncoupled<Gr: Ground<Spot = S>>(
        &self,
        st: Stage<'_, S>,
        g: &Gr,
        (frames, modes): AtStages<'_, Gr::Frame>,
        s: &PedState,
        k1: &PedState,
        h: f64,
    ) -> PedState {
        let Stage { m, f_ctrl, trail } = st;
        let f = |frame, modes, y: PedState| {
            let legs = self.legs_on(trail, g, frame, modes, &y);
            self.rate_as(m, &y, &legs, f_ctrl)
        };
        let half = 0.5 * h;
        let k2 = f(frames.0, modes[0], m.axpy(s, half, k1));
        let k3 = f(frames.0, modes[0], m.axpy(s, half, &k2));
        let k4 = f(frames.1, modes[1], m.axpy(s, h, &k3));
        m.combine(s, h / 6.0, [k1, &k2, &k3, &k4])
    }

    pub(super) fn leg_lengths<Gr: Ground<Spot = S>>(
        &self,
        g: &Gr,
        frame: Gr::Frame,
        s: &PedState,
        modes: &[f64],
    ) -> [f64; 2] {
        let len = |c: &Contact<S>| {
            let (h, _) = g.motion(frame, &c.spot, modes);
            norm(s[0] - c.x_m, s[1] - h)
        };
        [
            len(&self.lead),
            self.trail
                .as_ref()
                .map_or(self.p.rest_length_m, |t| len(&t.contact)),
        ]
    }

    pub(super) fn energy<Gr: Ground<Spot = S>>(
        &self,
        g: &Gr,
        frame: Gr::Frame,
        s: &PedState,
        modes: &[f64],
    ) -> f64 {
        energy_j(
            &self.p,
            s[1],
            [s[2], s[3]],
            &self.leg_lengths(g, frame, s, modes),
        )
    }

    /// BM2 control force F = (E0 − E)/(ẋ dt) when E < E0, held over the step (Eqs. 29–31,
    /// 42), with E of Eq. 30 at state `s` for legs of `lengths` (L_p for a foot in the air).
    #[inline]
    pub(super) fn control_force(&self, s: &PedState, lengths: &[f64; 2], dt: f64) -> f64 {
        let e = energy_j(&self.p, s[1], [s[2], s[3]], lengths);
        let xd = s[2];
        if e < self.e0 && xd > 0.0 {
            (self.e0 - e) / (xd * dt)
        } else {
            0.0
        }
    }

    /// Sample n's share of the gait figures: the total vertical GRF once past the transient,
    /// and the current step's largest leg GRF and smallest axial force.
    #[inline(always)]
    pub(super) fn sample(&mut self, n: usize, legs: &Legs) {
        if n >= self.entry_step + self.grf_skip {
            self.grf.push(legs.total_fz());
        }
        if let Some(step) = self.steps.last_mut() {
            legs.extremes(&mut step.max_leg_grf_n, &mut step.min_axial_n);
        }
    }

    /// Fallen, walking backwards, stalled or still walking at state `s` and time t.
    #[inline(always)]
    pub(super) fn status_at<Gr: Ground<Spot = S>>(
        &self,
        g: &Gr,
        frame: Gr::Frame,
        s: &PedState,
        modes: &[f64],
        t: f64,
    ) -> GaitStatus {
        let (h, _) = g.motion(frame, &self.lead.spot, modes);
        if s[1] - h < FALL_FRACTION * self.p.rest_length_m {
            GaitStatus::Fell { t_s: t }
        } else if s[2] < 0.0 {
            GaitStatus::Backwards { t_s: t }
        } else if t - self.last_td_s > STALL_S {
            GaitStatus::Stalled {
                t_s: self.last_td_s,
            }
        } else {
            GaitStatus::Walking
        }
    }

    /// Fall, backwards and stall checks at time t after a step, and the exit from a walkway
    /// of `length`; true when the walker is done from now on.
    #[inline(always)]
    pub(super) fn check<Gr: Ground<Spot = S>>(
        &mut self,
        g: &Gr,
        frame: Gr::Frame,
        s: &PedState,
        modes: &[f64],
        t: f64,
        length: Option<f64>,
    ) -> bool {
        let mut changed = false;
        let status = self.status_at(g, frame, s, modes, t);
        if !status.is_walking() {
            self.status = status;
            self.active = false;
            self.done = true;
            changed = true;
        }
        if let Some(l) = length
            && self.exited_at.is_none()
            && s[0] >= l
        {
            self.exited_at = Some(t);
            self.done = true;
            changed = true;
        }
        changed
    }

    pub(super) fn foot_ahead(&self, s: &PedState) -> f64 {
        match self.p.foot_placement {
            FootPlacement::FixedStepLength => self.lead.x_m + self.p.step_length_m,
            FootPlacement::FixedAttackAngle => s[0] + self.p.rest_length_m * self.rule_cos,
        }
    }
}

/// √(a² + b²) without libm's overflow-safe (and slower) hypot; lengths here are O(1 m).
#[inline]
pub(super) fn norm(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}
