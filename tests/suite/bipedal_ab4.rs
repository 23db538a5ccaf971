//! `solver.integrator: ab4` (Adams–Bashforth 4 between gait events, RK4 across them) against
//! the default RK4 on every kind of surface: the gait figures and coupled peaks agree to far
//! within the published tolerances, so the published checks hold for either scheme (they are
//! also run with both in `bipedal_rigid.rs`).

use crate::bipedal_common::*;
use stride::metrics::gait::pedestrian_metrics;
use stride::pedestrian::bipedal::{BipedalParams, Dof, FootPlacement};
use stride::solver::bipedal::{
    BipedalPedestrian, GaitIntegrator, GaitResponse, GaitSettings, InitialConditions,
    converge_start, simulate,
};
use stride::structure::{SineMotion, Surface};

/// Largest |AB4 − RK4| of f_s (Hz) and DLF1 on rigid ground and the platform. Both schemes are
/// fourth order: at dt 1e-3 their gap is ≈ 1e-7, and the published tolerances (0.02 in DLF1,
/// 0.04 Hz) are 2000× wider than this bound.
const GAIT_TOL: f64 = 1e-5;
/// Largest relative |AB4 − RK4| of a coupled peak acceleration (Fig. 91 allows 8 %).
const PEAK_TOL: f64 = 1e-4;
/// Largest difference of the settled TD phase on the platform, degrees.
const PHASE_TOL_DEG: f64 = 0.01;

fn both(
    surface: &Surface,
    peds: &[BipedalPedestrian],
    settings: GaitSettings,
) -> [GaitResponse; 2] {
    [GaitIntegrator::Rk4, GaitIntegrator::Ab4].map(|integrator| {
        let s = GaitSettings {
            integrator,
            ..settings
        };
        simulate(surface, peds, &s).expect("valid run")
    })
}

/// (f_s, DLF1) of pedestrian 0.
fn gait(r: &GaitResponse) -> (f64, f64) {
    let m = pedestrian_metrics(&r.pedestrians[0], r.dt_s).expect("steady gait");
    (m.fs_hz, m.dlf[0])
}

/// Table A.4, all 34 rows, BM1 and BM2 (E0 initial) at dt 1e-3 on rigid ground.
#[test]
fn table_a4_rows_agree() {
    let settings = GaitSettings {
        duration_s: Some(20.0),
        ..GaitSettings::default()
    };
    let mut worst = [0.0_f64; 2];
    for row in &read_table("tableA4_ts1_calibrated.csv") {
        for dof in [Dof::One, Dof::Two] {
            let ped = at_origin(table_a4_params(row, dof), InitialConditions::Given);
            let [rk4, ab4] = both(&Surface::Rigid, &[ped], settings);
            let ((f0, d0), (f1, d1)) = (gait(&rk4), gait(&ab4));
            let (df, dd) = ((f1 - f0).abs(), (d1 - d0).abs());
            worst = [worst[0].max(df), worst[1].max(dd)];
            assert!(
                df <= GAIT_TOL && dd <= GAIT_TOL,
                "{} {dof:?}: f_s {f0} vs {f1}, DLF1 {d0} vs {d1}",
                label(row)
            );
        }
    }
    println!(
        "Table A.4 BM1+BM2: largest |Δf_s| {:.1e} Hz, |ΔDLF1| {:.1e}",
        worst[0], worst[1]
    );
}

/// Table 40 set 1 (BM1) on the 1.61 Hz, 1.5 m/s² platform from first-TD phases 0–270°: the fixed
/// attack angle's settled TD phase (Fig. 79, ≈ 199°) within [`PHASE_TOL_DEG`], f_s and DLF1
/// of both foot rules within [`GAIT_TOL`].
#[test]
fn platform_agrees() {
    let settings = GaitSettings {
        duration_s: Some(30.0),
        ..GaitSettings::default()
    };
    for phase_deg in [0.0, 90.0, 180.0, 270.0] {
        let surface = Surface::Prescribed(SineMotion {
            acceleration_mps2: 1.5,
            frequency_hz: 1.61,
            phase_deg,
        });
        for foot_placement in [
            FootPlacement::FixedAttackAngle,
            FootPlacement::FixedStepLength,
        ] {
            let ped = at_origin(table40_set1(foot_placement), InitialConditions::Converged);
            let [rk4, ab4] = both(&surface, &[ped], settings);
            let [m0, m1] =
                [&rk4, &ab4].map(|r| pedestrian_metrics(&r.pedestrians[0], r.dt_s).expect("gait"));
            let (p0, p1) = (
                m0.td_phase_deg.expect("phase"),
                m1.td_phase_deg.expect("phase"),
            );
            let dp = ((p1 - p0 + 180.0).rem_euclid(360.0) - 180.0).abs();
            println!(
                "platform from {phase_deg}°, {foot_placement:?}: TD phase {p0:.2}° (Δ {dp:.1e}), f_s {:.4} (Δ {:.1e}), DLF1 {:.4} (Δ {:.1e})",
                m0.fs_hz,
                (m1.fs_hz - m0.fs_hz).abs(),
                m0.dlf[0],
                (m1.dlf[0] - m0.dlf[0]).abs()
            );
            assert!(dp <= PHASE_TOL_DEG, "TD phase {p0} vs {p1}");
            assert!((m0.fs_hz - m1.fs_hz).abs() <= GAIT_TOL);
            assert!((m0.dlf[0] - m1.dlf[0]).abs() <= GAIT_TOL);
        }
    }
}

fn peak(r: &GaitResponse) -> f64 {
    r.points[0]
        .acceleration_mps2
        .iter()
        .fold(0.0_f64, |m, a| m.max(a.abs()))
}

