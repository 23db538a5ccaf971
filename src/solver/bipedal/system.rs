//! The coupled pedestrian–surface system, its RK4 or Adams–Bashforth 4 step with located
//! events, and the run loop, monomorphised per [`Ground`] kind.

use super::ground::{Ground, Modal, Platform, Rigid};
use super::{
    BipedalPedestrian, EventKind, Foot, GaitEvent, GaitIntegrator, GaitResponse, GaitSettings,
    PedestrianOutcome, StartState,
};
use crate::metrics::Series;
use crate::metrics::gait::{GaitStatus, GaitTrace, StepRecord, gait_metrics};
use crate::pedestrian::G;
use crate::pedestrian::bipedal::{
    BipedalParams, DampingTransition, Dof, Energy, FootPlacement, LegForce, LegSpring, LegVector,
    energy_j,
};
use crate::structure::{Structure, Surface};

/// State entries per pedestrian: x, z, ẋ, ż, W.
const PED_DOFS: usize = 5;
/// A walker without a touch-down for this long is stuck, s.
const STALL_S: f64 = 3.0;
/// The CoM below this fraction of L_p above the surface has fallen.
const FALL_FRACTION: f64 = 0.5;
/// Events handled within one time step at most (guards against event chattering).
const MAX_EVENTS_PER_STEP: usize = 8;
/// Event-free steps after which a frame carried by rotation is recomputed exactly.
const REANCHOR_STEPS: usize = 1024;

/// One pedestrian's state: x, z, ẋ, ż (m, m/s) and W (J).
type PedState = [f64; PED_DOFS];

/// The full state: modal coordinates then velocities, and one block per pedestrian.
#[derive(Clone)]
struct State {
    modes: Vec<f64>,
    peds: Vec<PedState>,
}

impl State {
    fn zeros(n_modes: usize, n_peds: usize) -> Self {
        Self {
            modes: vec![0.0; 2 * n_modes],
            peds: vec![[0.0; PED_DOFS]; n_peds],
        }
    }

    /// self = y + h k.
    fn set_axpy(&mut self, y: &State, h: f64, k: &State) {
        for ((o, yi), ki) in self.modes.iter_mut().zip(&y.modes).zip(&k.modes) {
            *o = yi + h * ki;
        }
        for ((o, yi), ki) in self.peds.iter_mut().zip(&y.peds).zip(&k.peds) {
            *o = axpy(yi, h, ki);
        }
    }

    /// The modal coordinates of y + Σ b_j f_j, the Adams–Bashforth 4 step with weights `b`
    /// (see [`ab4_weights`]) and the rates `f` at samples n, n − 1, n − 2, n − 3 (the
    /// pedestrians take their model's [`Model::ab4`]).
    fn set_ab4_modes(&mut self, y: &State, b: &[f64; 4], f: [&State; 4]) {
        let [f0, f1, f2, f3] = f;
        for (i, o) in self.modes.iter_mut().enumerate() {
            *o = ab4_combine(
                y.modes[i],
                b,
                [f0.modes[i], f1.modes[i], f2.modes[i], f3.modes[i]],
            );
        }
    }

    /// self = y + h/6 (k1 + 2 (k2 + k3) + k4).
    fn set_rk4(&mut self, y: &State, sixth: f64, k: [&State; 4]) {
        let [k1, k2, k3, k4] = k;
        for (i, o) in self.modes.iter_mut().enumerate() {
            *o = rk4_combine(
                y.modes[i],
                sixth,
                [k1.modes[i], k2.modes[i], k3.modes[i], k4.modes[i]],
            );
        }
        for (p, o) in self.peds.iter_mut().enumerate() {
            *o = std::array::from_fn(|j| {
                rk4_combine(
                    y.peds[p][j],
                    sixth,
                    [k1.peds[p][j], k2.peds[p][j], k3.peds[p][j], k4.peds[p][j]],
                )
            });
        }
    }
}

/// A foot in contact: where it is, which one, and the ground's data there.
struct Contact<S> {
    x_m: f64,
    foot: Foot,
    spot: S,
}

/// The trailing foot in double support and its damping transition (Eq. 20).
struct Trail<S> {
    contact: Contact<S>,
    transition: DampingTransition,
}

/// Leg forces of a walker at one state, and the surface height under each foot.
#[derive(Clone, Copy, Default)]
struct Legs {
    lead: LegForce,
    trail: Option<LegForce>,
    y_lead: f64,
    y_trail: f64,
}

