//! Issue 11 item 3: `calibrate: { keep: best }` keeps only each case row's chosen candidate in
//! `runs/` and `pedestrians/` (docs/study-format.md "Calibration"), each row as `keep: all`
//! writes it; resumable, shardable and the same at any thread count; the summary and the
//! report of such a dataset; and the first `stride run` line of a calibration, which tells
//! the candidates its model refused apart from failed runs.

use super::calibration::{opts, scratch};
use super::runner::{path, stride, text};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use stride::output::{Row, Table, Value, read_dataset, read_parquet};
use stride::run::{RunOptions, Shard, run_study};
use stride::study::Study;

/// calibration.rs's small BM1 calibration (three case rows, short walks) as study `keep`,
/// eight candidates a row.
fn small() -> String {
    super::calibration::SMALL
        .replacen("study: calib\n", "study: keep\n", 1)
        .replacen("samples: 6\n", "samples: 8\n", 1)
}

/// The optimiser's settings that make it work on [`small`].
const NELDER_MEAD: &str = "  method: nelder_mead\n  nelder_mead: { starts: 2, evaluations: 30 }\n";

/// [`small`] with `extra` lines added under `calibrate:`.
fn with(extra: &str) -> String {
    small().replace("samples: 8\n", &format!("samples: 8\n{extra}"))
}

/// The study `text`, written as `<dir>/<name>.yaml` and loaded.
fn load(text: &str, dir: &Path, name: &str) -> Study {
    let path = dir.join(format!("{name}.yaml"));
    std::fs::write(&path, text).unwrap();
    Study::from_text(&path, text.to_string()).unwrap_or_else(|e| panic!("{e}"))
}

fn rows(t: &Table) -> Vec<Row> {
    (0..t.len()).map(|r| t.row(r)).collect()
}

fn text_col(t: &Table, name: &str) -> Vec<String> {
    t.column(name)
        .unwrap_or_else(|| panic!("no column {name}: {:?}", t.names()))
        .iter()
        .map(|c| match c {
            Some(Value::Str(s)) => s.clone(),
            other => format!("{other:?}"),
        })
        .collect()
}

/// The run ids `calibration.parquet` reports as chosen, in its row order (rows without a
/// valid candidate have none).
fn chosen(dir: &Path) -> Vec<String> {
    let t = read_parquet(&dir.join("calibration.parquet")).unwrap();
    let ids = t.column("run_id").unwrap();
    ids.iter()
        .filter_map(|c| match c {
            Some(Value::Str(s)) => Some(s.clone()),
            _ => None,
        })
        .collect()
}

/// The rows of `t` with run id `id`, in order.
fn rows_of(t: &Table, id: &str) -> Vec<Row> {
    let ids = text_col(t, "run_id");
    (0..t.len())
        .filter(|&r| ids[r] == id)
        .map(|r| t.row(r))
        .collect()
}

/// Every Parquet file under `dir` (recursively), by its path relative to `dir`.
fn parquet_files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut todo: Vec<PathBuf> = dir
        .exists()
        .then(|| dir.to_path_buf())
        .into_iter()
        .collect();
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else if p.extension().is_some_and(|x| x == "parquet") {
                out.push(p.strip_prefix(dir).unwrap().display().to_string());
            }
        }
    }
    out.sort();
    out
}

/// Bytes of the Parquet parts of `runs/` and `pedestrians/`.
fn table_bytes(dir: &Path) -> u64 {
    ["runs", "pedestrians"]
        .iter()
        .flat_map(|t| std::fs::read_dir(dir.join(t)).unwrap())
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum()
}

/// The tables a `keep: best` dataset is compared by: `calibration.parquet`, `runs/`,
/// `pedestrians/` and `summary.parquet`.
fn tables(dir: &Path) -> [Vec<Row>; 4] {
    [
        rows(&read_parquet(&dir.join("calibration.parquet")).unwrap()),
        rows(&read_dataset(&dir.join("runs")).unwrap()),
        rows(&read_dataset(&dir.join("pedestrians")).unwrap()),
        rows(&read_parquet(&dir.join("summary.parquet")).unwrap()),
    ]
}

