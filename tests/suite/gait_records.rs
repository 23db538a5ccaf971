//! Issue 12: walking-test records (C3D and CSV force plates and markers) to the experimental
//! gait and model parameters with `stride gait` (docs/records.md).
//!
//! The round trip: BM1 and BM2 walks simulated by stride on rigid ground (known L_p, k_leg,
//! θ0, v) are laid on a walkway of 3 × 3 plates, given sensor noise and plate offsets, written
//! as C3D by an independent writer (the Python `c3d` package, `tests/write_c3d.py`), and read
//! back. Without that package the C3D tests are skipped locally and fail in CI.

use crate::bipedal_common::{at_origin, read_table, table_a4_params};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use stride::metrics::gait::{GaitTrace, gait_metrics};
use stride::pedestrian::bipedal::{BipedalParams, Dof, energy_j};
use stride::solver::bipedal::{
    EventKind, Foot, GaitSettings, InitialConditions, PedestrianOutcome, simulate,
};
use stride::structure::{SineMotion, Surface};

/// Walkway: 3 rows of plates 2 m long along x from lab x = 0 (docs/records.md, tests/write_c3d.py).
const PLATE_LENGTH_M: f64 = 2.0;
const WALKWAY_M: f64 = 3.0 * PLATE_LENGTH_M;
/// Lateral foot positions: the left foot on plates 1, 4, 7 (y 0.2..0.6 m), the right on 3, 6, 9.
const FOOT_Y_M: [f64; 2] = [0.4, -0.4];
/// Analog samples per marker frame (1 kHz forces, 100 Hz markers).
const PER_FRAME: usize = 10;

/// What the walk was: the values `stride gait` must recover.
#[derive(Debug)]
struct Truth {
    fs_hz: f64,
    v_mps: f64,
    dlf1: f64,
    lp_m: f64,
    kleg_n_per_m: f64,
    theta0_deg: f64,
    e0_j: f64,
}

/// A simulated crossing in stride's CSV form, and its truth.
struct Walk {
    csv: String,
    truth: Truth,
}

fn channel<'a>(series: &'a stride::solver::response::Series, name: &str) -> &'a [f64] {
    &series
        .channels
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("series channel {name}"))
        .1
}

/// Interpolate `x` (sampled every `dt` from `t0`) at `t`.
fn at(x: &[f64], t0: f64, dt: f64, t: f64) -> f64 {
    let s = (t - t0) / dt;
    let i = (s.floor() as usize).min(x.len() - 2);
    let w = s - i as f64;
    x[i] * (1.0 - w) + x[i + 1] * w
}

/// A vibrating platform under the walkway: its motion and each plate's mass above the sensors.
struct Platform {
    motion: SineMotion,
    plate_mass_kg: [f64; 9],
}

/// Platform markers at the walkway's corners (x, y), m, their height at rest 1 cm.
const PLATFORM_MARKERS: [(&str, f64, f64); 4] = [
    ("PLAT1", 0.0, 0.8),
    ("PLAT2", 0.0, -0.8),
    ("PLAT3", WALKWAY_M, 0.8),
    ("PLAT4", WALKWAY_M, -0.8),
];

/// Simulate `params` on rigid ground and lay the crossing over the walkway with noise.
fn walk(params: BipedalParams, seed: u64) -> Walk {
    walk_on(params, seed, None)
}

