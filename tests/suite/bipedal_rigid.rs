//! BM1/BM2 on rigid ground against Tables A.4 and 42, plus energy and time-step checks.

use crate::bipedal_common::*;
use stride::metrics::gait::{GaitMetrics, pedestrian_metrics};
use stride::pedestrian::bipedal::{BipedalParams, Dof, Energy, FootPlacement};
use stride::solver::bipedal::{
    BipedalPedestrian, GaitIntegrator, GaitSettings, InitialConditions, converge_start, simulate,
};
use stride::structure::Surface;

/// Both schemes: every published check below holds for each.
const INTEGRATORS: [GaitIntegrator; 2] = [GaitIntegrator::Rk4, GaitIntegrator::Ab4];

fn walk(
    params: BipedalParams,
    initial: InitialConditions,
    (dt_s, integrator): (f64, GaitIntegrator),
    duration_s: f64,
) -> GaitMetrics {
    let settings = GaitSettings {
        dt_s,
        duration_s: Some(duration_s),
        integrator,
        ..GaitSettings::default()
    };
    let ped = at_origin(params, initial);
    let r = simulate(&Surface::Rigid, &[ped], &settings).expect("valid run");
    pedestrian_metrics(&r.pedestrians[0], r.dt_s).expect("steady gait")
}

/// Table A.4 (TS1, 71.7 kg), BM1 with d_s = v / f_s and the tabulated v, ξ, θ0, ż0, L_p, k_leg:
/// |DLF1 − target| ≤ 0.02 on ≥ 32 of 34 rows; single-foot max force within 3 % on ≥ 30 rows.
#[test]
fn table_a4_bm1() {
    for integrator in INTEGRATORS {
        table_a4_bm1_with(integrator);
    }
}

fn table_a4_bm1_with(integrator: GaitIntegrator) {
    let rows = read_table("tableA4_ts1_calibrated.csv");
    let (mut dlf_ok, mut force_ok) = (0, 0);
    for row in &rows {
        let m = walk(
            table_a4_params(row, Dof::One),
            InitialConditions::Given,
            (1e-3, integrator),
            20.0,
        );
        let (dlf_target, force_target) = (num(row, "target_dlf1"), num(row, "bm1_max_force_n"));
        let force_err = m.grf_max_n / force_target - 1.0;
        dlf_ok += usize::from((m.dlf[0] - dlf_target).abs() <= 0.02);
        force_ok += usize::from(force_err.abs() <= 0.03);
        println!(
            "{integrator:?} A.4 BM1 {:10} fs {:.3} (target {:.2})  DLF1 {:.3} (target {:.2})  max force {:6.1} N ({:+.1} %)  valid {}",
            label(row),
            m.fs_hz,
            num(row, "target_fs_hz"),
            m.dlf[0],
            dlf_target,
            m.grf_max_n,
            100.0 * force_err,
            m.gait_valid
        );
    }
    println!("{integrator:?}: DLF1 within 0.02: {dlf_ok}/34, max force within 3 %: {force_ok}/34");
    assert_eq!(rows.len(), 34);
    assert!(dlf_ok >= 32, "DLF1 within 0.02 on {dlf_ok}/34 rows");
    assert!(force_ok >= 30, "max force within 3 % on {force_ok}/34 rows");
}

/// Table A.4 BM2 columns, E0 = initial energy (docs/models.md): f_s within 0.04 Hz and DLF1 within
/// 0.02 on ≥ 29 of 34 rows. The printed E0 column is run too and reported (not asserted).
#[test]
fn table_a4_bm2() {
    for integrator in INTEGRATORS {
        table_a4_bm2_with(integrator);
    }
}

fn table_a4_bm2_with(integrator: GaitIntegrator) {
    let rows = read_table("tableA4_ts1_calibrated.csv");
    let (mut ok, mut printed_ok, mut printed_ran) = (0, 0, 0);
    for row in &rows {
        let params = table_a4_params(row, Dof::Two);
        let m = walk(params, InitialConditions::Given, (1e-3, integrator), 20.0);
        let (fs, dlf) = (num(row, "target_fs_hz"), num(row, "target_dlf1"));
        let hit = |m: &GaitMetrics| (m.fs_hz - fs).abs() <= 0.04 && (m.dlf[0] - dlf).abs() <= 0.02;
        ok += usize::from(hit(&m));
        let printed = BipedalParams {
            energy: Energy::Joules(num(row, "bm2_e0_j")),
            ..params
        };
        let settings = GaitSettings {
            duration_s: Some(20.0),
            integrator,
            ..GaitSettings::default()
        };
        let ped = at_origin(printed, InitialConditions::Given);
        let r = simulate(&Surface::Rigid, &[ped], &settings).expect("valid run");
        let printed_text = match pedestrian_metrics(&r.pedestrians[0], r.dt_s) {
            Ok(p) => {
                printed_ran += 1;
                printed_ok += usize::from(hit(&p));
                format!("fs {:.3} DLF1 {:.3}", p.fs_hz, p.dlf[0])
            }
            Err(e) => e,
        };
        println!(
            "{integrator:?} A.4 BM2 {:10} E0 initial {:.2} J: fs {:.3} (target {fs:.2}) DLF1 {:.3} (target {dlf:.2}) {} | printed E0 {:.2} J: {printed_text}",
            label(row),
            r.pedestrians[0].start.energy_j.unwrap_or(f64::NAN),
            m.fs_hz,
            m.dlf[0],
            if hit(&m) { "ok" } else { "MISS" },
            num(row, "bm2_e0_j"),
        );
    }
    println!(
        "{integrator:?} E0 initial: {ok}/34 rows hit; printed E0: {printed_ok}/34 hit ({printed_ran} walked)"
    );
    assert!(ok >= 29, "BM2 hits f_s and DLF1 on {ok}/34 rows");
}