impl Legs {
    /// Total vertical GRF, N.
    #[inline(always)]
    fn total_fz(&self) -> f64 {
        self.lead.fz_n + self.trail.map_or(0.0, |f| f.fz_n)
    }

    /// Fold the legs into a step's largest leg GRF and smallest axial force (as `f64::max`
    /// and `min` for the never-NaN running values: a NaN force is passed over).
    #[inline(always)]
    fn extremes(&self, max_grf_n: &mut f64, min_axial_n: &mut f64) {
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
    fn lengths(&self, rest_length_m: f64) -> [f64; 2] {
        [
            self.lead.length_m,
            self.trail.map_or(rest_length_m, |f| f.length_m),
        ]
    }
}

/// The inputs of a walker's stages besides the state (see [`Walker::rk4_uncoupled`]).
#[derive(Clone, Copy)]
struct Stage<'a, S> {
    m: Model,
    f_ctrl: f64,
    /// The trailing foot in double support.
    trail: Option<&'a Trail<S>>,
}

/// What a walker's stages integrate. BM1 holds ẋ exactly (its rate is 0), and the work W of
/// the BM1 constraint or BM2 control is only read by the recorded series, so it is integrated
/// only when they are asked (W stays 0 otherwise). The state entries a model holds are copied,
/// not updated with a zero rate: the same values without the arithmetic.
#[derive(Clone, Copy)]
struct Model {
    /// BM2 (ẋ is a DOF).
    two: bool,
    /// W is integrated.
    work: bool,
}

impl Model {
    /// y + h k.
    #[inline(always)]
    fn axpy(self, y: &PedState, h: f64, k: &PedState) -> PedState {
        self.held(y, axpy(y, h, k))
    }

    /// y + h/6 (k1 + 2 (k2 + k3) + k4).
    #[inline(always)]
    fn combine(self, y: &PedState, sixth: f64, [k1, k2, k3, k4]: [&PedState; 4]) -> PedState {
        self.held(
            y,
            std::array::from_fn(|j| rk4_combine(y[j], sixth, [k1[j], k2[j], k3[j], k4[j]])),
        )
    }

    /// y + Σ b_j f_j (Adams–Bashforth 4, rates at samples n … n − 3).
    #[inline(always)]
    fn ab4(self, y: &PedState, b: &[f64; 4], [f0, f1, f2, f3]: [&PedState; 4]) -> PedState {
        self.held(
            y,
            std::array::from_fn(|j| ab4_combine(y[j], b, [f0[j], f1[j], f2[j], f3[j]])),
        )
    }

    /// `next` with the entries the model holds taken from `y`.
    #[inline(always)]
    fn held(self, y: &PedState, mut next: PedState) -> PedState {
        if !self.two {
            next[2] = y[2];
        }
        if !self.work {
            next[4] = y[4];
        }
        next
    }
}

/// Where the run loop resumes after [`Run::quiet_steps`].
#[derive(Clone, Copy, PartialEq, Eq)]
enum Resume {
    /// At the start of a sample: activation, control, k1 and record still to do.
    Top,
    /// With the current sample prepared: its step (or the end check) still to do.
    Step,
}

/// One pedestrian: parameters, feet and records.
struct Walker<S> {
    p: BipedalParams,
    c_leg: f64,
    /// 1 / m_h, 1/kg (a division on the stages' critical path otherwise).
    inv_mass: f64,
    /// The work W is integrated (only the recorded series read it).
    work: bool,
    rule_cos: f64,
    rule_sin: f64,
    entry_step: usize,
    entry_time_s: f64,
    x0_m: f64,
    start: StartState,
    active: bool,
    done: bool,
    exited_at: Option<f64>,
    lead: Contact<S>,
    trail: Option<Trail<S>>,
    passed: bool,
    e0: f64,
    f_ctrl: f64,
    status: GaitStatus,
    last_td_s: f64,
    steps: Vec<StepRecord>,
    /// Total vertical GRF from sample `entry_step + grf_skip` on (earlier samples are transient).
    grf: Vec<f64>,
    grf_skip: usize,
    grf_t0_s: f64,
}

