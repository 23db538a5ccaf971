//! BM1/BM2 on a prescribed moving surface (Table 40 set 1, Eqs. 34–38, Fig. 79) and coupled to
//! the Aberfeldy footbridge (Table 42 set 3, Table 41, Eq. 44, Fig. 91).

use crate::bipedal_common::{aberfeldy, at_origin, table40_set1, table42_set3};

use stride::metrics::gait::{GaitMetrics, pedestrian_metrics};
use stride::pedestrian::bipedal::{BipedalParams, Dof, Energy, FootPlacement};
use stride::solver::bipedal::{
    BipedalPedestrian, GaitResponse, GaitSettings, InitialConditions, converge_start, simulate,
};
use stride::structure::{SineMotion, Surface};

/// Table 40 set 2 (BM2, printed E0 828.13 J is replaced by the initial energy, docs/models.md).
fn table40_set2(foot_placement: FootPlacement) -> BipedalParams {
    BipedalParams {
        dof: Dof::Two,
        damping_ratio: 0.089,
        attack_angle_deg: 72.2,
        vertical_velocity_mps: -0.162,
        forward_velocity_mps: 1.02,
        step_length_m: 0.92 / 1.61,
        ..table40_set1(foot_placement)
    }
}

fn on_platform(params: BipedalParams, surface: Surface) -> GaitMetrics {
    let settings = GaitSettings {
        duration_s: Some(30.0),
        ..GaitSettings::default()
    };
    let ped = at_origin(params, InitialConditions::Converged);
    let r = simulate(&surface, &[ped], &settings).expect("valid run");
    pedestrian_metrics(&r.pedestrians[0], r.dt_s).expect("steady gait")
}

fn platform(acceleration_mps2: f64, phase_deg: f64) -> Surface {
    Surface::Prescribed(SineMotion {
        acceleration_mps2,
        frequency_hz: 1.61,
        phase_deg,
    })
}

fn angle_diff(a: f64, b: f64) -> f64 {
    ((a - b + 180.0).rem_euclid(360.0) - 180.0).abs()
}

const PHASES: [f64; 4] = [0.0, 90.0, 180.0, 270.0];

/// Fig. 79 b/d/f/h: with a fixed attack angle the touch-down phase on the 1.61 Hz, 1.5 m/s²
/// platform converges to one value from any first-TD phase (thesis 199°; independent 198°).
#[test]
fn fixed_attack_angle_phase_converges() {
    let phases: Vec<f64> = PHASES
        .iter()
        .map(|&p| {
            on_platform(
                table40_set1(FootPlacement::FixedAttackAngle),
                platform(1.5, p),
            )
            .td_phase_deg
            .unwrap()
        })
        .collect();
    println!("fixed attack angle, 1.5 m/s²: steady TD phases {phases:.1?} from starts {PHASES:?}");
    for p in &phases {
        assert!(
            angle_diff(*p, 199.0) <= 5.0,
            "TD phase {p}° (Fig. 79: 199°)"
        );
        assert!(
            angle_diff(*p, phases[0]) <= 3.0,
            "phases {phases:?} should coincide"
        );
    }
}

/// Fig. 79 a/c/e/g and Fig. 83: with a fixed step length the TD phase stays within 15° of its
/// start; DLF1 rises above the rigid value at 180° and 270° and falls at 90°, and the rise
/// grows with the acceleration level (0.5, 1.0, 1.5 m/s²). 0° is reported.
#[test]
fn fixed_step_length_phase_and_dlf() {
    let rigid = on_platform(table40_set1(FootPlacement::FixedStepLength), Surface::Rigid).dlf[0];
    println!("rigid DLF1 {rigid:.4}");
    let mut previous = [rigid; 4];
    for acceleration in [0.5, 1.0, 1.5] {
        let mut dlf = [0.0; 4];
        for (i, &start) in PHASES.iter().enumerate() {
            let m = on_platform(
                table40_set1(FootPlacement::FixedStepLength),
                platform(acceleration, start),
            );
            let phase = m.td_phase_deg.unwrap();
            dlf[i] = m.dlf[0];
            println!(
                "{acceleration} m/s², start {start:5.1}°: steady TD phase {phase:6.1}°, DLF1 {:.4} ({:+.1} % of rigid), valid {}",
                m.dlf[0],
                100.0 * (m.dlf[0] / rigid - 1.0),
                m.gait_valid
            );
            assert!(
                angle_diff(phase, start) <= 15.0,
                "phase drifted from {start}° to {phase}°"
            );
        }
        assert!(
            dlf[2] > rigid && dlf[3] > rigid,
            "{acceleration}: DLF1 {dlf:?} vs rigid {rigid}"
        );
        assert!(
            dlf[1] < rigid,
            "{acceleration}: DLF1 at 90° {} vs rigid {rigid}",
            dlf[1]
        );
        assert!(
            dlf[2] > previous[2] && dlf[3] > previous[3],
            "rise grows with the level: {dlf:?} after {previous:?}"
        );
        previous = dlf;
    }
}

