//! The coupled pedestrian–surface system, its RK4 step with located events, and the run loop.

use super::{
    BipedalPedestrian, EventKind, Foot, GaitEvent, GaitResponse, GaitSettings, PedestrianOutcome,
    StartState,
};
use crate::metrics::Series;
use crate::metrics::gait::{GaitStatus, GaitTrace, StepRecord, gait_metrics};
use crate::pedestrian::G;
use crate::pedestrian::bipedal::{
    BipedalParams, Dof, Energy, FootPlacement, LegForce, LegSpring, damping_transition, energy_j,
    leg_force,
};
use crate::structure::{ShapeTable, SineMotion, Surface};

/// State entries per pedestrian: x, z, ẋ, ż, W.
const PED_DOFS: usize = 5;
/// A walker without a touch-down for this long is stuck, s.
const STALL_S: f64 = 3.0;
/// The CoM below this fraction of L_p above the surface has fallen.
const FALL_FRACTION: f64 = 0.5;
/// Events handled within one time step at most (guards against event chattering).
const MAX_EVENTS_PER_STEP: usize = 8;

/// Vertical mode in the integrator's terms.
struct ModeDyn {
    mass_kg: f64,
    stiffness_n_per_m: f64,
    damping_n_s_per_m: f64,
    omega: f64,
}

/// What the feet stand on.
enum Field {
    Rigid,
    Sine(SineMotion),
    Modal {
        modes: Vec<ModeDyn>,
        tables: Vec<ShapeTable>,
        length_m: f64,
    },
}

impl Field {
    fn n_modes(&self) -> usize {
        match self {
            Field::Modal { modes, .. } => modes.len(),
            _ => 0,
        }
    }

    fn shape_at(&self, x_m: f64, out: &mut Vec<f64>) {
        out.clear();
        if let Field::Modal { tables, .. } = self {
            out.extend(tables.iter().map(|t| t.value(x_m)));
        }
    }

    /// Surface height and vertical velocity at a point with mode-shape values `phi`.
    #[inline]
    fn motion(&self, phi: &[f64], t: f64, y: &[f64]) -> (f64, f64) {
        match self {
            Field::Rigid => (0.0, 0.0),
            Field::Sine(m) => (m.displacement(t), m.velocity(t)),
            Field::Modal { modes, .. } => {
                let n = modes.len();
                phi.iter().enumerate().fold((0.0, 0.0), |(d, v), (i, p)| {
                    (d + p * y[i], v + p * y[n + i])
                })
            }
        }
    }

    /// Height at an arbitrary x (next foot point), m.
    fn height_at(&self, x_m: f64, t: f64, y: &[f64]) -> f64 {
        match self {
            Field::Rigid => 0.0,
            Field::Sine(m) => m.displacement(t),
            Field::Modal { tables, .. } => tables
                .iter()
                .enumerate()
                .map(|(i, tab)| tab.value(x_m) * y[i])
                .sum(),
        }
    }

    /// Phase of the surface motion under a foot, degrees in [0, 360); on a structure taken from
    /// y = A sin ψ, ẏ = A ω1 cos ψ with ω1 of the first mode.
    fn phase_deg(&self, phi: &[f64], t: f64, y: &[f64]) -> Option<f64> {
        match self {
            Field::Rigid => None,
            Field::Sine(m) => Some(m.phase_at_deg(t)),
            Field::Modal { modes, .. } => {
                let (d, v) = self.motion(phi, t, y);
                modes
                    .first()
                    .map(|m| (m.omega * d).atan2(v).to_degrees().rem_euclid(360.0))
            }
        }
    }
}

/// A foot in contact: where it is, which one, and the mode shapes there.
#[derive(Clone)]
struct Contact {
    x_m: f64,
    foot: Foot,
    phi: Vec<f64>,
}

/// Forces of a walker's legs at one state.
#[derive(Clone, Copy, Default)]
struct Legs {
    lead: Option<LegForce>,
    trail: Option<LegForce>,
}

