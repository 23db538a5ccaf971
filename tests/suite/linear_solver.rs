//! The coupled modal solver against closed forms of a single damped mode.

use std::f64::consts::TAU;
use stride::metrics::structural::response_metrics;
use stride::pedestrian::linear::{Body, Harmonic, LinearPedestrian, Pacing, SmdLaw};
use stride::solver::SolverError;
use stride::solver::modal::{Integrator, ModalResponse, SolverSettings, solve};
use stride::structure::{Direction, Mode, ModeShape, ResponsePoint, Structure};

const MASS_KG: f64 = 10_000.0;
const FN_HZ: f64 = 2.0;
const ZETA: f64 = 0.02;
const SPAN_M: f64 = 50.0;

/// A 50 m simply supported span, first mode 2 Hz, 2 % damping, response at mid-span.
fn span() -> Structure {
    Structure {
        length_m: SPAN_M,
        modes: vec![Mode {
            mass_kg: MASS_KG,
            frequency_hz: FN_HZ,
            damping_ratio: ZETA,
            shape: ModeShape::Sine {
                length_m: SPAN_M,
                half_waves: 1,
            },
        }],
        points: vec![ResponsePoint {
            name: "mid".into(),
            x_m: 25.0,
        }],
    }
}

fn walker(dlf: f64, x0_m: f64, speed_mps: f64) -> LinearPedestrian {
    LinearPedestrian {
        mass_kg: 80.0,
        count: 1,
        enter_at_s: 0.0,
        x0_m,
        direction: Direction::Forward,
        speed_mps,
        pacing: Pacing::Constant { fs_hz: FN_HZ },
        harmonics: Harmonic::with_default_phases(&[dlf]),
        body: Body::Force,
    }
}

fn settings(dt_s: f64, tail_s: f64, duration_s: Option<f64>) -> SolverSettings {
    SolverSettings {
        dt_s,
        integrator: Integrator::Rk4,
        tail_s,
        duration_s,
        record_series: false,
    }
}

/// Positive local maxima of the samples from index `from`.
fn peaks(a: &[f64], from: usize) -> Vec<f64> {
    (from.max(1)..a.len() - 1)
        .filter(|&i| a[i] > a[i - 1] && a[i] >= a[i + 1] && a[i] > 0.0)
        .map(|i| a[i])
        .collect()
}