/// BM2 (Table 40 set 2) on the 1.5 m/s² platform: reported, not asserted beyond a finished run
/// (Fig. 80: BM2 with fixed step length varies its step frequency strongly).
#[test]
fn bm2_on_platform_report() {
    for fp in [
        FootPlacement::FixedStepLength,
        FootPlacement::FixedAttackAngle,
    ] {
        let rigid = on_platform(table40_set2(fp), Surface::Rigid);
        println!(
            "BM2 {fp:?} rigid: fs {:.3} v {:.3} DLF1 {:.3}",
            rigid.fs_hz, rigid.v_mps, rigid.dlf[0]
        );
        for start in PHASES {
            let settings = GaitSettings {
                duration_s: Some(30.0),
                ..GaitSettings::default()
            };
            let ped = at_origin(table40_set2(fp), InitialConditions::Converged);
            let r = simulate(&platform(1.5, start), &[ped], &settings).expect("valid run");
            let o = &r.pedestrians[0];
            match pedestrian_metrics(o, r.dt_s) {
                Ok(m) => println!(
                    "BM2 {fp:?} start {start:5.1}°: fs {:.3} v {:.3} DLF1 {:.3} TD phase {:.1}° valid {}",
                    m.fs_hz,
                    m.v_mps,
                    m.dlf[0],
                    m.td_phase_deg.unwrap(),
                    m.gait_valid
                ),
                Err(e) => println!("BM2 {fp:?} start {start:5.1}°: {:?} {e}", o.status),
            }
        }
    }
}

fn cross(params: BipedalParams) -> (GaitResponse, f64) {
    let ped = at_origin(params, InitialConditions::Converged);
    let r = simulate(&aberfeldy(), &[ped], &GaitSettings::default()).expect("valid run");
    let peak = r.points[0]
        .acceleration_mps2
        .iter()
        .fold(0.0_f64, |m, a| m.max(a.abs()));
    (r, peak)
}

/// Step frequencies 1 / (TD interval) over the crossing.
fn step_frequencies(r: &GaitResponse) -> Vec<f64> {
    r.pedestrians[0]
        .steps
        .windows(2)
        .map(|w| 1.0 / (w[1].td_time_s - w[0].td_time_s))
        .collect()
}

/// Section 4.3.2, Fig. 91: BM1 (Table 42 set 3) on Aberfeldy peaks at 2.82 m/s² with a fixed step
/// length and 1.92 m/s² with a fixed attack angle (±8 %); with the fixed attack angle (θ0 from the
/// fixed-step convergence, as the thesis does) f_s falls over the crossing while the vibration
/// builds up (5-step mean at least 0.02 Hz below the first steps'; it recovers near the exit).
#[test]
fn aberfeldy_bm1() {
    let (r, peak) = cross(table42_set3(FootPlacement::FixedStepLength));
    println!(
        "BM1 fixed step length: peak {peak:.3} m/s² (thesis 2.82), window {:?}",
        r.window
    );
    assert!((peak / 2.82 - 1.0).abs() <= 0.08, "peak {peak}");
    assert!(r.pedestrians[0].status.is_walking());

    let settings = GaitSettings {
        duration_s: Some(20.0),
        ..GaitSettings::default()
    };
    let start = converge_start(&table42_set3(FootPlacement::FixedStepLength), &settings)
        .expect("converges");
    let angle = BipedalParams {
        attack_angle_deg: start.attack_angle_deg,
        vertical_velocity_mps: start.vertical_velocity_mps,
        ..table42_set3(FootPlacement::FixedAttackAngle)
    };
    let (r, peak) = cross(angle);
    let fs = step_frequencies(&r);
    let (early, late) = (
        fs[..10].iter().sum::<f64>() / 10.0,
        fs[fs.len() - 10..].iter().sum::<f64>() / 10.0,
    );
    let lowest = fs
        .windows(5)
        .map(|w| w.iter().sum::<f64>() / 5.0)
        .fold(f64::INFINITY, f64::min);
    println!(
        "BM1 fixed attack angle {:.2}°: peak {peak:.3} m/s² (thesis 1.92); f_s first 10 steps {early:.3} Hz, last 10 {late:.3} Hz, lowest 5-step mean {lowest:.3} Hz",
        start.attack_angle_deg
    );
    assert!((peak / 1.92 - 1.0).abs() <= 0.08, "peak {peak}");
    assert!(lowest < early - 0.02, "f_s should fall: {early} → {lowest}");
}

