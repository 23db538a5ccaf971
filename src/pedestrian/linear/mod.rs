//! Linear pedestrians: the moving force (MF, Eqs. 3–6) and the spring–mass–damper (SMD) body
//! of Pfeil et al. (2014) (Eqs. 9–12), walking at constant speed along a structure.
//!
//! Sign convention (docs/models.md "Axes and signs"): the force F(t) of Eq. 3 is the ground
//! reaction on the pedestrian, upward; the structure carries its reaction, −F(t), downward.

mod dlf;
mod pacing;
mod smd;

pub use dlf::DlfLaw;
pub use pacing::{Pacing, PacingError, PacingHistory};
pub use smd::{RangedSet, SmdBody, SmdLaw};

use super::G;
use crate::structure::Direction;
use std::f64::consts::FRAC_PI_2;

/// One Fourier term of the walking load, Eq. 3: W · DLF_i · sin(i φ − θ_i).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Harmonic {
    /// Dynamic load factor DLF_i (fraction of the weight W, Eq. 5).
    pub dlf: f64,
    /// Phase lag θ_i relative to the first harmonic, rad.
    pub phase_rad: f64,
}

impl Harmonic {
    /// The usual phase of harmonic `order` (1-based): θ_1 = 0, θ_2 = θ_3 = … = π/2 (Eq. 3).
    pub fn default_phase_rad(order: usize) -> f64 {
        if order <= 1 { 0.0 } else { FRAC_PI_2 }
    }

    /// Advance the load's phase by φ0: sin(i (φ + φ0) − θ_i), i.e. θ_i becomes θ_i − i φ0
    /// (a member of a group walking out of step with the others).
    pub fn advance(harmonics: &mut [Harmonic], phase0_rad: f64) {
        for (i, h) in harmonics.iter_mut().enumerate() {
            h.phase_rad -= (i + 1) as f64 * phase0_rad;
        }
    }

    /// Harmonics 1, 2, … with the given DLFs and the default phases of Eq. 3.
    pub fn with_default_phases(dlfs: &[f64]) -> Vec<Harmonic> {
        dlfs.iter()
            .enumerate()
            .map(|(i, &dlf)| Harmonic {
                dlf,
                phase_rad: Self::default_phase_rad(i + 1),
            })
            .collect()
    }
}

/// The dimensionless load shape 1 + Σ_i DLF_i sin(i φ − θ_i) of Eq. 3, prepared so it can be
/// evaluated from sin φ and cos φ alone (the solver advances those by rotation, not `sin`).
#[derive(Clone, Debug, PartialEq)]
pub struct HarmonicSum {
    /// The static part: 1 (the walker's weight, Eq. 3) or 0 (a code's zero-mean harmonic load).
    mean: f64,
    /// (DLF_i cos θ_i, DLF_i sin θ_i) for i = 1, 2, …
    terms: Vec<(f64, f64)>,
}

impl HarmonicSum {
    /// Prepare `harmonics` (harmonic i + 1 at index i).
    pub fn new(harmonics: &[Harmonic]) -> Self {
        let terms = harmonics
            .iter()
            .map(|h| {
                let (s, c) = h.phase_rad.sin_cos();
                (h.dlf * c, h.dlf * s)
            })
            .collect();
        Self { mean: 1.0, terms }
    }

    /// Σ_i DLF_i sin(i φ − θ_i) without the static weight: the zero-mean harmonic load of the
    /// design codes (HiVoSS, Sétra, UK NA).
    pub fn zero_mean(harmonics: &[Harmonic]) -> Self {
        Self {
            mean: 0.0,
            ..Self::new(harmonics)
        }
    }

    /// The static part and the terms (DLF_i cos θ_i, DLF_i sin θ_i), for a solver that
    /// evaluates many walkers' sums side by side with the same operations as [`Self::factor`].
    pub fn parts(&self) -> (f64, &[(f64, f64)]) {
        (self.mean, &self.terms)
    }

