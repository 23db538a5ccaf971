//! The groups on the structure during a step: each group's load phase clock and sampling
//! (shared by every scheme and the lanes), and for RK4 its mode-shape values and load at the
//! step's start, middle and end, its SMD body state with the scheme's own part `B`, and the
//! active set that feeds and prunes them. The exact scheme keeps its walkers in columns
//! ([`crowd`](super::crowd)) with the same clock arithmetic.

use super::crest::Crest;
use super::vector::ModeVector;
use super::{BodyCoefficients, Group, LinearSystem, ModeCoefficients};
use crate::pedestrian::linear::Pacing;

/// Half-steps between exact re-evaluations of sin φ, cos φ for a constant pacing rate; in
/// between they advance by rotation (rounding drift stays below 1e-13).
const RESYNC_HALF_STEPS: u64 = 1024;

/// sin φ, cos φ of `group`'s load phase at half step `k` (t = k h/2), evaluated exactly.
#[inline]
pub(super) fn phase_at(group: &Group, k: u64, half_dt_s: f64) -> (f64, f64) {
    let tau = k as f64 * half_dt_s - group.enter_at_s;
    group.pacing.phase_rad(tau).sin_cos()
}

/// The rotation (sin, cos of 2π f_s h/2) that advances `group`'s phase by a half step, for a
/// constant pacing rate; None for a history, whose phase is evaluated at every half step.
pub(super) fn rotation(group: &Group, half_dt_s: f64) -> Option<(f64, f64)> {
    match &group.pacing {
        Pacing::Constant { fs_hz } => Some((std::f64::consts::TAU * fs_hz * half_dt_s).sin_cos()),
        Pacing::History(_) => None,
    }
}

/// True at the half steps where every clock re-evaluates its phase instead of rotating.
#[inline(always)]
pub(super) fn resyncs(k: u64) -> bool {
    k.is_multiple_of(RESYNC_HALF_STEPS)
}

/// (sin, cos) advanced by the rotation `(rs, rc)`.
#[inline(always)]
pub(super) fn rotate(sin: f64, cos: f64, (rs, rc): (f64, f64)) -> (f64, f64) {
    (sin * rc + cos * rs, cos * rc - sin * rs)
}

/// sin φ, cos φ of one group's load phase at successive half steps, t = k h/2.
pub(super) struct PhaseClock {
    k: u64,
    sin: f64,
    cos: f64,
    /// Rotation by 2π f_s h/2 for a constant rate, None for a history.
    rotation: Option<(f64, f64)>,
}

impl PhaseClock {
    /// The clock of `group` at half step `k`.
    pub(super) fn at(group: &Group, k: u64, half_dt_s: f64) -> Self {
        let (sin, cos) = phase_at(group, k, half_dt_s);
        Self {
            k,
            sin,
            cos,
            rotation: rotation(group, half_dt_s),
        }
    }

    /// sin φ, cos φ evaluated exactly at the current half step.
    fn resync(&mut self, group: &Group, half_dt_s: f64) {
        (self.sin, self.cos) = phase_at(group, self.k, half_dt_s);
    }

    /// Move to the next half step.
    #[inline(always)]
    pub(super) fn advance(&mut self, group: &Group, half_dt_s: f64) {
        self.k += 1;
        match self.rotation {
            Some(r) if !resyncs(self.k) => (self.sin, self.cos) = rotate(self.sin, self.cos, r),
            _ => self.resync(group, half_dt_s),
        }
    }
}

/// SMD body state of an active group: the state (u_p, u̇_p) of Eq. 12, the state of the
/// current RK4 stage, and `scheme`, what the time-stepping scheme keeps of its own.
pub(super) struct BodyState<B> {
    pub(super) damping_n_s_per_m: f64,
    pub(super) stiffness_n_per_m: f64,
    pub(super) inv_mass_per_kg: f64,
    pub(super) u_m: f64,
    pub(super) w_mps: f64,
    pub(super) stage_u_m: f64,
    pub(super) stage_w_mps: f64,
    /// The scheme's own part of the body state.
    pub(super) scheme: B,
    /// Largest |ü_p| while on the structure, read between the samples, m/s².
    pub(super) acceleration: Crest,
}

impl<B: Default> BodyState<B> {
    fn at_rest(b: BodyCoefficients) -> Self {
        Self {
            damping_n_s_per_m: b.damping_n_s_per_m,
            stiffness_n_per_m: b.stiffness_n_per_m,
            inv_mass_per_kg: 1.0 / b.mass_kg,
            u_m: 0.0,
            w_mps: 0.0,
            stage_u_m: 0.0,
            stage_w_mps: 0.0,
            scheme: B::default(),
            acceleration: Crest::default(),
        }
    }
}

/// A group on the structure during the current step.
pub(super) struct ActiveGroup<'a, V, B> {
    /// Position of the group in the input.
    index: usize,
    group: &'a Group,
    clock: PhaseClock,
    /// φ_i(x_p) at the step's start, middle and end; zero where the group is off.
    pub(super) phi: [V; 3],
    /// Load on the structure −N F_p(t) at the same instants (Eq. 3), N; zero where off.
    pub(super) force_n: [f64; 3],
    pub(super) on_at_start: bool,
    on_at_end: bool,
    pub(super) body: Option<BodyState<B>>,
}

