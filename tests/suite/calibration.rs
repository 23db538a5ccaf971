//! Issue 11: calibration studies (`calibrate:`, docs/study-format.md "Calibration"): located
//! errors, the Monte Carlo selection and `calibration.parquet`, its independence of threads
//! and shards, and the shipped TS1 calibration (Table A.1 → Table A.4) in a reduced form.

use crate::cli_errors::assert_located;
use std::path::{Path, PathBuf};
use std::process::Command;
use stride::output::{Table, Value, read_parquet};
use stride::run::{RunOptions, Shard, run_study};
use stride::study::Study;

/// A small BM1 calibration: three case rows, short walks, few candidates.
pub(crate) const SMALL: &str = r#"study: calib
seed: 7
solver: { dt: 0.001 }
structures:
  ground: { surface: rigid }
cohorts:
  ts1:
    mass: 71.7
    step_frequency: 1.7
    speed: { uniform: [{ expr: "0.8 * v_exp" }, { expr: "1.1 * v_exp" }] }
    model:
      bipedal: { dof: 1, rest_length: 1.16, leg_stiffness: 19000,
                 damping_ratio: { uniform: [0.03, 0.13] },
                 attack_angle: 70, initial_conditions: converge,
                 foot_placement: fixed_step_length }
scenarios:
  - { name: bm1, structure: ground, duration: 8.0, transient: 3.0, pedestrians: [{ cohort: ts1 }] }
cases:
  columns: [cohorts.ts1.step_frequency, v_exp, dlf1_exp]
  rows:
    - { label: slow, values: [1.73, 1.13, 0.22] }
    - { label: normal, values: [1.75, 1.33, 0.28] }
    - { label: fast, values: [2.02, 1.60, 0.38] }
calibrate:
  samples: 6
  targets:
    - { metric: fs, column: cohorts.ts1.step_frequency }
    - { metric: dlf1, column: dlf1_exp }
"#;

/// An empty scratch folder of this test process.
pub(crate) fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stride-calib-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Run options writing to `out` with `threads` threads, slice `shard`.
pub(crate) fn opts(out: &Path, threads: usize, shard: Shard) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        threads: Some(threads),
        series: false,
        shard,
        resume: false,
        overwrite: false,
        verbose: false,
    }
}

fn load(text: &str, dir: &Path) -> Study {
    let path = dir.join("calib.yaml");
    std::fs::write(&path, text).unwrap();
    Study::from_text(&path, text.to_string()).unwrap_or_else(|e| panic!("{e}"))
}

/// `stride validate` of SMALL with `from` replaced by `to`: exit 2, the line, the key path and
/// what is wrong (`cli_errors::assert_located`).
fn assert_refused(from: &str, to: &str, line: u32, key: &str, says: &str) {
    assert!(SMALL.contains(from), "test setup: `{from}` not in SMALL");
    let name = format!("calib-err-{line}-{}.yaml", key.replace('.', "-"));
    assert_located(&SMALL.replacen(from, to, 1), &name, line, key, says);
}

#[test]
fn lower_bound_above_upper_is_located_with_its_case() {
    assert_refused(
        r#"{ expr: "0.8 * v_exp" }"#,
        r#"{ expr: "1.2 * v_exp" }"#,
        10,
        "cohorts.ts1.speed",
        "on case `slow`",
    );
}

#[test]
fn unknown_target_column_is_located() {
    assert_refused(
        "column: dlf1_exp",
        "column: dlf_exp",
        28,
        "calibrate.targets.1.column",
        "no column `dlf_exp`",
    );
}

#[test]
fn metric_the_model_does_not_produce_is_located() {
    assert_refused(
        "{ metric: dlf1, column",
        "{ metric: body_a_max, column",
        28,
        "calibrate.targets.1.metric",
        "does not produce `body_a_max`",
    );
}

#[test]
fn calibration_without_free_input_is_located() {
    let fixed = SMALL
        .replace(
            r#"{ uniform: [{ expr: "0.8 * v_exp" }, { expr: "1.1 * v_exp" }] }"#,
            r#"{ expr: "v_exp" }"#,
        )
        .replace("{ uniform: [0.03, 0.13] }", "0.05");
    let dir = scratch("nofree");
    let path = dir.join("bad.yaml");
    std::fs::write(&path, &fixed).unwrap();
    let err = Study::from_text(&path, fixed).unwrap_err().to_string();
    assert!(err.contains("bad.yaml:25:"), "{err}");
    assert!(
        err.contains("calibrate") && err.contains("no free input"),
        "{err}"
    );
}

