//! The walking direction: a backward crossing (entering at x = L) of a structure whose mode
//! shape is mirrored, φ'(x) = φ(L − x), is the forward crossing of the original, for MF, SMD
//! and BM1; on a symmetric shape the two directions give the same response, and two MF
//! pedestrians entering from opposite ends load a symmetric mode symmetrically.
//!
//! Tolerance: 1e-9 of the peak acceleration. The two runs differ only by the rounding of
//! x = L − s and of the mirrored shape's samples, φ(L − i dx) against φ((n − i) dx).

use crate::bipedal_common::{at_origin, table42_set3};
use crate::linear_support::group;
use stride::pedestrian::bipedal::FootPlacement;
use stride::pedestrian::linear::LinearPedestrian;
use stride::solver::bipedal::{GaitSettings, InitialConditions, simulate};
use stride::solver::modal::{SolverSettings, solve};
use stride::structure::{Direction, Mode, ModeShape, ResponsePoint, ShapeExpr, Structure, Surface};

const SPAN_M: f64 = 40.0;
const TOLERANCE: f64 = 1e-9;

/// A 40 m span with one 1.6 Hz mode of shape `shape` (an expression of x) and a response
/// point at `point_m`.
fn span(shape: &str, point_m: f64) -> Structure {
    Structure {
        length_m: SPAN_M,
        modes: vec![Mode {
            mass_kg: 4000.0,
            frequency_hz: 1.6,
            damping_ratio: 0.01,
            shape: ModeShape::Expr(ShapeExpr::parse(shape).expect("shape parses")),
        }],
        points: vec![ResponsePoint {
            name: "p".into(),
            x_m: point_m,
        }],
    }
}

/// An unsymmetric shape and its mirror φ(L − x), with the response point mirrored too.
fn unsymmetric() -> (Structure, Structure) {
    (
        span("sin(pi*x/40) + 0.4*sin(2*pi*x/40)", 12.0),
        span("sin(pi*(40-x)/40) + 0.4*sin(2*pi*(40-x)/40)", SPAN_M - 12.0),
    )
}

fn backward(p: LinearPedestrian) -> LinearPedestrian {
    LinearPedestrian {
        direction: Direction::Backward,
        ..p
    }
}

/// Largest |a − b| over the largest |a|.
fn relative_gap(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "histories of different lengths");
    let peak = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let gap = a
        .iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    gap / peak
}

#[test]
fn backward_on_the_mirror_is_forward_mf_and_smd() {
    let (original, mirrored) = unsymmetric();
    let settings = SolverSettings {
        record_series: true,
        ..SolverSettings::default()
    };
    for smd in [false, true] {
        let p = group(75.0, 1, 1.6, 1.3, 0.4, smd);
        let fwd = solve(&original, std::slice::from_ref(&p), &settings).unwrap();
        let bwd = solve(&mirrored, &[backward(p)], &settings).unwrap();
        let gap = relative_gap(
            &fwd.points[0].acceleration_mps2,
            &bwd.points[0].acceleration_mps2,
        );
        println!("smd {smd}: relative gap {gap:.2e}");
        assert!(gap <= TOLERANCE, "smd {smd}: gap {gap:e}");
        assert_eq!(fwd.window, bwd.window);
        let (f, b) = (fwd.series.unwrap(), bwd.series.unwrap());
        for ((name, x), (_, y)) in f.channels.iter().zip(&b.channels) {
            assert!(relative_gap(x, y) <= TOLERANCE, "{name}");
        }
        if smd {
            let (f, b) = (
                fwd.pedestrians[0].body_acceleration_max_mps2.unwrap(),
                bwd.pedestrians[0].body_acceleration_max_mps2.unwrap(),
            );
            assert!((f - b).abs() <= TOLERANCE * f, "body {f} against {b}");
        }
    }
}

#[test]
fn backward_on_the_mirror_is_forward_bm1() {
    let (original, mirrored) = unsymmetric();
    let walker = at_origin(
        table42_set3(FootPlacement::FixedStepLength),
        InitialConditions::Given,
    );
    let settings = GaitSettings::default();
    let fwd = simulate(&Surface::Modal(original), &[walker], &settings).unwrap();
    let back = stride::solver::bipedal::BipedalPedestrian {
        direction: Direction::Backward,
        ..walker
    };
    let bwd = simulate(&Surface::Modal(mirrored), &[back], &settings).unwrap();
    let gap = relative_gap(
        &fwd.points[0].acceleration_mps2,
        &bwd.points[0].acceleration_mps2,
    );
    println!("bm1: relative gap {gap:.2e}");
    assert!(gap <= TOLERANCE, "gap {gap:e}");
    assert_eq!(fwd.window, bwd.window);
    let (f, b) = (&fwd.pedestrians[0], &bwd.pedestrians[0]);
    assert_eq!(f.steps.len(), b.steps.len());
    for (sf, sb) in f.steps.iter().zip(&b.steps) {
        assert!((sf.td_time_s - sb.td_time_s).abs() <= 1e-9);
        assert!((sf.foot_x_m - sb.foot_x_m).abs() <= 1e-9);
    }
}

#[test]
fn symmetric_shape_gives_the_same_response_both_ways() {
    let s = span("sin(pi*x/40)", SPAN_M / 2.0);
    let settings = SolverSettings::default();
    let p = group(75.0, 1, 1.6, 1.3, 0.4, true);
    let fwd = solve(&s, std::slice::from_ref(&p), &settings).unwrap();
    let bwd = solve(&s, &[backward(p)], &settings).unwrap();
    let gap = relative_gap(
        &fwd.points[0].acceleration_mps2,
        &bwd.points[0].acceleration_mps2,
    );
    assert!(gap <= TOLERANCE, "gap {gap:e}");
}

#[test]
fn two_walkers_from_opposite_ends_respond_symmetrically() {
    let mut s = span("sin(pi*x/40)", 10.0);
    s.points.push(ResponsePoint {
        name: "mirror".into(),
        x_m: SPAN_M - 10.0,
    });
    let p = group(75.0, 1, 1.6, 1.3, 0.4, false);
    let r = solve(&s, &[p.clone(), backward(p)], &SolverSettings::default()).unwrap();
    let gap = relative_gap(
        &r.points[0].acceleration_mps2,
        &r.points[1].acceleration_mps2,
    );
    assert!(gap <= TOLERANCE, "gap {gap:e}");
}
