//! The default time step: the largest step whose expected error, against RK4 at a tenth of
//! it, stays within a tolerance on the peak and RMS acceleration and the SMD body peak
//! (docs/models.md "Default step", which derives the bounds and gives the measured errors).
//!
//! Each term is taken at the frequency it concerns, ω = 2π f:
//! - the peak, read between samples by a quartic through the five samples around each
//!   sampled crest (`metrics::structural::interpolated_peak`, and the body peak likewise),
//!   misses at most 5 (ω h)⁶/1024 of a sinusoid, at the run's highest response frequency f_r
//!   (the largest of its highest mode, its stiffest SMD body √(k_p/m_p)/2π and its highest
//!   load harmonic, order × the fastest pacing rate);
//! - the RMS and the 1-s RMS integrate a² from edge to edge, its whole steps by the midpoint
//!   rule with the Euler–Maclaurin end correction: they miss the integral over a second by
//!   at most (17/5760) (2 ω h)³ h / 1 s at the deck's highest frequency (mode or load
//!   harmonic), a² oscillating at twice it;
//! - RK4: its amplitude error (ω h)⁴/144 per radian over the ≈ 1/(2ζ) radians a resonant
//!   response remembers, (ω h)⁴/144 · 1/(2 ζ_min), at f_r;
//! - exact propagators: a term held linear over a step is off by (ω h)²/12 in amplitude, the
//!   load at its highest harmonic f_l with `exact`; a term held quadratic through the step's
//!   start, middle and end is off by (ω h)⁴/960 (the load at f_l with `exact_quadratic`);
//! - the SMD coupling, held as the load is in both the modes and the bodies
//!   ([`CouplingError`]): each body's interaction force is off by e (ω² + ω_b² + 2 i ζ_b ω_b ω)/ω²
//!   at a deck motion of frequency ω, e the hold's own error ((ω h)²/12 linear, (ω h)⁴/960
//!   quadratic), which moves each mode's resonance; the largest amplitude error that moves,
//!   over every frequency a load could drive, is the structure's term, and the body peak adds
//!   its own share e |ω_b² + 2 i ζ_b ω_b ω|/ω² to it.

use super::Integrator;
use crate::pedestrian::linear::{Body, LinearPedestrian, Pacing};
use crate::structure::{Mode, ModeShape, Structure};
use nalgebra::Complex;
use std::f64::consts::TAU;

/// Default tolerance: peak and RMS within 0.1 % of RK4 at dt/10.
pub const DEFAULT_TOLERANCE: f64 = 1e-3;

/// The steps the default takes, s: the rule's step rounded down to one of these (times a
/// power of ten), so runs of a scenario with nearby parameters share their step and their
/// samples fall on round times (each divides a second). 8 closes the gap from 5 to 10 ms,
/// where a 7.6 Hz mode's peak read by the parabola of session 11 (1.2e-3 at 10 ms) took 5 ms,
/// 1.6× the steps of 8 ms (5.0e-4).
const LADDER: [f64; 7] = [1.0, 1.25, 2.0, 2.5, 4.0, 5.0, 8.0];

/// Largest default step, s: the largest a study accepts. Until session 12 the RMS figures were
/// sums over the samples inside the window, whose edges (each known to one step) moved them as
/// h, unmodelled, and held this at 25 ms; they now integrate the window from edge to edge
/// (`metrics::structural::point_metrics`) and the rule has their term (docs/models.md
/// "Default step").
const MAX_DEFAULT_DT_S: f64 = 0.05;

/// The ladder's decade at which the search starts, s (its rungs times this, down from the
/// largest within [`MAX_DEFAULT_DT_S`]).
const FIRST_DECADE_S: f64 = 0.01;

/// Frequencies at which [`CouplingError`] reads each mode's coupled response.
const COUPLING_GRID: usize = 96;