fn f64_col(t: &Table, name: &str) -> Vec<Option<f64>> {
    t.column(name)
        .unwrap_or_else(|| panic!("no column {name}: {:?}", t.names()))
        .iter()
        .map(|c| c.as_ref().and_then(Value::as_f64))
        .collect()
}

/// `calibration.parquet`: one row per case with the chosen inputs (inside their ranges),
/// achieved and target metrics, the counts, and `matched` exactly when both are within the
/// printed decimals; the same bytes at 1 and 2 threads and from two shards and a merge.
#[test]
fn calibration_table_is_complete_and_independent_of_threads_and_shards() {
    let dir = scratch("threads");
    let study = load(SMALL, &dir);
    let one = run_study(&study, &opts(&dir.join("t1"), 1, Shard::default())).unwrap();
    let two = run_study(&study, &opts(&dir.join("t2"), 2, Shard::default())).unwrap();
    let file = |d: &Path| std::fs::read(d.join("calibration.parquet")).unwrap();
    assert_eq!(file(&one.dir), file(&two.dir), "1 vs 2 threads");
    for i in 0..2 {
        let s = Shard { index: i, count: 2 };
        let r = run_study(&study, &opts(&dir.join("sh"), 1, s)).unwrap();
        assert_eq!(r.finalized, i == 1);
    }
    let t1 = read_parquet(&one.dir.join("calibration.parquet")).unwrap();
    let sharded = read_parquet(&dir.join("sh/calib/calibration.parquet")).unwrap();
    assert_eq!(t1.len(), 3);
    for name in t1.names() {
        assert_eq!(t1.column(name), sharded.column(name), "shards: {name}");
    }
    let names: Vec<&str> = t1.names().iter().map(String::as_str).collect();
    for c in [
        "case",
        "case_label",
        "cohorts.ts1.speed",
        "cohorts.ts1.model.bipedal.damping_ratio",
        "fs",
        "target_fs",
        "dlf1",
        "target_dlf1",
        "matched",
        "distance",
        "candidates",
        "valid_candidates",
    ] {
        assert!(names.contains(&c), "column {c} in {names:?}");
    }
    let v_exp = [1.13, 1.33, 1.60];
    let speed = f64_col(&t1, "cohorts.ts1.speed");
    let xi = f64_col(&t1, "cohorts.ts1.model.bipedal.damping_ratio");
    let (fs, tfs) = (f64_col(&t1, "fs"), f64_col(&t1, "target_fs"));
    let (dlf, tdlf) = (f64_col(&t1, "dlf1"), f64_col(&t1, "target_dlf1"));
    let matched = t1.column("matched").unwrap();
    let candidates = f64_col(&t1, "candidates");
    let valid = f64_col(&t1, "valid_candidates");
    for r in 0..3 {
        assert_eq!(candidates[r], Some(6.0));
        assert!(valid[r].unwrap() >= 1.0 && valid[r].unwrap() <= 6.0);
        let v = speed[r].unwrap();
        assert!(v >= 0.8 * v_exp[r] && v <= 1.1 * v_exp[r], "row {r}: v {v}");
        let x = xi[r].unwrap();
        assert!((0.03..=0.13).contains(&x), "row {r}: xi {x}");
        let within = (fs[r].unwrap() - tfs[r].unwrap()).abs() <= 0.005 + 1e-12
            && (dlf[r].unwrap() - tdlf[r].unwrap()).abs() <= 0.005 + 1e-12;
        assert_eq!(matched[r], Some(Value::Bool(within)), "row {r}");
    }
}

