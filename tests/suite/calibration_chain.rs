//! Issue 11 item 4: a calibration's output is the `cases:` of the next study (`cases: {
//! parquet: … }`, or the same table converted to CSV), docs/study-format.md "Chaining": the
//! chained runs take the calibration's chosen inputs bit for bit, and a missing file, an
//! unknown dotted column, a column type no case value has and a parameter column of text are
//! located refusals (exit 2).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use stride::output::{Table, Value, read_dataset, read_parquet};
use stride::run::{RunOptions, Shard, run_study};
use stride::study::Study;

/// A small BM1 calibration (three rows, six candidates, 8 s walks) carrying a reference
/// column.
const CALIBRATION: &str = r#"study: calib
seed: 11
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
  columns: [cohorts.ts1.step_frequency, v_exp, dlf1_exp, ref_v]
  carry: [ref_v]
  rows:
    - { label: slow, values: [1.73, 1.13, 0.22, 1.04] }
    - { label: normal, values: [1.75, 1.33, 0.28, 1.09] }
    - { label: fast, values: [2.02, 1.60, 0.38, 1.22] }
calibrate:
  samples: 6
  targets:
    - { metric: fs, column: cohorts.ts1.step_frequency }
    - { metric: dlf1, column: dlf1_exp }
"#;

/// The next study: the same walker with the calibrated v and ξ (placeholders the case rows
/// replace) on a platform, reading `CASES`.
const CHAINED: &str = r#"study: chained
seed: 3
solver: { dt: 0.001 }
structures:
  platform:
    surface:
      sine: { acceleration: 0.5, frequency: 1.61, phase: 0 }
cohorts:
  ts1:
    mass: 71.7
    step_frequency: 1.7
    speed: 1.0
    model:
      bipedal: { dof: 1, rest_length: 1.16, leg_stiffness: 19000, damping_ratio: 0.05,
                 attack_angle: 70, initial_conditions: converge,
                 foot_placement: fixed_step_length }
scenarios:
  - { name: platform, structure: platform, duration: 6.0, transient: 2.0, pedestrians: [{ cohort: ts1 }] }
cases:
  CASES
"#;

const INPUTS: [&str; 3] = [
    "cohorts.ts1.step_frequency",
    "cohorts.ts1.speed",
    "cohorts.ts1.model.bipedal.damping_ratio",
];

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stride-chain-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn opts(out: &Path) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        threads: Some(2),
        series: false,
        shard: Shard::default(),
        resume: false,
        overwrite: false,
        verbose: false,
    }
}

fn load(dir: &Path, name: &str, text: &str) -> Study {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    Study::from_text(&path, text.to_string()).unwrap_or_else(|e| panic!("{e}"))
}

/// Run the calibration in `dir`; its `calibration.parquet`, relative to `dir`.
fn calibrate(dir: &Path) -> &'static str {
    let study = load(dir, "calib.yaml", CALIBRATION);
    run_study(&study, &opts(&dir.join("out"))).unwrap();
    "out/calib/calibration.parquet"
}

fn chained(cases: &str) -> String {
    CHAINED.replace("CASES", cases)
}

fn f64s(t: &Table, name: &str) -> Vec<f64> {
    t.column(name)
        .unwrap_or_else(|| panic!("no column {name}: {:?}", t.names()))
        .iter()
        .map(|c| c.as_ref().and_then(Value::as_f64).unwrap())
        .collect()
}

/// The calibration table as a CSV writer (polars, pandas) prints it: shortest round-trip
/// numbers, `true`/`false`, nulls empty.
fn to_csv(t: &Table) -> String {
    let mut out = t.names().join(",") + "\n";
    for r in 0..t.len() {
        let cells: Vec<String> = t
            .names()
            .iter()
            .map(|n| match &t.column(n).unwrap()[r] {
                Some(Value::Str(s)) => s.clone(),
                Some(Value::Bool(b)) => b.to_string(),
                Some(Value::U32(n)) => n.to_string(),
                Some(Value::U64(n)) => n.to_string(),
                Some(Value::F64(x)) => x.to_string(),
                None => String::new(),
            })
            .collect();
        out += &(cells.join(",") + "\n");
    }
    out
}

