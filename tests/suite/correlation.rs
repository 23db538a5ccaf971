//! Issue 12 item 4: the experimental–numerical correlation (Sec. 4.2.1.1, Table A.1).
//! `derived:` per-run metrics (docs/study-format.md "Derived metrics"), `expect:` against each
//! case row's own value (`value: { column }`, `rows`), their located refusals, and the
//! shipped `studies/ts1-correlation.yaml` against the table's printed DLF1 and errors.

use crate::cli_errors::assert_located;
use std::path::{Path, PathBuf};
use stride::output::{Table, Value, read_dataset, read_parquet};
use stride::run::check::{CheckRow, compare, render};
use stride::run::{RunOptions, Shard, run_study};
use stride::study::Study;

/// Two BM1 crossings with a measured DLF1 and a "published" model DLF1 per row, short walks.
const SMALL: &str = r#"study: corr
seed: 3
solver: { dt: 0.001 }
structures:
  ground: { surface: rigid }
cohorts:
  w:
    mass: 71.7
    speed: 1.1
    step_frequency: 1.7
    model:
      bipedal: { dof: 1, rest_length: 1.16, leg_stiffness: 19120, damping_ratio: 0.03,
                 attack_angle: 70.07, vertical_velocity: -0.21 }
scenarios:
  - { name: bm1, structure: ground, duration: 8.0, transient: 3.0, pedestrians: [{ cohort: w }] }
cases:
  columns: [cohorts.w.speed, cohorts.w.step_frequency, dlf1_exp, dlf1_printed]
  rows:
    - { label: one, values: [1.13, 1.73, 0.22, 0.31] }
    - { label: two, values: [1.13, 1.59, 0.20, 0.31] }
derived:
  err_pct: { pedestrian: 0, expr: "100 * (dlf1 - dlf1_exp) / dlf1_exp" }
  twice_speed: { expr: "2 * {cohorts.w.speed}" }
expect:
  - { scenario: bm1, pedestrian: 0, metric: dlf1, value: { column: dlf1_printed }, abs_tol: 0.01 }
"#;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stride-corr-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Run `text` (written into a scratch folder `name`); its study, runs and pedestrians.
fn run(name: &str, text: &str) -> (Study, Table, Table) {
    let (study, dir) = run_in(name, text);
    let runs = read_dataset(&dir.join("runs")).unwrap();
    let peds = read_dataset(&dir.join("pedestrians")).unwrap();
    (study, runs, peds)
}

/// Run `text` in a scratch folder `name`; its study and output folder.
fn run_in(name: &str, text: &str) -> (Study, PathBuf) {
    let dir = scratch(name);
    let path = dir.join("corr.yaml");
    std::fs::write(&path, text).unwrap();
    let study = Study::from_text(&path, text.to_string()).unwrap_or_else(|e| panic!("{e}"));
    let opts = RunOptions {
        out: dir.join("out"),
        threads: Some(1),
        series: false,
        shard: Shard::default(),
        resume: false,
        overwrite: false,
        verbose: false,
    };
    let report = run_study(&study, &opts).unwrap();
    assert_eq!(report.failed, 0);
    (study, report.dir)
}

fn num(t: &Table, column: &str, r: usize) -> f64 {
    t.column(column)
        .unwrap_or_else(|| panic!("no column `{column}` in {:?}", t.names()))[r]
        .as_ref()
        .and_then(Value::as_f64)
        .unwrap_or_else(|| panic!("`{column}` row {r} is null"))
}

/// The derived column of each run is its expression of that run's pedestrian metric and case
/// value, and a braced dotted path reads the run's input.
#[test]
fn derived_metric_is_its_expression_of_the_run() {
    let (_, runs, peds) = run("derived", SMALL);
    assert_eq!(runs.len(), 2);
    for r in 0..runs.len() {
        let dlf1 = num(&peds, "dlf1", r);
        let exp = num(&runs, "dlf1_exp", r);
        let want = 100.0 * (dlf1 - exp) / exp;
        let got = num(&runs, "err_pct", r);
        assert!(
            (got - want).abs() <= 1e-9 * want.abs(),
            "row {r}: err_pct {got} against 100 (dlf1 {dlf1} − {exp}) / {exp} = {want}"
        );
        assert!(
            dlf1 > 0.2 && want > 10.0,
            "row {r}: a real gait (dlf1 {dlf1})"
        );
        assert_eq!(
            num(&runs, "twice_speed", r),
            2.0 * num(&runs, "cohorts.w.speed", r)
        );
    }
}

/// The summary holds each derived metric per case row, like a structure metric.
#[test]
fn derived_metric_is_summarised() {
    let (_, dir) = run_in("summary", SMALL);
    let runs = read_dataset(&dir.join("runs")).unwrap();
    let summary = read_parquet(&dir.join("summary.parquet")).unwrap();
    let text = |t: &Table, c: &str, r: usize| match &t.column(c).unwrap()[r] {
        Some(Value::Str(s)) => s.clone(),
        v => panic!("{c}: {v:?}"),
    };
    for r in 0..runs.len() {
        let label = text(&runs, "case_label", r);
        let row = (0..summary.len())
            .find(|&s| {
                text(&summary, "metric", s) == "err_pct" && text(&summary, "case_label", s) == label
            })
            .unwrap_or_else(|| panic!("no err_pct summary row for {label}"));
        assert_eq!(num(&summary, "mean", row), num(&runs, "err_pct", r));
        assert_eq!(num(&summary, "count", row), 1.0);
    }
}

