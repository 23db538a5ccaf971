//! `solver.integrator: ab4` (Adams–Bashforth 4 between gait events, RK4 across them) against
//! the default RK4 on every kind of surface: the gait figures and coupled peaks agree to far
//! within the published tolerances, so the published checks hold for either scheme (they are
//! also run with both in `bipedal_rigid.rs`).

mod bipedal_common;

use bipedal_common::*;
use stride::pedestrian::bipedal::{BipedalParams, Dof, FootPlacement};
use stride::solver::bipedal::{
    BipedalPedestrian, GaitIntegrator, GaitResponse, GaitSettings, InitialConditions,
    converge_start, simulate,
};
use stride::structure::{SineMotion, Surface};

/// Largest |AB4 − RK4| of f_s (Hz) and DLF1 allowed on rigid ground and the platform: 1/20 of
/// the Table A.4 DLF1 tolerance (0.02) and of the BM2 f_s tolerance (0.04 Hz).
const GAIT_TOL: f64 = 1e-3;
/// Largest relative |AB4 − RK4| of a coupled peak acceleration: 1/16 of the 8 % of Fig. 91.
const PEAK_TOL: f64 = 0.005;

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
        simulate(surface, peds, &s, false).expect("valid run")
    })
}

/// (f_s, DLF1) of pedestrian 0.
fn gait(r: &GaitResponse) -> (f64, f64) {
    let m = r.pedestrians[0].metrics.as_ref().expect("steady gait");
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
/// attack angle's settled TD phase (Fig. 79, ≈ 199°) within 0.5°, and the fixed step length's
/// f_s and DLF1 within [`GAIT_TOL`].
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
            let [m0, m1] = [&rk4, &ab4].map(|r| r.pedestrians[0].metrics.clone().expect("gait"));
            let (p0, p1) = (
                m0.td_phase_deg.expect("phase"),
                m1.td_phase_deg.expect("phase"),
            );
            let dp = ((p1 - p0 + 180.0).rem_euclid(360.0) - 180.0).abs();
            println!(
                "platform from {phase_deg}°, {foot_placement:?}: TD phase {p0:.2}° vs {p1:.2}°, f_s {:.4} vs {:.4}, DLF1 {:.4} vs {:.4}",
                m0.fs_hz, m1.fs_hz, m0.dlf[0], m1.dlf[0]
            );
            assert!(dp <= 0.5, "TD phase {p0} vs {p1}");
            assert!((m0.fs_hz - m1.fs_hz).abs() <= GAIT_TOL);
            assert!((m0.dlf[0] - m1.dlf[0]).abs() <= GAIT_TOL);
        }
    }
}

fn peak(r: &GaitResponse) -> f64 {
    r.points[0].iter().fold(0.0_f64, |m, a| m.max(a.abs()))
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
                "Aberfeldy {rule:?}, {} walker(s): peak {a0:.4} vs {a1:.4} m/s² (thesis {published} for one)",
                peds.len()
            );
            assert!((a1 / a0 - 1.0).abs() <= PEAK_TOL, "peak {a0} vs {a1}");
            assert!(ab4.pedestrians.iter().all(|p| p.status.is_walking()));
            if peds.len() == 1 {
                assert!((a1 / published - 1.0).abs() <= 0.08, "peak {a1}");
            }
        }
    }
}