/// Each chained run has the calibration's chosen f_s, v and ξ of its row, bit for bit, and the
/// row's label; the carried reference column is a `runs` column; the calibration's
/// bookkeeping (`distance`, `target_fs`, …) is not.
fn assert_chained(calibration: &Table, study: &Study, dir: &Path) {
    let report = run_study(study, &opts(&dir.join("out"))).unwrap();
    assert_eq!(report.failed, 0);
    let runs = read_dataset(&report.dir.join("runs")).unwrap();
    assert_eq!(runs.len(), calibration.len());
    assert_eq!(
        runs.column("case_label"),
        calibration.column("case_label"),
        "labels"
    );
    for input in INPUTS {
        let want = f64s(calibration, input);
        let got = f64s(&runs, input);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&got), bits(&want), "{input}");
    }
    assert_eq!(f64s(&runs, "ref_v"), vec![1.04, 1.09, 1.22]);
    for gone in ["distance", "target_fs", "fs", "matched"] {
        assert!(
            !runs.names().iter().any(|n| n == gone),
            "{gone} in {:?}",
            runs.names()
        );
    }
}

#[test]
fn chained_study_takes_the_calibrated_inputs_bit_for_bit() {
    let dir = scratch("parquet");
    let file = calibrate(&dir);
    let calibration = read_parquet(&dir.join(file)).unwrap();
    assert_eq!(f64s(&calibration, "ref_v"), vec![1.04, 1.09, 1.22]);
    let study = load(
        &dir,
        "chained.yaml",
        &chained(&format!("parquet: {file}\n  carry: [ref_v]")),
    );
    let labels = &study.cases.as_ref().unwrap().labels;
    assert_eq!(labels, &["slow", "normal", "fast"]);
    assert_chained(&calibration, &study, &dir);
}

#[test]
fn calibration_converted_to_csv_chains_the_same() {
    let dir = scratch("csv");
    let file = calibrate(&dir);
    let calibration = read_parquet(&dir.join(file)).unwrap();
    std::fs::write(dir.join("calibration.csv"), to_csv(&calibration)).unwrap();
    let study = load(
        &dir,
        "chained.yaml",
        &chained("csv: calibration.csv\n  carry: [ref_v]"),
    );
    assert_chained(&calibration, &study, &dir);
}

/// `stride validate` of the chained study with `cases` (in `dir`): exit 2, and stderr says
/// each of `says`.
fn assert_refused(dir: &Path, cases: &str, says: &[&str]) {
    let path = dir.join("bad.yaml");
    std::fs::write(&path, chained(cases)).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_stride"))
        .arg("validate")
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for s in says {
        assert!(stderr.contains(s), "no `{s}` in\n{stderr}");
    }
}

/// Write a one-row Parquet case table with these columns.
fn write_parquet(path: &Path, columns: Vec<(&str, arrow::array::ArrayRef)>) {
    let batch = arrow::record_batch::RecordBatch::try_from_iter(columns).unwrap();
    let file = std::fs::File::create(path).unwrap();
    let mut w = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None).unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
}

#[test]
fn missing_file_is_located() {
    let dir = scratch("missing");
    assert_refused(
        &dir,
        "parquet: out/calib/calibration.parquet",
        &["bad.yaml:20:12", "cases.parquet", "cannot read", "help:"],
    );
}

#[test]
fn column_that_is_no_parameter_is_located() {
    let dir = scratch("unknown");
    let file = calibrate(&dir);
    // The calibration's inputs are `cohorts.ts1.…`: a study whose cohort is `walker` has none.
    let text = chained(&format!("parquet: {file}\n  carry: [ref_v]"))
        .replace("  ts1:\n", "  walker:\n")
        .replace("cohort: ts1", "cohort: walker");
    let path = dir.join("bad.yaml");
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_stride"))
        .arg("validate")
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for s in [
        "bad.yaml:20:12",
        "calibration.parquet",
        "key: cohorts.ts1.",
        "names no parameter of the study",
    ] {
        assert!(stderr.contains(s), "no `{s}` in\n{stderr}");
    }
    // A plain column nothing reads, in a table that is no calibration's output, is refused too.
    use arrow::array::{ArrayRef, Float64Array, StringArray};
    write_parquet(
        &dir.join("plain.parquet"),
        vec![
            ("label", Arc::new(StringArray::from(vec!["a"])) as ArrayRef),
            ("cohorts.ts1.speed", Arc::new(Float64Array::from(vec![1.1]))),
            ("speed", Arc::new(Float64Array::from(vec![1.1]))),
        ],
    );
    assert_refused(
        &dir,
        "parquet: plain.parquet",
        &["bad.yaml:20:12", "key: speed", "no `expr` uses it"],
    );
}