/// Monte Carlo: with `keep: best`, `runs/` and `pedestrians/` hold exactly the chosen
/// candidate of each row, in the order of `calibration.parquet`, each row equal (every
/// column) to that run's rows under `keep: all`; `calibration.parquet` is the same; no
/// candidate part is left anywhere in the folder, and the tables take less disk.
#[test]
fn keep_best_holds_each_rows_chosen_candidate_as_keep_all_wrote_it() {
    let dir = scratch("mc");
    let all = run_study(
        &load(&small(), &dir, "all"),
        &opts(&dir.join("all"), 2, Shard::default()),
    )
    .unwrap()
    .dir;
    let best = run_study(
        &load(&with("  keep: best\n"), &dir, "best"),
        &opts(&dir.join("best"), 2, Shard::default()),
    )
    .unwrap()
    .dir;
    let ids = chosen(&all);
    assert!(!ids.is_empty(), "the setup has a valid candidate");
    assert_eq!(chosen(&best), ids, "keep does not change the choice");
    let (a, b) = (
        read_parquet(&all.join("calibration.parquet")).unwrap(),
        read_parquet(&best.join("calibration.parquet")).unwrap(),
    );
    assert_eq!(rows(&a), rows(&b), "calibration.parquet");
    for table in ["runs", "pedestrians"] {
        let (a, b) = (
            read_dataset(&all.join(table)).unwrap(),
            read_dataset(&best.join(table)).unwrap(),
        );
        assert_eq!(a.names(), b.names(), "{table}: the same columns");
        let want: Vec<Row> = ids.iter().flat_map(|id| rows_of(&a, id)).collect();
        assert_eq!(rows(&b), want, "{table}: the chosen rows of keep: all");
    }
    assert_eq!(read_dataset(&all.join("runs")).unwrap().len(), 24);
    assert_eq!(
        parquet_files(&best),
        [
            "calibration.parquet",
            "pedestrians/part-000000000000.parquet",
            "runs/part-000000000000.parquet",
            "summary.parquet",
        ],
        "no candidate part is left"
    );
    assert!(table_bytes(&best) < table_bytes(&all));
}

/// Nelder–Mead: a row the optimiser chose keeps its evaluation's rows (as `keep: all` writes
/// them in `optimiser_runs.parquet`) in `runs/`; the optimiser tables are not written.
#[test]
fn keep_best_holds_the_optimisers_choice_in_runs() {
    let dir = scratch("keep-nm");
    let all = run_study(
        &load(&with(NELDER_MEAD), &dir, "all"),
        &opts(&dir.join("all"), 2, Shard::default()),
    )
    .unwrap()
    .dir;
    let best = run_study(
        &load(&with(&format!("{NELDER_MEAD}  keep: best\n")), &dir, "best"),
        &opts(&dir.join("best"), 2, Shard::default()),
    )
    .unwrap()
    .dir;
    let ids = chosen(&all);
    assert_eq!(chosen(&best), ids);
    let opt_runs = read_parquet(&all.join("optimiser_runs.parquet")).unwrap();
    let opt_peds = read_parquet(&all.join("optimiser_pedestrians.parquet")).unwrap();
    let (mc_runs, mc_peds) = (
        read_dataset(&all.join("runs")).unwrap(),
        read_dataset(&all.join("pedestrians")).unwrap(),
    );
    let optimised = ids
        .iter()
        .filter(|id| !rows_of(&opt_runs, id).is_empty())
        .count();
    assert!(optimised >= 1, "the optimiser chose a row: {ids:?}");
    for (table, mc, opt) in [
        ("runs", &mc_runs, &opt_runs),
        ("pedestrians", &mc_peds, &opt_peds),
    ] {
        let want: Vec<Row> = ids
            .iter()
            .flat_map(|id| [rows_of(mc, id), rows_of(opt, id)].concat())
            .collect();
        let got = read_dataset(&best.join(table)).unwrap();
        assert_eq!(rows(&got), want, "{table}");
    }
    for f in ["optimiser_runs.parquet", "optimiser_pedestrians.parquet"] {
        assert!(!best.join(f).exists(), "{f} under keep: best");
    }
}