    /// 1 + Σ_i DLF_i sin(i φ − θ_i) given (sin φ, cos φ); multiple angles by the Chebyshev
    /// recurrence sin((i+1)φ) = 2 cos φ sin(iφ) − sin((i−1)φ), likewise for cos.
    #[inline]
    pub fn factor(&self, sin_phi: f64, cos_phi: f64) -> f64 {
        let (mut s_prev, mut c_prev) = (0.0, 1.0);
        let (mut s, mut c) = (sin_phi, cos_phi);
        let mut sum = self.mean;
        for &(a, b) in &self.terms {
            sum += a * s - b * c;
            let (s_next, c_next) = (2.0 * cos_phi * s - s_prev, 2.0 * cos_phi * c - c_prev);
            (s_prev, c_prev, s, c) = (s, c, s_next, c_next);
        }
        sum
    }
}

/// What the pedestrian is besides the load it applies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Body {
    /// Moving force only: the body parameters of Eq. 17 are null (Sec. 3.1).
    Force,
    /// Moving force plus an SMD body coupled to the surface (Eqs. 11–12).
    Smd(SmdBody),
    /// Moving force as the design codes and peers (DynSys) apply it, no body: the load
    /// conventions of [`CodeLoad`].
    CodeForce(CodeLoad),
}

/// How a code load differs from Eq. 3 as a walker applies it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CodeLoad {
    /// Drop the static weight: W Σ DLF_i sin(i φ − θ_i) (the HiVoSS, Sétra and UK NA loads are
    /// zero-mean harmonics).
    pub zero_mean: bool,
    /// Apply the load in the sign of each mode, |φ_i(x)| instead of φ_i(x), so that it always
    /// works with the mode as the codes intend; the response is still read with the signed
    /// shape.
    pub mode_sign: bool,
}

/// A group of `count` identical, fully synchronised pedestrians at one point, walking at
/// constant speed: one oscillator with N·m_p, N·c_p, N·k_p carrying N·F (docs/models.md "SMD").
#[derive(Clone, Debug, PartialEq)]
pub struct LinearPedestrian {
    /// Total mass M of one pedestrian (W = M g, Eq. 3), kg.
    pub mass_kg: f64,
    /// Number N of synchronised pedestrians in the group (≥ 1).
    pub count: u32,
    /// Time the group steps onto the structure at `x0_m`, s.
    pub enter_at_s: f64,
    /// Position along the path at `enter_at_s`, m (0 = the entrance).
    pub x0_m: f64,
    /// The end it enters at; positions here are along its own path (x = s forward,
    /// x = L − s backward, where the solver reads mode shapes).
    pub direction: Direction,
    /// Walking speed v ≥ 0, m/s; 0 holds the group at `x0_m` (used for closed-form checks).
    pub speed_mps: f64,
    /// Step frequency, constant or a history in the group's own time τ = t − enter_at.
    pub pacing: Pacing,
    /// Load harmonics of Eq. 3 (harmonic i + 1 at index i).
    pub harmonics: Vec<Harmonic>,
    /// Force only, or with an SMD body.
    pub body: Body,
}

impl LinearPedestrian {
    /// Weight of the whole group N·M·g, N.
    pub fn weight_n(&self) -> f64 {
        f64::from(self.count) * self.mass_kg * G
    }

    /// Ground reaction force N·F(t) on the group (Eq. 3, upward), N, at global time t;
    /// the phase runs from the group's entry.
    pub fn force_n(&self, t_s: f64) -> f64 {
        let (s, c) = self.pacing.phase_rad(t_s - self.enter_at_s).sin_cos();
        self.weight_n() * self.load().factor(s, c)
    }

    /// The load shape of Eq. 3, without its static part for a zero-mean [`CodeLoad`].
    pub fn load(&self) -> HarmonicSum {
        match self.body {
            Body::CodeForce(CodeLoad {
                zero_mean: true, ..
            }) => HarmonicSum::zero_mean(&self.harmonics),
            _ => HarmonicSum::new(&self.harmonics),
        }
    }

    /// True if the load acts in the sign of each mode ([`CodeLoad::mode_sign`]).
    pub fn in_mode_sign(&self) -> bool {
        matches!(
            self.body,
            Body::CodeForce(CodeLoad {
                mode_sign: true,
                ..
            })
        )
    }

    /// s(t) = x0 + v (t − enter_at) along its own path, m.
    pub fn position_m(&self, t_s: f64) -> f64 {
        self.x0_m + self.speed_mps * (t_s - self.enter_at_s)
    }

