//! `--series` / `record: true`: time histories in long form (run_id, channel, t, value) with
//! the channels of Figs. 52–58 and 86–93 (CoM, GRF per leg and total, surface under each
//! foot, touch-down and toe-off marks) for bipedal runs, and accelerations for MF/SMD runs.

use std::collections::BTreeSet;
use stride::output::{Value, read_dataset};
use stride::run::{RunOptions, Shard, run_study};
use stride::study::Study;

/// Run `study` on one thread with every series recorded into `dir`; every run must succeed.
fn run_with_series(study: &Study, dir: &std::path::Path) -> stride::run::RunReport {
    let opts = RunOptions {
        out: dir.to_path_buf(),
        threads: Some(1),
        series: true,
        shard: Shard::default(),
        resume: false,
        overwrite: false,
        verbose: false,
    };
    let report = run_study(study, &opts).unwrap();
    assert_eq!(report.failed, 0);
    report
}

fn channels(text: &str, name: &str) -> BTreeSet<String> {
    let dir = std::env::temp_dir().join(format!("stride-series-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let study = Study::from_text(&dir.join(format!("{name}.yaml")), text.to_string()).unwrap();
    let report = run_with_series(&study, &dir);
    let t = read_dataset(&report.dir.join("series")).unwrap();
    // At least every sample of a short crossing (the modal walk: 6.7 s at the default 50 ms,
    // 135 samples).
    assert!(t.len() > 250, "{} series rows", t.len());
    t.column("channel")
        .unwrap()
        .iter()
        .filter_map(|v| match v {
            Some(Value::Str(s)) => Some(s.clone()),
            _ => None,
        })
        .collect()
}

#[test]
fn bipedal_series_channels() {
    let text = r#"study: s
structures:
  platform: { surface: { sine: { acceleration: 1.0, frequency: 1.61, phase: 180 } } }
cohorts:
  ts1:
    mass: 71.7
    step_frequency: 1.61
    speed: 0.93
    model: { bipedal: { dof: 1, rest_length: 1.16, leg_stiffness: 18660, damping_ratio: 0.127, attack_angle: 72.1, vertical_velocity: -0.203 } }
scenarios:
  - { name: walk, structure: platform, duration: 3.0, transient: 0.5, pedestrians: [{ cohort: ts1 }] }
"#;
    let ch = channels(text, "bipedal");
    for c in [
        "p0_x_m",
        "p0_z_m",
        "p0_grf_right_n",
        "p0_grf_left_n",
        "p0_grf_total_n",
        "p0_y_right_m",
        "p0_y_left_m",
        "p0_td",
        "p0_to",
    ] {
        assert!(ch.contains(c), "missing channel {c} in {ch:?}");
    }
}

#[test]
fn modal_series_channels() {
    let text = r#"study: s
structures:
  b:
    length: 10.0
    modes: [{ mass: 10000, frequency: 2.0, damping: 0.01, shape: { sine: { length: 10 } } }]
    points: { mid: 5.0 }
cohorts:
  w: { mass: 75, step_frequency: 2.0, speed: 1.5, model: { moving_force: {} }, dlf: [0.4] }
scenarios:
  - { name: walk, structure: b, pedestrians: [{ cohort: w }] }
"#;
    let ch = channels(text, "modal");
    assert!(
        ch.contains("a_mid_mps2") && ch.contains("y_mid_m"),
        "{ch:?}"
    );
}

/// A one-mode footbridge crossed by one walker, then `tail` seconds of free decay, at dt 2 ms.
fn long_modal(tail: f64, every: Option<u32>) -> String {
    let every = every.map_or(String::new(), |n| format!(", series_every: {n}"));
    format!(
        r#"study: s
solver: {{ dt: 0.002{every} }}
structures:
  b:
    length: 10.0
    modes: [{{ mass: 10000, frequency: 2.0, damping: 0.01, shape: {{ sine: {{ length: 10 }} }} }}]
    points: {{ mid: 5.0 }}
cohorts:
  w: {{ mass: 75, step_frequency: 2.0, speed: 1.5, model: {{ moving_force: {{}} }}, dlf: [0.4] }}
scenarios:
  - {{ name: walk, structure: b, tail: {tail}, pedestrians: [{{ cohort: w }}] }}
"#
    )
}

/// Peak RSS (the manifest's `peak_rss_mb`) of `stride run` on `study`, with `extra` flags.
fn peak_rss_mb(study: &str, name: &str, extra: &[&str]) -> f64 {
    let dir = std::env::temp_dir().join(format!("stride-rss-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("s.yaml");
    std::fs::write(&file, study).unwrap();
    let out = dir.join("out");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(["run", file.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .args(["--threads", "1"])
        .args(extra)
        .env_remove("STRIDE_CHUNK_RUNS")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("s/manifest.json")).unwrap())
            .unwrap();
    let rss = manifest["peak_rss_mb"]
        .as_f64()
        .expect("peak_rss_mb on Linux");
    let _ = std::fs::remove_dir_all(&dir);
    rss
}

/// 200 s of tail at 2 ms is 103 000 samples of 3 channels, 310 000 long-form rows: kept whole
/// they took about 560 bytes a row (≈ 170 MB); streamed, the series cost a few batches.
#[test]
fn long_series_stream_in_bounded_memory() {
    let study = long_modal(200.0, None);
    let without = peak_rss_mb(&study, "without", &[]);
    let with = peak_rss_mb(&study, "with", &["--series"]);
    println!("peak RSS without series {without:.1} MB, with {with:.1} MB");
    assert!(
        with - without < 48.0,
        "series cost {:.1} MB (without {without:.1} MB, with {with:.1} MB)",
        with - without
    );
}

/// (channel, t, value) rows of one run's series, in file order.
fn long_rows(dir: &std::path::Path) -> Vec<(String, f64, f64)> {
    let t = read_dataset(dir).unwrap();
    let (c, tt, v) = (
        t.column("channel").unwrap(),
        t.column("t").unwrap(),
        t.column("value").unwrap(),
    );
    (0..t.len())
        .map(|r| match (&c[r], &tt[r], &v[r]) {
            (Some(Value::Str(c)), Some(Value::F64(t)), Some(Value::F64(v))) => (c.clone(), *t, *v),
            other => panic!("row {r}: {other:?}"),
        })
        .collect()
}

fn series_of(text: &str, name: &str) -> Vec<(String, f64, f64)> {
    let dir = std::env::temp_dir().join(format!("stride-every-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let study = Study::from_text(&dir.join("s.yaml"), text.to_string()).unwrap();
    let report = run_with_series(&study, &dir);
    let rows = long_rows(&report.dir.join("series"));
    let _ = std::fs::remove_dir_all(&dir);
    rows
}

/// `solver: { series_every: 10 }` keeps samples 0, 10, 20, … of every channel, with exactly
/// the times and values of the full series.
#[test]
fn series_every_keeps_every_nth_sample() {
    let full = series_of(&long_modal(2.0, None), "full");
    let tenth = series_of(&long_modal(2.0, Some(10)), "tenth");
    let channels: BTreeSet<&str> = full.iter().map(|r| r.0.as_str()).collect();
    assert_eq!(channels.len(), 3, "{channels:?}");
    let mut expected = Vec::new();
    for ch in &channels {
        let rows: Vec<_> = full.iter().filter(|r| r.0 == *ch).collect();
        expected.extend(rows.iter().step_by(10).map(|r| (*r).clone()));
        assert_eq!(rows[0].1, 0.0, "{ch}: first sample at t = 0");
    }
    assert_eq!(tenth.len(), expected.len());
    for (got, want) in tenth.iter().zip(&expected) {
        assert_eq!(got.0, want.0);
        assert_eq!(got.1.to_bits(), want.1.to_bits(), "{got:?} vs {want:?}");
        assert_eq!(got.2.to_bits(), want.2.to_bits(), "{got:?} vs {want:?}");
    }
}

/// `series_every: 0` is a load error at its key, in stride's words.
#[test]
fn series_every_zero_is_refused() {
    let text = long_modal(1.0, Some(0));
    let e = Study::from_text(std::path::Path::new("s.yaml"), text).unwrap_err();
    assert_eq!(e.key, "solver.series_every", "{e}");
    assert_eq!(e.loc.line, 2, "{e}");
    assert!(e.message.contains("≥ 1"), "{e}");
}

/// The streamed series (spilled by `SeriesWriter`, assembled by `write_series_part`, with a
/// spill batch much shorter than the run) hold exactly the values of the in-memory `Series`
/// of the same solve, in the same long-form order.
#[test]
fn streamed_series_equal_in_memory_series() {
    use stride::output::Provenance;
    use stride::output::stream::{SPILL_SAMPLES, SeriesWriter, write_series_part};
    use stride::solver::modal::{SolverSettings, solve, solve_into};
    let structure = crate::linear_support::aberfeldy();
    let peds = [crate::linear_support::group(75.0, 1, 1.59, 1.5, 0.4, true)];
    let settings = SolverSettings {
        tail_s: 10.0,
        record_series: true,
        ..SolverSettings::default()
    };
    let memory = solve(&structure, &peds, &settings).unwrap().series.unwrap();
    assert!(memory.t_s.len() > 3 * SPILL_SAMPLES, "{}", memory.t_s.len());
    let dir = std::env::temp_dir().join(format!("stride-stream-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut writer = SeriesWriter::new(dir.join("run-0.tmp"), "0000".into(), 1);
    let streamed = solve_into(&structure, &peds, &settings, Some(&mut writer)).unwrap();
    assert!(streamed.series.is_none());
    assert!(writer.largest_batch() <= SPILL_SAMPLES);
    let prov = Provenance {
        version: "test".into(),
        study: "s".into(),
        study_hash: String::new(),
        seed: 0,
        study_file: "s.yaml".into(),
    };
    let part = dir.join("series/part-000000000000.parquet");
    write_series_part(&part, [writer.finish()], &prov).unwrap();
    let rows = long_rows(&dir.join("series"));
    let expected: Vec<(String, f64, f64)> = memory
        .channels
        .iter()
        .flat_map(|(name, v)| {
            memory
                .t_s
                .iter()
                .zip(v)
                .map(|(t, x)| (name.clone(), *t, *x))
        })
        .collect();
    assert_eq!(rows.len(), expected.len());
    for (got, want) in rows.iter().zip(&expected) {
        assert_eq!(got.0, want.0);
        assert_eq!(got.1.to_bits(), want.1.to_bits(), "{got:?} vs {want:?}");
        assert_eq!(got.2.to_bits(), want.2.to_bits(), "{got:?} vs {want:?}");
    }
    assert!(!dir.join("run-0.tmp").exists(), "the spill is removed");
    let _ = std::fs::remove_dir_all(&dir);
}

/// With `series_every`, a touch-down is marked at the kept sample nearest to it: as many marks
/// as in the full series, each within half a kept interval of its full-series mark.
#[test]
fn series_every_marks_events_at_the_nearest_kept_sample() {
    let text = |every: &str| {
        format!(
            r#"study: s
solver: {{ dt: 0.001{every} }}
structures:
  platform: {{ surface: {{ sine: {{ acceleration: 1.0, frequency: 1.61, phase: 180 }} }} }}
cohorts:
  ts1:
    mass: 71.7
    step_frequency: 1.61
    speed: 0.93
    model: {{ bipedal: {{ dof: 1, rest_length: 1.16, leg_stiffness: 18660, damping_ratio: 0.127, attack_angle: 72.1, vertical_velocity: -0.203 }} }}
scenarios:
  - {{ name: walk, structure: platform, duration: 3.0, transient: 0.5, pedestrians: [{{ cohort: ts1 }}] }}
"#
        )
    };
    let marks = |rows: &[(String, f64, f64)]| -> Vec<f64> {
        rows.iter()
            .filter(|r| r.0 == "p0_td" && r.2 == 1.0)
            .map(|r| r.1)
            .collect()
    };
    let full = marks(&series_of(&text(""), "td-full"));
    let tenth = marks(&series_of(&text(", series_every: 10"), "td-tenth"));
    assert!(full.len() >= 4, "{full:?}");
    assert_eq!(full.len(), tenth.len(), "{full:?} vs {tenth:?}");
    for (f, t) in full.iter().zip(&tenth) {
        assert!((f - t).abs() <= 0.0051, "{full:?} vs {tenth:?}");
    }
}