#[test]
fn column_of_a_wrong_type_is_located() {
    use arrow::array::{ArrayRef, Date32Array, StringArray};
    let dir = scratch("types");
    write_parquet(
        &dir.join("dates.parquet"),
        vec![
            ("label", Arc::new(StringArray::from(vec!["a"])) as ArrayRef),
            (
                "cohorts.ts1.speed",
                Arc::new(Date32Array::from(vec![19_000])),
            ),
        ],
    );
    assert_refused(
        &dir,
        "parquet: dates.parquet",
        &[
            "bad.yaml:20:12",
            "cases.parquet",
            "column `cohorts.ts1.speed` holds Date32 values",
        ],
    );
    write_parquet(
        &dir.join("text.parquet"),
        vec![
            ("label", Arc::new(StringArray::from(vec!["a"])) as ArrayRef),
            (
                "cohorts.ts1.speed",
                Arc::new(StringArray::from(vec!["fast"])),
            ),
        ],
    );
    assert_refused(
        &dir,
        "parquet: text.parquet",
        &[
            "bad.yaml:20:12",
            "key: cohorts.ts1.speed",
            "text.parquet",
            "row 1, case `a`",
        ],
    );
}

/// Item 4: a calibration run as two shards and then merged (`stride merge`) writes the same
/// `calibration.parquet`, byte for byte, as the whole study at one thread; so does the last
/// shard when it completes the study.
#[test]
fn sharded_and_merged_calibration_is_byte_identical() {
    let dir = scratch("shards");
    let study = load(&dir, "calib.yaml", CALIBRATION);
    let mut one = opts(&dir.join("one"));
    one.threads = Some(1);
    let whole = run_study(&study, &one).unwrap();
    let reference = std::fs::read(whole.dir.join("calibration.parquet")).unwrap();
    let out = dir.join("sharded");
    for index in 0..2 {
        let mut o = opts(&out);
        o.shard = Shard { index, count: 2 };
        assert_eq!(run_study(&study, &o).unwrap().finalized, index == 1);
    }
    let data = out.join("calib");
    let file = data.join("calibration.parquet");
    assert!(std::fs::read(&file).unwrap() == reference, "last shard");
    for f in ["calibration.parquet", "summary.parquet", "manifest.json"] {
        std::fs::remove_file(data.join(f)).unwrap();
    }
    let o = Command::new(env!("CARGO_BIN_EXE_stride"))
        .arg("merge")
        .arg(&data)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&file).unwrap() == reference, "merge");
}

/// Item 5: the shipped BM2 calibration draws v, ξ and E0 inside Table 32's ranges of each
/// crossing's walking scenario (E0 0.95–1.05 E0_exp, 0.90–1.10 for fast walking; v 0.80–1.10
/// v_exp, 0.70–1.10 fast), and its `calibration.parquet` carries Table A.4's published v, ξ
/// and E0 beside ours, row by row as `data/thesis/tableA4_ts1_calibrated.csv` prints them (the
/// study in a reduced form: two rows, three candidates).
#[test]
fn shipped_bm2_calibration_draws_inside_table_32_and_carries_table_a4() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = scratch("bm2");
    std::fs::create_dir_all(dir.join("cases")).unwrap();
    let csv = std::fs::read_to_string(root.join("studies/cases/table_a1_ts1.csv")).unwrap();
    let keep = ["A.1 slow 1,", "A.1 fast 3,"];
    let reduced: Vec<&str> = csv
        .lines()
        .enumerate()
        .filter(|(i, l)| *i == 0 || keep.iter().any(|k| l.starts_with(k)))
        .map(|(_, l)| l)
        .collect();
    assert_eq!(reduced.len(), 3);
    std::fs::write(
        dir.join("cases/table_a1_ts1.csv"),
        reduced.join("\n") + "\n",
    )
    .unwrap();
    let text = std::fs::read_to_string(root.join("studies/ts1-calibration-bm2.yaml"))
        .unwrap()
        .replace("samples: 10000", "samples: 3")
        .replace(
            "duration: 20.0, transient: 5.0",
            "duration: 6.0, transient: 2.0",
        );
    let study = load(&dir, "bm2.yaml", &text);
    let report = run_study(&study, &opts(&dir.join("out"))).unwrap();
    let runs = read_dataset(&report.dir.join("runs")).unwrap();
    // Table A.1 slow 1 and fast 3: v_exp, E0_exp and the walking scenario's factors.
    let rows = [
        (1.13, 864.77, 0.80, 0.95, 1.05),
        (1.60, 903.83, 0.70, 0.90, 1.10),
    ];
    let (v, e0) = (
        f64s(&runs, "cohorts.ts1.speed"),
        f64s(&runs, "cohorts.ts1.model.bipedal.energy"),
    );
    let xi = f64s(&runs, "cohorts.ts1.model.bipedal.damping_ratio");
    let case = f64s(&runs, "case");
    assert_eq!(runs.len(), 6);
    for r in 0..runs.len() {
        let (v_exp, e0_exp, v_min, e_min, e_max) = rows[case[r] as usize];
        assert!(
            v[r] >= v_min * v_exp && v[r] <= 1.1 * v_exp,
            "run {r}: v {}",
            v[r]
        );
        assert!(
            e0[r] >= e_min * e0_exp && e0[r] <= e_max * e0_exp,
            "run {r}: E0 {}",
            e0[r]
        );
        assert!((0.03..=0.13).contains(&xi[r]), "run {r}: ξ {}", xi[r]);
    }
    let t = read_parquet(&report.dir.join("calibration.parquet")).unwrap();
    // Table A.4 slow 1 and fast 3 (BM2: v, ξ %, E0; BM1: v, ξ %).
    let a4 = std::fs::read_to_string(root.join("data/thesis/tableA4_ts1_calibrated.csv")).unwrap();
    let header = a4.lines().next().unwrap().split(',');
    let at = |name: &str| header.clone().position(|h| h == name).unwrap();
    let (bv, bxi, be0, mv, mxi) = (
        at("bm2_v_m_s"),
        at("bm2_xi_pct"),
        at("bm2_e0_j"),
        at("bm1_v_m_s"),
        at("bm1_xi_pct"),
    );
    let printed: Vec<Vec<f64>> = a4
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("TS1,slow,1,") || l.starts_with("TS1,fast,3,"))
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert_eq!(printed.len(), 2);
    for (column, index, scale) in [
        ("ref_bm2_v", bv, 1.0),
        ("ref_bm2_xi", bxi, 100.0),
        ("ref_bm2_e0", be0, 1.0),
        ("ref_bm1_v", mv, 1.0),
        ("ref_bm1_xi", mxi, 100.0),
    ] {
        let got = f64s(&t, column);
        for r in 0..2 {
            assert!(
                (got[r] * scale - printed[r][index]).abs() < 1e-9,
                "{column} row {r}: {} vs {}",
                got[r],
                printed[r][index]
            );
        }
    }
}

