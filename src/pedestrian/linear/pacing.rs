//! Pacing rate f_s of a linear pedestrian, constant or a measured history ("step losing",
//! Sections 4.1.1–4.1.2), and the load phase φ(τ) = 2π ∫₀^τ f_s dτ' (docs/models.md
//! "Moving force").
//! τ is the pedestrian's own time, τ = t − enter_at.

use std::f64::consts::TAU;
use std::sync::Arc;

/// How fast a pedestrian steps.
#[derive(Clone, Debug, PartialEq)]
pub enum Pacing {
    /// Constant step frequency f_s, Hz.
    Constant {
        /// Step frequency, Hz.
        fs_hz: f64,
    },
    /// Piecewise-linear f_s(τ), constant beyond the ends; one table shared by every run.
    History(Arc<PacingHistory>),
}

impl Pacing {
    /// Step frequency at pedestrian time τ, Hz.
    pub fn rate_hz(&self, tau_s: f64) -> f64 {
        match self {
            Pacing::Constant { fs_hz } => *fs_hz,
            Pacing::History(h) => h.rate_hz(tau_s),
        }
    }

    /// Load phase φ(τ) = 2π ∫₀^τ f_s, rad; negative before the pedestrian enters.
    pub fn phase_rad(&self, tau_s: f64) -> f64 {
        match self {
            Pacing::Constant { fs_hz } => TAU * fs_hz * tau_s,
            Pacing::History(h) => h.phase_rad(tau_s),
        }
    }

    /// Checks the rate is positive and finite.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            Pacing::Constant { fs_hz } => check_rate(*fs_hz),
            Pacing::History(_) => Ok(()),
        }
    }
}

fn check_rate(fs_hz: f64) -> Result<(), String> {
    if fs_hz.is_finite() && fs_hz > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "step frequency must be positive and finite, got {fs_hz} Hz"
        ))
    }
}

/// A pacing-rate history (τ_s, f_s in Hz) with its phase integral precomputed, so the phase
/// at any time costs one binary search.
#[derive(Clone, Debug, PartialEq)]
pub struct PacingHistory {
    points: Vec<(f64, f64)>,
    /// 2π ∫ f_s from the first point to each point, rad.
    cumulative_rad: Vec<f64>,
    /// Phase at the first point measured from τ = 0, rad.
    offset_rad: f64,
}

/// Why a pacing history was refused, and at which of its points (0-based), so a caller can
/// point at the row of its table.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct PacingError {
    /// Index of the offending point (0 for an empty history).
    pub point: usize,
    /// What is wrong.
    pub message: String,
}

impl PacingHistory {
    /// Build from (τ_s, f_s in Hz) points with strictly increasing times and positive rates.
    pub fn new(points: Vec<(f64, f64)>) -> Result<Self, PacingError> {
        let fail = |point: usize, message: String| Err(PacingError { point, message });
        if points.is_empty() {
            return fail(0, "pacing history needs at least one (t, fs) point".into());
        }
        for (i, &(t, f)) in points.iter().enumerate() {
            if !t.is_finite() {
                return fail(i, format!("pacing history time must be finite, got {t} s"));
            }
            if let Err(e) = check_rate(f) {
                return fail(i, format!("pacing history at t = {t} s: {e}"));
            }
        }
        if let Some(i) = points.windows(2).position(|w| w[1].0 <= w[0].0) {
            return fail(
                i + 1,
                format!(
                    "pacing history times must increase strictly: {} s follows {} s",
                    points[i + 1].0,
                    points[i].0
                ),
            );
        }
        let mut cumulative_rad = Vec::with_capacity(points.len());
        let mut acc = 0.0;
        cumulative_rad.push(acc);
        for w in points.windows(2) {
            acc += TAU * 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0);
            cumulative_rad.push(acc);
        }
        let mut history = Self {
            points,
            cumulative_rad,
            offset_rad: 0.0,
        };
        history.offset_rad = -history.phase_from_first(0.0);
        Ok(history)
    }

    /// The (τ_s, f_s) points as given.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }

    fn rate_hz(&self, tau_s: f64) -> f64 {
        let i = self.points.partition_point(|p| p.0 <= tau_s);
        if i == 0 {
            self.points[0].1
        } else if i == self.points.len() {
            self.points[i - 1].1
        } else {
            let (t0, f0) = self.points[i - 1];
            let (t1, f1) = self.points[i];
            f0 + (f1 - f0) * (tau_s - t0) / (t1 - t0)
        }
    }

    fn phase_rad(&self, tau_s: f64) -> f64 {
        self.phase_from_first(tau_s) + self.offset_rad
    }

    /// 2π ∫ f_s from the first point to τ (negative before it): the segment's trapezoid.
    fn phase_from_first(&self, tau_s: f64) -> f64 {
        let i = self.points.partition_point(|p| p.0 <= tau_s);
        if i == 0 {
            let (t0, f0) = self.points[0];
            return TAU * f0 * (tau_s - t0);
        }
        let (t0, f0) = self.points[i - 1];
        let f = self.rate_hz(tau_s);
        self.cumulative_rad[i - 1] + TAU * 0.5 * (f0 + f) * (tau_s - t0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_phase() {
        let p = Pacing::Constant { fs_hz: 1.56 };
        assert!((p.phase_rad(2.0) - TAU * 3.12).abs() < 1e-12);
    }

    /// A ramp 1.5 → 1.7 Hz over 0–10 s: φ(10) = 2π · 16 (trapezoid exact for linear f_s).
    #[test]
    fn history_phase_integrates_ramp() {
        let h = Pacing::History(Arc::new(
            PacingHistory::new(vec![(0.0, 1.5), (10.0, 1.7)]).unwrap(),
        ));
        assert!((h.phase_rad(10.0) - TAU * 16.0).abs() < 1e-9);
        assert!((h.phase_rad(5.0) - TAU * (7.5 + 0.5 * 0.1 * 5.0)).abs() < 1e-9);
        assert!((h.rate_hz(5.0) - 1.6).abs() < 1e-12);
        // constant beyond the ends
        assert!((h.phase_rad(12.0) - TAU * (16.0 + 3.4)).abs() < 1e-9);
        assert!((h.phase_rad(-1.0) + TAU * 1.5).abs() < 1e-9);
    }

    /// The phase is measured from τ = 0 even when the history starts later.
    #[test]
    fn history_starting_late_is_zero_at_entry() {
        let h = PacingHistory::new(vec![(2.0, 2.0), (4.0, 2.0)]).unwrap();
        assert!(h.phase_rad(0.0).abs() < 1e-12);
        assert!((h.phase_rad(3.0) - TAU * 6.0).abs() < 1e-9);
    }

    #[test]
    fn bad_histories_are_rejected() {
        assert!(PacingHistory::new(vec![]).is_err());
        assert_eq!(
            PacingHistory::new(vec![(0.0, 1.5), (0.0, 1.6)])
                .unwrap_err()
                .point,
            1
        );
        assert!(PacingHistory::new(vec![(0.0, -1.5)]).is_err());
        assert!(Pacing::Constant { fs_hz: 0.0 }.validate().is_err());
    }
}