/// Table 42 set 3: DLF1 0.24 ± 0.01, converged θ0 68.78° ± 0.3°, ż0 −0.24 (docs/findings.md:
/// −0.244).
#[test]
fn table42_set3_converged() {
    for integrator in INTEGRATORS {
        table42_set3_converged_with(integrator);
    }
}

fn table42_set3_converged_with(integrator: GaitIntegrator) {
    let settings = GaitSettings {
        duration_s: Some(20.0),
        integrator,
        ..GaitSettings::default()
    };
    let start = converge_start(&table42_set3(FootPlacement::FixedStepLength), &settings)
        .expect("converges");
    println!("{integrator:?} Table 42 set 3 converged start: {start:?}");
    assert!(
        (start.attack_angle_deg - 68.78).abs() <= 0.3,
        "θ0 {}",
        start.attack_angle_deg
    );
    assert!(
        (start.vertical_velocity_mps + 0.244).abs() <= 0.01,
        "ż0 {}",
        start.vertical_velocity_mps
    );
    let m = walk(
        table42_set3(FootPlacement::FixedStepLength),
        InitialConditions::Converged,
        (1e-3, integrator),
        20.0,
    );
    println!(
        "{integrator:?} Table 42 set 3: fs {:.3} v {:.3} DLF1 {:.3}",
        m.fs_hz, m.v_mps, m.dlf[0]
    );
    assert!((m.dlf[0] - 0.24).abs() <= 0.01, "DLF1 {}", m.dlf[0]);
    assert!((m.fs_hz - 1.56).abs() <= 0.005 && (m.v_mps - 1.06).abs() <= 1e-9);
}

/// Events are located inside the step: DLF1 changes < 0.005 between dt 1e-3 and 1e-4
/// (Table A.4 slow 1, normal 1, fast 1, BM1 and BM2).
#[test]
fn dlf1_time_step_converged() {
    let rows = read_table("tableA4_ts1_calibrated.csv");
    for (row, integrator) in [&rows[0], &rows[8], &rows[24]]
        .into_iter()
        .flat_map(|r| INTEGRATORS.map(|i| (r, i)))
    {
        for dof in [Dof::One, Dof::Two] {
            let coarse = walk(
                table_a4_params(row, dof),
                InitialConditions::Given,
                (1e-3, integrator),
                15.0,
            );
            let fine = walk(
                table_a4_params(row, dof),
                InitialConditions::Given,
                (1e-4, integrator),
                15.0,
            );
            let d = (coarse.dlf[0] - fine.dlf[0]).abs();
            println!(
                "{integrator:?} {} {dof:?}: DLF1 {:.5} (dt 1e-3) vs {:.5} (dt 1e-4), Δ {d:.1e}",
                label(row),
                coarse.dlf[0],
                fine.dlf[0]
            );
            assert!(
                d < 0.005,
                "{integrator:?} {} {dof:?}: ΔDLF1 {d}",
                label(row)
            );
        }
    }
}

/// Undamped walk over ~10 steps at dt 1e-4: BM2 without control conserves Eq. 30 to 1e-6
/// relative; BM1 conserves Eq. 30 minus the work of its constant-speed constraint, while
/// Eq. 30 alone drifts (docs/models.md: ~2 % within a step).
#[test]
fn undamped_energy_balance() {
    let rows = read_table("tableA4_ts1_calibrated.csv");
    let cases = INTEGRATORS
        .into_iter()
        .flat_map(|i| [(Dof::Two, i), (Dof::One, i)]);
    for (dof, integrator) in cases {
        let params = BipedalParams {
            damping_ratio: 0.0,
            // E0 far below E: the control force never acts.
            energy: Energy::Joules(1.0),
            ..table_a4_params(&rows[0], dof)
        };
        let settings = GaitSettings {
            dt_s: 1e-4,
            duration_s: Some(5.5),
            integrator,
            ..GaitSettings::default()
        };
        let ped = at_origin(params, InitialConditions::Given);
        let settings = GaitSettings {
            record_series: true,
            ..settings
        };
        let r = simulate(&Surface::Rigid, &[ped], &settings).expect("valid run");
        let steps = r.pedestrians[0].steps.len();
        assert!(steps >= 10, "{dof:?}: only {steps} touch-downs");
        let series = r.series.expect("recorded");
        let channel = |name: &str| {
            &series
                .channels
                .iter()
                .find(|(n, _)| n == name)
                .expect(name)
                .1
        };
        let (e, w) = (channel("p0_energy_j"), channel("p0_work_j"));
        let spread = |v: &mut dyn Iterator<Item = f64>| {
            let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            });
            (hi - lo) / e[0]
        };
        let balance = spread(&mut e.iter().zip(w).map(|(e, w)| e - w));
        let raw = spread(&mut e.iter().copied());
        println!(
            "{integrator:?} {dof:?}: {steps} TDs, (E − W) spread {balance:.2e}, E spread {raw:.2e} (relative)"
        );
        assert!(
            balance < 1e-6,
            "{integrator:?} {dof:?}: E − W varies by {balance:e}"
        );
        if dof == Dof::Two {
            assert!(raw < 1e-6, "{integrator:?} BM2 Eq. 30 varies by {raw:e}");
        } else {
            assert!(
                raw > 1e-3,
                "BM1 Eq. 30 alone should not be conserved ({raw:e})"
            );
        }
    }
}

