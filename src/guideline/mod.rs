//! Design-guideline procedures for vertical vibration (thesis Section 2.2): frequency
//! screening (Eq. 1, Fig. 2), the HiVoSS 2008 / Sétra 2006 equivalent crowd (Eq. 7, Tables 3
//! and 5, Fig. 3) and the UK NA to BS EN 1991-2 walkers, joggers and crowd (Eq. 8, Tables 4,
//! 7–9), with a verdict against the comfort limits (Table 6, Eq. 2).
//!
//! Each procedure is answered twice where it can be: in closed form (the steady-state resonant
//! response of each mode) and in the time domain through the modal solver (the same load built
//! up from rest, or the walkers crossing the span), so the two check each other. Like the rest
//! of the numerical core, this module reads no file.

mod assess;
mod crowd;
mod screening;
mod uk_na;

pub use assess::{Class, LoadInputs, ModeResult, Procedure, Request, assess, governing, verdicts};
pub use crowd::{EquivalentCrowd, Harmonic, psi};
pub use screening::{SetraRange, hivoss_critical, setra_range};
pub use uk_na::{
    UkNaClass, UkNaCrowd, UkNaGroup, UkNaLoad, effective_span_m, gamma_crowd, gamma_group, k_fv,
    log_decrement, outside_fig_na9,
};

use crate::metrics::structural::ComfortClass;
use crate::pedestrian::G;
use crate::pedestrian::linear::{
    Body, CodeLoad, Harmonic as LoadHarmonic, LinearPedestrian, Pacing,
};
use crate::solver::modal::{Integrator, SolverSettings, solve};
use crate::structure::{Direction, Mode, ShapeTable, Structure};

/// Points per metre at which a distributed load and the integrals of a mode shape are sampled
/// (midpoint rule: under 1e-4 relative error on a half-sine of 10 m or more).
const SAMPLES_PER_M: f64 = 4.0;

/// A mode of `structure` tabulated along its path.
fn table(structure: &Structure, mode: &Mode) -> ShapeTable {
    mode.shape
        .tabulate(structure.length_m, crate::structure::SHAPE_DX_M)
}

/// Midpoints and width of the segments a path of `length_m` is sampled at.
fn segments(length_m: f64) -> (Vec<f64>, f64) {
    let n = (length_m * SAMPLES_PER_M).ceil().max(16.0) as usize;
    let dx = length_m / n as f64;
    ((0..n).map(|i| (i as f64 + 0.5) * dx).collect(), dx)
}

/// ∫₀ᴸ |φ(x)| dx, m (the modal force of a unit load per metre applied in the sign of the mode).
pub fn abs_shape_integral_m(structure: &Structure, mode: &Mode) -> f64 {
    let t = table(structure, mode);
    let (xs, dx) = segments(structure.length_m);
    xs.iter().map(|&x| t.value(x).abs()).sum::<f64>() * dx
}

/// Steady-state resonant acceleration amplitude of a mode under a harmonic modal force of
/// amplitude `modal_force_n` at its own frequency: q̈ = F / (2 ξ m), m/s² per unit φ.
pub fn resonant_modal_acceleration(mode: &Mode, modal_force_n: f64) -> f64 {
    modal_force_n / (2.0 * mode.damping_ratio * mode.mass_kg)
}

/// Steady-state resonant peak at each response point of `structure` under a modal force of
/// amplitude `modal_force_n` on mode `mode`: |φ(x_p)| q̈, m/s².
pub fn steady_point_peaks(structure: &Structure, mode: usize, modal_force_n: f64) -> Vec<f64> {
    let m = &structure.modes[mode];
    let q = resonant_modal_acceleration(m, modal_force_n);
    let t = table(structure, m);
    structure
        .points
        .iter()
        .map(|p| t.value(p.x_m).abs() * q)
        .collect()
}

/// A structure of one mode of `structure`, same path and points (each code procedure loads
/// one mode at a time, at that mode's frequency).
pub fn single_mode(structure: &Structure, mode: usize) -> Structure {
    Structure {
        length_m: structure.length_m,
        modes: vec![structure.modes[mode].clone()],
        points: structure.points.clone(),
    }
}

/// A zero-mean harmonic code force of amplitude `amplitude_n` at `frequency_hz`, applied in
/// the sign of the mode, standing at `x_m` or moving at `speed_mps` from x = 0.
pub fn code_force(
    amplitude_n: f64,
    frequency_hz: f64,
    x_m: f64,
    speed_mps: f64,
) -> LinearPedestrian {
    LinearPedestrian {
        mass_kg: amplitude_n.abs() / G,
        count: 1,
        enter_at_s: 0.0,
        x0_m: x_m,
        direction: Direction::Forward,
        speed_mps,
        pacing: Pacing::Constant {
            fs_hz: frequency_hz,
        },
        harmonics: vec![LoadHarmonic {
            dlf: 1.0,
            phase_rad: 0.0,
        }],
        body: Body::CodeForce(CodeLoad {
            zero_mean: true,
            mode_sign: true,
        }),
    }
}

/// Peak |a| at each response point of a time-domain solve of `structure` (one mode) under
/// `loads`, over `duration_s` (None: until the last load has left), with RK4 at `dt_s`.
pub fn time_domain_peaks(
    structure: &Structure,
    loads: &[LinearPedestrian],
    dt_s: f64,
    duration_s: Option<f64>,
) -> Result<Vec<f64>, String> {
    let settings = SolverSettings {
        dt_s,
        integrator: Integrator::Rk4,
        tail_s: 0.0,
        duration_s,
        record_series: false,
    };
    let response = solve(structure, loads, &settings).map_err(|e| e.to_string())?;
    crate::metrics::structural::response_metrics(&response)
        .map(|m| m.into_iter().map(|p| p.a_max_mps2).collect())
}

/// The acceptance limit a verdict compares with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Limit {
    /// The upper bound of a Table 6 comfort class (CL1 0.5, CL2 1.0, CL3 2.5 m/s²).
    Comfort(ComfortClass),
    /// The UK NA limit of Eq. 2, m/s².
    UkNa(f64),
}

impl Limit {
    /// The limit, m/s² (CL4 has none: infinite).
    pub fn value_mps2(self) -> f64 {
        match self {
            Limit::Comfort(ComfortClass::Cl1) => 0.5,
            Limit::Comfort(ComfortClass::Cl2) => 1.0,
            Limit::Comfort(ComfortClass::Cl3) => 2.5,
            Limit::Comfort(ComfortClass::Cl4) => f64::INFINITY,
            Limit::UkNa(a) => a,
        }
    }
}

/// Pass/fail of a peak acceleration against a limit, with the margin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verdict {
    /// Peak acceleration, m/s².
    pub a_max_mps2: f64,
    /// The limit, m/s².
    pub limit_mps2: f64,
    /// a_max ≤ limit (a published limit is a value still accepted).
    pub pass: bool,
    /// 1 − a_max / limit: positive passes by that fraction, negative fails by it.
    pub margin: f64,
}

impl Verdict {
    /// The verdict of `a_max_mps2` against `limit`.
    pub fn of(a_max_mps2: f64, limit: Limit) -> Self {
        let limit_mps2 = limit.value_mps2();
        Verdict {
            a_max_mps2,
            limit_mps2,
            pass: a_max_mps2 <= limit_mps2,
            margin: 1.0 - a_max_mps2 / limit_mps2,
        }
    }
}
