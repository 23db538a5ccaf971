//! UK NA to BS EN 1991-2 (2008), NA.2.44: walkers and joggers in groups crossing the span
//! (Eq. 8) and a steady crowd, each at a mode's own frequency, in the sign of the mode.
//!
//! k(f_v) (Fig. NA.8) and γ (Fig. NA.9) are the digitisation of the open DynSys package
//! (R. Hollamby, COWI UK Bridge, MIT licence, 2018: `dynsys/ped_dyn.py`,
//! `UKNA_BSEN1991_2_Figure_NA_8` and `_NA_9`, as in the public repository
//! MEMAndersen/DynSys): both k curves at 31 points from 0 to 9 Hz (0.2 Hz apart up to 4 Hz,
//! then 0.5–1 Hz), the ten group curves of γ (S_eff 10–300 m) at δ = 0, 0.02, …, 0.2, and the
//! crowd line γ = 0.23 δ / 0.2, each to three decimals. The numbers are taken as DynSys
//! tabulates them; stride interpolates them linearly (DynSys reads k with a cubic spline and
//! γ bilinearly). docs/study-format.md "Design guidelines" gives the tables, how far they
//! agree with a second digitisation, and what holds beyond the figures' edges.

use super::{
    abs_shape_integral_m, code_force, single_mode, steady_point_peaks, table, time_domain_peaks,
};
use crate::structure::Structure;

/// Bridge class of Table NA.7 (A rural … D exceptionally crowded).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum UkNaClass {
    /// Rural locations, seldom used: 2 walkers, no joggers, no crowd.
    A,
    /// Suburban, occasional variation: 4 walkers, 1 jogger, 0.4 persons/m².
    B,
    /// Urban routes, significant variation: 8 walkers, 2 joggers, 0.8 persons/m².
    C,
    /// Primary access to major public assembly: 16 walkers, 4 joggers, 1.5 persons/m².
    D,
}

impl UkNaClass {
    /// Group size N of Table NA.7 for `load` (walkers or joggers); None for the crowd.
    pub fn group_size(self, load: UkNaLoad) -> Option<u32> {
        let (walkers, joggers) = match self {
            UkNaClass::A => (2, 0),
            UkNaClass::B => (4, 1),
            UkNaClass::C => (8, 2),
            UkNaClass::D => (16, 4),
        };
        match load {
            UkNaLoad::Walkers => Some(walkers),
            UkNaLoad::Joggers => Some(joggers),
            UkNaLoad::Crowd => None,
        }
    }

    /// Crowd density ρ of Table NA.8, persons/m².
    pub fn crowd_density_per_m2(self) -> f64 {
        match self {
            UkNaClass::A => 0.0,
            UkNaClass::B => 0.4,
            UkNaClass::C => 0.8,
            UkNaClass::D => 1.5,
        }
    }
}

/// The UK NA load case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum UkNaLoad {
    /// A group of walkers: F0 = 280 N at 1.7 m/s.
    Walkers,
    /// A group of joggers: F0 = 910 N at 3.0 m/s.
    Joggers,
    /// A steady crowd over the deck (F0 = 280 N).
    Crowd,
}

impl UkNaLoad {
    /// F0, N.
    pub fn f0_n(self) -> f64 {
        match self {
            UkNaLoad::Walkers | UkNaLoad::Crowd => 280.0,
            UkNaLoad::Joggers => 910.0,
        }
    }

    /// Crossing speed of a group, m/s.
    pub fn speed_mps(self) -> f64 {
        match self {
            UkNaLoad::Walkers | UkNaLoad::Crowd => 1.7,
            UkNaLoad::Joggers => 3.0,
        }
    }
}

/// Frequencies f_v (Hz) of the digitised points of Fig. NA.8, both curves.
const K_FV_HZ: [f64; 31] = [
    0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.7, 1.8, 2.0, 2.1, 2.2, 2.4, 2.6, 2.8, 3.0, 3.2,
    3.4, 3.6, 3.8, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5, 7.0, 8.0, 9.0,
];
/// Fig. NA.8, walking curve: k at [`K_FV_HZ`] (walkers and the crowd).
const K_WALKING: [f64; 31] = [
    0.0, 0.0, 0.01, 0.03, 0.08, 0.24, 0.44, 0.72, 0.93, 0.98, 1.0, 0.997, 0.97, 0.9, 0.65, 0.4,
    0.25, 0.28, 0.32, 0.34, 0.36, 0.36, 0.35, 0.28, 0.18, 0.13, 0.115, 0.098, 0.08, 0.02, 0.0,
];
/// Fig. NA.8, jogging curve: k at [`K_FV_HZ`] (joggers).
const K_JOGGING: [f64; 31] = [
    0.0, 0.0, 0.0, 0.0, 0.0, 0.01, 0.04, 0.15, 0.3, 0.45, 0.55, 0.87, 1.01, 1.11, 1.16, 1.12, 0.93,
    0.64, 0.36, 0.16, 0.1, 0.13, 0.16, 0.21, 0.22, 0.18, 0.11, 0.04, 0.03, 0.02, 0.0,
];