/// Per-walker sample output of a derivative evaluation.
#[derive(Clone, Copy, Default)]
struct Aux {
    legs: Legs,
    y_lead: f64,
    y_trail: f64,
}

/// One pedestrian: parameters, feet and records.
struct Walker {
    p: BipedalParams,
    c_leg: f64,
    rule_cos: f64,
    rule_sin: f64,
    off: usize,
    entry_step: usize,
    entry_time_s: f64,
    x0_m: f64,
    start: StartState,
    active: bool,
    done: bool,
    exited_at: Option<f64>,
    lead: Contact,
    trail: Option<(Contact, f64)>,
    passed: bool,
    e0: f64,
    f_ctrl: f64,
    status: GaitStatus,
    last_td_s: f64,
    steps: Vec<StepRecord>,
    grf: Vec<f64>,
    grf_t0_s: f64,
}

impl Walker {
    fn new(ped: &BipedalPedestrian, start: StartState, off: usize, dt: f64) -> Self {
        let p = ped.params;
        let (rule_sin, rule_cos) = p.attack_angle_deg.to_radians().sin_cos();
        let entry_step = (ped.entry_time_s / dt - 1e-9).ceil().max(0.0) as usize;
        let blank = Contact {
            x_m: 0.0,
            foot: Foot::Right,
            phi: Vec::new(),
        };
        Self {
            p,
            c_leg: p.leg_damping_n_s_per_m(),
            rule_cos,
            rule_sin,
            off,
            entry_step,
            entry_time_s: entry_step as f64 * dt,
            x0_m: ped.x0_m,
            start,
            active: false,
            done: false,
            exited_at: None,
            lead: blank.clone(),
            trail: None,
            passed: false,
            e0: 0.0,
            f_ctrl: 0.0,
            status: GaitStatus::Walking,
            last_td_s: 0.0,
            steps: Vec::new(),
            grf: Vec::new(),
            grf_t0_s: 0.0,
        }
    }

    fn spring(&self, damping: f64) -> LegSpring {
        LegSpring {
            rest_length_m: self.p.rest_length_m,
            stiffness_n_per_m: self.p.leg_stiffness_n_per_m,
            damping_n_s_per_m: damping,
        }
    }

    /// Leg forces at state `y` (Eqs. 19–28 and 36–41).
    #[inline]
    fn legs(&self, field: &Field, t: f64, y: &[f64], aux: Option<&mut Aux>) -> Legs {
        let s = &y[self.off..self.off + PED_DOFS];
        let com = [s[0], s[1]];
        let vel = [s[2], s[3]];
        let (yl, vl) = field.motion(&self.lead.phi, t, y);
        let mut legs = Legs::default();
        let mut alpha = 1.0;
        let mut y_trail = 0.0;
        if let Some((trail, lt0)) = &self.trail {
            let (yt, vt) = field.motion(&trail.phi, t, y);
            let length = norm(com[0] - trail.x_m, com[1] - yt);
            alpha = damping_transition(length, *lt0, self.p.rest_length_m);
            legs.trail = Some(leg_force(
                com,
                vel,
                [trail.x_m, yt],
                vt,
                self.spring((1.0 - alpha) * self.c_leg),
            ));
            y_trail = yt;
        }
        legs.lead = Some(leg_force(
            com,
            vel,
            [self.lead.x_m, yl],
            vl,
            self.spring(alpha * self.c_leg),
        ));
        if let Some(a) = aux {
            *a = Aux {
                legs,
                y_lead: yl,
                y_trail,
            };
        }
        legs
    }

    fn leg_lengths(&self, field: &Field, t: f64, y: &[f64]) -> [f64; 2] {
        let s = &y[self.off..];
        let rest = self.p.rest_length_m;
        let len = |c: &Contact| {
            let (h, _) = field.motion(&c.phi, t, y);
            norm(s[0] - c.x_m, s[1] - h)
        };
        [
            len(&self.lead),
            self.trail.as_ref().map_or(rest, |(c, _)| len(c)),
        ]
    }