impl<'a, V: ModeVector, B: Default> ActiveGroup<'a, V, B> {
    /// `group` entering the active set at half step `k` (a step start), body at rest.
    fn new(
        index: usize,
        group: &'a Group,
        k: u64,
        half_dt_s: f64,
        modes: &[ModeCoefficients],
    ) -> Self {
        let zeros = V::from_fn(modes.len(), |_| 0.0);
        let mut walker = Self {
            index,
            group,
            clock: PhaseClock::at(group, k, half_dt_s),
            phi: [zeros.clone(), zeros.clone(), zeros],
            force_n: [0.0; 3],
            on_at_start: false,
            on_at_end: false,
            body: group.body.map(BodyState::at_rest),
        };
        walker.on_at_start = walker.sample(0, half_dt_s, modes);
        walker
    }

    /// Fill input `slot` at the clock's half step; returns whether the group is on.
    #[inline(always)]
    fn sample(&mut self, slot: usize, half_dt_s: f64, modes: &[ModeCoefficients]) -> bool {
        let (on, force_n) = sample_at(
            self.group,
            &self.clock,
            half_dt_s,
            modes,
            self.phi[slot].values_mut(),
        );
        self.force_n[slot] = force_n;
        on
    }

    /// Sample the middle and the end of the step.
    #[inline(always)]
    pub(super) fn sample_step(&mut self, half_dt_s: f64, modes: &[ModeCoefficients]) {
        self.clock.advance(self.group, half_dt_s);
        self.sample(1, half_dt_s, modes);
        self.clock.advance(self.group, half_dt_s);
        self.on_at_end = self.sample(2, half_dt_s, modes);
    }
    /// The end inputs become the next step's start inputs.
    #[inline(always)]
    pub(super) fn next_step(&mut self) {
        self.phi.swap(0, 2);
        self.force_n.swap(0, 2);
        self.on_at_start = self.on_at_end;
    }

    fn body_max(&self) -> Option<f64> {
        self.body.as_ref().map(|b| b.acceleration.peak())
    }
}

/// `group`'s mode-shape values (into `phi`, per mode) and load −N F_p(t) at `clock`'s half
/// step, zero where it is off; and whether it is on.
#[inline(always)]
pub(super) fn sample_at(
    g: &Group,
    clock: &PhaseClock,
    half_dt_s: f64,
    modes: &[ModeCoefficients],
    phi: &mut [f64],
) -> (bool, f64) {
    let t_s = clock.k as f64 * half_dt_s;
    let on = t_s >= g.on_s && t_s <= g.off_s;
    if on {
        let x_m = g.x_start_m + g.velocity_mps * (t_s - g.on_s);
        for (v, mode) in phi.iter_mut().zip(modes) {
            *v = mode.table.value(x_m);
        }
        if g.mode_sign {
            phi.iter_mut().for_each(|v| *v = v.abs());
        }
        (on, -g.weight_n * g.load.factor(clock.sin, clock.cos))
    } else {
        phi.fill(0.0);
        (on, 0.0)
    }
}

/// The order in which `groups` enter the active set: by entry time, ties latest in the
/// input first (the order of the active set, and of the sums over it).
pub(super) fn activation_order(groups: &[Group]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..groups.len()).collect();
    order.sort_by(|&a, &b| groups[b].on_s.total_cmp(&groups[a].on_s));
    order.reverse();
    order
}

/// The groups not yet on at a run's start, latest entry first so that the next one to enter
/// is last, and every group's body peak so far (None for MF): where an active set starts.
pub(super) fn feed(groups: &[Group]) -> (Vec<usize>, Vec<Option<f64>>) {
    let mut pending = activation_order(groups);
    pending.reverse();
    (
        pending,
        groups.iter().map(|g| g.body.map(|_| 0.0)).collect(),
    )
}

/// The groups on the structure during the current step: fed from the groups not yet on, in
/// entry order, and pruned once a group has left, keeping its body peak.
pub(super) struct ActiveSet<'a, V, B> {
    groups: &'a [Group],
    /// Groups not yet on, latest entry first so the next one to enter is last.
    pending: Vec<usize>,
    pub(super) active: Vec<ActiveGroup<'a, V, B>>,
    /// Earliest exit among the active groups, s.
    retire_after_s: f64,
    body_max: Vec<Option<f64>>,
}

impl<'a, V: ModeVector, B: Default> ActiveSet<'a, V, B> {
    pub(super) fn new(model: &'a LinearSystem) -> Self {
        let groups = &model.groups[..];
        let (pending, body_max) = feed(groups);
        Self {
            groups,
            pending,
            active: Vec::new(),
            retire_after_s: f64::INFINITY,
            body_max,
        }
    }

    /// Make the set that of the step starting at half step `k`: drop the groups that left
    /// before its start, add those that enter by its end (inputs sampled at its start).
    #[inline(always)]
    pub(super) fn update(&mut self, k: u64, half_dt_s: f64, modes: &[ModeCoefficients]) {
        let t_s = k as f64 * half_dt_s;
        if self.retire_after_s < t_s {
            let body_max = &mut self.body_max;
            self.active.retain(|w| {
                let on = w.group.off_s >= t_s;
                if !on {
                    body_max[w.index] = w.body_max();
                }
                on
            });
            self.retire_after_s = self
                .active
                .iter()
                .map(|w| w.group.off_s)
                .fold(f64::INFINITY, f64::min);
        }
        let step_end_s = (k + 2) as f64 * half_dt_s;
        while let Some(&i) = self.pending.last()
            && self.groups[i].on_s <= step_end_s
        {
            self.pending.pop();
            let group = &self.groups[i];
            self.active
                .push(ActiveGroup::new(i, group, k, half_dt_s, modes));
            self.retire_after_s = self.retire_after_s.min(group.off_s);
        }
    }

    /// Largest |ü_p| of every group (None for MF), in input order.
    pub(super) fn body_max(mut self) -> Vec<Option<f64>> {
        for w in &self.active {
            self.body_max[w.index] = w.body_max();
        }
        self.body_max
    }
}