/// A derived metric whose input is missing in a run (no gait figures) is null, not NaN.
#[test]
fn derived_metric_without_its_input_is_null() {
    let text = SMALL.replace(
        "duration: 8.0, transient: 3.0",
        "duration: 2.0, transient: 3.0",
    );
    let (_, runs, peds) = run("null", &text);
    // A column with no value at all may be left out of the table read back.
    let all_null = |t: &Table, c: &str| t.column(c).is_none_or(|v| v.iter().all(Option::is_none));
    assert!(all_null(&peds, "dlf1"));
    assert!(all_null(&runs, "err_pct"));
    assert_eq!(runs.len(), 2);
    assert!(
        runs.column("twice_speed")
            .unwrap()
            .iter()
            .all(Option::is_some)
    );
}

/// `value: { column }` compares each case row with its own published value: both rows pass
/// against their own model DLF1, one misses when its published value is moved, and `rows`
/// lets a stated number of rows miss.
#[test]
fn expectation_per_case_row() {
    let (study, runs, peds) = run("per-row", SMALL);
    let rows = compare(&study, &runs, &peds);
    assert_eq!(rows.len(), 1);
    assert!(rows[0].pass, "{:#?}", rows[0]);
    assert_eq!((rows[0].got, rows[0].n), (Some(2.0), 2));

    let moved = SMALL.replace("0.20, 0.31] }", "0.20, 0.41] }");
    let (study, runs, peds) = run("per-row-moved", &moved);
    let rows: Vec<CheckRow> = compare(&study, &runs, &peds);
    assert!(!rows[0].pass);
    assert_eq!((rows[0].got, rows[0].expected), (Some(1.0), 2.0));
    assert_eq!(rows[0].misses.len(), 1, "{:?}", rows[0].misses);
    assert!(
        rows[0].misses[0].starts_with("two: ") && rows[0].misses[0].ends_with("against 0.41"),
        "{:?}",
        rows[0].misses
    );
    let text = render(&study, &rows);
    assert!(text.contains("1 of 2 case rows outside ±0.01"), "{text}");
    assert!(text.contains("0 of 1 expectation(s) met"), "{text}");

    let one_may_miss = moved.replace("abs_tol: 0.01 }", "abs_tol: 0.01, rows: 1 }");
    let (study, runs, peds) = run("per-row-rows", &one_may_miss);
    assert!(compare(&study, &runs, &peds)[0].pass);
}

/// `stride validate` of SMALL with `from` replaced by `to`: exit 2, the line, the key path and
/// what is wrong (`cli_errors::assert_located`).
fn assert_refused(from: &str, to: &str, line: u32, key: &str, says: &str) {
    assert!(SMALL.contains(from), "test setup: `{from}` not in SMALL");
    let name = format!("corr-err-{line}-{}.yaml", key.replace('.', "-"));
    assert_located(&SMALL.replacen(from, to, 1), &name, line, key, says);
}

#[test]
fn unknown_name_in_a_derived_metric_is_located() {
    assert_refused(
        "(dlf1 - dlf1_exp)",
        "(dlf9 - dlf1_exp)",
        22,
        "derived.err_pct.expr",
        "`dlf9` names no metric or input of the run",
    );
    assert_refused(
        "{cohorts.w.speed}",
        "{cohorts.w.mass}",
        23,
        "derived.twice_speed.expr",
        "`cohorts.w.mass` is no numeric column of `runs`",
    );
    assert_refused(
        "{ pedestrian: 0, expr:",
        "{ expr:",
        22,
        "derived.err_pct.expr",
        "say whose with `pedestrian: 0`",
    );
    assert_refused(
        "twice_speed:",
        "status:",
        23,
        "derived.status",
        "already a column of `runs`",
    );
}

#[test]
fn unknown_expectation_column_is_located() {
    assert_refused(
        "{ column: dlf1_printed }",
        "{ column: dlf1_print }",
        25,
        "expect.0.value.column",
        "the cases have no column `dlf1_print`",
    );
    assert_refused(
        "abs_tol: 0.01 }",
        "abs_tol: 0.01, rows: 3 }",
        25,
        "expect.0.rows",
        "between 1 and the 2 case rows",
    );
}

/// The shipped study: every expectation against Table A.1 is met (the row counts, the mean
/// and extreme errors, max force and E0), with 68 runs of 34 crossings × 2 models.
#[test]
fn shipped_ts1_correlation_meets_table_a1() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/ts1-correlation.yaml");
    let text = std::fs::read_to_string(&path).unwrap();
    let study = Study::from_text(&path, text).unwrap_or_else(|e| panic!("{e}"));
    let out = scratch("shipped");
    let opts = RunOptions {
        out,
        threads: None,
        series: false,
        shard: Shard::default(),
        resume: false,
        overwrite: false,
        verbose: false,
    };
    let report = run_study(&study, &opts).unwrap();
    assert_eq!((report.failed, study.run_count()), (0, 68));
    let runs = read_dataset(&report.dir.join("runs")).unwrap();
    let peds = read_dataset(&report.dir.join("pedestrians")).unwrap();
    let rows = compare(&study, &runs, &peds);
    let missed: Vec<_> = rows.iter().filter(|r| !r.pass).collect();
    assert!(rows.len() >= 14 && missed.is_empty(), "{missed:#?}");
}