    fn energy(&self, field: &Field, t: f64, y: &[f64]) -> f64 {
        let s = &y[self.off..];
        energy_j(&self.p, s[1], [s[2], s[3]], &self.leg_lengths(field, t, y))
    }

    /// Event function, an event when it reaches ≥ 0: toe-off L_t − L_p in double support;
    /// after the CoM passed the leading foot, the touch-down condition of the foot rule.
    fn event_value(&self, field: &Field, t: f64, y: &[f64]) -> Option<f64> {
        let s = &y[self.off..];
        let lp = self.p.rest_length_m;
        if let Some((trail, _)) = &self.trail {
            let (h, _) = field.motion(&trail.phi, t, y);
            return Some(norm(s[0] - trail.x_m, s[1] - h) - lp);
        }
        if !self.passed {
            return None;
        }
        Some(match self.p.foot_placement {
            FootPlacement::FixedStepLength => {
                let xn = self.lead.x_m + self.p.step_length_m;
                lp - norm(xn - s[0], s[1] - field.height_at(xn, t, y))
            }
            FootPlacement::FixedAttackAngle => {
                let xn = s[0] + lp * self.rule_cos;
                lp * self.rule_sin - (s[1] - field.height_at(xn, t, y))
            }
        })
    }

    fn foot_ahead(&self, y: &[f64]) -> f64 {
        match self.p.foot_placement {
            FootPlacement::FixedStepLength => self.lead.x_m + self.p.step_length_m,
            FootPlacement::FixedAttackAngle => y[self.off] + self.p.rest_length_m * self.rule_cos,
        }
    }
}

/// Derivative buffers for RK4.
#[derive(Default)]
struct Scratch {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
    trial: Vec<f64>,
    next: Vec<f64>,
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

/// A run in progress.
pub(super) struct Run {
    field: Field,
    walkers: Vec<Walker>,
    points_phi: Vec<(String, Vec<f64>)>,
    points: Vec<Vec<f64>>,
    y: Vec<f64>,
    t: f64,
    n: usize,
    end_n: Option<usize>,
    dt: f64,
    tail_s: f64,
    transient_s: f64,
    events: Vec<GaitEvent>,
    aux: Vec<Aux>,
    scratch: Scratch,
    recorder: Option<Recorder>,
}

impl Run {
    pub(super) fn new(
        surface: &Surface,
        pedestrians: &[BipedalPedestrian],
        starts: &[StartState],
        settings: &GaitSettings,
        record: bool,
    ) -> Self {
        let (field, points_phi) = match surface {
            Surface::Rigid => (Field::Rigid, Vec::new()),
            Surface::Prescribed(m) => (Field::Sine(*m), Vec::new()),
            Surface::Modal(s) => {
                let modes = s
                    .modes
                    .iter()
                    .map(|m| ModeDyn {
                        mass_kg: m.mass_kg,
                        stiffness_n_per_m: m.stiffness_n_per_m(),
                        damping_n_s_per_m: m.damping_n_s_per_m(),
                        omega: m.omega(),
                    })
                    .collect();
                let points = s
                    .points
                    .iter()
                    .map(|p| {
                        (
                            p.name.clone(),
                            s.modes.iter().map(|m| m.shape.value(p.x_m)).collect(),
                        )
                    })
                    .collect();
                (
                    Field::Modal {
                        modes,
                        tables: s.shape_tables(),
                        length_m: s.length_m,
                    },
                    points,
                )
            }
        };
        let nm = field.n_modes();
        let dt = settings.dt_s;
        let walkers: Vec<Walker> = pedestrians
            .iter()
            .zip(starts)
            .enumerate()
            .map(|(i, (p, s))| Walker::new(p, *s, 2 * nm + i * PED_DOFS, dt))
            .collect();
        let len = 2 * nm + walkers.len() * PED_DOFS;
        let end_n = settings.duration_s.map(|d| (d / dt).round() as usize);
        let buf = || vec![0.0; len];
        Self {
            points: vec![Vec::new(); points_phi.len()],
            points_phi,
            aux: vec![Aux::default(); walkers.len()],
            recorder: record.then(|| Recorder {
                t: Vec::new(),
                per_walker: walkers
                    .iter()
                    .map(|_| std::array::from_fn(|_| Vec::new()))
                    .collect(),
            }),
            field,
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
                k2: buf(),
                k3: buf(),
                k4: buf(),
                tmp: buf(),
                trial: buf(),
                next: buf(),
            },
        }
    }