/// Log decrements δ of the rows of [`GAMMA_GROUP`]: 0 to 0.2 by 0.02 (the figure's range).
const GAMMA_DELTA: [f64; 11] = [
    0.0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.12, 0.14, 0.16, 0.18, 0.20,
];
/// Effective spans S_eff of the curves of Fig. NA.9 (the columns of [`GAMMA_GROUP`]), m.
const GAMMA_SPAN_M: [f64; 10] = [
    10.0, 12.0, 15.0, 20.0, 30.0, 40.0, 60.0, 100.0, 200.0, 300.0,
];
/// Fig. NA.9, groups: γ at the log decrements [`GAMMA_DELTA`] (rows) on the curves of
/// [`GAMMA_SPAN_M`] (columns).
const GAMMA_GROUP: [[f64; 10]; 11] = [
    [
        0.680, 0.435, 0.315, 0.245, 0.200, 0.135, 0.100, 0.062, 0.048, 0.030,
    ],
    [
        0.692, 0.462, 0.345, 0.283, 0.240, 0.180, 0.150, 0.117, 0.103, 0.093,
    ],
    [
        0.705, 0.488, 0.380, 0.320, 0.280, 0.225, 0.200, 0.175, 0.163, 0.155,
    ],
    [
        0.716, 0.512, 0.410, 0.350, 0.315, 0.267, 0.248, 0.230, 0.218, 0.215,
    ],
    [
        0.728, 0.535, 0.437, 0.382, 0.352, 0.310, 0.292, 0.277, 0.270, 0.268,
    ],
    [
        0.738, 0.556, 0.465, 0.415, 0.385, 0.350, 0.335, 0.322, 0.320, 0.320,
    ],
    [
        0.746, 0.577, 0.492, 0.445, 0.420, 0.390, 0.375, 0.367, 0.366, 0.366,
    ],
    [
        0.755, 0.597, 0.518, 0.473, 0.451, 0.426, 0.415, 0.408, 0.408, 0.408,
    ],
    [
        0.763, 0.614, 0.540, 0.503, 0.482, 0.460, 0.450, 0.445, 0.445, 0.445,
    ],
    [
        0.774, 0.632, 0.565, 0.530, 0.513, 0.496, 0.485, 0.480, 0.480, 0.480,
    ],
    [
        0.783, 0.645, 0.585, 0.555, 0.540, 0.530, 0.520, 0.513, 0.513, 0.513,
    ],
];
/// Fig. NA.9, crowd: the straight line γ = 0.23 δ / 0.2 over the figure's δ range.
const GAMMA_CROWD_AT_0_2: f64 = 0.23;

/// Linear interpolation in sorted `xs`, constant beyond the ends: (index, weight of index+1).
fn bracket(xs: &[f64], x: f64) -> (usize, f64) {
    let i = xs.partition_point(|&v| v <= x);
    if i == 0 {
        (0, 0.0)
    } else if i == xs.len() {
        (xs.len() - 2, 1.0)
    } else {
        (i - 1, (x - xs[i - 1]) / (xs[i] - xs[i - 1]))
    }
}

/// k(f_v) of Fig. NA.8 for `load` (the walking curve for walkers and the crowd, the jogging
/// curve for joggers), linear between the digitised points, 0 beyond 9 Hz.
pub fn k_fv(load: UkNaLoad, f_hz: f64) -> f64 {
    let k = match load {
        UkNaLoad::Walkers | UkNaLoad::Crowd => &K_WALKING,
        UkNaLoad::Joggers => &K_JOGGING,
    };
    let (i, w) = bracket(&K_FV_HZ, f_hz);
    k[i] + w * (k[i + 1] - k[i])
}

/// Logarithmic decrement δ = 2π ξ of a damping ratio ξ (Fig. NA.9 reads δ).
pub fn log_decrement(damping_ratio: f64) -> f64 {
    std::f64::consts::TAU * damping_ratio
}

/// γ of Fig. NA.9 for a group: bilinear in (δ, S_eff) between the digitised curves, held at
/// the figure's edges beyond δ 0–0.2 and S_eff 10–300 m ([`outside_fig_na9`] says when).
pub fn gamma_group(delta: f64, s_eff_m: f64) -> f64 {
    let (i, wi) = bracket(&GAMMA_DELTA, delta);
    let (j, wj) = bracket(&GAMMA_SPAN_M, s_eff_m);
    let row = |r: &[f64; 10]| r[j] + wj * (r[j + 1] - r[j]);
    row(&GAMMA_GROUP[i]) + wi * (row(&GAMMA_GROUP[i + 1]) - row(&GAMMA_GROUP[i]))
}

