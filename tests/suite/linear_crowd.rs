//! Crowds of groups entering at different times: the solver integrates only the groups on the
//! structure, which must not change the response.

use crate::linear_support::{aberfeldy, group, zlotnicka};
use stride::pedestrian::linear::LinearPedestrian;
use stride::solver::modal::{ModalResponse, SolverSettings, solve};
use stride::structure::Structure;

fn settings(duration_s: f64) -> SolverSettings {
    SolverSettings {
        duration_s: Some(duration_s),
        ..SolverSettings::default()
    }
}

fn peak(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

fn acceleration(r: &ModalResponse) -> &[f64] {
    &r.points[0].acceleration_mps2
}

/// MF loads enter Eqs. 14–15 linearly (Sec. 3.1: null body parameters), so the response to a
/// crowd is the sum of the responses to each group alone. Twelve groups entering between 0 and
/// 40 s, some mid-span, over 90 s on Aberfeldy and on Złotnicka: the crowd run against the
/// sum of twelve single runs, within 1e-9 of the peak (rounding only).
#[test]
fn moving_force_crowd_superposes() {
    for structure in [aberfeldy(), zlotnicka()] {
        crowd_superposes(&structure);
    }
}

fn crowd_superposes(structure: &Structure) {
    let crowd: Vec<LinearPedestrian> = (0..12)
        .map(|k| LinearPedestrian {
            enter_at_s: 3.3 * f64::from(k),
            x0_m: if k % 3 == 2 { 20.0 } else { 0.0 },
            ..group(
                70.0 + f64::from(k),
                1,
                1.5 + 0.01 * f64::from(k),
                1.3,
                0.3,
                false,
            )
        })
        .collect();
    let together = solve(structure, &crowd, &settings(90.0)).unwrap();
    let mut sum = vec![0.0; acceleration(&together).len()];
    for p in &crowd {
        let alone = solve(structure, std::slice::from_ref(p), &settings(90.0)).unwrap();
        for (s, a) in sum.iter_mut().zip(acceleration(&alone)) {
            *s += a;
        }
    }
    let scale = peak(acceleration(&together));
    let worst = acceleration(&together)
        .iter()
        .zip(&sum)
        .fold(0.0, |m: f64, (a, b)| m.max((a - b).abs()));
    eprintln!("crowd peak {scale:.4} m/s², largest deviation from superposition {worst:.2e}");
    assert!(scale > 0.01, "crowd peak {scale}");
    assert!(worst <= 1e-9 * scale, "deviation {worst} vs peak {scale}");
}

/// An SMD group (Silva & Pimentel 2011, Table 12) entering 7.25 s late responds exactly as the
/// early one, shifted by 7.25 s: the structure is at rest before, and the body is at rest until
/// it steps on (Eq. 12 with φ = 0). Within 1e-9 of the peak; the structure does not move
/// before the entry, and the body peak ü_p agrees to 1e-9. Entry and exit lie a quarter step
/// off the sample grid, so rounding cannot move a boundary sample (Eq. 44 has φ(0) ≠ 0).
#[test]
fn smd_late_entry_is_a_time_shift() {
    let structure = aberfeldy();
    let early = LinearPedestrian {
        enter_at_s: 0.000_25,
        ..group(80.0, 1, 1.56, 1.404, 0.27, true)
    };
    let late = LinearPedestrian {
        enter_at_s: 7.250_25,
        ..early.clone()
    };
    let shift = 7250;
    let a = solve(&structure, std::slice::from_ref(&early), &settings(50.0)).unwrap();
    let b = solve(&structure, std::slice::from_ref(&late), &settings(57.25)).unwrap();
    let (a_early, a_late) = (acceleration(&a), acceleration(&b));
    assert!(a_late[..shift].iter().all(|v| *v == 0.0));
    let scale = peak(a_early);
    let worst = a_early
        .iter()
        .zip(&a_late[shift..])
        .fold(0.0, |m: f64, (x, y)| m.max((x - y).abs()));
    eprintln!("peak {scale:.4} m/s², largest deviation of the shifted run {worst:.2e}");
    assert!(worst <= 1e-9 * scale, "deviation {worst} vs peak {scale}");
    let body = |r: &ModalResponse| r.pedestrians[0].body_acceleration_max_mps2.unwrap();
    assert!((body(&a) / body(&b) - 1.0).abs() < 1e-9);
}
