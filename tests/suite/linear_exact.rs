//! The exact-propagator integrator against RK4 and a closed form: equal accuracy on the
//! thesis crossings (a_max within 0.1 % of RK4 at dt 1e-4).

use crate::linear_support::{aberfeldy, group, zlotnicka};
use stride::metrics::structural::{PointMetrics, response_metrics};
use stride::pedestrian::linear::{Harmonic, LinearPedestrian};
use stride::solver::modal::{Integrator, ModalResponse, SolverSettings, solve};
use stride::structure::{Mode, ModeShape, ResponsePoint, Structure};

fn run(
    structure: &Structure,
    p: &LinearPedestrian,
    integrator: Integrator,
    dt_s: f64,
    duration_s: Option<f64>,
) -> ModalResponse {
    let settings = SolverSettings {
        dt_s,
        integrator,
        duration_s,
        ..SolverSettings::default()
    };
    solve(structure, std::slice::from_ref(p), &settings).unwrap()
}

fn metrics(r: &ModalResponse) -> PointMetrics {
    response_metrics(r).unwrap()[0]
}

/// Aberfeldy TS-P2 at 1.56 Hz, MF (DLF 0.26) and SMD (Silva & Pimentel, DLF 0.27), and the
/// Złotnicka group of 16 SMD pedestrians (Fig. 45): the exact scheme at dt 1e-3 against RK4 at
/// dt 1e-4, a_max, a_rms and the SMD body peak |ü_p| each within 0.1 %.
#[test]
fn exact_matches_fine_rk4_on_thesis_crossings() {
    let cases = [
        (
            "Aberfeldy MF",
            aberfeldy(),
            group(80.0, 1, 1.56, 1.404, 0.26, false),
        ),
        (
            "Aberfeldy SMD",
            aberfeldy(),
            group(80.0, 1, 1.56, 1.404, 0.27, true),
        ),
        (
            "Zlotnicka SMD N=16",
            zlotnicka(),
            group(72.3, 16, 2.07, 1.51, 0.273, true),
        ),
    ];
    for (name, structure, p) in cases {
        let fine = run(&structure, &p, Integrator::Rk4, 1e-4, None);
        let rk4 = run(&structure, &p, Integrator::Rk4, 1e-3, None);
        let exact = run(&structure, &p, Integrator::Exact, 1e-3, None);
        let (f, r, e) = (metrics(&fine), metrics(&rk4), metrics(&exact));
        let dev = |ours: f64, reference: f64| ours / reference - 1.0;
        eprintln!(
            "{name}: a_max RK4 1e-4 {:.5}, RK4 1e-3 {:+.2e}, exact 1e-3 {:+.2e}; a_rms exact {:+.2e}",
            f.a_max_mps2,
            dev(r.a_max_mps2, f.a_max_mps2),
            dev(e.a_max_mps2, f.a_max_mps2),
            dev(e.a_rms_mps2, f.a_rms_mps2),
        );
        assert!(dev(e.a_max_mps2, f.a_max_mps2).abs() < 1e-3, "{name} a_max");
        assert!(dev(e.a_rms_mps2, f.a_rms_mps2).abs() < 1e-3, "{name} a_rms");
        if let (Some(bf), Some(be)) = (
            fine.pedestrians[0].body_acceleration_max_mps2,
            exact.pedestrians[0].body_acceleration_max_mps2,
        ) {
            eprintln!(
                "{name}: body peak RK4 1e-4 {bf:.5}, exact {:+.2e}",
                dev(be, bf)
            );
            assert!(dev(be, bf).abs() < 1e-3, "{name} body peak");
        }
    }
}

/// A pedestrian standing at mid-span of a 2 Hz, 2 % mode (φ = 1) stepping at f_n: steady
/// amplitude W DLF / (2 ζ m) (harmonic resonance of one mode, as in linear_solver.rs), 60 s.
/// The piecewise-linear load is off by about (ω h)²/12 ≈ 1.3e-5 at 1 ms; asserted < 1e-4.
#[test]
fn exact_resonance_reaches_closed_form_amplitude() {
    let (mass_kg, fn_hz, zeta) = (10_000.0, 2.0, 0.02);
    let span = Structure {
        length_m: 50.0,
        modes: vec![Mode {
            mass_kg,
            frequency_hz: fn_hz,
            damping_ratio: zeta,
            shape: ModeShape::Sine {
                length_m: 50.0,
                half_waves: 1,
            },
        }],
        points: vec![ResponsePoint {
            name: "mid".into(),
            x_m: 25.0,
        }],
    };
    let p = LinearPedestrian {
        x0_m: 25.0,
        speed_mps: 0.0,
        harmonics: Harmonic::with_default_phases(&[0.1]),
        ..group(80.0, 1, fn_hz, 0.0, 0.1, false)
    };
    let expected = p.weight_n() * 0.1 / (2.0 * zeta * mass_kg);
    let r = run(&span, &p, Integrator::Exact, 1e-3, Some(60.0));
    let a = &r.points[0].acceleration_mps2;
    let amp = a[a.len() - 2000..]
        .iter()
        .fold(0.0, |m: f64, v| m.max(v.abs()));
    let err = amp / expected - 1.0;
    eprintln!("exact: steady amplitude {amp:.6}, closed form {expected:.6}, {err:+.2e}");
    assert!(err.abs() < 1e-4, "{err}");
}