/// What bounds a run's step: the frequencies of its response and its load, its SMD
/// coupling, and its damping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepBounds {
    /// Highest of the modes, the SMD bodies and the load harmonics, Hz: the peak's and RK4's.
    pub frequency_hz: f64,
    /// Highest load harmonic, Hz: the load hold's.
    pub load_hz: f64,
    /// Highest of the modes and the load harmonics, Hz: what the deck's acceleration carries
    /// (a body's own frequency reaches it only through the coupling), whose square the RMS
    /// integrates.
    pub deck_hz: f64,
    /// How the SMD coupling's hold errs; None without SMD bodies.
    pub coupling: Option<CouplingError>,
    /// Smallest modal damping ratio (bounds how long RK4's error accumulates).
    pub damping_ratio: f64,
}

/// The error of the SMD coupling held over a step, per h² for the linear hold (`exact`) and per
/// h⁴ for the quadratic (`exact_quadratic`) (docs/models.md "Default step"). With the body's
/// forcing (c_p u̇_s + k_p u_s)/m_p and the mode's forcing φ F_int each held so, a deck motion
/// u_s at ω gives an interaction force F_int = Z(ω) u_s, with
/// Z = m_p ω² (k_p + i ω c_p)/(k_p − m_p ω² + i ω c_p), off by the relative error
/// ε = e (ω² + (k_p + i ω c_p)/m_p)/ω², e = (ω h)²/12 (linear) or (ω h)⁴/960 (quadratic). On
/// mode i that is an error ΔK = Σ φ² ε Z in its
/// coupled dynamic stiffness K = k_i − m_i ω² + i ω c_i − Σ φ² Z, and its response at ω is
/// off by Re(ΔK/K) in amplitude. Near a resonance, where the real part of K crosses zero and
/// its imaginary part holds it, the largest |Re(ΔK/K)| over the frequencies a load can drive
/// there is (|Im ΔK| + |ΔK|)/(2 |Im K|); away from one it is at most |ΔK/K|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CouplingError {
    /// Largest amplitude error of a mode's coupled response under the linear hold, per h²,
    /// 1/s²: every body at the largest |φ| of the mode (the error grows with the bodies'
    /// share of the coupled stiffness), read over a grid through the coupled resonances.
    pub structure_per_s2: f64,
    /// The stiffest body's ω_b²/12, 1/s²: the part of the interaction force's error under the
    /// linear hold that the body's own acceleration shows at every frequency, on top of the
    /// deck's.
    pub body_per_s2: f64,
    /// [`Self::structure_per_s2`] under the quadratic hold, per h⁴, 1/s⁴.
    pub structure_per_s4: f64,
    /// The body's own share under the quadratic hold, per h⁴, 1/s⁴: ω² |ω_b² + i ω c_p/m_p|/960
    /// at the run's highest response frequency ω, the largest over the bodies.
    pub body_per_s4: f64,
}

/// How much more the quadratic hold's error per h⁴ is than the linear one's per h², at ω:
/// (ω h)⁴/960 against (ω h)²/12, so ω² 12/960.
fn quadratic_per_linear(w: f64) -> f64 {
    w * w / 80.0
}