/// BM1 (Table 42 set 3) coupled to Aberfeldy, both foot rules (Fig. 91: 2.82 and 1.92 m/s²; the
/// fixed attack angle from the fixed-step converged θ0, as in `bipedal_surface.rs`), alone and
/// as two walkers 3 s apart (the generic, coupled path with several walkers).
#[test]
fn aberfeldy_agrees() {
    let fixed_step = table42_set3(FootPlacement::FixedStepLength);
    let settings = GaitSettings {
        duration_s: Some(20.0),
        ..GaitSettings::default()
    };
    let start = converge_start(&fixed_step, &settings).expect("converges");
    let fixed_angle = BipedalParams {
        attack_angle_deg: start.attack_angle_deg,
        vertical_velocity_mps: start.vertical_velocity_mps,
        ..table42_set3(FootPlacement::FixedAttackAngle)
    };
    for (params, published) in [(fixed_step, 2.82), (fixed_angle, 1.92)] {
        let rule = params.foot_placement;
        let ped = at_origin(params, InitialConditions::Converged);
        let second = BipedalPedestrian {
            entry_time_s: 3.0,
            ..ped
        };
        for peds in [vec![ped], vec![ped, second]] {
            let [rk4, ab4] = both(&aberfeldy(), &peds, GaitSettings::default());
            let (a0, a1) = (peak(&rk4), peak(&ab4));
            println!(
                "Aberfeldy {rule:?}, {} walker(s): peak {a0:.4} m/s² (relative Δ {:.1e}; thesis {published} for one)",
                peds.len(),
                (a1 / a0 - 1.0).abs()
            );
            assert!((a1 / a0 - 1.0).abs() <= PEAK_TOL, "peak {a0} vs {a1}");
            assert!(ab4.pedestrians.iter().all(|p| p.status.is_walking()));
            if peds.len() == 1 {
                assert!((a1 / published - 1.0).abs() <= 0.08, "peak {a1}");
            }
        }
    }
}

/// Largest |z_AB4 − z_RK4| of the CoM over a walk at time step `dt_s`, m: both schemes solve the
/// same model (the held BM2 control included), so the gap falls as dt⁴.
fn z_gap(params: BipedalParams, dt_s: f64) -> f64 {
    let settings = GaitSettings {
        dt_s,
        duration_s: Some(6.0),
        ..GaitSettings::default()
    };
    let ped = at_origin(params, InitialConditions::Given);
    let [rk4, ab4] = [GaitIntegrator::Rk4, GaitIntegrator::Ab4].map(|integrator| {
        let s = GaitSettings {
            integrator,
            record_series: true,
            ..settings
        };
        let series = simulate(&Surface::Rigid, &[ped], &s)
            .expect("valid run")
            .series
            .expect("recorded");
        let (_, z) = series
            .channels
            .into_iter()
            .find(|(n, _)| n == "p0_z_m")
            .expect("z channel");
        z
    });
    rk4.iter()
        .zip(&ab4)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
}

/// Fourth order: halving dt from 2e-3 to 1e-3 shrinks the AB4–RK4 gap of the CoM height at
/// least 8× (16× ideal) for BM1 and for BM2 with its control force acting (Table A.4 slow 1).
/// A control increment counted twice in x made BM2 first order (ratio 2).
#[test]
fn fourth_order_against_rk4() {
    let rows = read_table("tableA4_ts1_calibrated.csv");
    for dof in [Dof::One, Dof::Two] {
        let params = table_a4_params(&rows[0], dof);
        let (coarse, fine) = (z_gap(params, 2e-3), z_gap(params, 1e-3));
        println!(
            "{dof:?}: max |Δz| {coarse:.2e} m (dt 2e-3), {fine:.2e} m (dt 1e-3), ratio {:.1}",
            coarse / fine
        );
        assert!(coarse / fine >= 8.0, "{dof:?}: ratio {}", coarse / fine);
    }
}

/// Beyond its stability limit AB4 is refused with a reason, not let diverge into a "fall": a
/// 20 Hz mode at dt 4e-3 (ω·dt 0.50) and stiff legs at dt 0.01 (√(2·60 000/50)·0.01 = 0.49);
/// RK4 takes both.
#[test]
fn unstable_ab4_is_refused() {
    let Surface::Modal(mut bridge) = aberfeldy() else {
        unreachable!()
    };
    let mut high = bridge.modes[0].clone();
    high.frequency_hz = 20.0;
    bridge.modes.push(high);
    let stiff = BipedalParams {
        mass_kg: 50.0,
        leg_stiffness_n_per_m: 60_000.0,
        ..table42_set3(FootPlacement::FixedStepLength)
    };
    let cases = [
        (
            Surface::Modal(bridge),
            table42_set3(FootPlacement::FixedStepLength),
            4e-3,
            "mode 1",
        ),
        (Surface::Rigid, stiff, 1e-2, "the legs of pedestrian 0"),
    ];
    for (surface, params, dt_s, what) in cases {
        let ped = at_origin(params, InitialConditions::Given);
        let settings = GaitSettings {
            dt_s,
            duration_s: Some(5.0),
            ..GaitSettings::default()
        };
        assert!(simulate(&surface, &[ped], &settings).is_ok());
        let ab4 = GaitSettings {
            integrator: GaitIntegrator::Ab4,
            ..settings
        };
        let err = simulate(&surface, &[ped], &ab4)
            .expect_err("ab4 refused")
            .to_string();
        println!("{err}");
        assert!(
            err.contains("ab4 would be unstable") && err.contains(what),
            "{err}"
        );
    }
}