/// `keep: best` (Nelder–Mead, so both stages) is the same at 1 and 2 threads (byte for byte),
/// from two shards and a merge, and from a run killed after its first chunk and resumed; a
/// `--resume` or `merge` of the finished folder solves nothing and changes nothing; a plain
/// rerun replaces it by the same rows.
#[test]
fn keep_best_is_the_same_at_any_threads_shards_and_resume() {
    let dir = scratch("same");
    let text_best = with(&format!("{NELDER_MEAD}  keep: best\n"));
    let study = load(&text_best, &dir, "keep");
    let one = run_study(&study, &opts(&dir.join("t1"), 1, Shard::default()))
        .unwrap()
        .dir;
    let two = run_study(&study, &opts(&dir.join("t2"), 2, Shard::default()))
        .unwrap()
        .dir;
    for f in [
        "calibration.parquet",
        "runs/part-000000000000.parquet",
        "pedestrians/part-000000000000.parquet",
        "summary.parquet",
    ] {
        let bytes = |d: &Path| std::fs::read(d.join(f)).unwrap();
        assert_eq!(bytes(&one), bytes(&two), "1 vs 2 threads: {f}");
    }
    let expected = tables(&one);
    for i in 0..2 {
        let r = run_study(
            &study,
            &opts(&dir.join("sh"), 1, Shard { index: i, count: 2 }),
        )
        .unwrap();
        assert_eq!(r.finalized, i == 1);
    }
    assert!(tables(&dir.join("sh/keep")) == expected, "two shards");

    // Two shards and a merge, through the CLI, chunks of 4 runs.
    let file = dir.join("keep.yaml");
    let merged = dir.join("merged");
    for s in ["0/2", "1/2"] {
        let o = stride(&["run", path(&file), "-o", path(&merged), "--shard", s], 4);
        assert!(o.status.success(), "{}", text(&o));
    }
    let o = stride(&["merge", path(&merged.join("keep"))], 4);
    assert!(o.status.success(), "{}", text(&o));
    assert!(tables(&merged.join("keep")) == expected, "shards + merge");

    // Killed after its first chunk of candidates, then resumed.
    let killed = dir.join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(["run", path(&file), "-o", path(&killed), "--threads", "1"])
        .env("STRIDE_CHUNK_RUNS", "2")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while parquet_files(&killed).is_empty() && child.try_wait().unwrap().is_none() {
        assert!(t0.elapsed().as_secs() < 60, "no first chunk after 60 s");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let data = killed.join("keep");
    assert!(
        !data.join("manifest.json").exists() || tables(&data) == expected,
        "a killed run does not read as complete"
    );
    let o = stride(&["run", path(&file), "-o", path(&killed), "--resume"], 2);
    assert!(o.status.success(), "{}", text(&o));
    assert!(tables(&data) == expected, "killed and resumed");

    // The finished folder: `--resume` and `merge` solve nothing; a rerun gives the same.
    let manifest = || std::fs::read(data.join("manifest.json")).unwrap();
    let before = manifest();
    let o = stride(&["run", path(&file), "-o", path(&killed), "--resume"], 2);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains(": 0 run(s) of 24 solved"), "{}", text(&o));
    assert_eq!(manifest(), before, "nothing rewritten");
    let o = stride(&["merge", path(&data)], 2);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(manifest(), before, "nothing rewritten");
    let o = stride(&["run", path(&file), "-o", path(&killed)], 2);
    assert!(o.status.success(), "{}", text(&o));
    assert!(tables(&data) == expected, "solved again");
    assert_eq!(
        parquet_files(&data),
        [
            "calibration.parquet",
            "pedestrians/part-000000000000.parquet",
            "runs/part-000000000000.parquet",
            "summary.parquet",
        ]
    );
}

