//! Issue 13, items 1–3 and 6: the guideline procedures against their closed forms and an
//! independent hand calculation, on the 50 m deck of the issue and on Aberfeldy (Table 18).

use crate::linear_support::aberfeldy;
use stride::guideline::{
    EquivalentCrowd, Harmonic, SetraRange, UkNaClass, UkNaCrowd, UkNaGroup, UkNaLoad, code_force,
    effective_span_m, gamma_crowd, gamma_group, hivoss_critical, k_fv, setra_range,
    time_domain_peaks,
};
use stride::structure::{Mode, ModeShape, ResponsePoint, Structure};

/// 50 m simply supported, 3 m wide, 1 000 kg/m²: modal mass ρ b L / 2 = 75 000 kg for the
/// unit-max half-sine; ξ = 0.5 %, f = 2.0 Hz; response at mid-span.
fn deck() -> Structure {
    Structure {
        length_m: 50.0,
        modes: vec![Mode {
            mass_kg: 75_000.0,
            frequency_hz: 2.0,
            damping_ratio: 0.005,
            shape: ModeShape::Sine {
                length_m: 50.0,
                half_waves: 1,
            },
        }],
        points: vec![ResponsePoint {
            name: "midspan".into(),
            x_m: 25.0,
        }],
    }
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        ((got - want) / want).abs() <= rel,
        "{what}: got {got}, want {want} (± {:.2} %)",
        rel * 100.0
    );
}

/// Sétra class II (0.8 P/m²): n′ = 10.8 √(0.005 · 120) / 150 = 0.05577 P/m², p = 280 n′ =
/// 15.62 N/m², F = p b 2L/π, a = F / (2 ξ m) = 1.988 m/s²; class I (1.0 P/m²):
/// n′ = 1.85 √150 / 150, a = 5.385 m/s². Within 0.5 %.
#[test]
fn setra_equivalent_crowd_closed_forms() {
    let s = deck();
    let ii = EquivalentCrowd::for_mode(&s, 0, 0.8, 3.0);
    close(ii.n, 120.0, 1e-12, "n");
    close(ii.n_eq_per_m2, 0.05577, 0.005, "n′ class II");
    assert_eq!((ii.harmonic, ii.psi), (Harmonic::First, 1.0));
    close(ii.load_n_per_m2, 15.62, 0.005, "p class II");
    close(
        ii.steady_peaks(&s, 0)[0],
        1.988,
        0.005,
        "steady peak class II",
    );
    let i = EquivalentCrowd::for_mode(&s, 0, 1.0, 3.0);
    close(
        i.n_eq_per_m2,
        1.85 * 150f64.sqrt() / 150.0,
        1e-12,
        "n′ class I",
    );
    close(
        i.steady_peaks(&s, 0)[0],
        5.385,
        0.005,
        "steady peak class I",
    );
}

/// The same load built up from rest through the modal solver tends to the steady value: the
/// envelope is 1 − e^(−2π ξ N) after N cycles, so 1 % needs N ≥ ln 100 / (2π · 0.005) ≈ 147;
/// at 160 cycles the solver is within 1 %, at 50 cycles still more than 10 % short.
#[test]
fn setra_time_domain_builds_up_to_the_steady_peak() {
    let s = deck();
    let crowd = EquivalentCrowd::for_mode(&s, 0, 0.8, 3.0);
    let steady = crowd.steady_peaks(&s, 0)[0];
    let long = crowd.time_domain_peaks(&s, 0, 160.0, 1e-3).unwrap()[0];
    close(long, steady, 0.01, "time domain after 160 cycles");
    let short = crowd.time_domain_peaks(&s, 0, 50.0, 1e-3).unwrap()[0];
    let envelope = 1.0 - (-std::f64::consts::TAU * 0.005 * 50.0).exp();
    assert!(short < 0.9 * steady, "50 cycles: {short} vs {steady}");
    close(
        short,
        envelope * steady,
        0.02,
        "time domain after 50 cycles",
    );
}

/// Item 1: HiVoSS critical range and Sétra ranges of the deck and of Aberfeldy.
#[test]
fn frequency_screening() {
    assert!(hivoss_critical(2.0) && hivoss_critical(1.59));
    assert_eq!(setra_range(2.0), SetraRange::R1);
    assert_eq!(setra_range(1.59), SetraRange::R2);
    assert!(!hivoss_critical(5.5));
    assert_eq!(setra_range(5.5).number(), 4);
}