impl CouplingError {
    /// The coupling error of the SMD bodies among `pedestrians` on `structure`; None without
    /// SMD bodies. `drive_hz` is the highest load harmonic (with the stiffest body, the
    /// highest frequency anything drives the deck at off a resonance).
    /// `response_hz` is the highest response frequency (the body's own share of the quadratic
    /// hold is taken there).
    fn of(
        structure: &Structure,
        pedestrians: &[LinearPedestrian],
        drive_hz: f64,
        response_hz: f64,
    ) -> Option<Self> {
        // Per group: N m_p, N k_p, N c_p (a synchronised group is one body of N times each).
        let bodies: Vec<(f64, f64, f64)> = pedestrians
            .iter()
            .filter_map(|p| match p.body {
                Body::Smd(b) => {
                    let n = f64::from(p.count);
                    Some((
                        n * b.mass_kg,
                        n * b.stiffness_n_per_m,
                        n * b.damping_n_s_per_m,
                    ))
                }
                _ => None,
            })
            .collect();
        if bodies.is_empty() {
            return None;
        }
        let body_omega_sq = bodies.iter().map(|&(m, k, _)| k / m).fold(0.0, f64::max);
        let drive = TAU * drive_hz;
        let [structure_per_s2, structure_per_s4] = structure
            .modes
            .iter()
            .map(|mode| {
                let phi = shape_max(mode, structure.length_m);
                mode_error(mode, phi * phi, &bodies, body_omega_sq.sqrt().max(drive))
            })
            .fold([0.0_f64, 0.0_f64], |[a, b], [x, y]| [a.max(x), b.max(y)]);
        let w = TAU * response_hz;
        let body_per_s4 = bodies
            .iter()
            .map(|&(m, k, c)| {
                Complex::new(k / m, w * c / m).norm() * quadratic_per_linear(w) / 12.0
            })
            .fold(0.0, f64::max);
        Some(Self {
            structure_per_s2,
            body_per_s2: body_omega_sq / 12.0,
            structure_per_s4,
            body_per_s4,
        })
    }
}

/// Points at which [`shape_max`] reads a shape that is not tabulated.
const SHAPE_POINTS: u32 = 1000;

/// Largest |φ| of `mode` along the path: a study's tabulated shape keeps it; any other shape is
/// read at [`SHAPE_POINTS`] + 1 points (a thousandth of the path apart, the solver's own table
/// being far finer: tabulating that for every run would cost more than the rule).
fn shape_max(mode: &Mode, length_m: f64) -> f64 {
    match &mode.shape {
        ModeShape::Sampled(table) => table.max_abs(),
        shape => (0..=SHAPE_POINTS)
            .map(|i| {
                shape
                    .value(length_m * f64::from(i) / f64::from(SHAPE_POINTS))
                    .abs()
            })
            .fold(0.0, f64::max),
    }
}

