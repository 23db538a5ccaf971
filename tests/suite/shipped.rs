//! The shipped studies against their published values (`stride check`), through the library.

use std::collections::BTreeMap;
use std::path::Path;
use stride::output::read_dataset;
use stride::run::check::{CheckRow, compare};
use stride::run::{RunOptions, Shard, run_study};
use stride::study::Study;

fn check(name: &str) -> Vec<CheckRow> {
    check_as(name, |text| text)
}

/// [`check`] on the study's text as `edit` leaves it (read from where the study lives, so its
/// case files are found).
fn check_as(name: &str, edit: impl FnOnce(String) -> String) -> Vec<CheckRow> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("studies")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    let study = Study::from_text(&path, edit(text)).unwrap_or_else(|e| panic!("{e}"));
    let out = std::env::temp_dir().join(format!("stride-shipped-{}", std::process::id()));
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
    assert_eq!(report.failed, 0, "{name}: failed runs");
    let runs = read_dataset(&report.dir.join("runs")).unwrap();
    let peds = read_dataset(&report.dir.join("pedestrians")).unwrap();
    compare(&study, &runs, &peds)
}

fn all_pass(name: &str) {
    assert_all_pass(name, &check(name));
}

fn assert_all_pass(name: &str, rows: &[CheckRow]) {
    let missed: Vec<_> = rows.iter().filter(|r| !r.pass).collect();
    assert!(!rows.is_empty() && missed.is_empty(), "{name}: {missed:#?}");
}

/// The bipedal studies with `solver.integrator: ab4` (under a study name of their own): the
/// published checks pass with Adams–Bashforth 4 as with RK4 (Table A.4 by its row counts).
#[test]
fn bipedal_studies_with_ab4() {
    for name in [
        "bm1-aberfeldy.yaml",
        "moving-surface-phase.yaml",
        "vsimulator-ts1-calibrated.yaml",
    ] {
        let rows = check_as(name, |text| {
            let study = name.trim_end_matches(".yaml");
            assert!(
                text.contains("solver: { dt: 0.001 }"),
                "{name}: solver line"
            );
            let edited = text
                .replacen(
                    "solver: { dt: 0.001 }",
                    "solver: { dt: 0.001, integrator: ab4 }",
                    1,
                )
                .replacen(
                    &format!("study: {study}\n"),
                    &format!("study: {study}-ab4\n"),
                    1,
                );
            assert!(
                edited.contains(&format!("study: {study}-ab4\n")),
                "{name}: study line"
            );
            edited
        });
        if name.starts_with("vsimulator") {
            assert_table_a4_counts(&rows);
        } else {
            assert_all_pass(name, &rows);
        }
    }
}

/// Fig. 45: MF 0.29 / 2.32 m/s² at N = 2 / 16 (±5 %), SMD within 5 % of MF at N = 2 and
/// 20–30 % below it at N = 16.
#[test]
fn zlotnicka_group() {
    all_pass("zlotnicka-group.yaml");
}

/// Table 25 at ±20 % with a constant pacing rate (docs/findings.md).
#[test]
fn aberfeldy_table25() {
    all_pass("aberfeldy-table25.yaml");
}

/// Table 42 set 3 on rigid ground and coupled to Aberfeldy (2.82 and 1.92 m/s² ±8 %).
#[test]
fn bm1_aberfeldy() {
    all_pass("bm1-aberfeldy.yaml");
}

/// Fig. 79–80: one TD phase with a fixed attack angle, the start phase with a fixed step length.
#[test]
fn moving_surface_phase() {
    all_pass("moving-surface-phase.yaml");
}

/// Table A.4: BM1 DLF1 within 0.02 on ≥ 32/34 rows and max force within 3 % on ≥ 30/34;
/// BM2 f_s within 0.04 Hz and DLF1 within 0.02 on ≥ 29/34 rows.
#[test]
fn vsimulator_ts1_calibrated() {
    assert_table_a4_counts(&check("vsimulator-ts1-calibrated.yaml"));
}

/// Table A.4's counts: BM1 DLF1 on ≥ 32 of 34 rows and max force on ≥ 30; BM2 f_s and
/// DLF1 together on ≥ 29.
fn assert_table_a4_counts(rows: &[CheckRow]) {
    let mut pass: BTreeMap<(String, String), usize> = BTreeMap::new();
    let mut bm2_rows: BTreeMap<String, bool> = BTreeMap::new();
    for r in rows {
        *pass
            .entry((r.scenario.clone(), r.metric.clone()))
            .or_default() += usize::from(r.pass);
        if r.scenario == "bm2" {
            *bm2_rows.entry(r.selection.clone()).or_insert(true) &= r.pass;
        }
    }
    let get = |s: &str, m: &str| {
        pass.get(&(s.to_string(), m.to_string()))
            .copied()
            .unwrap_or(0)
    };
    assert!(
        get("bm1", "dlf1") >= 32,
        "BM1 DLF1 on {}/34",
        get("bm1", "dlf1")
    );
    assert!(
        get("bm1", "grf_max") >= 30,
        "BM1 max force on {}/34",
        get("bm1", "grf_max")
    );
    let both = bm2_rows.values().filter(|ok| **ok).count();
    assert_eq!(bm2_rows.len(), 34);
    assert!(both >= 29, "BM2 f_s and DLF1 on {both}/34");
}
