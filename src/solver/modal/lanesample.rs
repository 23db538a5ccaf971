//! The lanes' sampler: one group slot's load phase, position, mode-shape values and load for
//! all `W` lanes at once, each lane a different run's group. Every lane does what
//! [`PhaseClock::advance`](super::groups::PhaseClock) and [`sample_at`](super::groups::sample_at)
//! do for its group, the same operations in the same order and resyncing at the same half
//! steps, so its samples are the scalar path's bits; over `[f64; W]` the rotations and
//! interpolations of the lanes run side by side instead of one lane's chain after another's.

use super::groups::{phase_at, resyncs, rotate, rotation};
use super::lanevec::{Lanes, Mask};
use super::{Group, LinearSystem};
use crate::structure::{ShapeTable, TableLanes};

/// One sample of a slot in every lane: φ per mode, the load, and whether the group is on.
pub(super) struct LaneSample<const M: usize, const W: usize> {
    pub(super) phi: [Lanes<W>; M],
    pub(super) force: Lanes<W>,
    pub(super) on: Mask<W>,
}

/// The sampling state of one group slot across the lanes.
pub(super) struct LaneSampler<'a, const M: usize, const W: usize> {
    group: [&'a Group; W],
    /// Per mode, each lane's shape table.
    tables: [TableLanes<'a, W>; M],
    on_s: Lanes<W>,
    off_s: Lanes<W>,
    x_start_m: Lanes<W>,
    velocity_mps: Lanes<W>,
    neg_weight_n: Lanes<W>,
    mean: Lanes<W>,
    /// Per harmonic (DLF_i cos θ_i, DLF_i sin θ_i), (0, 0) past a lane's own harmonics: a
    /// zero term adds ±0 to a sum that starts at 1 or +0 and so is never −0, which leaves
    /// it unchanged (as the crowd columns pad theirs).
    terms: Vec<[Lanes<W>; 2]>,
    /// Lanes whose load acts through |φ|.
    signed: Mask<W>,
    any_signed: bool,
    /// The half-step rotation of each lane's constant rate, (0, 1) for a history.
    rot_sin: Lanes<W>,
    rot_cos: Lanes<W>,
    /// Lanes with a pacing history, whose phase is evaluated at every half step.
    history: Mask<W>,
    any_history: bool,
    sin: Lanes<W>,
    cos: Lanes<W>,
}

impl<'a, const M: usize, const W: usize> LaneSampler<'a, M, W> {
    /// The sampler of the slot whose group is `group[l]` in lane `l` (a run of `models[l]`).
    pub(super) fn new(group: [&'a Group; W], models: &[&'a LinearSystem; W], half: f64) -> Self {
        let of = |f: fn(&Group) -> f64| Lanes::from_fn(|l| f(group[l]));
        let harmonics = group
            .iter()
            .map(|g| g.load.parts().1.len())
            .max()
            .unwrap_or(0);
        let terms = (0..harmonics)
            .map(|h| {
                let term = |l: usize| {
                    group[l]
                        .load
                        .parts()
                        .1
                        .get(h)
                        .copied()
                        .unwrap_or((0.0, 0.0))
                };
                [Lanes::from_fn(|l| term(l).0), Lanes::from_fn(|l| term(l).1)]
            })
            .collect();
        let rotations: [Option<(f64, f64)>; W] = std::array::from_fn(|l| rotation(group[l], half));
        let (rot_sin, rot_cos) = (
            Lanes::from_fn(|l| rotations[l].map_or(0.0, |r| r.0)),
            Lanes::from_fn(|l| rotations[l].map_or(1.0, |r| r.1)),
        );
        let history: Mask<W> = rotations.map(|r| r.is_none());
        let signed: Mask<W> = group.map(|g| g.mode_sign);
        LaneSampler {
            group,
            tables: std::array::from_fn(|i| ShapeTable::lanes(models.map(|m| &m.modes[i].table))),
            on_s: of(|g| g.on_s),
            off_s: of(|g| g.off_s),
            x_start_m: of(|g| g.x_start_m),
            velocity_mps: of(|g| g.velocity_mps),
            neg_weight_n: of(|g| -g.weight_n),
            mean: of(|g| g.load.parts().0),
            terms,
            signed,
            any_signed: signed.contains(&true),
            rot_sin,
            rot_cos,
            history,
            any_history: history.contains(&true),
            sin: Lanes::splat(0.0),
            cos: Lanes::splat(1.0),
        }
    }

    /// Set lane `l`'s clock to half step `k`, as [`PhaseClock::at`](super::groups::PhaseClock::at).
    pub(super) fn enter(&mut self, l: usize, k: u64, half: f64) {
        (self.sin.0[l], self.cos.0[l]) = phase_at(self.group[l], k, half);
    }

    /// Move the clocks of the lanes `live` to half step `k` from `k − 1`: by rotation, or
    /// evaluated exactly where [`PhaseClock::advance`](super::groups::PhaseClock) would
    /// (a resync step, or a history). Other lanes rotate too, harmlessly: their clocks are
    /// set again when their group enters.
    #[inline(always)]
    pub(super) fn advance(&mut self, k: u64, half: f64, live: &Mask<W>) {
        let resync_all = resyncs(k);
        if !resync_all {
            for l in 0..W {
                (self.sin.0[l], self.cos.0[l]) = rotate(
                    self.sin.0[l],
                    self.cos.0[l],
                    (self.rot_sin.0[l], self.rot_cos.0[l]),
                );
            }
        }
        if resync_all || self.any_history {
            for (l, &live) in live.iter().enumerate() {
                if live && (resync_all || self.history[l]) {
                    self.enter(l, k, half);
                }
            }
        }
    }

    /// The sample at time `t_s` (the clocks' half step) in the lanes `live`, zero in the
    /// others, as [`sample_at`](super::groups::sample_at) gives it per lane.
    #[inline(always)]
    pub(super) fn sample(&self, t_s: f64, live: &Mask<W>) -> LaneSample<M, W> {
        let mut on = [false; W];
        for l in 0..W {
            on[l] = live[l] && t_s >= self.on_s.0[l] && t_s <= self.off_s.0[l];
        }
        let x_m = self.x_start_m + self.velocity_mps * (Lanes::splat(t_s) - self.on_s);
        let zero = Lanes::splat(0.0);
        let mut phi = [zero; M];
        for (p, table) in phi.iter_mut().zip(&self.tables) {
            let mut v = Lanes(table.values(&x_m.0));
            if self.any_signed {
                v = v.select(&self.signed, v.abs());
            }
            *p = zero.select(&on, v);
        }
        let force = zero.select(&on, self.neg_weight_n * self.harmonic_sum());
        LaneSample { phi, force, on }
    }

    /// 1 + Σ_i DLF_i sin(i φ − θ_i) per lane, as
    /// [`HarmonicSum::factor`](crate::pedestrian::linear::HarmonicSum::factor) sums it.
    #[inline(always)]
    fn harmonic_sum(&self) -> Lanes<W> {
        let two = Lanes::splat(2.0);
        let cos_phi = self.cos;
        let (mut s_prev, mut c_prev) = (Lanes::splat(0.0), Lanes::splat(1.0));
        let (mut s, mut c) = (self.sin, cos_phi);
        let mut sum = self.mean;
        for [a, b] in &self.terms {
            sum += *a * s - *b * c;
            let (s_next, c_next) = (two * cos_phi * s - s_prev, two * cos_phi * c - c_prev);
            (s_prev, c_prev, s, c) = (s, c, s_next, c_next);
        }
        sum
    }
}