impl<S> Walker<S> {
    fn new(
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
    fn spring(&self, damping: f64) -> LegSpring {
        LegSpring {
            rest_length_m: self.p.rest_length_m,
            stiffness_n_per_m: self.p.leg_stiffness_n_per_m,
            damping_n_s_per_m: damping,
        }
    }

    /// Leg forces at state `s` (Eqs. 19–28 and 36–41).
    #[inline(always)]
    fn legs<Gr: Ground<Spot = S>>(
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
    fn legs_on<Gr: Ground<Spot = S>>(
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
    fn rate(&self, s: &PedState, legs: &Legs) -> PedState {
        self.rate_as(self.model(), s, legs, self.f_ctrl)
    }

    /// BM2 or BM1, and whether the work W is integrated (see [`Model`]).
    #[inline(always)]
    fn model(&self) -> Model {
        Model {
            two: self.p.dof == Dof::Two,
            work: self.work,
        }
    }

    /// d(x, z, ẋ, ż, W)/dt from the leg forces for model `m`: BM1 holds ẋ and accumulates the
    /// constraint's work, BM2 adds the control force `f_ctrl` (Eqs. 22, 32, 39, 42).
    #[inline(always)]
    fn rate_as(&self, m: Model, s: &PedState, legs: &Legs, f_ctrl: f64) -> PedState {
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
    fn with_control(
        &self,
        m: Model,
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
    fn load<Gr: Ground<Spot = S>>(&self, g: &Gr, legs: &Legs, d_modes: &mut [f64]) {
        g.load(&self.lead.spot, legs.lead.fz_n, d_modes);
        if let (Some(f), Some(t)) = (&legs.trail, &self.trail) {
            g.load(&t.contact.spot, f.fz_n, d_modes);
        }
    }

    /// What the stages take besides the state: the walker's own model, control force and
    /// trailing foot.
    #[inline(always)]
    fn stage(&self) -> Stage<'_, S> {
        Stage {
            m: self.model(),
            f_ctrl: self.f_ctrl,
            trail: self.trail.as_ref(),
        }
    }

    /// One RK4 step of length h from `s` with k1 given, on a ground without modes, with the
    /// stage inputs `st`: the walker is then independent of the others and its stages stay in
    /// registers. `frames` are the ground's frames at t + h/2 and t + h.
    #[inline(always)]
    fn rk4_uncoupled<Gr: Ground<Spot = S>>(
        &self,
        st: Stage<'_, S>,
        g: &Gr,
        frames: (Gr::Frame, Gr::Frame),
        s: &PedState,
        k1: &PedState,
        h: f64,
    ) -> PedState {
        let Stage { m, f_ctrl, trail } = st;
        let f = |frame, y: PedState| {
            let legs = self.legs_on(trail, g, frame, &[], &y);
            self.rate_as(m, &y, &legs, f_ctrl)
        };
        let half = 0.5 * h;
        let k2 = f(frames.0, m.axpy(s, half, k1));
        let k3 = f(frames.0, m.axpy(s, half, &k2));
        let k4 = f(frames.1, m.axpy(s, h, &k3));
        m.combine(s, h / 6.0, [k1, &k2, &k3, &k4])
    }

    fn leg_lengths<Gr: Ground<Spot = S>>(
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

    fn energy<Gr: Ground<Spot = S>>(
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

    /// Event function, an event when it reaches ≥ 0: toe-off L_t − L_p in double support;
    /// after the CoM passed the leading foot, the touch-down condition of the foot rule.
    /// `legs`, when given, are the leg forces at `s`: the toe-off test then takes their
    /// trailing-leg length (the same value, without a second square root).
    #[inline(always)]
    fn event_value<Gr: Ground<Spot = S>>(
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
                lp - norm(xn - s[0], s[1] - g.height_at(frame, xn, modes))
            }
            FootPlacement::FixedAttackAngle => {
                let xn = s[0] + lp * self.rule_cos;
                lp * self.rule_sin - (s[1] - g.height_at(frame, xn, modes))
            }
        })
    }

    /// BM2 control force F = (E0 − E)/(ẋ dt) when E < E0, held over the step (Eqs. 29–31,
    /// 42), with E of Eq. 30 at state `s` for legs of `lengths` (L_p for a foot in the air).
    #[inline]
    fn control_force(&self, s: &PedState, lengths: &[f64; 2], dt: f64) -> f64 {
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
    fn sample(&mut self, n: usize, legs: &Legs) {
        if n >= self.entry_step + self.grf_skip {
            self.grf.push(legs.total_fz());
        }
        if let Some(step) = self.steps.last_mut() {
            legs.extremes(&mut step.max_leg_grf_n, &mut step.min_axial_n);
        }
    }

    /// Fallen, walking backwards, stalled or still walking at state `s` and time t.
    #[inline(always)]
    fn status_at<Gr: Ground<Spot = S>>(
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
    fn check<Gr: Ground<Spot = S>>(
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

    fn foot_ahead(&self, s: &PedState) -> f64 {
        match self.p.foot_placement {
            FootPlacement::FixedStepLength => self.lead.x_m + self.p.step_length_m,
            FootPlacement::FixedAttackAngle => s[0] + self.p.rest_length_m * self.rule_cos,
        }
    }
}

/// dy/dt at `y` with the ground in state `frame`; fills per-walker `legs` when given.
fn derivative<Gr: Ground>(
    g: &Gr,
    walkers: &[Walker<Gr::Spot>],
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

/// y + h k, per pedestrian.
#[inline(always)]
fn axpy(y: &PedState, h: f64, k: &PedState) -> PedState {
    std::array::from_fn(|j| y[j] + h * k[j])
}

/// Adams–Bashforth 4 weights h/24 · (55, −59, 37, −9) for the rates at n, n − 1, n − 2, n − 3.
fn ab4_weights(h: f64) -> [f64; 4] {
    let u = h / 24.0;
    [55.0 * u, -59.0 * u, 37.0 * u, -9.0 * u]
}

/// y + Σ b_j f_j for one entry, the older rates summed first: the newest rate f0 is then one
/// multiply-add from the result.
#[inline(always)]
fn ab4_combine(y: f64, b: &[f64; 4], [f0, f1, f2, f3]: [f64; 4]) -> f64 {
    (y + (b[3] * f3 + b[2] * f2 + b[1] * f1)) + b[0] * f0
}

/// Adams–Bashforth 4 bookkeeping of a run: the control-free rates at the current sample and
/// at the three before it, of which `filled` lie on the current event-free stretch.
struct Multistep {
    weights: [f64; 4],
    now: State,
    past: [State; 3],
    filled: usize,
}

impl Multistep {
    /// All four rates are on one smooth stretch: the next step may be an AB4 step.
    fn ready(&self) -> bool {
        self.filled == 3
    }

    /// After an event-free step: the current rates become the newest past ones.
    fn advance(&mut self) {
        let [p0, p1, p2] = &mut self.past;
        std::mem::swap(p2, p1);
        std::mem::swap(p1, p0);
        std::mem::swap(p0, &mut self.now);
        self.filled = (self.filled + 1).min(3);
    }

    /// After an event, an activation or a stop: the past rates belong to another stretch.
    fn restart(&mut self) {
        self.filled = 0;
    }
}

/// y + h/6 (k1 + 2 (k2 + k3) + k4) for one entry.
#[inline(always)]
fn rk4_combine(y: f64, sixth: f64, [a, b, c, d]: [f64; 4]) -> f64 {
    y + sixth * (a + 2.0 * (b + c) + d)
}

/// RK4 stage buffers.
struct Stages {
    k2: State,
    k3: State,
    k4: State,
    tmp: State,
}

/// Derivative and trial buffers of a step.
struct Scratch {
    k1: State,
    stages: Stages,
    trial: State,
    next: State,
}

/// The fixed start of an integration pass: RK4 sub-steps of any length from (t, y) with
/// k1 = f(t, y).
struct Pass<'a, Gr: Ground> {
    g: &'a Gr,
    walkers: &'a [Walker<Gr::Spot>],
    t: f64,
    frame: Gr::Frame,
    y: &'a State,
    k1: &'a State,
}

impl<Gr: Ground> Pass<'_, Gr> {
    /// One RK4 step of length h into `out`; returns the ground's frame at t + h. Without
    /// modes each walker is stepped on its own; a structure couples them, so its stages run
    /// over the whole state.
    #[inline]
    fn rk4(&self, h: f64, s: &mut Stages, out: &mut State) -> Gr::Frame {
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

    /// Earliest event within (t, t + h] given the full-step result `next` (frame `end`): its
    /// offset from t (regula falsi, Illinois variant, on RK4 sub-steps) and the walker.
    fn first_event(
        &self,
        h: f64,
        dt: f64,
        end: Gr::Frame,
        next: &State,
        s: &mut Stages,
        trial: &mut State,
    ) -> Option<(f64, usize)> {
        let (g, y) = (self.g, self.y);
        let mut first: Option<(f64, usize)> = None;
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
            let tau = if g0 >= 0.0 {
                0.0
            } else {
                let (mut lo, mut hi, mut glo, mut ghi) = (0.0, h, g0, g1);
                let mut side = 0i8;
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
                    let frame = self.rk4(mid, s, trial);
                    let gm = w
                        .event_value(g, frame, &trial.peds[wi], &trial.modes, None)
                        .unwrap_or(-1.0);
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
                hi
            };
            if first.is_none_or(|(best, _)| tau < best) {
                first = Some((tau, wi));
            }
        }
        first
    }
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
    w: &Walker<Gr::Spot>,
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
    w: &Walker<Gr::Spot>,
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
    let m = Model {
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
            w.rk4_uncoupled(st, g, (mid, end), &s, &k1, dt)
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

/// Recorded channels (when asked).
struct Recorder {
    t: Vec<f64>,
    per_walker: Vec<[Vec<f64>; 9]>,
}

const WALKER_CHANNELS: [&str; 9] = [
    "x_m",
    "z_m",
    "grf_right_n",
    "grf_left_n",
    "grf_total_n",
    "y_right_m",
    "y_left_m",
    "energy_j",
    "work_j",
];

/// Simulate `pedestrians` (with resolved `starts`) on `surface`, monomorphised for its kind.
pub(super) fn run_on(
    surface: &Surface,
    pedestrians: &[BipedalPedestrian],
    starts: &[StartState],
    settings: &GaitSettings,
    record: bool,
) -> GaitResponse {
    fn complete<Gr: Ground>(mut run: Run<Gr>) -> GaitResponse {
        run.run_to_end();
        run.finish()
    }
    let args = (pedestrians, starts, settings, record);
    match surface {
        Surface::Rigid => complete(Run::new(Rigid, Vec::new(), args)),
        Surface::Prescribed(m) => {
            complete(Run::new(Platform::new(*m, settings.dt_s), Vec::new(), args))
        }
        Surface::Modal(s) => complete(Run::new(Modal::new(s), response_points(s), args)),
    }
}

/// Response points of a structure with the mode-shape values there.
fn response_points(s: &Structure) -> Vec<(String, Vec<f64>)> {
    s.points
        .iter()
        .map(|p| {
            (
                p.name.clone(),
                s.modes.iter().map(|m| m.shape.value(p.x_m)).collect(),
            )
        })
        .collect()
}

/// A run in progress.
pub(super) struct Run<Gr: Ground> {
    ground: Gr,
    walkers: Vec<Walker<Gr::Spot>>,
    points_phi: Vec<(String, Vec<f64>)>,
    points: Vec<Vec<f64>>,
    y: State,
    /// The ground's frame at `t`.
    frame: Gr::Frame,
    t: f64,
    n: usize,
    end_n: Option<usize>,
    dt: f64,
    tail_s: f64,
    transient_s: f64,
    events: Vec<GaitEvent>,
    legs: Vec<Legs>,
    scratch: Scratch,
    /// Rates for Adams–Bashforth 4 (`None`: RK4 throughout).
    multistep: Option<Multistep>,
    recorder: Option<Recorder>,
}

impl<Gr: Ground> Run<Gr> {
    /// A run on `ground` with modal response points `points_phi` (name, φ_i there); `args` are
    /// the pedestrians, their start states, the settings and whether to record time series.
    pub(super) fn new(
        ground: Gr,
        points_phi: Vec<(String, Vec<f64>)>,
        args: (&[BipedalPedestrian], &[StartState], &GaitSettings, bool),
    ) -> Self {
        let (pedestrians, starts, settings, record) = args;
        let nm = ground.n_modes();
        let dt = settings.dt_s;
        let walkers: Vec<Walker<Gr::Spot>> = pedestrians
            .iter()
            .zip(starts)
            .map(|(p, s)| Walker::new(p, *s, settings, record, ground.spot(0.0)))
            .collect();
        let np = walkers.len();
        let end_n = settings.duration_s.map(|d| (d / dt).round() as usize);
        let buf = || State::zeros(nm, np);
        Self {
            points: vec![Vec::new(); points_phi.len()],
            points_phi,
            legs: vec![Legs::default(); np],
            recorder: record.then(|| Recorder {
                t: Vec::new(),
                per_walker: walkers
                    .iter()
                    .map(|_| std::array::from_fn(|_| Vec::new()))
                    .collect(),
            }),
            frame: ground.frame(0.0),
            ground,
            walkers,
            y: buf(),
            t: 0.0,
            n: 0,
            end_n,
            dt,
            tail_s: settings.tail_s,
            transient_s: settings.transient_s,
            events: Vec::new(),
            scratch: Scratch {
                k1: buf(),
                stages: Stages {
                    k2: buf(),
                    k3: buf(),
                    k4: buf(),
                    tmp: buf(),
                },
                trial: buf(),
                next: buf(),
            },
            multistep: (settings.integrator == GaitIntegrator::Ab4).then(|| Multistep {
                weights: ab4_weights(dt),
                now: buf(),
                past: [buf(), buf(), buf()],
                filled: 0,
            }),
        }
    }

    /// Place walkers whose entry is at sample n at their first touch-down.
    fn activate(&mut self) {
        let (g, frame) = (&self.ground, self.frame);
        for (wi, w) in self.walkers.iter_mut().enumerate() {
            if w.entry_step != self.n || w.active || w.done {
                continue;
            }
            if let Some(ms) = &mut self.multistep {
                ms.restart();
            }
            let st = w.start;
            let lp = w.p.rest_length_m;
            let (sin0, cos0) = st.attack_angle_deg.to_radians().sin_cos();
            let x_lead = w.x0_m + lp * cos0;
            let x_trail = x_lead - st.step_length_m;
            let (spot_l, spot_t) = (g.spot(x_lead), g.spot(x_trail));
            let (y_lead, _) = g.motion(frame, &spot_l, &self.y.modes);
            let (y_trail, _) = g.motion(frame, &spot_t, &self.y.modes);
            let z = y_lead + lp * sin0;
            self.y.peds[wi] = [
                w.x0_m,
                z,
                st.forward_velocity_mps,
                st.vertical_velocity_mps,
                0.0,
            ];
            let lt0 = norm(w.x0_m - x_trail, z - y_trail);
            w.lead = Contact {
                x_m: x_lead,
                foot: Foot::Right,
                spot: spot_l,
            };
            w.trail = Some(Trail {
                contact: Contact {
                    x_m: x_trail,
                    foot: Foot::Left,
                    spot: spot_t,
                },
                transition: DampingTransition::new(lt0, lp),
            });
            w.active = true;
            w.passed = false;
            w.last_td_s = self.t;
            if let Some(end) = self.end_n {
                w.grf
                    .reserve((end + 1).saturating_sub(w.entry_step + w.grf_skip));
            }
            w.e0 = match (w.p.dof, st.energy_j, w.p.energy) {
                (Dof::One, _, _) => 0.0,
                (Dof::Two, Some(e), _) | (Dof::Two, None, Energy::Joules(e)) => e,
                (Dof::Two, None, Energy::Initial) => energy_j(
                    &w.p,
                    z,
                    [st.forward_velocity_mps, st.vertical_velocity_mps],
                    &[lp, lt0],
                ),
            };
            if w.p.dof == Dof::Two {
                w.start.energy_j = Some(w.e0);
            }
            let phase = g.phase_deg(self.t, frame, &w.lead.spot, &self.y.modes);
            w.steps.push(StepRecord {
                td_time_s: self.t,
                td_com_x_m: w.x0_m,
                foot_x_m: x_lead,
                foot_y_m: y_lead,
                attack_angle_deg: st.attack_angle_deg,
                td_vertical_velocity_mps: st.vertical_velocity_mps,
                td_forward_velocity_mps: st.forward_velocity_mps,
                step_length_m: st.step_length_m,
                surface_phase_deg: phase,
                to_time_s: None,
                max_leg_grf_n: 0.0,
                min_axial_n: f64::INFINITY,
            });
            self.events.push(GaitEvent {
                pedestrian: wi,
                kind: EventKind::TouchDown,
                t_s: self.t,
                foot: Foot::Right,
                foot_x_m: x_lead,
            });
            if lt0 >= lp {
                toe_off(w, wi, self.t, &mut self.events);
            }
        }
    }

    /// BM2 control force F = (E0 − E)/(ẋ dt) when E < E0, held over the step (Eqs. 29–31, 42).
    fn control(&mut self) {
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
    fn first_stage(&mut self, with_legs: bool) {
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
    fn multistep(&mut self, t_end: f64) -> bool {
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
        self.finish_step(t_end, Some(end));
        true
    }

    /// Advance one dt from sample n, handling events; k1 = f(t_n, y_n) in the scratch buffer.
    fn step(&mut self) {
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
            let found = p.first_event(rem, self.dt, end, &sc.next, &mut sc.stages, &mut sc.trial);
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
    fn finish_step(&mut self, t_end: f64, carried: Option<Gr::Frame>) {
        self.n += 1;
        self.t = t_end;
        self.frame = match carried {
            Some(f) if !self.n.is_multiple_of(REANCHOR_STEPS) => f,
            _ => self.ground.frame(t_end),
        };
        self.update_passed();
    }

    fn update_passed(&mut self) {
        for (w, s) in self.walkers.iter_mut().zip(&self.y.peds) {
            if w.active && !w.passed {
                w.passed = s[0] >= w.lead.x_m;
            }
        }
    }

    fn apply_event(&mut self, wi: usize, t: f64, frame: Gr::Frame) {
        let g = &self.ground;
        let w = &mut self.walkers[wi];
        if w.trail.is_some() {
            toe_off(w, wi, t, &mut self.events);
            return;
        }
        let s = self.y.peds[wi];
        let modes = &self.y.modes;
        let x_new = w.foot_ahead(&s);
        let spot = g.spot(x_new);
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
        self.events.push(GaitEvent {
            pedestrian: wi,
            kind: EventKind::TouchDown,
            t_s: t,
            foot,
            foot_x_m: x_new,
        });
        if lt0 >= w.p.rest_length_m {
            toe_off(w, wi, t, &mut self.events);
        }
    }

    /// Record sample n from the k1 evaluation (forces, accelerations, channels).
    fn record(&mut self) {
        let k1 = &self.scratch.k1;
        let nm = self.ground.n_modes();
        for ((_, phi), series) in self.points_phi.iter().zip(&mut self.points) {
            series.push(
                phi.iter()
                    .enumerate()
                    .map(|(i, p)| p * k1.modes[nm + i])
                    .sum(),
            );
        }
        for (w, a) in self.walkers.iter_mut().zip(&self.legs) {
            if w.active {
                w.sample(self.n, a);
            }
        }
        let Some(rec) = &mut self.recorder else {
            return;
        };
        rec.t.push(self.t);
        let walkers = self.walkers.iter().zip(&self.y.peds).zip(&self.legs);
        for (((w, s), a), ch) in walkers.zip(&mut rec.per_walker) {
            let (active, lead_right) = (w.active, w.lead.foot == Foot::Right);
            let f = |l: Option<LegForce>| {
                if active {
                    l.map_or(0.0, |f| f.fz_n)
                } else {
                    0.0
                }
            };
            let (fl, ft) = (f(Some(a.lead)), f(a.trail));
            let (yl, yt) = (
                a.y_lead,
                if w.trail.is_some() {
                    a.y_trail
                } else {
                    a.y_lead
                },
            );
            let (fr, fle, yr, yle) = if lead_right {
                (fl, ft, yl, yt)
            } else {
                (ft, fl, yt, yl)
            };
            let energy = if active {
                w.energy(&self.ground, self.frame, s, &self.y.modes)
            } else {
                0.0
            };
            for (c, v) in ch
                .iter_mut()
                .zip([s[0], s[1], fr, fle, fl + ft, yr, yle, energy, s[4]])
            {
                c.push(v);
            }
        }
    }

    /// Fall, backwards, stall and exit checks after a step; the end time is set once every
    /// walker is done.
    fn check_walkers(&mut self) {
        let length = self.ground.length_m();
        let mut changed = false;
        for (w, s) in self.walkers.iter_mut().zip(&self.y.peds) {
            if w.active {
                changed |= w.check(&self.ground, self.frame, s, &self.y.modes, self.t, length);
            }
        }
        if changed {
            if let Some(ms) = &mut self.multistep {
                ms.restart();
            }
            self.end_if_all_done();
        }
    }

    /// Set the end time `tail_s` from now once every walker is done.
    fn end_if_all_done(&mut self) {
        if self.walkers.iter().all(|w| w.done) {
            let stop = ((self.t + self.tail_s) / self.dt).round() as usize;
            self.end_n = Some(self.end_n.map_or(stop, |e| e.min(stop)));
        }
    }

    /// Step a lone walker on a ground without modes with [`quiet_run`] for as long as nothing
    /// but its state changes. The stages, events, samples and checks are those of
    /// [`Self::step`], [`Self::record`] (when `record`) and [`Self::check_walkers`]. Returns
    /// where the generic loop resumes: at a sample boundary once the walker is done, or with
    /// the current sample prepared (control, k1, record) when its step holds an event or the
    /// run ends there.
    fn quiet_steps(&mut self, record: bool) -> Resume {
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
            filled: ms.map_or(0, |ms| ms.filled),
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
            let stop = match (w.p.dof == Dof::Two, run.ab4.is_some()) {
                (true, true) => quiet_run::<Gr, true, true>(g, w, &mut grf, &mut q, run),
                (true, false) => quiet_run::<Gr, true, false>(g, w, &mut grf, &mut q, run),
                (false, true) => quiet_run::<Gr, false, true>(g, w, &mut grf, &mut q, run),
                (false, false) => quiet_run::<Gr, false, false>(g, w, &mut grf, &mut q, run),
            };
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
            ms.filled = q.filled;
            if resume == Resume::Top {
                ms.restart();
            }
        }
        if resume == Resume::Top {
            self.end_if_all_done();
        }
        resume
    }

    /// Run until the end time (duration, or all pedestrians gone plus the tail).
    pub(super) fn run_to_end(&mut self) {
        let mut resume = Resume::Top;
        loop {
            if resume == Resume::Top {
                self.activate();
                self.control();
                self.first_stage(true);
                self.record();
            }
            if self.end_n.is_some_and(|e| self.n >= e) {
                break;
            }
            self.step();
            self.check_walkers();
            resume = self.quiet_steps(true);
        }
    }

    /// Step until walker 0 has at least `steps` touch-downs or stops walking; false if stopped.
    pub(super) fn run_until_steps(&mut self, steps: usize) -> bool {
        let mut resume = Resume::Top;
        while self.walkers[0].steps.len() < steps {
            if !self.walkers[0].status.is_walking() || self.end_n.is_some_and(|e| self.n >= e) {
                return false;
            }
            if resume == Resume::Top {
                self.activate();
                self.control();
                self.first_stage(false);
            }
            self.step();
            self.check_walkers();
            resume = if self.walkers[0].steps.len() < steps {
                self.quiet_steps(false)
            } else {
                Resume::Top
            };
        }
        true
    }

    /// Walker 0's steps, status and resolved start (for convergence).
    pub(super) fn first_walker(&self) -> (&[StepRecord], GaitStatus, StartState) {
        let w = &self.walkers[0];
        (&w.steps, w.status, w.start)
    }

    pub(super) fn finish(self) -> GaitResponse {
        let dt = self.dt;
        let window = self.ground.length_m().map(|_| {
            let start = self
                .walkers
                .iter()
                .map(|w| w.entry_time_s)
                .fold(f64::INFINITY, f64::min);
            let end = self
                .walkers
                .iter()
                .map(|w| w.exited_at.unwrap_or(self.t))
                .fold(0.0, f64::max);
            (start, end)
        });
        let series = self.recorder.map(|rec| {
            let mut channels = Vec::new();
            for (i, ch) in rec.per_walker.into_iter().enumerate() {
                for (name, values) in WALKER_CHANNELS.iter().zip(ch) {
                    channels.push((format!("p{i}_{name}"), values));
                }
            }
            for ((name, _), values) in self.points_phi.iter().zip(&self.points) {
                channels.push((format!("a_{name}_mps2"), values.clone()));
            }
            Series {
                t_s: rec.t,
                channels,
            }
        });
        let transient = self.transient_s;
        let pedestrians = self
            .walkers
            .into_iter()
            .map(|w| {
                let trace = GaitTrace {
                    dt_s: dt,
                    t0_s: w.grf_t0_s,
                    grf_total_n: &w.grf,
                    steps: &w.steps,
                    weight_n: w.p.weight_n(),
                    steady_from_s: w.entry_time_s + transient,
                };
                let metrics = if w.status.is_walking() {
                    gait_metrics(&trace)
                } else {
                    Err(format!("no gait figures: the walk ended as {:?}", w.status))
                };
                PedestrianOutcome {
                    status: w.status,
                    start: w.start,
                    steps: w.steps,
                    metrics,
                }
            })
            .collect();
        let mut events = self.events;
        events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        GaitResponse {
            dt_s: dt,
            pedestrians,
            points: self.points,
            window,
            events,
            series,
        }
    }
}

/// √(a² + b²) without libm's overflow-safe (and slower) hypot; lengths here are O(1 m).
#[inline]
fn norm(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

fn toe_off<S>(w: &mut Walker<S>, wi: usize, t: f64, events: &mut Vec<GaitEvent>) {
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
