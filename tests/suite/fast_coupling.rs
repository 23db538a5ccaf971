//! The default step of SMD runs (issue 15, item 1): the rule's expected error bounds what the
//! SMD coupling, held quadratic over a step as the load is, costs the structure's peak and the
//! body peak, and the step it gives holds the peak, RMS and running RMS within the tolerance,
//! against RK4 at a tenth of the step, on inputs built to hurt it: a stiff body
//! entering at mid-span, a lightly damped body tuned to the mode, heavy groups, a lightly
//! damped structure, several modes, a load that drives only the second mode, and a body
//! bouncing on the spot at the frequency where the coupling's error is largest
//! (docs/models.md "Default step").

use stride::metrics::structural::response_metrics;
use stride::pedestrian::linear::{Body, Harmonic, LinearPedestrian, Pacing, SmdBody};
use stride::solver::modal::rule::{DEFAULT_TOLERANCE, StepBounds};
use stride::solver::modal::{Integrator, SolverSettings, solve};
use stride::structure::{Direction, Mode, ModeShape, ResponsePoint, Structure};

/// Relative errors of `exact_quadratic` at `dt_s` against RK4 at dt/10, each the largest in
/// magnitude over the points (peak, RMS, 1-s running RMS) or the bodies (body peak).
pub fn errors(
    structure: &Structure,
    pedestrians: &[LinearPedestrian],
    duration_s: Option<f64>,
    dt_s: f64,
) -> [f64; 4] {
    let run = |integrator, dt_s| {
        let settings = SolverSettings {
            dt_s,
            integrator,
            tail_s: 5.0,
            duration_s,
            record_series: false,
        };
        let r = solve(structure, pedestrians, &settings).unwrap();
        let bodies: Vec<f64> = r
            .pedestrians
            .iter()
            .filter_map(|p| p.body_acceleration_max_mps2)
            .collect();
        (response_metrics(&r).unwrap(), bodies)
    };
    let (ours, our_bodies) = run(Integrator::ExactQuadratic, dt_s);
    let (fine, fine_bodies) = run(Integrator::Rk4, dt_s / 10.0);
    let mut e = [0.0_f64; 4];
    let mut keep = |i: usize, x: f64| {
        if x.abs() > e[i].abs() {
            e[i] = x;
        }
    };
    for (o, f) in ours.iter().zip(&fine) {
        keep(0, o.a_max_mps2 / f.a_max_mps2 - 1.0);
        keep(1, o.a_rms_mps2 / f.a_rms_mps2 - 1.0);
        keep(2, o.a_rms_1s_max_mps2 / f.a_rms_1s_max_mps2 - 1.0);
    }
    for (o, f) in our_bodies.iter().zip(&fine_bodies) {
        keep(3, o / f - 1.0);
    }
    e
}

/// A simply supported deck of `length_m` with sine modes (mass kg, frequency Hz, damping
/// ratio, half-waves), read at mid-span and at a quarter.
fn deck(length_m: f64, modes: &[(f64, f64, f64, u32)]) -> Structure {
    Structure {
        length_m,
        modes: modes
            .iter()
            .map(|&(mass_kg, frequency_hz, damping_ratio, half_waves)| Mode {
                mass_kg,
                frequency_hz,
                damping_ratio,
                shape: ModeShape::Sine {
                    length_m,
                    half_waves,
                },
            })
            .collect(),
        points: vec![
            ResponsePoint {
                name: "mid".into(),
                x_m: length_m / 2.0,
            },
            ResponsePoint {
                name: "quarter".into(),
                x_m: length_m / 4.0,
            },
        ],
    }
}

/// `count` synchronised 80-kg walkers from `x0_m` at `fs_hz` (0.75 m steps; standing with
/// `speed_mps` 0), with an SMD body (m_p kg, ξ_p, f_np Hz).
fn smd(count: u32, x0_m: f64, fs_hz: f64, dlfs: &[f64], body: (f64, f64, f64)) -> LinearPedestrian {
    LinearPedestrian {
        mass_kg: 80.0,
        count,
        enter_at_s: 0.0,
        x0_m,
        direction: Direction::Forward,
        speed_mps: 0.75 * fs_hz,
        pacing: Pacing::Constant { fs_hz },
        harmonics: Harmonic::with_default_phases(dlfs),
        body: Body::Smd(SmdBody::from_modal(body.0, body.1, body.2)),
    }
}