/// The best candidate is the nearest valid run of its case: no other valid run of the row in
/// `runs/` + `pedestrians/` is closer to the targets.
#[test]
fn the_chosen_candidate_is_the_nearest_valid_run() {
    let dir = scratch("nearest");
    let study = load(SMALL, &dir);
    let report = run_study(&study, &opts(&dir, 2, Shard::default())).unwrap();
    let t = read_parquet(&report.dir.join("calibration.parquet")).unwrap();
    let runs = stride::output::read_dataset(&report.dir.join("runs")).unwrap();
    let peds = stride::output::read_dataset(&report.dir.join("pedestrians")).unwrap();
    let targets = [(1.73, 0.22), (1.75, 0.28), (2.02, 0.38)];
    let dist = f64_col(&t, "distance");
    let text = |t: &Table, c: &str, i: usize| format!("{:?}", t.column(c).unwrap()[i]);
    let case_of: std::collections::HashMap<String, String> = (0..runs.len())
        .map(|i| (text(&runs, "run_id", i), text(&runs, "case", i)))
        .collect();
    let valid = peds.column("gait_valid").unwrap();
    let (fs, dlf) = (f64_col(&peds, "fs"), f64_col(&peds, "dlf1"));
    for (r, (tf, td)) in targets.iter().enumerate() {
        let best = (0..peds.len())
            .filter(|&i| {
                case_of[&text(&peds, "run_id", i)] == format!("{:?}", Some(Value::U32(r as u32)))
            })
            .filter(|&i| valid[i] == Some(Value::Bool(true)))
            .map(|i| {
                let (df, dd) = (
                    (fs[i].unwrap() - tf) / 0.005,
                    (dlf[i].unwrap() - td) / 0.005,
                );
                ((df * df + dd * dd) / 2.0).sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            (dist[r].unwrap() - best).abs() < 1e-9,
            "row {r}: {dist:?} vs {best}"
        );
    }
}

/// The shipped TS1 BM1 calibration in a reduced form (four Table A.1 rows, one per walking
/// scenario, 120 candidates each instead of 5 000; the full check is the study's `expect:`
/// run by `stride check`): every row matched to |Δ| ≤ 0.005 in f_s and DLF1 with a valid
/// gait, its v inside the Table 32 range of its walking scenario and ξ inside 3–13 %.
#[test]
fn shipped_ts1_bm1_calibration_matches_reduced_rows() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    let dir = scratch("ts1");
    std::fs::create_dir_all(dir.join("cases")).unwrap();
    let csv = std::fs::read_to_string(root.join("cases/table_a1_ts1.csv")).unwrap();
    let keep = ["A.1 slow 3,", "A.1 normal 4,", "A.1 free 6,", "A.1 fast 2,"];
    let reduced: Vec<&str> = csv
        .lines()
        .enumerate()
        .filter(|(i, l)| *i == 0 || keep.iter().any(|k| l.starts_with(k)))
        .map(|(_, l)| l)
        .collect();
    assert_eq!(reduced.len(), 5, "the four rows are in the shipped cases");
    std::fs::write(
        dir.join("cases/table_a1_ts1.csv"),
        reduced.join("\n") + "\n",
    )
    .unwrap();
    let text = std::fs::read_to_string(root.join("ts1-calibration-bm1.yaml"))
        .unwrap()
        .replace("samples: 5000", "samples: 120");
    let study = load(&text, &dir);
    let report = run_study(&study, &opts(&dir, 2, Shard::default())).unwrap();
    let t = read_parquet(&report.dir.join("calibration.parquet")).unwrap();
    assert_eq!(t.len(), 4);
    let v_exp = [1.08, 1.38, 1.22, 1.60];
    let v_min = [0.8, 0.8, 0.8, 0.7];
    let speed = f64_col(&t, "cohorts.ts1.speed");
    let xi = f64_col(&t, "cohorts.ts1.model.bipedal.damping_ratio");
    let (fs, tfs) = (f64_col(&t, "fs"), f64_col(&t, "target_fs"));
    let (dlf, tdlf) = (f64_col(&t, "dlf1"), f64_col(&t, "target_dlf1"));
    for r in 0..4 {
        assert_eq!(
            t.column("matched").unwrap()[r],
            Some(Value::Bool(true)),
            "row {r}"
        );
        assert!((fs[r].unwrap() - tfs[r].unwrap()).abs() <= 0.005 + 1e-12);
        assert!((dlf[r].unwrap() - tdlf[r].unwrap()).abs() <= 0.005 + 1e-12);
        let v = speed[r].unwrap();
        assert!(
            v >= v_min[r] * v_exp[r] && v <= 1.1 * v_exp[r],
            "row {r}: v {v}"
        );
        assert!((0.03..=0.13).contains(&xi[r].unwrap()), "row {r}");
    }
}