/// The summary of a `keep: best` dataset describes the rows it keeps (one run a case row),
/// and `stride report` writes its page with the calibration table.
#[test]
fn keep_best_summary_and_report_describe_the_chosen_rows() {
    let dir = scratch("report");
    let best = run_study(
        &load(&with("  keep: best\n"), &dir, "best"),
        &opts(&dir.join("best"), 2, Shard::default()),
    )
    .unwrap()
    .dir;
    let summary = read_parquet(&best.join("summary.parquet")).unwrap();
    let peds = read_dataset(&best.join("pedestrians")).unwrap();
    let cal = read_parquet(&best.join("calibration.parquet")).unwrap();
    let labels = text_col(&summary, "case_label");
    let metrics = text_col(&summary, "metric");
    let runs = summary.column("runs").unwrap();
    let mean = summary.column("mean").unwrap();
    let chosen_labels: Vec<String> = (0..cal.len())
        .filter(|&r| cal.column("run_id").unwrap()[r].is_some())
        .map(|r| text_col(&cal, "case_label")[r].clone())
        .collect();
    let dlf1: Vec<usize> = (0..summary.len())
        .filter(|&r| metrics[r] == "pedestrians.dlf1")
        .collect();
    assert_eq!(
        dlf1.iter().map(|&r| labels[r].clone()).collect::<Vec<_>>(),
        chosen_labels
    );
    for (i, &r) in dlf1.iter().enumerate() {
        assert_eq!(runs[r].as_ref().and_then(Value::as_f64), Some(1.0));
        assert_eq!(
            mean[r].as_ref().and_then(Value::as_f64),
            peds.column("dlf1").unwrap()[i]
                .as_ref()
                .and_then(Value::as_f64),
            "{}",
            labels[r]
        );
    }
    let o = Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(["report", path(&best)])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let page = std::fs::read_to_string(best.join("report.html")).unwrap();
    assert!(
        page.contains("calibration.parquet"),
        "the calibration table"
    );
}