/// Steady amplitude of |a| at mid-span over the last `last_s` seconds.
fn late_peak(r: &ModalResponse, last_s: f64) -> f64 {
    let a = &r.points[0].acceleration_mps2;
    let from = a.len() - (last_s / r.dt_s) as usize;
    a[from..].iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

/// Free decay after the pedestrian has left (the thesis identifies damping the same way,
/// Fig. 41): the logarithmic decrement over 20 cycles, δ = ln(a_0/a_20)/20, gives
/// ζ = δ/√(4π² + δ²) within 1 % of the mode's 2 %.
#[test]
fn free_decay_matches_damping_ratio() {
    let p = walker(0.4, 0.0, 1.5);
    let r = solve(&span(), &[p], &settings(1e-3, 12.0, None)).unwrap();
    let a = &r.points[0].acceleration_mps2;
    let left = r.window[0].samples(r.dt_s, a.len()).end;
    let pk = peaks(a, left + 100);
    assert!(pk.len() > 21, "{} peaks", pk.len());
    let delta = (pk[0] / pk[20]).ln() / 20.0;
    let zeta = delta / (TAU * TAU + delta * delta).sqrt();
    assert!(
        (zeta / ZETA - 1.0).abs() < 0.01,
        "identified ζ = {zeta}, mode ζ = {ZETA}"
    );
}

/// A pedestrian standing at mid-span (φ = 1) stepping at f_n: the steady acceleration
/// amplitude is ω² F φ² / (2 ζ k) = W DLF / (2 ζ m) (harmonic resonance of one mode).
/// 60 s is 15 time constants 1/(ζω). Within 1 %.
#[test]
fn resonance_reaches_closed_form_amplitude() {
    let p = walker(0.1, 25.0, 0.0);
    let expected = p.weight_n() * 0.1 / (2.0 * ZETA * MASS_KG);
    let r = solve(&span(), &[p], &settings(1e-3, 0.0, Some(60.0))).unwrap();
    let amp = late_peak(&r, 2.0);
    assert!(
        (amp / expected - 1.0).abs() < 0.01,
        "steady amplitude {amp}, closed form {expected}"
    );
}

/// Accuracy of RK4 against the closed form above as the step grows: relative error of the
/// steady resonant amplitude. Measured: 1.7e-7 at 1 ms, 1.6e-7 at 2 ms, 2.8e-8 at 5 ms
/// (ω h = 0.063), i.e. at the level of sampling the peak on the grid; asserted < 1e-5. So 1 ms,
/// as in the thesis, is far inside the accurate range for a 2 Hz mode.
#[test]
fn rk4_accuracy_versus_step() {
    for dt in [1e-3, 2e-3, 5e-3] {
        let p = walker(0.1, 25.0, 0.0);
        let expected = p.weight_n() * 0.1 / (2.0 * ZETA * MASS_KG);
        let r = solve(&span(), &[p], &settings(dt, 0.0, Some(60.0))).unwrap();
        let err = (late_peak(&r, 2.0) / expected - 1.0).abs();
        eprintln!("RK4 dt = {dt}: relative amplitude error {err:.2e}");
        assert!(err < 1e-5, "dt = {dt}: {err}");
    }
}

/// Off the structure a group neither loads nor couples: a group entering after the run ends
/// leaves the structure at rest, and a standing group without a duration is refused.
#[test]
fn groups_off_the_structure_do_nothing() {
    let late = LinearPedestrian {
        enter_at_s: 5.0,
        ..walker(0.4, 0.0, 1.5)
    };
    let r = solve(
        &span(),
        std::slice::from_ref(&late),
        &settings(1e-3, 0.0, Some(4.0)),
    )
    .unwrap();
    assert!(r.points[0].acceleration_mps2.iter().all(|a| *a == 0.0));
    assert!(r.window.is_empty());
    assert!(response_metrics(&r).is_err());
    let err = solve(
        &span(),
        &[walker(0.4, 25.0, 0.0)],
        &settings(1e-3, 0.0, None),
    )
    .unwrap_err();
    assert_eq!(err, SolverError::StandsStill);
    assert!(err.to_string().contains("duration"), "{err}");
}

/// Bad inputs are errors, not panics: a step too large for RK4, a response point off the
/// path, a bad mode.
#[test]
fn bad_inputs_are_errors() {
    let p = walker(0.4, 0.0, 1.5);
    let err = solve(&span(), std::slice::from_ref(&p), &settings(0.2, 0.0, None)).unwrap_err();
    assert!(
        matches!(err, SolverError::StepTooLarge { dt_s: 0.2, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("too large"), "{err}");
    let mut s = span();
    s.points[0].x_m = 60.0;
    assert!(
        solve(&s, std::slice::from_ref(&p), &settings(1e-3, 0.0, None))
            .unwrap_err()
            .to_string()
            .contains("outside")
    );
    let mut s = span();
    s.modes[0].mass_kg = 0.0;
    assert!(
        solve(&s, &[p], &settings(1e-3, 0.0, None))
            .unwrap_err()
            .to_string()
            .contains("mode 1")
    );
}

/// The series carries t, a and y at the point and the modal coordinate, all equally long,
/// and the SMD body acceleration is reported for SMD groups only.
#[test]
fn series_and_body_acceleration() {
    let smd = LinearPedestrian {
        body: Body::Smd(SmdLaw::SilvaPimentel2011.body(80.0, FN_HZ).unwrap()),
        ..walker(0.4, 0.0, 1.5)
    };
    let mut s = settings(1e-3, 1.0, None);
    s.record_series = true;
    let r = solve(&span(), &[smd, walker(0.4, 0.0, 1.5)], &s).unwrap();
    let series = r.series.as_ref().unwrap();
    let names: Vec<&str> = series.channels.iter().map(|c| c.0.as_str()).collect();
    assert_eq!(names, ["a_mid_mps2", "y_mid_m", "y_mode1_m"]);
    assert!(
        series
            .channels
            .iter()
            .all(|c| c.1.len() == series.t_s.len())
    );
    assert_eq!(series.channels[0].1, r.points[0].acceleration_mps2);
    assert!(r.pedestrians[0].body_acceleration_max_mps2.unwrap() > 0.0);
    assert_eq!(r.pedestrians[1].body_acceleration_max_mps2, None);
}