/// γ of Fig. NA.9 for a crowd: 0.23 δ / 0.2, held at 0.23 beyond δ = 0.2.
pub fn gamma_crowd(delta: f64) -> f64 {
    GAMMA_CROWD_AT_0_2 * delta.clamp(0.0, 0.2) / 0.2
}

/// Why a γ read at (δ, S_eff) lies outside Fig. NA.9 (S_eff None: the crowd line, δ only),
/// and which way the edge value held errs; None inside the figure.
pub fn outside_fig_na9(delta: f64, s_eff_m: Option<f64>) -> Option<String> {
    let mut why = Vec::new();
    if delta > 0.2 {
        why.push(format!(
            "δ = {delta:.4} is above the figure's 0.2 (γ held at δ = 0.2: an under-estimate, γ rises with δ)"
        ));
    }
    match s_eff_m {
        Some(s) if s < 10.0 => why.push(format!(
            "S_eff = {s:.2} m is below its 10 m curve (γ held at 10 m: an under-estimate)"
        )),
        Some(s) if s > 300.0 => why.push(format!(
            "S_eff = {s:.1} m is beyond its 300 m curve (γ held at 300 m: on the safe side)"
        )),
        _ => {}
    }
    (!why.is_empty()).then(|| format!("outside Fig. NA.9: {}", why.join(", ")))
}

/// Effective span S_eff of a mode (Fig. NA.7): the span of a half-sine with the same area
/// as |φ|, S_eff = ∫|φ| dx / (0.634 max |φ|), m (1.004 L for a half-sine over the path L:
/// 0.634 is the NA's rounding of 2/π).
pub fn effective_span_m(structure: &Structure, mode: usize) -> f64 {
    let m = &structure.modes[mode];
    let t = table(structure, m);
    let n = (structure.length_m / t.dx_m()).round() as usize;
    let peak = (0..=n)
        .map(|i| t.value(i as f64 * t.dx_m()).abs())
        .fold(0.0, f64::max);
    abs_shape_integral_m(structure, m) / (0.634 * peak)
}

/// The factors of one UK NA load on one mode, printed beside every result.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Factors {
    k: f64,
    delta: f64,
    s_eff_m: f64,
    gamma: f64,
}

impl Factors {
    /// k from the `load`'s curve of Fig. NA.8; γ from the group curves of Fig. NA.9 for
    /// walkers and joggers, from its crowd line for the crowd; `k`, `gamma` replace them.
    fn of(
        structure: &Structure,
        mode: usize,
        load: UkNaLoad,
        k: Option<f64>,
        gamma: Option<f64>,
    ) -> Self {
        let m = &structure.modes[mode];
        let delta = log_decrement(m.damping_ratio);
        let s_eff_m = effective_span_m(structure, mode);
        Factors {
            k: k.unwrap_or_else(|| k_fv(load, m.frequency_hz)),
            delta,
            s_eff_m,
            gamma: gamma.unwrap_or_else(|| match load {
                UkNaLoad::Crowd => gamma_crowd(delta),
                UkNaLoad::Walkers | UkNaLoad::Joggers => gamma_group(delta, s_eff_m),
            }),
        }
    }
}

/// A group of walkers or joggers (Eq. 8): F = F0 k(f_v) √(1 + γ (N − 1)) sin(2π f_v t),
/// crossing the span at the load's speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UkNaGroup {
    /// Walkers or joggers.
    pub load: UkNaLoad,
    /// Group size N (Table NA.7).
    pub n: u32,
    /// k(f_v) used.
    pub k: f64,
    /// Log decrement δ of the mode.
    pub delta: f64,
    /// Effective span of the mode, m.
    pub s_eff_m: f64,
    /// γ used.
    pub gamma: f64,
    /// Force amplitude F0 k √(1 + γ (N − 1)), N.
    pub amplitude_n: f64,
    /// The mode's frequency f_v, Hz.
    pub frequency_hz: f64,
}