/// Section 4.3.1 (Table 41 last trial, Lin 2023 law: k_leg 15.04 kN/m, L_p 1.2813 m, θ0 69.96°,
/// E0 1029 J; ξ 7 % and ż0 −0.188 m/s from Ruiz 2022 as the thesis gives none): rigid-ground
/// gait and coupled peak are reported (thesis 2.37 m/s²); the run must finish walking.
#[test]
fn aberfeldy_bm2_lin2023_report() {
    for e0 in [1029.0, 1021.8] {
        let params = BipedalParams {
            mass_kg: 80.0,
            dof: Dof::Two,
            rest_length_m: 0.394 + 0.507 * 1.75,
            leg_stiffness_n_per_m: 15_040.0,
            damping_ratio: 0.07,
            attack_angle_deg: 69.96,
            vertical_velocity_mps: -0.188,
            forward_velocity_mps: 1.06,
            step_length_m: 0.68,
            energy: Energy::Joules(e0),
            foot_placement: FootPlacement::FixedAttackAngle,
        };
        let settings = GaitSettings {
            duration_s: Some(30.0),
            ..GaitSettings::default()
        };
        let ped = at_origin(params, InitialConditions::Given);
        let rigid = simulate(&Surface::Rigid, &[ped], &settings).expect("valid run");
        let m = pedestrian_metrics(&rigid.pedestrians[0], rigid.dt_s).expect("steady gait");
        let coupled = simulate(&aberfeldy(), &[ped], &GaitSettings::default()).expect("valid run");
        let peak = coupled.points[0]
            .acceleration_mps2
            .iter()
            .fold(0.0_f64, |m, a| m.max(a.abs()));
        let fs = step_frequencies(&coupled);
        let fs_max = fs.iter().fold(0.0_f64, |m, f| m.max(*f));
        println!(
            "BM2 Lin 2023, E0 {e0} J: rigid fs {:.3} Hz v {:.3} m/s DLF1 {:.3}; Aberfeldy peak {peak:.3} m/s², highest step frequency {fs_max:.3} Hz, {:?}",
            m.fs_hz, m.v_mps, m.dlf[0], coupled.pedestrians[0].status
        );
        assert!(coupled.pedestrians[0].status.is_walking());
    }
}

/// Two pedestrians on Aberfeldy, the second entering 3 s later: both cross, the window spans
/// the first entry to the last exit, and the response differs from one pedestrian alone.
#[test]
fn two_pedestrians_on_aberfeldy() {
    let p = at_origin(
        table42_set3(FootPlacement::FixedStepLength),
        InitialConditions::Converged,
    );
    let q = BipedalPedestrian {
        entry_time_s: 3.0,
        ..p
    };
    let r = simulate(&aberfeldy(), &[p, q], &GaitSettings::default()).expect("valid run");
    let (_, alone) = cross(p.params);
    let peak = r.points[0]
        .acceleration_mps2
        .iter()
        .fold(0.0_f64, |m, a| m.max(a.abs()));
    // The window: from the first entry to the last exit.
    let [on] = &r.window[..] else {
        panic!("one window: {:?}", r.window)
    };
    let (start, end) = (on.start_s, on.end_s);
    println!(
        "two pedestrians: peak {peak:.3} m/s² (one: {alone:.3}), window {start:.2}–{end:.2} s"
    );
    assert!(r.pedestrians.iter().all(|o| o.status.is_walking()));
    assert!(
        start == 0.0 && (end - (3.0 + 63.0 / 1.06)).abs() < 0.01,
        "window {start}–{end}"
    );
    assert!((peak - alone).abs() > 0.05);
    assert_eq!(r.pedestrians[1].steps[0].td_time_s, 3.0);
}