/// The first line of `stride run` of a calibration counts the candidates their model refused
/// (no double-support start, a fall) as rejected, apart from failed runs (run errors).
#[test]
fn the_run_line_of_a_calibration_tells_rejected_from_failed() {
    let dir = scratch("line");
    let file = dir.join("keep.yaml");
    std::fs::write(&file, small().replace("samples: 8", "samples: 40")).unwrap();
    let o = stride(&["run", path(&file), "-o", path(&dir.join("out"))], 4096);
    assert!(o.status.success(), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/keep/manifest.json")).unwrap())
            .unwrap();
    let refused = manifest["failed"].as_u64().unwrap();
    assert!(refused > 0, "the setup has candidates their model refuses");
    let first = stdout.lines().next().unwrap_or_default();
    let want = format!(", {refused} rejected by their model, 0 failed → ");
    assert!(first.contains(&want), "`{want}` in `{first}`");
}

/// Recorded series (`--series`): with `keep: best`, `series/` holds the chosen candidates'
/// rows of `keep: all`'s `series/`, and no other run's.
#[test]
fn keep_best_keeps_the_chosen_candidates_series() {
    let dir = scratch("series");
    let run = |text: &str, name: &str| {
        let mut o = opts(&dir.join(name), 2, Shard::default());
        o.series = true;
        run_study(&load(text, &dir, name), &o).unwrap().dir
    };
    let all = run(&small(), "all");
    let best = run(&with("  keep: best\n"), "best");
    let ids = chosen(&all);
    let series = read_dataset(&all.join("series")).unwrap();
    let want: Vec<Row> = ids.iter().flat_map(|id| rows_of(&series, id)).collect();
    assert!(!want.is_empty(), "the chosen runs recorded series");
    let got = read_dataset(&best.join("series")).unwrap();
    assert_eq!(got.len(), want.len());
    assert!(rows(&got) == want, "the chosen runs' series of keep: all");
    assert_eq!(
        parquet_files(&best.join("series")),
        ["part-000000000000.parquet"]
    );
}

/// Finishing that stops half way (here the summary cannot be written: a folder holds the
/// name of its temporary) leaves no manifest, so the folder does not read as complete, and
/// keeps every candidate part: `--resume` then finishes it with the rows of one process.
#[test]
fn keep_best_interrupted_while_finishing_keeps_its_candidates() {
    let dir = scratch("finish");
    let study = load(&with("  keep: best\n"), &dir, "keep");
    let one = run_study(&study, &opts(&dir.join("one"), 2, Shard::default()))
        .unwrap()
        .dir;
    let expected = tables(&one);
    let out = dir.join("out");
    let data = out.join("keep");
    run_study(&study, &opts(&out, 2, Shard { index: 1, count: 2 })).unwrap();
    let blocker = data.join(format!("summary.parquet.{}.tmp", std::process::id()));
    std::fs::create_dir_all(&blocker).unwrap();
    let last = opts(&out, 2, Shard { index: 0, count: 2 });
    let err = run_study(&study, &last).unwrap_err();
    assert!(err.contains("Is a directory"), "{err}");
    assert!(!data.join("manifest.json").exists(), "not complete");
    let candidates = parquet_files(&data.join(".stride/candidates"));
    assert_eq!(
        candidates.len(),
        4,
        "every candidate part is kept: {candidates:?}"
    );
    std::fs::remove_dir(&blocker).unwrap();
    let resumed = RunOptions {
        resume: true,
        ..last
    };
    let r = run_study(&study, &resumed).unwrap();
    assert!(r.finalized && r.solved == 0, "{r:?}");
    assert!(tables(&data) == expected, "finished as one process");
    assert!(parquet_files(&data.join(".stride/candidates")).is_empty());

    // A damaged kept part: `--resume` solves every candidate again (none is kept).
    let part = one.join("runs/part-000000000000.parquet");
    let mut bytes = std::fs::read(&part).unwrap();
    let at = bytes.len() / 2;
    bytes[at] ^= 0x40;
    std::fs::write(&part, bytes).unwrap();
    let again = RunOptions {
        resume: true,
        ..opts(&dir.join("one"), 2, Shard::default())
    };
    let r = run_study(&study, &again).unwrap();
    assert_eq!(r.solved, 24);
    assert!(tables(&one) == expected, "solved again");
}

/// Copy `from`'s files and table folders (not `.stride/`) into `to`.
fn copy_finished(from: &Path, to: &Path) {
    for entry in std::fs::read_dir(from).unwrap().flatten() {
        let name = entry.file_name();
        if name == ".stride" {
            continue;
        }
        let target = to.join(&name);
        if entry.path().is_dir() {
            std::fs::create_dir_all(&target).unwrap();
            for f in std::fs::read_dir(entry.path()).unwrap().flatten() {
                std::fs::copy(f.path(), target.join(f.file_name())).unwrap();
            }
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

#[test]
fn keep_best_finished_with_its_candidates_still_there_resumes() {
    let dir = scratch("late-drop");
    let study = load(&with("  keep: best\n"), &dir, "keep");
    let a = run_study(&study, &opts(&dir.join("a"), 2, Shard::default()))
        .unwrap()
        .dir;
    let expected = tables(&a);
    // The state a finish leaves when it stops between its manifest and dropping the
    // candidates: A's manifest and chosen tables over whole candidates (a finish blocked
    // before its manifest).
    let crashed = |name: &str| -> (PathBuf, RunOptions) {
        let out = dir.join(name);
        let data = out.join("keep");
        std::fs::create_dir_all(&data).unwrap();
        let blocker = data.join(format!("summary.parquet.{}.tmp", std::process::id()));
        std::fs::create_dir_all(&blocker).unwrap();
        let plain = opts(&out, 2, Shard::default());
        assert!(run_study(&study, &plain).is_err());
        std::fs::remove_dir(&blocker).unwrap();
        assert!(!parquet_files(&data.join(".stride/candidates")).is_empty());
        copy_finished(&a, &data);
        let resumed = RunOptions {
            resume: true,
            ..plain
        };
        (data, resumed)
    };

    // Whole: `--resume` solves nothing and drops the candidates left behind.
    let (data, resumed) = crashed("whole");
    let r = run_study(&study, &resumed).unwrap();
    assert_eq!(r.solved, 0, "{r:?}");
    assert!(tables(&data) == expected);
    assert!(parquet_files(&data.join(".stride/candidates")).is_empty());

    // A kept part damaged: the rows are picked again from the candidates, nothing solved.
    let (data, resumed) = crashed("damaged");
    let part = data.join("runs/part-000000000000.parquet");
    let mut bytes = std::fs::read(&part).unwrap();
    let at = bytes.len() / 2;
    bytes[at] ^= 0x40;
    std::fs::write(&part, bytes).unwrap();
    let r = run_study(&study, &resumed).unwrap();
    assert!(r.finalized && r.solved == 0, "{r:?}");
    assert!(tables(&data) == expected, "picked again");
    assert!(parquet_files(&data.join(".stride/candidates")).is_empty());
}