/// Simulate `params` on rigid ground or on `platform` and lay the crossing over the walkway
/// with noise. On a platform every plate also reads its mass above the sensors times the
/// platform's acceleration, the feet move with the platform in stance, and the record holds
/// the platform's accelerometer (`PLATACC_mps2`, 0.02 m/s² of noise) and four markers on it.
fn walk_on(params: BipedalParams, seed: u64, platform: Option<&Platform>) -> Walk {
    let dt = 1e-3;
    let settings = GaitSettings {
        dt_s: dt,
        duration_s: Some(24.0),
        record_series: true,
        ..GaitSettings::default()
    };
    let initial = if params.damping_ratio > 0.0 {
        InitialConditions::Converged
    } else {
        InitialConditions::Given
    };
    let surface = platform.map_or(Surface::Rigid, |p| Surface::Prescribed(p.motion));
    let r = simulate(&surface, &[at_origin(params, initial)], &settings).expect("walks");
    // The platform's displacement and acceleration at time t (zero on rigid ground).
    let lift_of = |time: f64| platform.map_or(0.0, |p| p.motion.displacement(time));
    let acc_of = |time: f64| platform.map_or(0.0, |p| p.motion.acceleration(time));
    let outcome: &PedestrianOutcome = &r.pedestrians[0];
    assert!(outcome.status.is_walking(), "{:?}", outcome.status);
    let series = r.series.as_ref().expect("series");
    let t = &series.t_s;
    let (x, z) = (channel(series, "p0_x_m"), channel(series, "p0_z_m"));
    let grf = [
        channel(series, "p0_grf_left_n"),
        channel(series, "p0_grf_right_n"),
    ];
    // The walkway starts 1.5 m ahead of where the CoM is at 12 s; the record runs from 1.6 m
    // before it to 1.6 m after its end.
    let x0 = at(x, t[0], dt, 12.0) + 1.5;
    let first = x.iter().position(|&v| v >= x0 - 1.6).expect("start");
    let last = x
        .iter()
        .position(|&v| v >= x0 + WALKWAY_M + 1.6)
        .expect("end");
    let n = (last - first) / PER_FRAME * PER_FRAME;
    // Each foot's contacts (TD, TO, foot x) from the events; left = 0, right = 1.
    let side = |f: Foot| match f {
        Foot::Left => 0,
        Foot::Right => 1,
    };
    let mut contacts: [Vec<(f64, f64, f64)>; 2] = Default::default();
    for e in &outcome.events {
        match e.kind {
            EventKind::TouchDown => contacts[side(e.foot)].push((e.t_s, f64::INFINITY, e.foot_x_m)),
            EventKind::ToeOff => {
                if let Some(c) = contacts[side(e.foot)].last_mut() {
                    c.1 = e.t_s;
                }
            }
        }
    }
    // Foot x and height at time t and whether it is in stance; swing moves linearly with a
    // 10 cm lift, from the platform's height at toe-off to its height at the next touch-down.
    let foot_at = |s: usize, time: f64| -> (f64, f64, bool) {
        let c = &contacts[s];
        let k = c.partition_point(|c| c.0 <= time);
        if k == 0 {
            return (c.first().map_or(0.0, |c| c.2), lift_of(time), false);
        }
        let (_, to, fx) = c[k - 1];
        if time < to {
            return (fx, lift_of(time), true);
        }
        match c.get(k) {
            Some(&(td_next, _, fx_next)) => {
                let u = ((time - to) / (td_next - to)).clamp(0.0, 1.0);
                (
                    fx + u * (fx_next - fx),
                    0.10 * (std::f64::consts::PI * u).sin()
                        + (1.0 - u) * lift_of(to)
                        + u * lift_of(td_next),
                    false,
                )
            }
            None => (fx, lift_of(to), false),
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let force_noise = Normal::new(0.0, 2.0).unwrap();
    let marker_noise = Normal::new(0.0, 0.0005).unwrap();
    let mut out = String::from("time_s");
    for p in 1..=9 {
        write!(out, ",fp{p}_fz_n,fp{p}_fx_n").unwrap();
    }
    let mut markers = vec![
        "LHEE", "RHEE", "LTOE", "RTOE", "LASI", "RASI", "LPSI", "RPSI",
    ];
    if platform.is_some() {
        markers.extend(PLATFORM_MARKERS.map(|m| m.0));
    }
    for m in &markers {
        write!(out, ",{m}_x_m,{m}_y_m,{m}_z_m").unwrap();
    }
    if platform.is_some() {
        out.push_str(",PLATACC_mps2");
    }
    out.push('\n');
    let acc_noise = Normal::new(0.0, 0.02).unwrap();
    for j in 0..n {
        let i = first + j;
        let time = t[i];
        write!(out, "{}", j as f64 / 1000.0).unwrap();
        let mut plates = [[0.0; 2]; 9];
        for (s, foot_grf) in grf.iter().enumerate() {
            let (fx, _, stance) = foot_at(s, time);
            let lab = fx - x0;
            if stance && (0.0..WALKWAY_M).contains(&lab) {
                let row = (lab / PLATE_LENGTH_M) as usize;
                let plate = 3 * row + if s == 0 { 0 } else { 2 };
                let fz = foot_grf[i];
                plates[plate][0] += fz;
                plates[plate][1] += fz * (x[i] - fx) / (z[i] - lift_of(time));
            }
        }
        for (p, f) in plates.iter().enumerate() {
            let offset = 5.0 * p as f64 - 20.0
                + platform.map_or(0.0, |pl| pl.plate_mass_kg[p] * acc_of(time));
            write!(
                out,
                ",{},{}",
                f[0] + offset + force_noise.sample(&mut rng),
                f[1] + 0.3 * offset + force_noise.sample(&mut rng)
            )
            .unwrap();
        }
        if j % PER_FRAME == 0 {
            let mut noisy = |v: f64| v + marker_noise.sample(&mut rng);
            let mut feet = Vec::new();
            for (s, dx, h) in [
                (0, -0.08, 0.05),
                (1, -0.08, 0.05),
                (0, 0.08, 0.04),
                (1, 0.08, 0.04),
            ] {
                let (fx, lift, _) = foot_at(s, time);
                feet.push([fx + dx - x0, FOOT_Y_M[s], h + lift]);
            }
            let hips = [(0.10, 0.12), (0.10, -0.12), (-0.10, 0.12), (-0.10, -0.12)]
                .map(|(dx, dy)| [x[i] - x0 + dx, dy, z[i] - 0.10]);
            let on_platform: Vec<[f64; 3]> = match platform {
                Some(_) => PLATFORM_MARKERS
                    .iter()
                    .map(|&(_, px, py)| [px, py, 0.01 + lift_of(time)])
                    .collect(),
                None => Vec::new(),
            };
            for p in feet.iter().chain(&hips).chain(&on_platform) {
                write!(out, ",{},{},{}", noisy(p[0]), noisy(p[1]), noisy(p[2])).unwrap();
            }
        } else {
            out.push_str(&",".repeat(3 * markers.len()));
        }
        if platform.is_some() {
            write!(out, ",{}", acc_of(time) + acc_noise.sample(&mut rng)).unwrap();
        }
        out.push('\n');
    }
    // Truth over the touch-downs on the walkway inside the record.
    let (t_a, t_b) = (t[first], t[first + n - 1]);
    let on: Vec<usize> = (0..outcome.steps.len())
        .filter(|&k| {
            let s = &outcome.steps[k];
            (0.0..WALKWAY_M).contains(&(s.foot_x_m - x0)) && s.td_time_s > t_a && s.td_time_s < t_b
        })
        .collect();
    let steps: Vec<_> = on.iter().map(|&k| outcome.steps[k]).collect();
    let (ta, tb) = (steps[0].td_time_s, steps[steps.len() - 1].td_time_s);
    let window = GaitTrace {
        dt_s: dt,
        t0_s: outcome.grf_t0_s,
        grf_total_n: &outcome.grf_total_n,
        steps: &steps[1..],
        weight_n: outcome.weight_n,
        steady_from_s: 0.0,
    };
    let metrics = gait_metrics(&window).expect("gait figures");
    let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
    let e0 = mean(
        steps
            .iter()
            .map(|s| {
                let zc = at(z, t[0], dt, s.td_time_s);
                // Both feet stand on the platform, at its height at the touch-down.
                let h = zc - s.foot_y_m;
                let trailing = (s.td_com_x_m - (s.foot_x_m - s.step_length_m)).hypot(h);
                let lead = (s.td_com_x_m - s.foot_x_m).hypot(h);
                energy_j(
                    &params,
                    zc,
                    [s.td_forward_velocity_mps, s.td_vertical_velocity_mps],
                    &[lead, trailing],
                )
            })
            .collect(),
    );
    Walk {
        csv: out,
        truth: Truth {
            fs_hz: metrics.fs_hz,
            v_mps: (at(x, t[0], dt, tb) - at(x, t[0], dt, ta)) / (tb - ta),
            dlf1: metrics.dlf[0],
            lp_m: params.rest_length_m,
            kleg_n_per_m: params.leg_stiffness_n_per_m,
            theta0_deg: mean(steps.iter().map(|s| s.attack_angle_deg).collect()),
            e0_j: e0,
        },
    }
}

/// Table A.4's first normal-walking row as BM1 or BM2, with damping ratio `xi`.
fn params(dof: Dof, xi: f64) -> BipedalParams {
    scenario_params("normal", dof, xi)
}

/// Table A.4's first row of `scenario` as BM1 or BM2, with damping ratio `xi`.
fn scenario_params(scenario: &str, dof: Dof, xi: f64) -> BipedalParams {
    let rows = read_table("tableA4_ts1_calibrated.csv");
    let row = rows
        .iter()
        .find(|r| r["walking_scenario"] == scenario)
        .expect("a row of the scenario");
    BipedalParams {
        damping_ratio: xi,
        ..table_a4_params(row, dof)
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stride-gait-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const CONFIG: &str = "subject: { mass_kg: 71.7, leg_length_m: 0.95 }\nscenario: normal\n";

/// Run `stride gait` on `records` with the test configuration; (exit code, stdout + stderr).
fn gait(dir: &Path, records: &[PathBuf], out: &str) -> (i32, String) {
    gait_with(dir, records, out, CONFIG)
}

/// Run `stride gait` on `records` with the configuration `config`.
fn gait_with(dir: &Path, records: &[PathBuf], out: &str, config: &str) -> (i32, String) {
    let path = dir.join(format!("{out}.yaml"));
    std::fs::write(&path, config).unwrap();
    let config = path;
    let o = Command::new(env!("CARGO_BIN_EXE_stride"))
        .arg("gait")
        .args(records)
        .arg("--config")
        .arg(&config)
        .arg("-o")
        .arg(dir.join(out))
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        ),
    )
}

/// Rows of an output table as column → value maps.
fn rows(path: &Path) -> Vec<HashMap<String, stride::output::Value>> {
    let table = stride::output::read_parquet(path).expect("parquet");
    (0..table.len())
        .map(|r| table.row(r).into_iter().collect())
        .collect()
}

fn f(row: &HashMap<String, stride::output::Value>, col: &str) -> f64 {
    row.get(col)
        .and_then(|v| v.as_f64())
        .unwrap_or_else(|| panic!("{col} missing in {row:?}"))
}

fn s(row: &HashMap<String, stride::output::Value>, col: &str) -> String {
    match row.get(col) {
        Some(stride::output::Value::Str(s)) => s.clone(),
        other => panic!("{col}: {other:?}"),
    }
}

/// Python with the `c3d` package, or `None` (skipped locally, a failure in CI).
fn python_c3d() -> Option<()> {
    let have = Command::new("python3")
        .args(["-c", "import c3d, numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if !have {
        assert!(
            std::env::var("CI").is_err(),
            "CI must install the Python c3d package (see .ci/run)"
        );
        eprintln!("skipped: python3 with the c3d package not found (pip install c3d numpy)");
        return None;
    }
    Some(())
}

/// Write `walk` as `<name>.c3d` (and its rounded CSV twin `<name>.csv`) with tests/write_c3d.py.
fn write_c3d(dir: &Path, name: &str, walk: &Walk) -> (PathBuf, PathBuf) {
    write_c3d_as(dir, name, walk, &[])
}

/// [`write_c3d`] with the writer's options `flags` (e.g. `--type4`).
fn write_c3d_as(dir: &Path, name: &str, walk: &Walk, flags: &[&str]) -> (PathBuf, PathBuf) {
    let src = dir.join(format!("{name}-input.csv"));
    std::fs::write(&src, &walk.csv).unwrap();
    let (c3d, csv) = (
        dir.join(format!("{name}.c3d")),
        dir.join(format!("{name}.csv")),
    );
    let o = Command::new("python3")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/write_c3d.py"))
        .args([&src, &c3d, &csv])
        .args(flags)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (c3d, csv)
}

/// Check one crossing row against the walk's truth within the issue's tolerances.
fn check_row(label: &str, row: &HashMap<String, stride::output::Value>, truth: &Truth, k_tol: f64) {
    assert_eq!(s(row, "status"), "ok", "{label}: {row:?}");
    let missed = misses(label, row, truth, k_tol);
    assert!(missed.is_empty(), "{label}: {missed:?} out of tolerance");
}

/// Fig. 32's check: the markers' CoM acceleration minus (GRF − W)/m. On a record processed as
/// it was made (`consistent`) its RMS is below 0.6 m/s², under a quarter of the 2.5 m/s² RMS
/// of (GRF − W)/m itself (what is left is mostly the 6 Hz marker filter's rounding of the
/// CoM's acceleration). A vibrating floor processed as rigid keeps the plates' inertial force
/// and false contacts in the GRF, and the check shows it: above 2 m/s².
fn assert_com_check(label: &str, row: &HashMap<String, stride::output::Value>, consistent: bool) {
    let rms = f(row, "com_check_rms_mps2");
    if consistent {
        assert!(rms < 0.6, "{label}: CoM check {rms} m/s²");
    } else {
        assert!(
            rms > 2.0,
            "{label}: CoM check {rms} m/s² does not show the error"
        );
    }
}

/// The figures of an `ok` crossing row outside the issue's tolerances (printed with the truth).
fn misses(
    label: &str,
    row: &HashMap<String, stride::output::Value>,
    truth: &Truth,
    k_tol: f64,
) -> Vec<&'static str> {
    let got = |c: &str| f(row, c);
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    println!(
        "{label}: f_s {:.4}/{:.4} Hz, v {:.4}/{:.4}, DLF1 {:.4}/{:.4}, L_p {:.4}/{:.4}, k {:.3}/{:.3} kN/m, θ0 {:.3}/{:.3}°, E0 {:.2}/{:.2} J, steps {} used, R² min {:.3}",
        got("exp_fs_hz"),
        truth.fs_hz,
        got("exp_v_m_s"),
        truth.v_mps,
        got("exp_dlf1"),
        truth.dlf1,
        got("exp_lp_m"),
        truth.lp_m,
        got("exp_kleg_kn_m"),
        truth.kleg_n_per_m / 1000.0,
        got("exp_theta0_deg"),
        truth.theta0_deg,
        got("exp_e0_j"),
        truth.e0_j,
        got("steps_used"),
        got("r2_min"),
    );
    let pct = |a: f64, b: f64| 100.0 * (a - b) / b;
    println!(
        "{label}, recovered − true: f_s {:+.4} Hz, DLF1 {:+.4}, v {:+.2} %, L_p {:+.2} %, θ0 {:+.2}°, E0 {:+.2} %, k_leg {:+.2} %",
        got("exp_fs_hz") - truth.fs_hz,
        got("exp_dlf1") - truth.dlf1,
        pct(got("exp_v_m_s"), truth.v_mps),
        pct(got("exp_lp_m"), truth.lp_m),
        got("exp_theta0_deg") - truth.theta0_deg,
        pct(got("exp_e0_j"), truth.e0_j),
        pct(got("exp_kleg_kn_m") * 1000.0, truth.kleg_n_per_m),
    );
    [
        ("f_s", (got("exp_fs_hz") - truth.fs_hz).abs() <= 0.005),
        ("DLF1", (got("exp_dlf1") - truth.dlf1).abs() <= 0.005),
        ("v", rel(got("exp_v_m_s"), truth.v_mps) <= 0.005),
        ("L_p", rel(got("exp_lp_m"), truth.lp_m) <= 0.01),
        (
            "θ0",
            (got("exp_theta0_deg") - truth.theta0_deg).abs() <= 0.5,
        ),
        ("E0", rel(got("exp_e0_j"), truth.e0_j) <= 0.01),
        (
            "k_leg",
            rel(got("exp_kleg_kn_m") * 1000.0, truth.kleg_n_per_m) <= k_tol,
        ),
        ("steps used", got("steps_used") >= 4.0),
    ]
    .into_iter()
    .filter(|(_, ok)| !ok)
    .map(|(name, _)| name)
    .collect()
}

/// The heart of issue 12: undamped BM1 and BM2 walks through C3D files written by another
/// library come back within the issue's tolerances, and the CSV form gives the same rows.
#[test]
fn c3d_round_trip_recovers_the_walk() {
    if python_c3d().is_none() {
        return;
    }
    let dir = scratch("roundtrip");
    let walks = [
        ("bm1", walk(params(Dof::One, 0.0), 1)),
        ("bm2", walk(params(Dof::Two, 0.0), 2)),
    ];
    let mut c3ds = Vec::new();
    let mut csvs = Vec::new();
    for (name, w) in &walks {
        let (c3d, csv) = write_c3d(&dir, name, w);
        c3ds.push(c3d);
        csvs.push(csv);
    }
    let (code, text) = gait(&dir, &c3ds, "from-c3d");
    assert_eq!(code, 0, "{text}");
    let from_c3d = rows(&dir.join("from-c3d/crossings.parquet"));
    assert_eq!(from_c3d.len(), 2);
    for ((name, w), row) in walks.iter().zip(&from_c3d) {
        check_row(name, row, &w.truth, 0.01);
        assert_com_check(name, row, true);
    }
    // A truncated C3D file fails alone, named, and the other crossing still comes out.
    let bytes = std::fs::read(&c3ds[0]).unwrap();
    let cut = dir.join("cut.c3d");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let (code, text) = gait(&dir, &[cut.clone(), c3ds[1].clone()], "cut");
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("cut.c3d: failed: truncated"), "{text}");
    let cut_rows = rows(&dir.join("cut/crossings.parquet"));
    assert_eq!(s(&cut_rows[0], "status"), "failed");
    assert_eq!(s(&cut_rows[1], "status"), "ok");
    // No prefix of the file makes the reader panic.
    for len in (0..bytes.len()).step_by(bytes.len() / 97 + 1) {
        assert!(
            stride::records::c3d::parse(&bytes[..len]).is_err(),
            "{len} bytes read"
        );
    }
    let footer = stride::output::footer(&dir.join("from-c3d/crossings.parquet"))
        .unwrap()
        .0;
    assert!(
        footer
            .iter()
            .any(|(k, v)| k == "stride.study" && v == "gait"),
        "{footer:?}"
    );
    // The CSV form of the same records: the same rows (but the record's name).
    let (code, text) = gait(&dir, &csvs, "from-csv");
    assert_eq!(code, 0, "{text}");
    for table in ["crossings.parquet", "steps.parquet"] {
        let strip =
            |rows: Vec<HashMap<String, stride::output::Value>>| -> Vec<Vec<(String, String)>> {
                rows.into_iter()
                    .map(|r| {
                        let mut v: Vec<(String, String)> = r
                            .into_iter()
                            .filter(|(k, _)| k != "record")
                            .map(|(k, v)| (k, format!("{v:?}")))
                            .collect();
                        v.sort();
                        v
                    })
                    .collect()
            };
        let a = strip(rows(&dir.join("from-c3d").join(table)));
        let b = strip(rows(&dir.join("from-csv").join(table)));
        assert!(!a.is_empty());
        assert_eq!(a, b, "{table}: the CSV form differs from the C3D form");
    }
}

/// Table 21's slow-walking platform (1.60 Hz, 1.0 m/s²) under plates of 14.2–15.8 kg above
/// their sensors.
fn table21_platform() -> Platform {
    Platform {
        motion: SineMotion {
            acceleration_mps2: 1.0,
            frequency_hz: 1.60,
            phase_deg: 0.0,
        },
        plate_mass_kg: std::array::from_fn(|p| 14.2 + 0.2 * p as f64),
    }
}

/// The configuration of a vibrating-floor record: the platform's motion from `source`
/// (`acceleration: …` or `marker: …`) and the plates' masses.
fn platform_config(platform: &Platform, source: &str) -> String {
    let masses: Vec<String> = platform
        .plate_mass_kg
        .iter()
        .map(|m| m.to_string())
        .collect();
    format!(
        "subject: {{ mass_kg: 71.7, leg_length_m: 0.95 }}\nscenario: slow\nplatform:\n  {source}\n  plate_mass_kg: [{}]\n",
        masses.join(", ")
    )
}

/// Issue 12 on a vibrating floor: BM1 and BM2 walks simulated on Table 21's 1.60 Hz,
/// 1.0 m/s² platform, whose plates read their own inertial force (mass above the sensors ×
/// the platform's acceleration), written as C3D by the independent writer, come back within
/// the issue's tolerances once the inertial force is subtracted: BM1 with the platform's
/// accelerometer channel, BM2 with its markers (differentiated twice). Processed as a rigid
/// floor, the same records miss (the subtraction is what makes them pass).
#[test]
fn vibrating_floor_round_trip_after_the_inertial_subtraction() {
    if python_c3d().is_none() {
        return;
    }
    let dir = scratch("vibrating");
    let platform = table21_platform();
    let sources = [
        "acceleration: PLATACC",
        "marker: [PLAT1, PLAT2, PLAT3, PLAT4]",
    ];
    for (k, (name, dof)) in [("bm1", Dof::One), ("bm2", Dof::Two)]
        .into_iter()
        .enumerate()
    {
        let w = walk_on(
            scenario_params("slow", dof, 0.0),
            20 + k as u64,
            Some(&platform),
        );
        let (c3d, csv) = write_c3d(&dir, name, &w);
        let config = platform_config(&platform, sources[k]);
        let (code, text) = gait_with(&dir, std::slice::from_ref(&c3d), name, &config);
        assert_eq!(code, 0, "{name}: {text}");
        let row = &rows(&dir.join(name).join("crossings.parquet"))[0];
        // k_leg within the issue's 1 %, as on rigid ground, though the undamped walker bounces
        // on its legs at 2.8 Hz on this platform, which the 6 Hz marker filter takes 2 % off
        // the CoM's motion: the leg fit's CoM takes that band from the forces
        // (docs/records.md "Leg fit").
        let label = format!("{name} vibrating, {}", sources[k]);
        check_row(&label, row, &w.truth, 0.01);
        assert_com_check(&label, row, true);
        // The CSV form (the accelerometer as a `_mps2` column) gives the same crossing.
        let twin = format!("{name}-csv");
        let (code, text) = gait_with(&dir, &[csv], &twin, &config);
        assert_eq!(code, 0, "{name}: {text}");
        let from_csv = &rows(&dir.join(&twin).join("crossings.parquet"))[0];
        for col in [
            "exp_fs_hz",
            "exp_dlf1",
            "exp_kleg_kn_m",
            "exp_lp_m",
            "exp_e0_j",
        ] {
            assert_eq!(
                f(row, col),
                f(from_csv, col),
                "{name}: {col}, CSV against C3D"
            );
        }
        // Without the subtraction (a rigid floor's processing) the record misses.
        let rigid = format!("{name}-rigid");
        let (_, text) = gait_with(
            &dir,
            &[c3d],
            &rigid,
            "subject: { mass_kg: 71.7, leg_length_m: 0.95 }\nscenario: slow\n",
        );
        let row = &rows(&dir.join(&rigid).join("crossings.parquet"))[0];
        if s(row, "status") == "ok" {
            let missed = misses(&format!("{name} as rigid"), row, &w.truth, 0.01);
            assert!(!missed.is_empty(), "{name}: rigid processing passes too");
            assert_com_check(&format!("{name} as rigid"), row, false);
            println!("{name} processed as a rigid floor misses {missed:?}");
        } else {
            println!("{name} processed as a rigid floor fails: {text}");
        }
    }
}

/// FORCE_PLATFORM type 4: plates whose channels hold raw volts and whose CAL_MATRIX (a full
/// matrix with cross-talk, written by the independent writer) turns them into forces and
/// moments give the crossing of the same walk written with type 2 plates.
#[test]
fn type4_plates_apply_their_calibration_matrix() {
    if python_c3d().is_none() {
        return;
    }
    let dir = scratch("type4");
    let w = walk(params(Dof::One, 0.0), 5);
    let (type2, _) = write_c3d(&dir, "type2", &w);
    let (type4, _) = write_c3d_as(&dir, "type4", &w, &["--type4"]);
    let (code, text) = gait(&dir, &[type2, type4], "out");
    assert_eq!(code, 0, "{text}");
    let rows = rows(&dir.join("out/crossings.parquet"));
    check_row("type 4", &rows[1], &w.truth, 0.01);
    for col in [
        "exp_fs_hz",
        "exp_dlf1",
        "exp_v_m_s",
        "exp_lp_m",
        "exp_kleg_kn_m",
        "exp_e0_j",
    ] {
        let (a, b) = (f(&rows[0], col), f(&rows[1], col));
        assert!(
            (a - b).abs() <= 1e-5 * a.abs(),
            "{col}: type 2 {a}, type 4 {b}"
        );
    }
}

/// The bias of k_leg and L_p for a damped leg (ξ = 3–13 %): printed for the report; the
/// other figures keep their tolerances.
#[test]
fn damped_legs_bias_the_stiffness_fit() {
    let dir = scratch("damped");
    for (i, xi) in [0.03, 0.08, 0.13].into_iter().enumerate() {
        let w = walk(params(Dof::One, xi), 10 + i as u64);
        let csv = dir.join(format!("xi{i}.csv"));
        std::fs::write(&csv, &w.csv).unwrap();
        let (code, text) = gait(&dir, &[csv], &format!("out{i}"));
        assert_eq!(code, 0, "{text}");
        let row = &rows(&dir.join(format!("out{i}/crossings.parquet")))[0];
        let k = f(row, "exp_kleg_kn_m") * 1000.0;
        let lp = f(row, "exp_lp_m");
        println!(
            "ξ = {:.0} %: k_leg bias {:+.2} %, L_p bias {:+.2} %",
            xi * 100.0,
            100.0 * (k - w.truth.kleg_n_per_m) / w.truth.kleg_n_per_m,
            100.0 * (lp - w.truth.lp_m) / w.truth.lp_m
        );
        check_row(&format!("BM1 ξ {xi}"), row, &w.truth, f64::INFINITY);
    }
}

/// `csv` without the columns whose names start with `prefix`.
fn drop_columns(csv: &str, prefix: &str) -> String {
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let keep: Vec<bool> = header.iter().map(|h| !h.starts_with(prefix)).collect();
    csv.lines()
        .map(|l| {
            let cells: Vec<&str> = l
                .split(',')
                .zip(&keep)
                .filter(|c| *c.1)
                .map(|c| c.0)
                .collect();
            cells.join(",") + "\n"
        })
        .collect()
}

/// Bad input: a missing marker, a plate without channels, unknown units, a crossing with too
/// few steps: each a crossing row with its reason naming what is missing, the others still
/// come out, exit code 1; never a panic.
#[test]
fn bad_records_fail_alone_with_their_reason() {
    let dir = scratch("bad");
    let good = walk(params(Dof::One, 0.0), 3).csv;
    let edit_header = |from: &str, to: &str| good.replacen(from, to, 1);
    let short: String = good.lines().take(2501).map(|l| format!("{l}\n")).collect();
    let cases = [
        ("good", good.clone(), None),
        (
            "no-heel",
            good.replacen("LHEE_", "LHEX_", 3),
            Some("marker LHEE is missing"),
        ),
        (
            "no-axis",
            drop_columns(&good, "RTOE_y"),
            Some("marker RTOE has no y column"),
        ),
        (
            "no-channel",
            drop_columns(&good, "fp4_"),
            Some("plate 4 has no channels"),
        ),
        ("units", edit_header("fp1_fz_n", "fp1_fz_kn"), Some("units")),
        ("short", short, Some("step")),
    ];
    let mut paths = Vec::new();
    for (name, text, _) in &cases {
        let p = dir.join(format!("{name}.csv"));
        std::fs::write(&p, text).unwrap();
        paths.push(p);
    }
    let (code, text) = gait(&dir, &paths, "out");
    assert_eq!(code, 1, "{text}");
    assert!(!text.contains("panicked"), "{text}");
    let rows = rows(&dir.join("out/crossings.parquet"));
    assert_eq!(rows.len(), cases.len());
    for ((name, _, reason), row) in cases.iter().zip(&rows) {
        assert!(s(row, "record").ends_with(&format!("{name}.csv")));
        match reason {
            None => assert_eq!(s(row, "status"), "ok", "{name}: {row:?}"),
            Some(r) => {
                assert_eq!(s(row, "status"), "failed", "{name}");
                let error = s(row, "error");
                assert!(error.contains(r), "{name}: {error}");
                assert!(text.contains(&format!("{name}.csv: failed")), "{text}");
            }
        }
    }
}

/// A configuration error is located like a study error (file, line, key) and exits 2 before
/// any record is read.
#[test]
fn configuration_errors_are_located() {
    let dir = scratch("config");
    let config = dir.join("walkway.yaml");
    std::fs::write(
        &config,
        "subject: { mass_kg: 71.7 }\nfeet: { left: [1, 4, 7], rigth: [3] }\n",
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(["gait", "missing.c3d", "--config"])
        .arg(&config)
        .arg("-o")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{text}");
    assert!(text.contains("walkway.yaml:2:"), "{text}");
    assert!(text.contains("feet"), "{text}");
    assert!(!dir.join("out").exists());
}

/// `records:` in a study: the layout as a study key, with its record files (relative to the
/// study), read by `stride gait --config STUDY`; an error inside it is located in the study
/// with its key path; and the study still validates (`stride run` leaves the key alone).
#[test]
fn a_study_carries_its_records() {
    let dir = scratch("study");
    let w = walk(params(Dof::One, 0.0), 6);
    std::fs::create_dir_all(dir.join("trials")).unwrap();
    std::fs::write(dir.join("trials/bm1.csv"), &w.csv).unwrap();
    let shipped = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/moving-surface-phase.yaml"
    ))
    .unwrap();
    let shipped = shipped.trim_end();
    let study = dir.join("study.yaml");
    let stride = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_stride"))
            .args(args)
            .output()
            .unwrap();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        (o.status.code(), text)
    };
    let (path, out) = (study.to_str().unwrap(), dir.join("out"));
    std::fs::write(
        &study,
        format!(
            "{shipped}\n\nrecords:\n  files: [trials/bm1.csv]\n  subject: {{ mass_kg: 71.7, leg_length_m: 0.95 }}\n  scenario: normal\n"
        ),
    )
    .unwrap();
    let (code, text) = stride(&["gait", "--config", path, "-o", out.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{text}");
    let row = &rows(&out.join("crossings.parquet"))[0];
    assert!(s(row, "record").ends_with("trials/bm1.csv"), "{row:?}");
    check_row("records: in a study", row, &w.truth, 0.01);
    let (code, text) = stride(&["validate", path]);
    assert_eq!(code, Some(0), "the study with `records:` validates: {text}");
    // A typo inside `records:`: file, line and key path in the study.
    std::fs::write(
        &study,
        format!(
            "{shipped}\n\nrecords:\n  files: [trials/bm1.csv]\n  feet: {{ left: [1, 4, 7], rigth: [3] }}\n"
        ),
    )
    .unwrap();
    let (code, text) = stride(&["gait", "--config", path, "-o", out.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{text}");
    let line = shipped.lines().count() + 4;
    assert!(text.contains(&format!("study.yaml:{line}:")), "{text}");
    assert!(text.contains("records.feet"), "{text}");
    // A bad value found after parsing: its key path starts with `records.` too.
    std::fs::write(
        &study,
        format!(
            "{shipped}\n\nrecords:\n  files: [trials/bm1.csv]\n  platform: {{ acceleration: ACC, plate_mass_kg: -1 }}\n"
        ),
    )
    .unwrap();
    let (code, text) = stride(&["gait", "--config", path, "-o", out.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{text}");
    assert!(
        text.contains(&format!("study.yaml:{line}:"))
            && text.contains("records.platform.plate_mass_kg"),
        "{text}"
    );
}

/// A study whose walker is each crossing of `crossings.parquet`: its figures set f_s, v, L_p,
/// the model k_leg, θ0 and the mass by `expr`.
const CROSSINGS_STUDY: &str = r#"study: from-gait
seed: 5
solver: { dt: 0.001 }
structures:
  ground: { surface: rigid }
cohorts:
  w:
    mass: { expr: mass_kg }
    speed: { expr: exp_v_m_s }
    step_frequency: { expr: exp_fs_hz }
    model:
      bipedal: { dof: 1, rest_length: { expr: exp_lp_m },
                 leg_stiffness: { expr: "1000 * model_kleg_kn_m" }, damping_ratio: 0.08,
                 attack_angle: { expr: exp_theta0_deg }, initial_conditions: converge,
                 foot_placement: fixed_step_length }
scenarios:
  - { name: bm1, structure: ground, duration: 8.0, transient: 3.0, pedestrians: [{ cohort: w }] }
cases:
  parquet: gait/crossings.parquet
"#;

/// Item 3: `crossings.parquet` is the `cases:` of a study as it is. Its figures set the
/// walker, each run carries the crossing's other columns (`record`, `exp_dlf1`, …), and the
/// crossing's `scenario`, `status` and `error` are not read, so they do not clash with the
/// runs' own columns of those names.
#[test]
fn crossings_are_the_cases_of_a_study() {
    let dir = scratch("chain");
    let records: Vec<PathBuf> = [(Dof::One, 7), (Dof::Two, 8)]
        .into_iter()
        .enumerate()
        .map(|(i, (dof, seed))| {
            let p = dir.join(format!("walk{i}.csv"));
            std::fs::write(&p, walk(params(dof, 0.0), seed).csv).unwrap();
            p
        })
        .collect();
    let (code, text) = gait(&dir, &records, "gait");
    assert_eq!(code, 0, "{text}");
    let study = dir.join("study.yaml");
    std::fs::write(&study, CROSSINGS_STUDY).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_stride"))
        .arg("run")
        .arg(&study)
        .arg("-o")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{text}");
    let crossings = stride::output::read_parquet(&dir.join("gait/crossings.parquet")).unwrap();
    let runs = stride::output::read_dataset(&dir.join("out/from-gait/runs")).unwrap();
    assert_eq!(runs.len(), 2);
    let column = |t: &stride::output::Table, name: &str| -> Vec<stride::output::Value> {
        t.column(name)
            .unwrap_or_else(|| panic!("no column {name}: {:?}", t.names()))
            .iter()
            .map(|c| c.clone().expect("a value"))
            .collect()
    };
    let numbers = |t: &stride::output::Table, name: &str| -> Vec<f64> {
        column(t, name)
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    for (param, col, scale) in [
        ("cohorts.w.mass", "mass_kg", 1.0),
        ("cohorts.w.speed", "exp_v_m_s", 1.0),
        ("cohorts.w.step_frequency", "exp_fs_hz", 1.0),
        ("cohorts.w.model.bipedal.rest_length", "exp_lp_m", 1.0),
        (
            "cohorts.w.model.bipedal.leg_stiffness",
            "model_kleg_kn_m",
            1000.0,
        ),
        (
            "cohorts.w.model.bipedal.attack_angle",
            "exp_theta0_deg",
            1.0,
        ),
    ] {
        let want: Vec<u64> = numbers(&crossings, col)
            .iter()
            .map(|x| (scale * x).to_bits())
            .collect();
        let got: Vec<u64> = numbers(&runs, param).iter().map(|x| x.to_bits()).collect();
        assert_eq!(got, want, "{param} from {col}");
    }
    for carried in ["exp_dlf1", "exp_e0_j", "steps_used"] {
        assert_eq!(
            numbers(&runs, carried),
            numbers(&crossings, carried),
            "{carried}"
        );
    }
    let strings = |t: &stride::output::Table, name: &str| -> Vec<String> {
        column(t, name)
            .into_iter()
            .map(|v| match v {
                stride::output::Value::Str(s) => s,
                other => panic!("{name}: {other:?}"),
            })
            .collect()
    };
    assert_eq!(strings(&runs, "record"), strings(&crossings, "record"));
    for own in ["scenario", "status", "error"] {
        let count = runs.names().iter().filter(|n| *n == own).count();
        assert_eq!(count, 1, "{own} in {:?}", runs.names());
    }
    assert_eq!(strings(&runs, "scenario"), ["bm1", "bm1"], "the runs' own");
    assert_eq!(strings(&runs, "status"), ["ok", "ok"], "the runs' own");
    // A failed crossing has no figures: the study is refused, naming it and the row.
    let short: String = std::fs::read_to_string(&records[0])
        .unwrap()
        .lines()
        .take(2501)
        .map(|l| format!("{l}\n"))
        .collect();
    let bad = dir.join("short.csv");
    std::fs::write(&bad, short).unwrap();
    let (code, text) = gait(&dir, &[records[0].clone(), bad], "gait");
    assert_eq!(code, 1, "{text}");
    let o = Command::new(env!("CARGO_BIN_EXE_stride"))
        .arg("validate")
        .arg(&study)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{text}");
    assert!(
        text.contains("crossing ")
            && text.contains("short.csv has no figures")
            && text.contains("valid step")
            && text.contains("(row 2"),
        "{text}"
    );
}

/// `csv` with `dz` added to the heights of `markers` on the marker rows within `half_s` of
/// `t_s`.
fn lift_markers(csv: &str, markers: &[&str], t_s: f64, half_s: f64, dz: f64) -> String {
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let names: Vec<&str> = header.split(',').collect();
    let cols: Vec<usize> = markers
        .iter()
        .map(|m| {
            let name = format!("{m}_z_m");
            names.iter().position(|n| *n == name).unwrap()
        })
        .collect();
    let mut out = format!("{header}\n");
    for line in lines {
        let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
        let t: f64 = cells[0].parse().unwrap();
        if (t - t_s).abs() <= half_s {
            for &c in &cols {
                if let Ok(z) = cells[c].parse::<f64>() {
                    cells[c] = (z + dz).to_string();
                }
            }
        }
        out += &(cells.join(",") + "\n");
    }
    out
}

/// Fig. 34: a touch-down counts only when the heel or toe is near the floor, a toe-off only
/// when the toe is. With the heel and toe markers held 20 cm up around one touch-down, and the
/// toe around another stance's toe-off, the plates still see both contacts, but those two
/// steps are excluded with the reason; the others are used as before.
#[test]
fn heel_and_toe_heights_confirm_the_events() {
    let dir = scratch("fig34");
    let good = walk(params(Dof::One, 0.0), 3).csv;
    let path = dir.join("good.csv");
    std::fs::write(&path, &good).unwrap();
    let (code, text) = gait(&dir, &[path], "good");
    assert_eq!(code, 0, "{text}");
    let steps = rows(&dir.join("good/steps.parquet"));
    let used = |steps: &[HashMap<String, stride::output::Value>]| -> Vec<bool> {
        steps
            .iter()
            .map(|r| matches!(r.get("included"), Some(stride::output::Value::Bool(true))))
            .collect()
    };
    let before = used(&steps);
    let (td_step, to_step) = (4, 6);
    assert!(before[td_step] && before[to_step], "{before:?}");
    let foot = |k: usize| {
        if s(&steps[k], "foot") == "left" {
            "L"
        } else {
            "R"
        }
    };
    let heel_toe = [
        format!("{}HEE", foot(td_step)),
        format!("{}TOE", foot(td_step)),
    ];
    let lifted = lift_markers(
        &good,
        &[&heel_toe[0], &heel_toe[1]],
        f(&steps[td_step], "td_s"),
        0.06,
        0.2,
    );
    let toe = format!("{}TOE", foot(to_step));
    let lifted = lift_markers(&lifted, &[&toe], f(&steps[to_step], "to_s"), 0.06, 0.2);
    let path = dir.join("lifted.csv");
    std::fs::write(&path, lifted).unwrap();
    let (code, text) = gait(&dir, &[path], "lifted");
    assert_eq!(code, 0, "{text}");
    let after_steps = rows(&dir.join("lifted/steps.parquet"));
    assert_eq!(after_steps.len(), steps.len());
    let after = used(&after_steps);
    for (k, (a, b)) in before.iter().zip(&after).enumerate() {
        let reason = match after_steps[k].get("reason") {
            Some(stride::output::Value::Str(r)) => r.clone(),
            _ => String::new(),
        };
        if k == td_step {
            assert!(!b && reason.starts_with("touch-down at"), "{k}: {reason}");
            assert!(reason.contains("not confirmed"), "{reason}");
        } else if k == to_step {
            assert!(!b && reason.starts_with("toe-off at"), "{k}: {reason}");
            assert!(reason.contains("not confirmed"), "{reason}");
        } else {
            assert_eq!(a, b, "step {k}: {reason}");
        }
    }
}