/// The adversarial cases: name, structure, pedestrians, fixed duration.
fn cases() -> Vec<(&'static str, Structure, Vec<LinearPedestrian>, Option<f64>)> {
    let one = deck(50.0, &[(5000.0, 2.0, 0.005, 1)]);
    let light = deck(50.0, &[(5000.0, 2.0, 0.001, 1)]);
    let three = deck(
        40.0,
        &[
            (8000.0, 2.0, 0.01, 1),
            (8000.0, 5.5, 0.01, 2),
            (8000.0, 9.0, 0.01, 3),
        ],
    );
    let crowd_deck = deck(50.0, &[(30000.0, 1.9, 0.005, 1), (30000.0, 7.6, 0.005, 2)]);
    let silva = (60.55, 0.535, 2.67);
    let standing = |fs_hz: f64, body| {
        let mut p = smd(1, 31.5, fs_hz, &[0.26], body);
        p.speed_mps = 0.0;
        vec![p]
    };
    vec![
        (
            "a stiff body (6 Hz) stepping on at mid-span",
            one.clone(),
            vec![smd(1, 25.0, 2.0, &[0.4], (80.0, 0.3, 6.0))],
            None,
        ),
        (
            "a lightly damped body (5 %) tuned to the mode, from mid-span",
            one.clone(),
            vec![smd(1, 25.0, 2.0, &[0.4], (80.0, 0.05, 2.0))],
            None,
        ),
        (
            "a group of 8 off resonance",
            one.clone(),
            vec![smd(8, 0.0, 1.7, &[0.4], silva)],
            None,
        ),
        (
            "a structure damped at 0.1 %",
            light,
            vec![smd(1, 0.0, 2.0, &[0.4], silva)],
            None,
        ),
        (
            "three modes, a stiff pair from 10 m",
            three,
            vec![smd(2, 10.0, 1.83, &[0.4, 0.1, 0.1], (60.0, 0.2, 5.5))],
            None,
        ),
        (
            "a load on the second mode only (4th harmonic at 7.6 Hz)",
            crowd_deck,
            vec![smd(10, 0.0, 1.9, &[0.0, 0.0, 0.0, 0.1], silva)],
            None,
        ),
        (
            "a Shahabpoor body (3 Hz, 27.5 %) bouncing at mid-span of Aberfeldy at 1.543 Hz",
            crate::linear_support::aberfeldy(),
            standing(1.543, (80.0, 0.275, 3.0)),
            Some(150.0),
        ),
        (
            "a Silva & Pimentel body bouncing at mid-span of Aberfeldy at 1.55 Hz",
            crate::linear_support::aberfeldy(),
            standing(1.55, silva),
            Some(150.0),
        ),
    ]
}

/// At the rule's step every figure is within the tolerance, and at the rule's step and at
/// 5 ms the peak and the body peak within the rule's expected error for that step, RMS and
/// running RMS within the tolerance (their error is the window's edges, known to a step,
/// which the rule does not model: docs/models.md "Default step"). With the coupling held
/// linear, the rule expected 3.3e-4 at 5 ms for the tuned body (measured peak +3.7e-4) and
/// 7.4e-4 for the bouncing Shahabpoor body (measured RMS −1.04e-3, body peak −1.6e-3).
#[test]
fn the_rule_bounds_the_coupling_error_on_adversarial_inputs() {
    for (name, structure, pedestrians, duration_s) in cases() {
        let bounds = StepBounds::of(&structure, &pedestrians);
        let rule = bounds.default_step(Integrator::ExactQuadratic, DEFAULT_TOLERANCE);
        for dt_s in [rule, 0.005] {
            let expected = bounds.expected_error(Integrator::ExactQuadratic, dt_s);
            let e = errors(&structure, &pedestrians, duration_s, dt_s);
            eprintln!(
                "{name}: rule {rule} s, dt {dt_s} s, expected {expected:.2e}: peak {:+.2e}, rms {:+.2e}, 1-s rms {:+.2e}, body {:+.2e}",
                e[0], e[1], e[2], e[3]
            );
            for (what, x) in ["peak", "rms", "1-s rms", "body peak"].iter().zip(e) {
                let bound = if matches!(*what, "peak" | "body peak") {
                    expected
                } else {
                    DEFAULT_TOLERANCE
                };
                assert!(
                    x.abs() <= bound,
                    "{name}, dt {dt_s}: {what} {x:+.2e} beyond {bound:.2e}"
                );
                if dt_s == rule {
                    assert!(x.abs() <= DEFAULT_TOLERANCE, "{name}: {what} {x:+.2e}");
                }
            }
        }
    }
}

/// The coupling held quadratic earns the largest default step where the linear hold was worst:
/// the two bodies bouncing on the spot at mid-span of Aberfeldy, on the flank of the coupled
/// resonance, get 25 ms (the Shahabpoor body, 3 Hz at 27.5 %: its coupling's h⁴ term refuses
/// 40 ms) and 40 ms (the Silva & Pimentel body; 25 ms was the cap until session 13), and there
/// every figure is within the tolerance, the peak and the body peak within the rule's expected
/// error. With the coupling held linear the rule gave them 2.5
/// and 4 ms, and at 10 ms the Shahabpoor body's peak was off by −3.5e-3 (RMS −4.1e-3, body
/// peak −6.4e-3).
#[test]
fn bouncing_bodies_get_and_hold_the_largest_step() {
    let structure = crate::linear_support::aberfeldy();
    for (fs_hz, body, step) in [
        (1.543, (80.0, 0.275, 3.0), 0.025),
        (1.55, (60.55, 0.535, 2.67), 0.04),
    ] {
        let mut p = smd(1, 31.5, fs_hz, &[0.26], body);
        p.speed_mps = 0.0;
        let bounds = StepBounds::of(&structure, std::slice::from_ref(&p));
        let rule = bounds.default_step(Integrator::ExactQuadratic, DEFAULT_TOLERANCE);
        let expected = bounds.expected_error(Integrator::ExactQuadratic, rule);
        let e = errors(&structure, &[p], Some(150.0), rule);
        eprintln!(
            "{fs_hz} Hz: rule {rule} s, expected {expected:.2e}: peak {:+.2e}, rms {:+.2e}, 1-s rms {:+.2e}, body {:+.2e}",
            e[0], e[1], e[2], e[3]
        );
        assert_eq!(rule, step, "{fs_hz} Hz");
        assert!(e.iter().all(|x| x.abs() <= DEFAULT_TOLERANCE), "{e:?}");
        assert!(
            e[0].abs() <= expected && e[3].abs() <= expected,
            "{e:?} against {expected:.2e}"
        );
    }
}