    /// dy/dt at (t, y); fills per-walker `aux` when given.
    fn deriv(
        field: &Field,
        walkers: &[Walker],
        t: f64,
        y: &[f64],
        dy: &mut [f64],
        mut aux: Option<&mut [Aux]>,
    ) {
        let nm = field.n_modes();
        if let Field::Modal { modes, .. } = field {
            for (i, m) in modes.iter().enumerate() {
                dy[i] = y[nm + i];
                dy[nm + i] =
                    -(m.damping_n_s_per_m * y[nm + i] + m.stiffness_n_per_m * y[i]) / m.mass_kg;
            }
        }
        for (wi, w) in walkers.iter().enumerate() {
            let o = w.off;
            if !w.active {
                dy[o..o + PED_DOFS].fill(0.0);
                continue;
            }
            let legs = w.legs(field, t, y, aux.as_deref_mut().map(|a| &mut a[wi]));
            let (mut fx, mut fz) = (0.0, 0.0);
            for f in [legs.lead, legs.trail].into_iter().flatten() {
                fx += f.fx_n;
                fz += f.fz_n;
            }
            let m = w.p.mass_kg;
            let (xd, zd) = (y[o + 2], y[o + 3]);
            dy[o] = xd;
            dy[o + 1] = zd;
            dy[o + 3] = fz / m - G;
            match w.p.dof {
                Dof::One => {
                    dy[o + 2] = 0.0;
                    dy[o + 4] = -fx * xd;
                }
                Dof::Two => {
                    dy[o + 2] = (fx + w.f_ctrl) / m;
                    dy[o + 4] = w.f_ctrl * xd;
                }
            }
            if let Field::Modal { modes, .. } = field {
                let feet = [
                    (legs.lead, &w.lead.phi),
                    (
                        legs.trail,
                        w.trail.as_ref().map_or(&w.lead.phi, |t| &t.0.phi),
                    ),
                ];
                for (f, phi) in feet {
                    if let Some(f) = f {
                        for (i, mode) in modes.iter().enumerate() {
                            dy[nm + i] -= f.fz_n * phi[i] / mode.mass_kg;
                        }
                    }
                }
            }
        }
    }

    /// One RK4 step of length h from (t, y) with k1 = f(t, y) given; result in `out`.
    #[allow(clippy::too_many_arguments)]
    fn rk4(
        field: &Field,
        walkers: &[Walker],
        t: f64,
        y: &[f64],
        h: f64,
        k1: &[f64],
        s: &mut RkBuf<'_>,
        out: &mut [f64],
    ) {
        let half = 0.5 * h;
        axpy(s.tmp, y, half, k1);
        Self::deriv(field, walkers, t + half, &s.tmp[..], &mut s.k2[..], None);
        axpy(s.tmp, y, half, s.k2);
        Self::deriv(field, walkers, t + half, &s.tmp[..], &mut s.k3[..], None);
        axpy(s.tmp, y, h, s.k3);
        Self::deriv(field, walkers, t + h, &s.tmp[..], &mut s.k4[..], None);
        let sixth = h / 6.0;
        for ((((o, yi), a), (b, c)), d) in out
            .iter_mut()
            .zip(y)
            .zip(k1)
            .zip(s.k2.iter().zip(s.k3.iter()))
            .zip(s.k4.iter())
        {
            *o = yi + sixth * (a + 2.0 * (b + c) + d);
        }
    }