/// q̈ + 2ξω q̇ + ω² q = F(t) / m by classical RK4 at `dt`, written out here independently of
/// stride's solver; returns max |q̈| φ_r over [0, t_end].
fn hand_sdof(m: f64, f: f64, xi: f64, phi_r: f64, t_end: f64, load: impl Fn(f64) -> f64) -> f64 {
    let w = std::f64::consts::TAU * f;
    let acc = |t: f64, q: f64, v: f64| load(t) / m - 2.0 * xi * w * v - w * w * q;
    let dt = 1e-3;
    let (mut t, mut q, mut v, mut peak) = (0.0, 0.0, 0.0, 0.0_f64);
    while t < t_end {
        let (k1q, k1v) = (v, acc(t, q, v));
        let (k2q, k2v) = (
            v + 0.5 * dt * k1v,
            acc(t + 0.5 * dt, q + 0.5 * dt * k1q, v + 0.5 * dt * k1v),
        );
        let (k3q, k3v) = (
            v + 0.5 * dt * k2v,
            acc(t + 0.5 * dt, q + 0.5 * dt * k2q, v + 0.5 * dt * k2v),
        );
        let (k4q, k4v) = (v + dt * k3v, acc(t + dt, q + dt * k3q, v + dt * k3v));
        q += dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
        v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        t += dt;
        peak = peak.max((acc(t, q, v) * phi_r).abs());
    }
    peak
}

/// The DynSys digitisation of Figs. NA.8–NA.9 (docs/study-format.md "Design guidelines"),
/// typed in here from the source at the points the hand calculations below use: (f Hz, k)
/// of the walking and jogging curves, and γ of the group curves at (δ, S_eff m).
const K_WALKING_AT: [(f64, f64); 6] = [
    (1.0, 0.24),
    (1.4, 0.72),
    (1.6, 0.93),
    (1.8, 1.0),
    (2.0, 0.997),
    (3.0, 0.28),
];
const K_JOGGING_AT: [(f64, f64); 4] = [(1.4, 0.15), (1.6, 0.3), (2.0, 0.87), (2.4, 1.16)];
const GAMMA_GROUP_AT: [(f64, f64, f64); 12] = [
    (0.02, 30.0, 0.240),
    (0.02, 40.0, 0.180),
    (0.02, 60.0, 0.150),
    (0.04, 30.0, 0.280),
    (0.04, 40.0, 0.225),
    (0.04, 60.0, 0.200),
    (0.06, 30.0, 0.315),
    (0.06, 40.0, 0.267),
    (0.0, 10.0, 0.680),
    (0.1, 100.0, 0.322),
    (0.2, 12.0, 0.645),
    (0.2, 300.0, 0.513),
];

/// Item 3: at the digitised points stride's lookups give the source's values, to within
/// half the last of its three decimals; the crowd line of Fig. NA.9 is 0.23 at δ = 0.2.
#[test]
fn uk_na_tables_equal_the_digitisation_at_its_points() {
    let within = |got: f64, want: f64, what: String| {
        assert!((got - want).abs() <= 5e-4, "{what}: {got} vs {want}");
    };
    for (f, k) in K_WALKING_AT {
        within(k_fv(UkNaLoad::Walkers, f), k, format!("walking k({f})"));
        within(k_fv(UkNaLoad::Crowd, f), k, format!("crowd k({f})"));
    }
    for (f, k) in K_JOGGING_AT {
        within(k_fv(UkNaLoad::Joggers, f), k, format!("jogging k({f})"));
    }
    for (d, s, g) in GAMMA_GROUP_AT {
        within(gamma_group(d, s), g, format!("γ({d}, {s} m)"));
    }
    within(gamma_crowd(0.2), 0.23, "crowd γ(0.2)".into());
    within(gamma_crowd(0.1), 0.115, "crowd γ(0.1)".into());
}

/// Linear interpolation in a table typed into this test (the hand calculation's own).
fn lerp(x: f64, (x0, y0): (f64, f64), (x1, y1): (f64, f64)) -> f64 {
    y0 + (x - x0) / (x1 - x0) * (y1 - y0)
}