impl UkNaGroup {
    /// The group of `class` for `load` (walkers or joggers) on mode `mode`; `k` and `gamma`
    /// replace the digitised values when given. None for a class with no such group (class A
    /// joggers) or for the crowd.
    pub fn new(
        structure: &Structure,
        mode: usize,
        class: UkNaClass,
        load: UkNaLoad,
        k: Option<f64>,
        gamma: Option<f64>,
    ) -> Option<Self> {
        let n = class.group_size(load).filter(|&n| n > 0)?;
        let f = Factors::of(structure, mode, load, k, gamma);
        Some(UkNaGroup {
            load,
            n,
            k: f.k,
            delta: f.delta,
            s_eff_m: f.s_eff_m,
            gamma: f.gamma,
            amplitude_n: load.f0_n() * f.k * (1.0 + f.gamma * (f64::from(n) - 1.0)).sqrt(),
            frequency_hz: structure.modes[mode].frequency_hz,
        })
    }

    /// Peak |a| at each response point while the group crosses mode `mode` alone, in its sign,
    /// through the modal solver at `dt_s`, m/s².
    pub fn time_domain_peaks(
        &self,
        structure: &Structure,
        mode: usize,
        dt_s: f64,
    ) -> Result<Vec<f64>, String> {
        let force = code_force(
            self.amplitude_n,
            self.frequency_hz,
            0.0,
            self.load.speed_mps(),
        );
        time_domain_peaks(&single_mode(structure, mode), &[force], dt_s, None)
    }
}

/// The steady crowd: w = 1.8 (F0 / A) k(f_v) √(γ N / λ) per m², N = ρ A, λ = 0.634 S_eff / S,
/// over the deck in the sign of the mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UkNaCrowd {
    /// Crowd density ρ, persons/m².
    pub density_per_m2: f64,
    /// Deck area A = S b, m².
    pub area_m2: f64,
    /// N = ρ A, persons.
    pub n: f64,
    /// k(f_v) used.
    pub k: f64,
    /// Log decrement δ of the mode.
    pub delta: f64,
    /// Effective span of the mode, m.
    pub s_eff_m: f64,
    /// γ used.
    pub gamma: f64,
    /// λ = 0.634 S_eff / S.
    pub lambda: f64,
    /// Load amplitude w, N/m².
    pub load_n_per_m2: f64,
    /// Deck width b, m.
    pub width_m: f64,
}

impl UkNaCrowd {
    /// The crowd of `class` on mode `mode` of a deck `width_m` wide; `k` and `gamma` replace
    /// the digitised values when given.
    pub fn new(
        structure: &Structure,
        mode: usize,
        class: UkNaClass,
        width_m: f64,
        k: Option<f64>,
        gamma: Option<f64>,
    ) -> Self {
        let f = Factors::of(structure, mode, UkNaLoad::Crowd, k, gamma);
        let span = structure.length_m;
        let area_m2 = span * width_m;
        let density_per_m2 = class.crowd_density_per_m2();
        let n = density_per_m2 * area_m2;
        let lambda = 0.634 * f.s_eff_m / span;
        UkNaCrowd {
            density_per_m2,
            area_m2,
            n,
            k: f.k,
            delta: f.delta,
            s_eff_m: f.s_eff_m,
            gamma: f.gamma,
            lambda,
            load_n_per_m2: 1.8 * UkNaLoad::Crowd.f0_n() / area_m2
                * f.k
                * (f.gamma * n / lambda).sqrt(),
            width_m,
        }
    }

    /// Steady-state resonant peak at each response point, |φ(x_r)| w b ∫|φ| / (2 ξ m), m/s².
    pub fn steady_peaks(&self, structure: &Structure, mode: usize) -> Vec<f64> {
        let m = &structure.modes[mode];
        let force = self.load_n_per_m2 * self.width_m * abs_shape_integral_m(structure, m);
        steady_point_peaks(structure, mode, force)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_interpolate_and_hold_at_the_ends() {
        assert_eq!(k_fv(UkNaLoad::Walkers, 0.1), 0.0);
        assert_eq!(k_fv(UkNaLoad::Walkers, 1.8), 1.0);
        assert!((k_fv(UkNaLoad::Crowd, 1.9) - 0.9985).abs() < 1e-12);
        assert_eq!(k_fv(UkNaLoad::Joggers, 2.4), 1.16);
        assert_eq!(k_fv(UkNaLoad::Joggers, 12.0), 0.0);
        assert_eq!(gamma_group(0.04, 30.0), 0.28);
        assert!((gamma_group(0.05, 35.0) - 0.27175).abs() < 1e-12);
        assert_eq!(gamma_group(0.5, 500.0), 0.513);
        assert_eq!(gamma_crowd(0.1), 0.115);
        assert_eq!(gamma_crowd(0.3), 0.23);
        assert!(outside_fig_na9(0.1, Some(50.0)).is_none());
        assert!(
            outside_fig_na9(0.25, None)
                .unwrap()
                .contains("under-estimate")
        );
        assert!(
            outside_fig_na9(0.1, Some(400.0))
                .unwrap()
                .contains("safe side")
        );
    }
}