/// The shipped chain: `studies/chain/ts1-calibrated-platform.yaml` reads the output of
/// `studies/ts1-calibration-bm1.yaml` where a run from the repository's root puts it
/// (`results/…`, relative to the chained study's folder), and its rigid-ground runs give each
/// row's calibrated f_s and DLF1 again, bit for bit (the calibration at three candidates a row,
/// in a copy of the studies folder).
#[test]
fn shipped_chain_reads_the_bm1_calibration_and_repeats_its_gaits() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    let dir = scratch("shipped");
    let studies = dir.join("studies");
    std::fs::create_dir_all(studies.join("cases")).unwrap();
    std::fs::create_dir_all(studies.join("chain")).unwrap();
    let csv = std::fs::read_to_string(root.join("cases/table_a1_ts1.csv")).unwrap();
    std::fs::write(studies.join("cases/table_a1_ts1.csv"), csv).unwrap();
    let text = std::fs::read_to_string(root.join("ts1-calibration-bm1.yaml"))
        .unwrap()
        .replace("samples: 5000", "samples: 3");
    let calibration = load(&studies, "ts1-calibration-bm1.yaml", &text);
    run_study(&calibration, &opts(&dir.join("results"))).unwrap();
    let chain = std::fs::read_to_string(root.join("chain/ts1-calibrated-platform.yaml")).unwrap();
    let study = load(
        &studies.join("chain"),
        "ts1-calibrated-platform.yaml",
        &chain,
    );
    assert_eq!(study.cases.as_ref().unwrap().labels.len(), 34);
    let table = read_parquet(&dir.join("results/ts1-calibration-bm1/calibration.parquet")).unwrap();
    let report = run_study(&study, &opts(&dir.join("results"))).unwrap();
    let runs = read_dataset(&report.dir.join("runs")).unwrap();
    let peds = read_dataset(&report.dir.join("pedestrians")).unwrap();
    assert_eq!(runs.len(), 34 * 4);
    let scenario = runs.column("scenario").unwrap();
    let case = f64s(&runs, "case");
    let chosen = table.column("run_id").unwrap();
    for metric in ["fs", "dlf1"] {
        let want = table.column(metric).unwrap();
        let got = peds.column(metric).unwrap();
        for r in (0..runs.len()).filter(|&r| scenario[r] == Some(Value::Str("rigid".into()))) {
            let row = case[r] as usize;
            if chosen[row].is_none() {
                continue;
            }
            let bits = |v: &Option<Value>| v.as_ref().and_then(Value::as_f64).map(f64::to_bits);
            assert_eq!(bits(&got[r]), bits(&want[row]), "{metric} of row {row}");
        }
    }
}