/// γ of the group curves by hand: bilinear between the four typed-in points around (δ, S).
fn gamma_by_hand(delta: f64, s: f64, (d0, d1): (f64, f64), (s0, s1): (f64, f64)) -> f64 {
    let at = |d: f64, sp: f64| {
        GAMMA_GROUP_AT
            .iter()
            .find(|p| p.0 == d && p.1 == sp)
            .expect("typed-in point")
            .2
    };
    let lo = lerp(s, (s0, at(d0, s0)), (s1, at(d0, s1)));
    let hi = lerp(s, (s0, at(d1, s0)), (s1, at(d1, s1)));
    lerp(delta, (d0, lo), (d1, hi))
}

/// UK NA class C on the deck, by hand: k(2.0) = 0.997 (walking curve), δ = 2π · 0.005 =
/// 0.031416, S_eff = (2L/π) / 0.634 = 50.207 m (Fig. NA.7), γ = 0.19183 bilinear between
/// the group curves 40 and 60 m at δ = 0.02 and 0.04. Walkers: N = 8,
/// F = 280 · 0.997 √(1 + 7γ) = 427.29 N crossing at 1.7 m/s, peak from an independent RK4 of
/// the modal equation (0.34433 m/s²). Crowd: γ = 0.23 δ / 0.2 = 0.036128 (the crowd line),
/// N = 0.8 · 150 = 120, λ = 0.634 S_eff / S = 2/π, w = 1.8 · 280 / 150 · 0.997 √(γ N / λ)
/// = 8.7420 N/m², a = w b (2L/π) / (2 ξ m) = 1.1131 m/s².
#[test]
fn uk_na_walkers_and_crowd_by_hand() {
    use std::f64::consts::{PI, TAU};
    let s = deck();
    let s_eff_hand = 100.0 / PI / 0.634;
    // The code integrates |φ| by the midpoint rule at 0.25 m: 1e-5 on this half-sine.
    close(effective_span_m(&s, 0), s_eff_hand, 1e-4, "S_eff");
    let delta = TAU * 0.005;
    let gamma_hand = gamma_by_hand(delta, s_eff_hand, (0.02, 0.04), (40.0, 60.0));
    close(gamma_hand, 0.19183, 1e-4, "γ by hand");
    let walkers = UkNaGroup::new(&s, 0, UkNaClass::C, UkNaLoad::Walkers, None, None).unwrap();
    println!(
        "UK NA class C walkers, 50 m deck: k = {}, δ = {:.5}, S_eff = {:.3} m, γ = {:.6}, F = {:.2} N",
        walkers.k, walkers.delta, walkers.s_eff_m, walkers.gamma, walkers.amplitude_n
    );
    assert_eq!((walkers.n, walkers.k), (8, 0.997));
    close(walkers.gamma, gamma_hand, 1e-4, "γ");
    let f_hand = 280.0 * 0.997 * (1.0 + 7.0 * gamma_hand).sqrt();
    close(f_hand, 427.29, 1e-4, "F by hand");
    close(walkers.amplitude_n, f_hand, 1e-4, "F");
    let stride_peak = walkers.time_domain_peaks(&s, 0, 1e-3).unwrap()[0];
    let w = TAU * 2.0;
    let hand_peak = hand_sdof(75_000.0, 2.0, 0.005, 1.0, 50.0 / 1.7, |t| {
        f_hand * (PI * 1.7 * t / 50.0).sin() * (w * t).sin()
    });
    println!("  walkers peak: stride {stride_peak:.5} m/s², hand {hand_peak:.5} m/s²");
    close(hand_peak, 0.34433, 1e-4, "walkers peak by hand");
    close(stride_peak, hand_peak, 1e-3, "walkers peak");

    let crowd = UkNaCrowd::new(&s, 0, UkNaClass::C, 3.0, None, None);
    let gamma_crowd_hand = 0.23 * delta / 0.2;
    close(crowd.gamma, gamma_crowd_hand, 1e-12, "crowd γ");
    close(crowd.lambda, 2.0 / PI, 1e-4, "λ");
    let w_hand = 1.8 * 280.0 / 150.0 * 0.997 * (gamma_crowd_hand * 120.0 / (2.0 / PI)).sqrt();
    close(w_hand, 8.7420, 1e-4, "w by hand");
    close(crowd.load_n_per_m2, w_hand, 1e-4, "w");
    let a_hand = w_hand * 3.0 * (2.0 * 50.0 / PI) / (2.0 * 0.005 * 75_000.0);
    close(a_hand, 1.1131, 1e-4, "crowd peak by hand");
    println!(
        "UK NA class C crowd, 50 m deck: k = {}, γ = {:.6}, λ = {:.5}, w = {:.4} N/m², steady peak {:.4} m/s² (hand {a_hand:.4})",
        crowd.k,
        crowd.gamma,
        crowd.lambda,
        crowd.load_n_per_m2,
        crowd.steady_peaks(&s, 0)[0]
    );
    close(
        crowd.steady_peaks(&s, 0)[0],
        a_hand,
        1e-4,
        "crowd steady peak",
    );
    assert!(UkNaGroup::new(&s, 0, UkNaClass::A, UkNaLoad::Joggers, None, None).is_none());
}