    /// (t_on, t_off): the group loads a path of `length_m` while t_on ≤ t ≤ t_off, s;
    /// t_off is infinite for a group standing still.
    pub fn on_interval_s(&self, length_m: f64) -> (f64, f64) {
        let t_off = if self.speed_mps > 0.0 {
            self.enter_at_s + (length_m - self.x0_m) / self.speed_mps
        } else {
            f64::INFINITY
        };
        (self.enter_at_s, t_off)
    }

    /// Checks the inputs on a path of `length_m`: positive mass and count, finite times,
    /// 0 ≤ x0 ≤ L, v ≥ 0, finite DLFs and phases, a valid pacing and body.
    pub fn validate(&self, length_m: f64) -> Result<(), String> {
        if !(self.mass_kg.is_finite() && self.mass_kg > 0.0) {
            return Err(format!(
                "pedestrian mass must be positive, got {} kg",
                self.mass_kg
            ));
        }
        if self.count == 0 {
            return Err("pedestrian count must be at least 1".into());
        }
        if !(self.enter_at_s.is_finite() && self.enter_at_s >= 0.0) {
            return Err(format!("enter_at must be ≥ 0 s, got {} s", self.enter_at_s));
        }
        if !(self.x0_m >= 0.0 && self.x0_m <= length_m) {
            return Err(format!(
                "start position {} m is outside the path 0–{length_m} m",
                self.x0_m
            ));
        }
        if !(self.speed_mps.is_finite() && self.speed_mps >= 0.0) {
            return Err(format!(
                "walking speed must be ≥ 0 m/s, got {} m/s",
                self.speed_mps
            ));
        }
        if let Some(h) = self
            .harmonics
            .iter()
            .find(|h| !(h.dlf.is_finite() && h.phase_rad.is_finite()))
        {
            return Err(format!("harmonic DLF and phase must be finite, got {h:?}"));
        }
        self.pacing.validate()?;
        match &self.body {
            Body::Force | Body::CodeForce(_) => Ok(()),
            Body::Smd(b) => b.validate(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn walker(harmonics: Vec<Harmonic>) -> LinearPedestrian {
        LinearPedestrian {
            mass_kg: 80.0,
            count: 2,
            enter_at_s: 1.0,
            x0_m: 0.0,
            direction: Direction::Forward,
            speed_mps: 1.404,
            pacing: Pacing::Constant { fs_hz: 1.56 },
            harmonics,
            body: Body::Force,
        }
    }

    /// Eq. 3 with θ_2 = π/2, evaluated directly, against the recurrence in HarmonicSum.
    #[test]
    fn force_matches_eq3() {
        let p = walker(Harmonic::with_default_phases(&[0.4, 0.1, 0.1]));
        for t in [1.0, 1.3, 2.77, 10.0] {
            let phi = TAU * 1.56 * (t - 1.0);
            let direct = 2.0
                * 80.0
                * G
                * (1.0
                    + 0.4 * phi.sin()
                    + 0.1 * (2.0 * phi - FRAC_PI_2).sin()
                    + 0.1 * (3.0 * phi - FRAC_PI_2).sin());
            assert!((p.force_n(t) - direct).abs() < 1e-9, "t = {t}");
        }
    }

    #[test]
    fn on_interval_and_validation() {
        let p = walker(vec![]);
        let (on, off) = p.on_interval_s(63.0);
        assert_eq!(on, 1.0);
        assert!((off - (1.0 + 63.0 / 1.404)).abs() < 1e-12);
        assert!(p.validate(63.0).is_ok());
        let standing = LinearPedestrian {
            speed_mps: 0.0,
            x0_m: 30.0,
            ..p.clone()
        };
        assert_eq!(standing.on_interval_s(63.0).1, f64::INFINITY);
        assert!(
            LinearPedestrian {
                x0_m: 70.0,
                ..p.clone()
            }
            .validate(63.0)
            .is_err()
        );
        assert!(
            LinearPedestrian {
                count: 0,
                ..p.clone()
            }
            .validate(63.0)
            .is_err()
        );
        assert!(
            LinearPedestrian {
                speed_mps: -1.0,
                ..p
            }
            .validate(63.0)
            .is_err()
        );
    }
}