/// [`CouplingError::structure_per_s2`] and [`CouplingError::structure_per_s4`] of one mode, the
/// bodies at φ² = `phi_sq`; frequencies above `drive` (rad/s) count only at a resonance.
fn mode_error(mode: &Mode, phi_sq: f64, bodies: &[(f64, f64, f64)], drive: f64) -> [f64; 2] {
    let (mi, wi) = (mode.mass_kg, mode.omega());
    let (ki, ci) = (mode.stiffness_n_per_m(), mode.damping_n_s_per_m());
    let added_kg: f64 = bodies.iter().map(|b| phi_sq * b.0).sum();
    let body_max = bodies
        .iter()
        .map(|&(m, k, _)| (k / m).sqrt())
        .fold(0.0, f64::max);
    // From below the resonance the bodies' whole mass would give to past the stiffest body.
    let lo = 0.8 * wi * (mi / (mi + added_kg)).sqrt();
    let hi = 1.25 * wi.max(body_max);
    let at = |w: f64| {
        let (mut dk, mut zs) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
        for &(m, k, c) in bodies {
            let kc = Complex::new(k, w * c);
            let z = kc * (m * w * w) / Complex::new(k - m * w * w, w * c);
            dk += z * (kc / m + w * w) * (phi_sq / 12.0);
            zs += z * phi_sq;
        }
        (dk, Complex::new(ki - mi * w * w, w * ci) - zs)
    };
    let ratio = (hi / lo).powf(1.0 / (COUPLING_GRID - 1) as f64);
    let grid: Vec<(f64, Complex<f64>, Complex<f64>)> =
        std::iter::successors(Some(lo), |w| Some(w * ratio))
            .take(COUPLING_GRID)
            .map(|w| {
                let (dk, k) = at(w);
                (w, dk, k)
            })
            .collect();
    let crosses = |g: usize| {
        let sign = |g: usize| grid[g].2.re < 0.0;
        (g > 0 && sign(g - 1) != sign(g)) || (g + 1 < grid.len() && sign(g + 1) != sign(g))
    };
    let error = |dk: Complex<f64>, g: usize| {
        let (w, _, k) = grid[g];
        if k.re.abs() <= 2.0 * k.im.abs() || crosses(g) {
            (dk.im.abs() + dk.norm()) / (2.0 * k.im.abs())
        } else if w <= 1.1 * drive {
            dk.norm() / k.norm()
        } else {
            0.0
        }
    };
    (0..grid.len())
        .map(|g| {
            let (w, dk, _) = grid[g];
            [error(dk, g), error(dk * quadratic_per_linear(w), g)]
        })
        .fold([0.0_f64, 0.0_f64], |[a, b], [x, y]| [a.max(x), b.max(y)])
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
        let mut body_hz = 0.0_f64;
        for p in pedestrians {
            let fs_hz = match &p.pacing {
                Pacing::Constant { fs_hz } => *fs_hz,
                Pacing::History(h) => h.points().iter().map(|&(_, f)| f).fold(0.0, f64::max),
            };
            load_hz = load_hz.max(fs_hz * p.harmonics.len() as f64);
            if let Body::Smd(b) = p.body {
                body_hz = body_hz.max((b.stiffness_n_per_m / b.mass_kg).sqrt() / TAU);
            }
        }
        let frequency_hz = mode_hz.max(load_hz).max(body_hz);
        let damping_ratio = structure
            .modes
            .iter()
            .map(|m| m.damping_ratio)
            .fold(f64::INFINITY, f64::min);
        Self {
            frequency_hz,
            load_hz,
            deck_hz: mode_hz.max(load_hz),
            coupling: CouplingError::of(structure, pedestrians, load_hz, frequency_hz),
            damping_ratio,
        }
    }

    /// Expected relative error of peak and RMS, and of the SMD body peak, with `integrator`
    /// at `dt_s` against RK4 at dt/10 (module docs): the terms of the metrics read from the
    /// samples (the interpolated peak's, the RMS integral's) plus the scheme's own (with SMD
    /// bodies, the body peak's: the deck's error plus its own).
    pub fn expected_error(&self, integrator: Integrator, dt_s: f64) -> f64 {
        let wh = |hz: f64| TAU * hz * dt_s;
        let linear = |hz: f64| wh(hz) * wh(hz) / 12.0;
        let peak = 5.0 * wh(self.frequency_hz).powi(6) / 1024.0;
        // The 1-s RMS's integral of a², which oscillates at twice the deck's frequency:
        // (17/5760) (2 ω h)³ h / 1 s (docs/models.md "Default step").
        let rms = 17.0 / 5760.0 * (2.0 * wh(self.deck_hz)).powi(3) * dt_s;
        let h2 = dt_s * dt_s;
        let scheme = match integrator {
            Integrator::Rk4 => {
                wh(self.frequency_hz).powi(4) / 144.0 / (2.0 * self.damping_ratio.max(1e-3))
            }
            Integrator::Exact => {
                linear(self.load_hz)
                    + self
                        .coupling
                        .map_or(0.0, |c| h2 * (c.structure_per_s2 + c.body_per_s2))
            }
            Integrator::ExactQuadratic => {
                wh(self.load_hz).powi(4) / 960.0
                    + self
                        .coupling
                        .map_or(0.0, |c| h2 * h2 * (c.structure_per_s4 + c.body_per_s4))
            }
        };
        peak.max(rms) + scheme
    }

    /// The largest step of the ladder, up to 50 ms, whose [`expected_error`](Self::expected_error)
    /// with `integrator` stays within `tolerance`.
    pub fn default_step(&self, integrator: Integrator, tolerance: f64) -> f64 {
        let mut decade = FIRST_DECADE_S;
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