/// UK NA on Aberfeldy (Table 18: 1.59 Hz, ξ 0.84 %, 63 m, Eq. 44, deck 2.12 m wide):
/// k(1.59) = 0.72 + 0.95 · (0.93 − 0.72) = 0.9195 on the walking curve's rising flank,
/// δ = 0.052779, S_eff = ∫|φ| / (0.634 max |φ|) = 37.37 m (Eq. 44 is one narrow loop between
/// the towers), γ bilinear between the 30 and 40 m curves at δ = 0.04 and 0.06; class B
/// walkers (N = 4) checked against the independent RK4 with the shape of Eq. 44; joggers
/// (N = 1) take the jogging curve, k(1.59) = 0.15 + 0.95 · 0.15 = 0.2925.
#[test]
fn uk_na_on_aberfeldy() {
    use std::f64::consts::{PI, TAU};
    let s = aberfeldy();
    let phi = |x: f64| 0.11867 - 1845.64 / (4.0 * PI * (x - 31.881).powi(2) + 513.413 * PI);
    let area: f64 = (0..63_000)
        .map(|i| phi((i as f64 + 0.5) * 1e-3).abs())
        .sum::<f64>()
        * 1e-3;
    let s_eff_hand = area / (0.634 * phi(31.881).abs());
    close(s_eff_hand, 37.37, 1e-3, "S_eff by hand");
    let walkers = UkNaGroup::new(&s, 0, UkNaClass::B, UkNaLoad::Walkers, None, None).unwrap();
    let k_hand = lerp(1.59, K_WALKING_AT[1], K_WALKING_AT[2]);
    close(k_hand, 0.9195, 1e-12, "k by hand");
    close(walkers.k, k_hand, 1e-12, "k(1.59)");
    close(walkers.s_eff_m, s_eff_hand, 1e-4, "S_eff");
    let delta = TAU * 0.0084;
    let gamma_hand = gamma_by_hand(delta, s_eff_hand, (0.04, 0.06), (30.0, 40.0));
    close(walkers.gamma, gamma_hand, 1e-4, "γ");
    let f_hand = 280.0 * k_hand * (1.0 + 3.0 * gamma_hand).sqrt();
    close(walkers.amplitude_n, f_hand, 1e-4, "F");
    let w = TAU * 1.59;
    let hand_peak = hand_sdof(2547.0, 1.59, 0.0084, phi(31.5), 63.0 / 1.7, |t| {
        f_hand * phi(1.7 * t).abs() * (w * t).sin()
    });
    let stride_peak = walkers.time_domain_peaks(&s, 0, 1e-3).unwrap()[0];
    println!(
        "UK NA class B walkers, Aberfeldy: k = {}, S_eff = {:.3} m, γ = {:.4}, F = {:.2} N, peak stride {stride_peak:.4}, hand {hand_peak:.4} m/s²",
        walkers.k, walkers.s_eff_m, walkers.gamma, walkers.amplitude_n
    );
    close(stride_peak, hand_peak, 2e-3, "walkers peak on Aberfeldy");
    let joggers = UkNaGroup::new(&s, 0, UkNaClass::B, UkNaLoad::Joggers, None, None).unwrap();
    let k_jog = lerp(1.59, K_JOGGING_AT[0], K_JOGGING_AT[1]);
    close(joggers.k, k_jog, 1e-12, "jogging k(1.59)");
    close(joggers.amplitude_n, 910.0 * k_jog, 1e-12, "one jogger");
    let crowd = UkNaCrowd::new(&s, 0, UkNaClass::B, 2.12, None, None);
    let lambda_hand = 0.634 * s_eff_hand / 63.0;
    close(crowd.lambda, lambda_hand, 1e-4, "λ");
    let n = 0.4 * 63.0 * 2.12;
    let gamma_crowd_hand = 0.23 * delta / 0.2;
    let w_hand = 1.8 * 280.0 / (63.0 * 2.12) * k_hand * (gamma_crowd_hand * n / lambda_hand).sqrt();
    close(crowd.load_n_per_m2, w_hand, 1e-4, "w");
    let a_hand = w_hand * 2.12 * area * phi(31.5).abs() / (2.0 * 0.0084 * 2547.0);
    println!(
        "UK NA class B crowd, Aberfeldy (b = 2.12 m): k = {}, γ = {:.4}, λ = {:.4}, w = {:.4} N/m², steady {:.4} m/s² (hand {a_hand:.4})",
        crowd.k,
        crowd.gamma,
        crowd.lambda,
        crowd.load_n_per_m2,
        crowd.steady_peaks(&s, 0)[0]
    );
    close(
        crowd.steady_peaks(&s, 0)[0],
        a_hand,
        1e-3,
        "crowd steady peak",
    );
}