    /// Place walkers whose entry is at sample n at their first touch-down.
    fn activate(&mut self) {
        for wi in 0..self.walkers.len() {
            if self.walkers[wi].entry_step != self.n
                || self.walkers[wi].active
                || self.walkers[wi].done
            {
                continue;
            }
            let w = &mut self.walkers[wi];
            let st = w.start;
            let lp = w.p.rest_length_m;
            let (sin0, cos0) = st.attack_angle_deg.to_radians().sin_cos();
            let x_lead = w.x0_m + lp * cos0;
            let x_trail = x_lead - st.step_length_m;
            let mut phi_l = Vec::new();
            let mut phi_t = Vec::new();
            self.field.shape_at(x_lead, &mut phi_l);
            self.field.shape_at(x_trail, &mut phi_t);
            let (y_lead, _) = self.field.motion(&phi_l, self.t, &self.y);
            let (y_trail, _) = self.field.motion(&phi_t, self.t, &self.y);
            let o = w.off;
            let z = y_lead + lp * sin0;
            self.y[o..o + PED_DOFS].copy_from_slice(&[
                w.x0_m,
                z,
                st.forward_velocity_mps,
                st.vertical_velocity_mps,
                0.0,
            ]);
            let lt0 = norm(w.x0_m - x_trail, z - y_trail);
            w.lead = Contact {
                x_m: x_lead,
                foot: Foot::Right,
                phi: phi_l,
            };
            w.trail = Some((
                Contact {
                    x_m: x_trail,
                    foot: Foot::Left,
                    phi: phi_t,
                },
                lt0,
            ));
            w.active = true;
            w.passed = false;
            w.last_td_s = self.t;
            w.grf_t0_s = self.t;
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
            let phase = self.field.phase_deg(&w.lead.phi, self.t, &self.y);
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
        for w in self
            .walkers
            .iter_mut()
            .filter(|w| w.active && w.p.dof == Dof::Two)
        {
            let e = w.energy(&self.field, self.t, &self.y);
            let xd = self.y[w.off + 2];
            w.f_ctrl = if e < w.e0 && xd > 0.0 {
                (w.e0 - e) / (xd * self.dt)
            } else {
                0.0
            };
        }
    }

    /// Advance one dt from sample n, handling events; k1 = f(t_n, y_n) in the scratch buffer.
    fn step(&mut self) {
        let mut scratch = std::mem::take(&mut self.scratch);
        let Scratch {
            k1,
            k2,
            k3,
            k4,
            tmp,
            trial,
            next,
        } = &mut scratch;
        let mut buf = RkBuf { k2, k3, k4, tmp };
        let t_end = (self.n + 1) as f64 * self.dt;
        let mut t = self.t;
        let mut rem = self.dt;
        for _ in 0..=MAX_EVENTS_PER_STEP {
            Self::rk4(
                &self.field,
                &self.walkers,
                t,
                &self.y,
                rem,
                k1,
                &mut buf,
                next,
            );
            let mut first: Option<(f64, usize)> = None;
            for (wi, w) in self.walkers.iter().enumerate().filter(|(_, w)| w.active) {
                let Some(g1) = w.event_value(&self.field, t + rem, next) else {
                    continue;
                };
                if g1 < 0.0 {
                    continue;
                }
                let g0 = w.event_value(&self.field, t, &self.y).unwrap_or(-1.0);
                let tau = if g0 >= 0.0 {
                    0.0
                } else {
                    let (mut lo, mut hi, mut glo, mut ghi) = (0.0, rem, g0, g1);
                    let mut side = 0i8;
                    for _ in 0..40 {
                        if hi - lo <= 1e-12 * self.dt {
                            break;
                        }
                        let mid = (lo * ghi - hi * glo) / (ghi - glo);
                        let mid = if mid > lo && mid < hi {
                            mid
                        } else {
                            0.5 * (lo + hi)
                        };
                        Self::rk4(
                            &self.field,
                            &self.walkers,
                            t,
                            &self.y,
                            mid,
                            k1,
                            &mut buf,
                            trial,
                        );
                        let g = w.event_value(&self.field, t + mid, trial).unwrap_or(-1.0);
                        if g >= 0.0 {
                            hi = mid;
                            ghi = g;
                            if side == 1 {
                                glo *= 0.5;
                            }
                            side = 1;
                        } else {
                            lo = mid;
                            glo = g;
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
            let Some((tau, wi)) = first else {
                std::mem::swap(&mut self.y, next);
                break;
            };
            if tau > 0.0 {
                Self::rk4(
                    &self.field,
                    &self.walkers,
                    t,
                    &self.y,
                    tau,
                    k1,
                    &mut buf,
                    trial,
                );
                std::mem::swap(&mut self.y, trial);
            }
            t += tau;
            rem = t_end - t;
            self.update_passed();
            self.apply_event(wi, t);
            if rem <= 1e-9 * self.dt {
                break;
            }
            Self::deriv(&self.field, &self.walkers, t, &self.y, k1, None);
        }
        self.scratch = scratch;
        self.n += 1;
        self.t = t_end;
        self.update_passed();
    }

    fn update_passed(&mut self) {
        for w in self.walkers.iter_mut().filter(|w| w.active && !w.passed) {
            w.passed = self.y[w.off] >= w.lead.x_m;
        }
    }

    fn apply_event(&mut self, wi: usize, t: f64) {
        let w = &mut self.walkers[wi];
        if w.trail.is_some() {
            toe_off(w, wi, t, &mut self.events);
            return;
        }
        let o = w.off;
        let x_new = w.foot_ahead(&self.y);
        let mut phi = Vec::new();
        self.field.shape_at(x_new, &mut phi);
        let (y_new, _) = self.field.motion(&phi, t, &self.y);
        let (yl, _) = self.field.motion(&w.lead.phi, t, &self.y);
        let (x, z) = (self.y[o], self.y[o + 1]);
        let lt0 = norm(x - w.lead.x_m, z - yl);
        let foot = match w.lead.foot {
            Foot::Right => Foot::Left,
            Foot::Left => Foot::Right,
        };
        let phase = self.field.phase_deg(&phi, t, &self.y);
        let old_lead = std::mem::replace(
            &mut w.lead,
            Contact {
                x_m: x_new,
                foot,
                phi,
            },
        );
        w.steps.push(StepRecord {
            td_time_s: t,
            td_com_x_m: x,
            foot_x_m: x_new,
            foot_y_m: y_new,
            attack_angle_deg: (z - y_new).atan2(x_new - x).to_degrees(),
            td_vertical_velocity_mps: self.y[o + 3],
            td_forward_velocity_mps: self.y[o + 2],
            step_length_m: x_new - old_lead.x_m,
            surface_phase_deg: phase,
            to_time_s: None,
            max_leg_grf_n: 0.0,
            min_axial_n: f64::INFINITY,
        });
        w.trail = Some((old_lead, lt0));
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
        if let Field::Modal { modes, .. } = &self.field {
            let nm = modes.len();
            for ((_, phi), series) in self.points_phi.iter().zip(&mut self.points) {
                series.push(phi.iter().enumerate().map(|(i, p)| p * k1[nm + i]).sum());
            }
        }
        for (w, a) in self.walkers.iter_mut().zip(&self.aux) {
            if !w.active {
                continue;
            }
            let (fl, ft) = (
                a.legs.lead.map_or(0.0, |f| f.fz_n),
                a.legs.trail.map_or(0.0, |f| f.fz_n),
            );
            w.grf.push(fl + ft);
            if let Some(step) = w.steps.last_mut() {
                for f in [a.legs.lead, a.legs.trail].into_iter().flatten() {
                    step.max_leg_grf_n = step.max_leg_grf_n.max(f.fz_n);
                    step.min_axial_n = step.min_axial_n.min(f.axial_n);
                }
            }
        }
        let Some(rec) = &mut self.recorder else {
            return;
        };
        rec.t.push(self.t);
        for ((w, a), ch) in self.walkers.iter().zip(&self.aux).zip(&mut rec.per_walker) {
            let s = &self.y[w.off..w.off + PED_DOFS];
            let (active, lead_right) = (w.active, w.lead.foot == Foot::Right);
            let f = |l: Option<LegForce>| {
                if active {
                    l.map_or(0.0, |f| f.fz_n)
                } else {
                    0.0
                }
            };
            let (fl, ft) = (f(a.legs.lead), f(a.legs.trail));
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
                w.energy(&self.field, self.t, &self.y)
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

    /// Fall, backwards, stall and exit checks after a step.
    fn check_walkers(&mut self) {
        let length = match &self.field {
            Field::Modal { length_m, .. } => Some(*length_m),
            _ => None,
        };
        for w in self.walkers.iter_mut().filter(|w| w.active) {
            let s = &self.y[w.off..w.off + PED_DOFS];
            let (h, _) = self.field.motion(&w.lead.phi, self.t, &self.y);
            let status = if s[1] - h < FALL_FRACTION * w.p.rest_length_m {
                GaitStatus::Fell { t_s: self.t }
            } else if s[2] < 0.0 {
                GaitStatus::Backwards { t_s: self.t }
            } else if self.t - w.last_td_s > STALL_S {
                GaitStatus::Stalled { t_s: w.last_td_s }
            } else {
                GaitStatus::Walking
            };
            if !status.is_walking() {
                w.status = status;
                w.active = false;
                w.done = true;
            }
            if let Some(l) = length
                && w.exited_at.is_none()
                && s[0] >= l
            {
                w.exited_at = Some(self.t);
                w.done = true;
            }
        }
        if self.walkers.iter().all(|w| w.done) {
            let stop = ((self.t + self.tail_s) / self.dt).round() as usize;
            self.end_n = Some(self.end_n.map_or(stop, |e| e.min(stop)));
        }
    }

    /// Run until the end time (duration, or all pedestrians gone plus the tail).
    pub(super) fn run_to_end(&mut self) {
        loop {
            self.activate();
            self.control();
            Self::deriv(
                &self.field,
                &self.walkers,
                self.t,
                &self.y,
                &mut self.scratch.k1,
                Some(&mut self.aux),
            );
            self.record();
            if self.end_n.is_some_and(|e| self.n >= e) {
                break;
            }
            self.step();
            self.check_walkers();
        }
    }

    /// Step until walker 0 has at least `steps` touch-downs or stops walking; false if stopped.
    pub(super) fn run_until_steps(&mut self, steps: usize) -> bool {
        while self.walkers[0].steps.len() < steps {
            if !self.walkers[0].status.is_walking() || self.end_n.is_some_and(|e| self.n >= e) {
                return false;
            }
            self.activate();
            self.control();
            Self::deriv(
                &self.field,
                &self.walkers,
                self.t,
                &self.y,
                &mut self.scratch.k1,
                None,
            );
            self.step();
            self.check_walkers();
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
        let window = match &self.field {
            Field::Modal { .. } => {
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
                Some((start, end))
            }
            _ => None,
        };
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

/// RK4 stage buffers borrowed from [`Scratch`].
struct RkBuf<'a> {
    k2: &'a mut Vec<f64>,
    k3: &'a mut Vec<f64>,
    k4: &'a mut Vec<f64>,
    tmp: &'a mut Vec<f64>,
}

/// √(a² + b²) without libm's overflow-safe (and slower) hypot; lengths here are O(1 m).
#[inline]
fn norm(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

/// out = y + h k.
#[inline]
fn axpy(out: &mut [f64], y: &[f64], h: f64, k: &[f64]) {
    for ((o, yi), ki) in out.iter_mut().zip(y).zip(k) {
        *o = yi + h * ki;
    }
}

fn toe_off(w: &mut Walker, wi: usize, t: f64, events: &mut Vec<GaitEvent>) {
    if let Some((trail, _)) = w.trail.take() {
        if let Some(step) = w.steps.last_mut() {
            step.to_time_s = Some(t);
        }
        events.push(GaitEvent {
            pedestrian: wi,
            kind: EventKind::ToeOff,
            t_s: t,
            foot: trail.foot,
            foot_x_m: trail.x_m,
        });
    }
}