/// Table 42 set 1 (Ruiz 2023, ξ = −20 %) has no stable gait: the run ends with a failure status
/// and no gait figures, without panicking.
#[test]
fn unstable_gait_is_a_status() {
    let params = BipedalParams {
        rest_length_m: 1.10,
        leg_stiffness_n_per_m: 21_720.0,
        damping_ratio: -0.20,
        ..table42_set3(FootPlacement::FixedStepLength)
    };
    let settings = GaitSettings {
        duration_s: Some(20.0),
        ..GaitSettings::default()
    };
    let ped = at_origin(params, InitialConditions::Given);
    let r = simulate(&Surface::Rigid, &[ped], &settings).expect("valid input");
    let o = &r.pedestrians[0];
    println!("Table 42 set 1: {:?}", o.status);
    assert!(!o.status.is_walking() && pedestrian_metrics(o, r.dt_s).is_err());
    let bad = BipedalParams {
        mass_kg: f64::NAN,
        ..params
    };
    let ped = BipedalPedestrian { params: bad, ..ped };
    assert!(simulate(&Surface::Rigid, &[ped], &settings).is_err());
}

/// A lone walker on rigid ground is stepped by the solver's lone-walker kernel; beside a second
/// pedestrian (one that enters after the end, so it adds no events) it goes through the generic
/// integrator. Both give the same outcome to the bit, for BM1 and BM2, both foot rules, a
/// converged start, a walk that fails, and with or without recorded series.
#[test]
fn lone_walker_matches_generic_path() {
    for integrator in INTEGRATORS {
        lone_walker_matches_generic_path_with(integrator);
    }
}

fn lone_walker_matches_generic_path_with(integrator: GaitIntegrator) {
    let rows = read_table("tableA4_ts1_calibrated.csv");
    let settings = GaitSettings {
        duration_s: Some(12.0),
        integrator,
        ..GaitSettings::default()
    };
    let unstable = BipedalParams {
        rest_length_m: 1.10,
        leg_stiffness_n_per_m: 21_720.0,
        damping_ratio: -0.20,
        ..table42_set3(FootPlacement::FixedStepLength)
    };
    let cases = [
        (
            table_a4_params(&rows[0], Dof::One),
            InitialConditions::Given,
        ),
        (
            table_a4_params(&rows[7], Dof::Two),
            InitialConditions::Given,
        ),
        (
            table42_set3(FootPlacement::FixedAttackAngle),
            InitialConditions::Converged,
        ),
        (unstable, InitialConditions::Given),
    ];
    for (params, initial) in cases {
        let lone = at_origin(params, initial);
        // Given initial conditions: no convergence walk of its own in the counters.
        let late = BipedalPedestrian {
            entry_time_s: 100.0,
            initial: InitialConditions::Given,
            ..lone
        };
        let generic = simulate(&Surface::Rigid, &[lone, late], &settings).expect("valid run");
        let reference = generic.pedestrians[0].clone();
        let c = generic.counters;
        assert_eq!(c.rk4_steps + c.ab4_steps, c.steps, "{c:?}");
        // The run's own events, and those of the rigid-ground walk that converged its start.
        assert!(c.gait_events >= reference.events.len() as u64, "{c:?}");
        for record_series in [false, true] {
            let settings = GaitSettings {
                record_series,
                ..settings
            };
            let r = simulate(&Surface::Rigid, &[lone], &settings).expect("valid run");
            assert_eq!(
                r.pedestrians[0], reference,
                "{integrator:?} {params:?} {initial:?}, record {record_series}"
            );
            // The lone-walker path counts its steps as the generic one does (a walk that fails
            // ends a lone run early, but not the run with a pedestrian still to come).
            if reference.status.is_walking() {
                assert_eq!(r.counters, c, "{integrator:?} {params:?} {initial:?}");
            }
        }
    }
}