/// `stride run` of a calibration says how many rows matched and names each row it could not
/// match with its nearest candidate (here a DLF1 target no gait reaches).
#[test]
fn run_reports_matched_rows_and_the_nearest_candidate_of_a_miss() {
    let dir = scratch("cli");
    let path = dir.join("calib.yaml");
    std::fs::write(&path, SMALL.replace("0.38] }", "0.90] }")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(["run", "--threads", "2", "-o"])
        .arg(dir.join("out"))
        .arg(&path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("case rows matched"), "{stdout}");
    let miss = stdout
        .lines()
        .find(|l| l.contains("not matched: bm1 fast"))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(
        miss.contains("dlf1") && miss.contains("vs 0.9000"),
        "{miss}"
    );
}

/// Candidates the model rejects (here starts that are no double support, and gaits that are
/// not valid) are the method at work: `stride run` exits 0, and the manifest and the
/// terminal count them apart from run errors.
#[test]
fn rejected_candidates_are_counted_apart_and_exit_zero() {
    let dir = scratch("exit");
    let path = dir.join("calib.yaml");
    std::fs::write(&path, SMALL.replace("samples: 6", "samples: 40")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(["run", "--threads", "2", "-o"])
        .arg(dir.join("out"))
        .arg(&path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("out/calib/manifest.json")).unwrap(),
    )
    .unwrap();
    let failed = manifest["failed"].as_u64().unwrap();
    assert!(failed > 0, "the setup has candidates that fail: {manifest}");
    let c = &manifest["calibration"];
    assert_eq!(c["candidates"].as_u64(), Some(120), "{c}");
    assert_eq!(c["run_errors"].as_u64(), Some(0), "{c}");
    let (valid, rejected) = (
        c["valid"].as_u64().unwrap(),
        c["rejected"].as_u64().unwrap(),
    );
    assert_eq!(valid + rejected, 120, "{c}");
    assert!(rejected >= failed, "{c}");
    let line = format!("120 candidates: {valid} valid, {rejected} rejected, 0 run errors");
    assert!(stdout.contains(&line), "`{line}` in {stdout}");
    assert_eq!(out.status.code(), Some(0), "{stdout}");
}

/// `method: nelder_mead`: the optimiser refines each row from its best Monte Carlo
/// candidates; a row matched by the draws costs no optimiser run, the others get at most
/// `evaluations`; no row ends farther than its Monte Carlo best; every chosen input stays in
/// its range; the chosen evaluation's rows are in `optimiser_runs.parquet`; and the tables
/// are the same bytes at 1 and 2 threads and from two shards and a merge.
#[test]
fn nelder_mead_refines_rows_and_is_independent_of_threads_and_shards() {
    let dir = scratch("nm");
    let mc = load(SMALL, &dir);
    let mc_dir = run_study(&mc, &opts(&dir.join("mc"), 2, Shard::default()))
        .unwrap()
        .dir;
    let text = SMALL.replace(
        "samples: 6\n",
        "samples: 6\n  method: nelder_mead\n  nelder_mead: { starts: 2, evaluations: 40 }\n",
    );
    let study = load(&text, &dir);
    let one = run_study(&study, &opts(&dir.join("t1"), 1, Shard::default())).unwrap();
    let two = run_study(&study, &opts(&dir.join("t2"), 2, Shard::default())).unwrap();
    for s in 0..2 {
        let shard = Shard { index: s, count: 2 };
        run_study(&study, &opts(&dir.join("sh"), 1, shard)).unwrap();
    }
    for file in [
        "calibration.parquet",
        "optimiser_runs.parquet",
        "optimiser_pedestrians.parquet",
    ] {
        let bytes = |d: &Path| std::fs::read(d.join(file)).unwrap();
        assert_eq!(bytes(&one.dir), bytes(&two.dir), "1 vs 2 threads: {file}");
        let sharded = read_parquet(&dir.join("sh/calib").join(file)).unwrap();
        let t1 = read_parquet(&one.dir.join(file)).unwrap();
        for name in t1.names() {
            assert_eq!(
                t1.column(name),
                sharded.column(name),
                "shards: {file} {name}"
            );
        }
    }
    let t = read_parquet(&one.dir.join("calibration.parquet")).unwrap();
    let m = read_parquet(&mc_dir.join("calibration.parquet")).unwrap();
    let (d, d_mc) = (f64_col(&t, "distance"), f64_col(&m, "distance"));
    let (opt, cands) = (f64_col(&t, "optimiser_runs"), f64_col(&t, "candidates"));
    let matched = |t: &Table, r: usize| t.column("matched").unwrap()[r] == Some(Value::Bool(true));
    let optimised = read_parquet(&one.dir.join("optimiser_runs.parquet")).unwrap();
    let ids: Vec<String> = (0..optimised.len())
        .map(|i| format!("{:?}", optimised.column("run_id").unwrap()[i]))
        .collect();
    assert_eq!(
        ids.len() as f64,
        opt.iter().map(|o| o.unwrap()).sum::<f64>()
    );
    let v_exp = [1.13, 1.33, 1.60];
    let speed = f64_col(&t, "cohorts.ts1.speed");
    let xi = f64_col(&t, "cohorts.ts1.model.bipedal.damping_ratio");
    let mut refined = 0;
    for r in 0..3 {
        assert_eq!(cands[r], Some(6.0 + opt[r].unwrap()), "row {r}");
        assert!(
            d[r].unwrap() <= d_mc[r].unwrap(),
            "row {r}: {d:?} vs {d_mc:?}"
        );
        assert!(!matched(&m, r) || matched(&t, r), "row {r}");
        if matched(&m, r) {
            assert_eq!(opt[r], Some(0.0), "row {r} is matched by the draws");
        } else {
            assert!(opt[r].unwrap() >= 1.0 && opt[r].unwrap() <= 40.0, "row {r}");
        }
        if d[r].unwrap() < d_mc[r].unwrap() {
            refined += 1;
            let id = format!("{:?}", t.column("run_id").unwrap()[r]);
            assert!(ids.contains(&id), "row {r}: the chosen evaluation is kept");
        }
        let v = speed[r].unwrap();
        assert!(v >= 0.8 * v_exp[r] && v <= 1.1 * v_exp[r], "row {r}: v {v}");
        assert!((0.03..=0.13).contains(&xi[r].unwrap()), "row {r}");
    }
    assert!(
        refined >= 1,
        "the optimiser improves a row of six draws: {d:?} vs {d_mc:?}"
    );
}

/// `keep: all` with the optimiser keeps every evaluation in `optimiser_runs.parquet` (and
/// their walkers in `optimiser_pedestrians.parquet`) and every Monte Carlo candidate in
/// `runs/`; `keep: best` does not change the search (`calibration_keep` checks what it keeps).
#[test]
fn keep_all_holds_every_optimiser_evaluation() {
    let dir = scratch("keep");
    let nm = "samples: 6\n  method: nelder_mead\n  nelder_mead: { starts: 2, evaluations: 30 }\n";
    let calibrate = |keep: &str| {
        let text = SMALL.replace("samples: 6\n", &format!("{nm}  keep: {keep}\n"));
        let study = load(&text, &dir);
        let report = run_study(&study, &opts(&dir.join(keep), 2, Shard::default())).unwrap();
        (
            report.dir.clone(),
            read_parquet(&report.dir.join("calibration.parquet")).unwrap(),
        )
    };
    let (all, t) = calibrate("all");
    let runs = read_parquet(&all.join("optimiser_runs.parquet")).unwrap();
    let peds = read_parquet(&all.join("optimiser_pedestrians.parquet")).unwrap();
    let mc = stride::output::read_dataset(&all.join("runs")).unwrap();
    assert_eq!(mc.len(), 18, "every Monte Carlo candidate");
    let used: f64 = f64_col(&t, "optimiser_runs")
        .iter()
        .map(|o| o.unwrap())
        .sum();
    assert!(used >= 1.0, "the optimiser ran");
    assert_eq!(
        runs.len(),
        used as usize,
        "keep: all holds every evaluation"
    );
    assert!(peds.len() <= runs.len(), "at most one walker a run");
    let (_, t_best) = calibrate("best");
    for name in t.names() {
        assert_eq!(
            t.column(name),
            t_best.column(name),
            "keep does not change {name}"
        );
    }
}
