//! Bipedal crowds (issue 15 item 3): each walker keeps its own Adams–Bashforth 4 history, so
//! one walker's gait event no longer sends the others back to RK4. On rigid ground walkers are
//! independent, and a walker in a crowd walks exactly as it walks alone; on a structure the
//! crowd stays within the default's tolerance (0.1 %) of RK4 at a tenth of the step.

use crate::bipedal_common::{aberfeldy, converged_bm1, staggered};
use stride::metrics::gait::pedestrian_metrics;
use stride::solver::Counters;
use stride::solver::bipedal::{GaitIntegrator, GaitResponse, GaitSettings, simulate};
use stride::structure::Surface;

/// The default scheme, `ab4` at 1 ms.
fn ab4() -> GaitSettings {
    GaitSettings {
        integrator: GaitIntegrator::Ab4,
        ..GaitSettings::default()
    }
}

/// Share of the walker-steps taken by Adams–Bashforth 4.
fn ab4_share(c: &Counters) -> f64 {
    c.walker_ab4_steps as f64 / c.walker_steps as f64
}

/// Ten walkers entering about 0.6 s apart on rigid ground for 20 s: each one's outcome (status,
/// steps, events, GRF) is that of the same walker alone, bit for bit, and the walker-steps and
/// those by AB4 add up to the lone runs' (before: every event restarted every walker's history,
/// and walker 0's outcome already differed; the bench's crowd of 50 took 52 % of its
/// walker-steps by AB4 against 98.7 % alone).
#[test]
fn rigid_crowd_walkers_walk_as_alone() {
    let settings = GaitSettings {
        duration_s: Some(20.0),
        ..ab4()
    };
    let walkers = staggered(converged_bm1(), 10, 0.6);
    let crowd = simulate(&Surface::Rigid, &walkers, &settings).expect("valid run");
    let mut lone = Counters::default();
    for (i, w) in walkers.iter().enumerate() {
        let alone = simulate(&Surface::Rigid, std::slice::from_ref(w), &settings).expect("run");
        lone.add(&alone.counters);
        let mut outcome = alone.pedestrians[0].clone();
        for e in &mut outcome.events {
            e.pedestrian = i;
        }
        assert_eq!(crowd.pedestrians[i], outcome, "walker {i}");
    }
    let c = crowd.counters;
    println!(
        "rigid crowd of 10: {:.1} % of walker-steps by AB4 (alone {:.1} %)",
        100.0 * ab4_share(&c),
        100.0 * ab4_share(&lone)
    );
    assert_eq!(
        (c.walker_steps, c.walker_ab4_steps, c.gait_events),
        (lone.walker_steps, lone.walker_ab4_steps, lone.gait_events),
        "crowd {c:?}, alone {lone:?}"
    );
}

/// Largest relative gap allowed against RK4 at a tenth of the step (the tolerance).
const TOL: f64 = 1e-3;

/// Peak and RMS of the mid-span acceleration over the whole run.
fn peak_rms(r: &GaitResponse) -> (f64, f64) {
    let a = &r.points[0].acceleration_mps2;
    let peak = a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let rms = (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt();
    (peak, rms)
}

/// Ten walkers crossing Aberfeldy about 0.6 s apart with the default (`ab4`, 1 ms): the
/// mid-span peak and RMS within 0.1 % of RK4 at 0.1 ms, and every walker's f_s and DLF1 within
/// 0.1 % of RK4 at the same 1 ms (the gait figures are read from the GRF samples, so their own
/// sampling moves DLF1 by about 2e-3 between 1 and 0.1 ms, whatever the scheme), while most
/// walker-steps go by AB4 (before: 88 %; a lone walker: 98.7 %).
#[test]
fn aberfeldy_crowd_within_tolerance_of_rk4() {
    let walkers = staggered(converged_bm1(), 10, 0.6);
    let surface = aberfeldy();
    let fast = simulate(&surface, &walkers, &ab4()).expect("valid run");
    let rk4 = |dt_s| {
        let settings = GaitSettings {
            dt_s,
            integrator: GaitIntegrator::Rk4,
            ..GaitSettings::default()
        };
        simulate(&surface, &walkers, &settings).expect("valid run")
    };
    let (fine, same) = (rk4(1e-4), rk4(1e-3));
    let ((p0, r0), (p1, r1)) = (peak_rms(&fine), peak_rms(&fast));
    let share = ab4_share(&fast.counters);
    println!(
        "Aberfeldy crowd of 10: peak {p0:.4} m/s² (relative {:+.1e}), RMS {r0:.4} ({:+.1e}); {:.1} % of walker-steps by AB4",
        p1 / p0 - 1.0,
        r1 / r0 - 1.0,
        100.0 * share
    );
    assert!((p1 / p0 - 1.0).abs() <= TOL, "peak {p1} vs {p0}");
    assert!((r1 / r0 - 1.0).abs() <= TOL, "RMS {r1} vs {r0}");
    let mut worst = 0.0_f64;
    for (i, (a, b)) in same.pedestrians.iter().zip(&fast.pedestrians).enumerate() {
        let (m0, m1) = (
            pedestrian_metrics(a, same.dt_s).expect("gait"),
            pedestrian_metrics(b, fast.dt_s).expect("gait"),
        );
        for (x0, x1, what) in [(m0.fs_hz, m1.fs_hz, "f_s"), (m0.dlf[0], m1.dlf[0], "DLF1")] {
            worst = worst.max((x1 / x0 - 1.0).abs());
            assert!(
                (x1 / x0 - 1.0).abs() <= TOL,
                "walker {i} {what}: {x1} vs {x0}"
            );
        }
    }
    println!("largest relative gap of a walker's f_s or DLF1 to RK4 at 1 ms: {worst:.1e}");
    assert!(share >= 0.95, "{:.1} % by AB4", 100.0 * share);
}