/// Item 6: a code force is zero-mean (standing still at mid-span it gives exactly the
/// response of the harmonic alone: no static step, so no free vibration at t = 0 beyond the
/// harmonic's own), and it loads in the sign of the mode: on the negative lobe of a
/// two-half-wave mode it drives the mode as its mirror image on the positive lobe does.
#[test]
fn code_force_is_zero_mean_and_in_the_mode_sign() {
    let s = deck();
    let f = 100.0;
    let stride_peak =
        time_domain_peaks(&s, &[code_force(f, 2.0, 25.0, 0.0)], 1e-3, Some(20.0)).unwrap()[0];
    let w = std::f64::consts::TAU * 2.0;
    let hand = hand_sdof(75_000.0, 2.0, 0.005, 1.0, 20.0, |t| f * (w * t).sin());
    close(stride_peak, hand, 1e-3, "standing code force");

    let mut two = deck();
    two.modes[0].shape = ModeShape::Sine {
        length_m: 50.0,
        half_waves: 2,
    };
    two.points[0].x_m = 12.5;
    let neg =
        time_domain_peaks(&two, &[code_force(f, 2.0, 37.5, 0.0)], 1e-3, Some(20.0)).unwrap()[0];
    let pos =
        time_domain_peaks(&two, &[code_force(f, 2.0, 12.5, 0.0)], 1e-3, Some(20.0)).unwrap()[0];
    close(neg, pos, 1e-9, "negative lobe in the mode sign");
    close(pos, hand, 1e-3, "positive lobe");
}

/// A γ read beyond Fig. NA.9 warns: on an 8 m span (S_eff 8.03 m, below the 10 m curve) the
/// walkers' γ is held at the 10 m curve, an under-estimate, and the run says so; a `gamma:`
/// of the user's own silences it.
#[test]
fn a_gamma_beyond_fig_na9_warns() {
    use stride::guideline::{Class, Procedure, Request, assess};
    let mut s = deck();
    s.length_m = 8.0;
    s.modes[0].shape = ModeShape::Sine {
        length_m: 8.0,
        half_waves: 1,
    };
    s.points[0].x_m = 4.0;
    let request = |gamma| Request {
        procedure: Procedure::UkNa2008,
        class: Class::C,
        width_m: 2.0,
        load: UkNaLoad::Walkers,
        k: None,
        gamma,
        dt_s: 1e-3,
    };
    let modes = assess(&s, &request(None)).unwrap();
    let warnings = modes[0].warnings(&request(None));
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("outside Fig. NA.9") && w.contains("under-estimate")),
        "{warnings:?}"
    );
    assert!(modes[0].warnings(&request(Some(0.7))).is_empty());
}
