//! The default time step: the largest step whose expected error, against RK4 at a tenth of
//! it, stays within a tolerance on the peak and RMS acceleration (docs/models.md "Default
//! step", which derives the bounds and gives the measured errors).
//!
//! Each term is taken at the frequency it concerns, ω = 2π f:
//! - the peak, read between samples by a parabola through the three samples around each
//!   sampled crest (`metrics::structural::interpolated_peak`), misses at most 3 (ω h)⁴/128 of
//!   a sinusoid, at the run's highest response frequency f_r (the largest of its highest
//!   mode, its stiffest SMD body √(k_p/m_p)/2π and its highest load harmonic, order × the
//!   fastest pacing rate);
//! - RK4: its amplitude error (ω h)⁴/144 per radian over the ≈ 1/(2ζ) radians a resonant
//!   response remembers, (ω h)⁴/144 · 1/(2 ζ_min), at f_r;
//! - exact propagators: a term held linear over a step is off by (ω h)²/12 in amplitude: the
//!   SMD coupling at the coupled frequency f_c (the largest of the highest mode and the
//!   stiffest body: what the bodies and the modes they couple move at), and with `exact` the
//!   load at its highest harmonic f_l; the quadratic hold of the load is off by (ω h)⁴/2880
//!   at f_l.

use super::Integrator;
use crate::pedestrian::linear::{Body, LinearPedestrian, Pacing};
use crate::structure::Structure;
use std::f64::consts::TAU;

/// Default tolerance: peak and RMS within 0.1 % of RK4 at dt/10.
pub const DEFAULT_TOLERANCE: f64 = 1e-3;

/// The steps the default takes, s: the rule's step rounded down to one of these (times a
/// power of ten), so runs of a scenario with nearby parameters share their step and their
/// samples fall on round times.
const LADDER: [f64; 6] = [1.0, 1.25, 2.0, 2.5, 4.0, 5.0];

/// Largest default step, s: beyond it a crossing's entry and exit are resolved too coarsely
/// for the window and the running RMS.
const MAX_DEFAULT_DT_S: f64 = 0.01;

/// What bounds a run's step: the frequencies of its response, its load and its SMD coupling,
/// and its damping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepBounds {
    /// Highest of the modes, the SMD bodies and the load harmonics, Hz: the peak's and RK4's.
    pub frequency_hz: f64,
    /// Highest load harmonic, Hz: the load hold's.
    pub load_hz: f64,
    /// Highest of the modes and the SMD bodies when any group has an SMD body, Hz: the
    /// coupling's (held linear over a step); None without SMD bodies.
    pub coupled_hz: Option<f64>,
    /// Smallest modal damping ratio (bounds how long RK4's error accumulates).
    pub damping_ratio: f64,
}

impl StepBounds {
    /// The bounds of `pedestrians` on `structure`.
    pub fn of(structure: &Structure, pedestrians: &[LinearPedestrian]) -> Self {
        let mode_hz = structure
            .modes
            .iter()
            .map(|m| m.frequency_hz)
            .fold(0.0, f64::max);
        let mut load_hz = 0.0_f64;
        let mut coupled_hz: Option<f64> = None;
        for p in pedestrians {
            let fs_hz = match &p.pacing {
                Pacing::Constant { fs_hz } => *fs_hz,
                Pacing::History(h) => h.points().iter().map(|&(_, f)| f).fold(0.0, f64::max),
            };
            load_hz = load_hz.max(fs_hz * p.harmonics.len() as f64);
            if let Body::Smd(b) = p.body {
                let body_hz = (b.stiffness_n_per_m / b.mass_kg).sqrt() / TAU;
                coupled_hz = Some(coupled_hz.unwrap_or(mode_hz).max(body_hz));
            }
        }
        let frequency_hz = mode_hz.max(load_hz).max(coupled_hz.unwrap_or(0.0));
        let damping_ratio = structure
            .modes
            .iter()
            .map(|m| m.damping_ratio)
            .fold(f64::INFINITY, f64::min);
        Self {
            frequency_hz,
            load_hz,
            coupled_hz,
            damping_ratio,
        }
    }

    /// Expected relative error of peak and RMS with `integrator` at `dt_s` against RK4 at
    /// dt/10 (module docs): the interpolated peak's term plus the scheme's own.
    pub fn expected_error(&self, integrator: Integrator, dt_s: f64) -> f64 {
        let wh = |hz: f64| TAU * hz * dt_s;
        let linear = |hz: f64| wh(hz) * wh(hz) / 12.0;
        let peak = 3.0 * wh(self.frequency_hz).powi(4) / 128.0;
        let coupling = self.coupled_hz.map_or(0.0, linear);
        let scheme = match integrator {
            Integrator::Rk4 => {
                wh(self.frequency_hz).powi(4) / 144.0 / (2.0 * self.damping_ratio.max(1e-3))
            }
            Integrator::Exact => linear(self.load_hz) + coupling,
            Integrator::ExactQuadratic => wh(self.load_hz).powi(4) / 2880.0 + coupling,
        };
        peak + scheme
    }

    /// The largest step of the ladder, up to 10 ms, whose [`expected_error`](Self::expected_error)
    /// with `integrator` stays within `tolerance`.
    pub fn default_step(&self, integrator: Integrator, tolerance: f64) -> f64 {
        let mut decade = MAX_DEFAULT_DT_S;
        loop {
            for &rung in LADDER.iter().rev() {
                let dt_s = rung * decade;
                if dt_s <= MAX_DEFAULT_DT_S && self.expected_error(integrator, dt_s) <= tolerance {
                    return dt_s;
                }
            }
            decade /= 10.0;
            if decade < 1e-9 {
                return 10.0 * decade;
            }
        }
    }
}
