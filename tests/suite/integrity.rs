//! The dataset folder's integrity (issue 10): one study version per folder, `--overwrite`
//! swapping in a new dataset, kept parts verified by their checksums, one writer per slice of
//! runs, durable writes, and `merge`'s messages.

use super::runner::{
    copy_dir, outputs, part_paths, path, run_ok, stride, study_text, text, tmp, write_study,
};
use std::path::Path;
use std::process::{Command, Stdio};
use stride::output::{footer, read_dataset};

/// Item 2: an edited study (here 24 runs instead of 48) run into the folder of its first
/// version is refused with what is there and what to do; `--overwrite` then leaves exactly
/// the new version (no stale part), and `--resume` of the old version is refused.
#[test]
fn a_folder_holds_one_study_version() {
    let dir = tmp("version");
    let s = write_study(&dir, &study_text("0.005, 0.01", 12));
    let out = dir.join("out");
    run_ok(&["run", path(&s), "-o", path(&out)], 8);
    let v2 = dir.join("v2.yaml");
    std::fs::write(&v2, study_text("0.005", 12)).unwrap();
    let o = stride(&["run", path(&v2), "-o", path(&out)], 8);
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    for want in [
        "study `mc`",
        "mc.yaml",
        "48 of 48 runs",
        "--overwrite",
        "sha256 ",
    ] {
        assert!(msg.contains(want), "says `{want}`: {msg}");
    }
    let o = stride(&["run", path(&v2), "-o", path(&out), "--overwrite"], 8);
    let msg = text(&o);
    assert!(o.status.success(), "{msg}");
    assert!(
        !msg.contains("shard"),
        "an unsharded run is no shard: {msg}"
    );
    let runs = read_dataset(&out.join("mc/runs")).unwrap();
    assert_eq!(runs.len(), 24, "only the new version's runs");
    let v2_hash = stride::study::Study::load(&v2).unwrap().hash;
    for p in part_paths(&out.join("mc")) {
        let (kv, _) = footer(&out.join("mc").join(&p)).unwrap();
        assert!(
            kv.contains(&("stride.study_sha256".into(), v2_hash.clone())),
            "{p} is of the new version"
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers, ["mc"], "the swap leaves nothing beside");
    let o = stride(&["run", path(&s), "-o", path(&out), "--resume"], 8);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("one study version"), "{}", text(&o));
    // The same version, complete: run again, the same rows.
    let before = outputs(&out);
    run_ok(&["run", path(&v2), "-o", path(&out)], 8);
    assert_eq!(outputs(&out), before);
}

/// Item 2: an unfinished run of the same version is not thrown away by a run without
/// `--resume`; `--overwrite` does not combine with `--shard` or `--resume`.
#[test]
fn an_unfinished_folder_asks_for_resume_or_overwrite() {
    let dir = tmp("unfinished");
    let s = write_study(&dir, &study_text("0.005, 0.01", 4));
    let out = dir.join("out");
    run_ok(&["run", path(&s), "-o", path(&out), "--shard", "0/2"], 4);
    let o = stride(&["run", path(&s), "-o", path(&out)], 4);
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(
        msg.contains("already holds 8 of 16 runs")
            && msg.contains("--resume")
            && msg.contains("--overwrite"),
        "{msg}"
    );
    for extra in [&["--shard", "1/2"][..], &["--resume"]] {
        let o = stride(
            &[
                &["run", path(&s), "-o", path(&out), "--overwrite"][..],
                extra,
            ]
            .concat(),
            4,
        );
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", text(&o));
        assert!(text(&o).contains("--overwrite"), "{}", text(&o));
    }
    run_ok(&["run", path(&s), "-o", path(&out), "--resume"], 4);
    assert_eq!(read_dataset(&out.join("mc/runs")).unwrap().len(), 16);
}

/// Flip a byte in the middle of a file.
fn flip(p: &Path) {
    let mut b = std::fs::read(p).unwrap();
    let at = b.len() / 2;
    b[at] ^= 0x40;
    std::fs::write(p, b).unwrap();
}

/// Item 4: flipped bytes, a truncated part and a deleted pedestrians part are each named in a
/// warning and re-solved by `--resume`, which then gives the rows of an undamaged run.
#[test]
fn resume_verifies_kept_parts() {
    let dir = tmp("verify");
    let s = write_study(&dir, &study_text("0.005, 0.01", 4));
    let reference = dir.join("reference");
    run_ok(&["run", path(&s), "-o", path(&reference)], 4);
    let expected = outputs(&reference);
    let out = dir.join("out");
    let data = out.join("mc");
    copy_dir(&reference.join("mc"), &data);
    flip(&data.join("runs/part-000000000004.parquet"));
    let t = data.join("runs/part-000000000008.parquet");
    let len = std::fs::metadata(&t).unwrap().len();
    std::fs::OpenOptions::new()
        .write(true)
        .open(&t)
        .unwrap()
        .set_len(len - 10)
        .unwrap();
    std::fs::remove_file(data.join("pedestrians/part-000000000012.parquet")).unwrap();
    let o = stride(&["run", path(&s), "-o", path(&out), "--resume"], 4);
    let msg = text(&o);
    assert!(o.status.success(), "{msg}");
    for want in [
        "runs/part-000000000004.parquet: checksum mismatch",
        "runs/part-000000000008.parquet: truncated",
        "pedestrians/part-000000000012.parquet: missing",
    ] {
        assert!(msg.contains(want), "warns `{want}`: {msg}");
    }
    assert_eq!(outputs(&out), expected);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data.join("manifest.json")).unwrap())
            .unwrap();
    let files = manifest["files"].as_array().unwrap();
    assert_eq!(
        files.len(),
        1 + 2 * 4,
        "summary and 4 runs and 4 pedestrians parts"
    );
    for f in files {
        let p = data.join(f["path"].as_str().unwrap());
        let bytes = std::fs::read(&p).unwrap();
        let sha = format!("{:x}", <sha2::Sha256 as sha2::Digest>::digest(&bytes));
        assert_eq!(f["sha256"].as_str(), Some(sha.as_str()), "{p:?}");
        assert_eq!(f["bytes"].as_u64(), Some(bytes.len() as u64), "{p:?}");
    }
}

/// Item 4: `merge` checks every file of every chunk (a deleted pedestrians part, a flipped
/// series part) and refuses, naming the file and `--resume`.
#[test]
fn merge_refuses_damaged_parts() {
    let dir = tmp("merge-damage");
    let s = write_study(&dir, &study_text("0.005, 0.01", 2));
    let out = dir.join("out");
    for i in 0..2 {
        let shard = format!("{i}/2");
        run_ok(
            &[
                "run",
                path(&s),
                "-o",
                path(&out),
                "--series",
                "--shard",
                &shard,
            ],
            2,
        );
    }
    let data = out.join("mc");
    let reference = dir.join("reference");
    copy_dir(&data, &reference);
    for (damage, name) in [
        ("series/part-000000000002.parquet", "checksum mismatch"),
        ("pedestrians/part-000000000006.parquet", "missing"),
    ] {
        let _ = std::fs::remove_dir_all(&data);
        copy_dir(&reference, &data);
        for f in ["summary.parquet", "manifest.json"] {
            std::fs::remove_file(data.join(f)).unwrap();
        }
        if name == "missing" {
            std::fs::remove_file(data.join(damage)).unwrap();
        } else {
            flip(&data.join(damage));
        }
        let o = stride(&["merge", path(&data)], 2);
        let msg = text(&o);
        assert_eq!(o.status.code(), Some(2), "{damage}: {msg}");
        assert!(
            msg.contains(&format!("{damage}: {name}")) && msg.contains("--resume"),
            "{msg}"
        );
        assert!(!data.join("manifest.json").exists());
    }
}

/// Item 13 (part): `merge` prints a missing or duplicated range low to high; a shard of
/// another layout is refused before it can duplicate runs.
#[test]
fn merge_ranges_read_low_to_high() {
    let dir = tmp("merge-range");
    let s = write_study(&dir, &study_text("0.005, 0.01", 12));
    let out = dir.join("out");
    run_ok(&["run", path(&s), "-o", path(&out), "--shard", "0/2"], 5);
    let data = out.join("mc");
    let o = stride(&["merge", path(&data)], 5);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("runs 24..48 are missing"), "{}", text(&o));
    // Shard 1/3 (runs 16..32) would cross the chunk of runs 15..20.
    let o = stride(
        &[
            "run",
            path(&s),
            "-o",
            path(&out),
            "--shard",
            "1/3",
            "--resume",
        ],
        5,
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("crosses this run's slice 16..32"),
        "{}",
        text(&o)
    );
    // Overlapping chunks put in by hand (runs 16..24 of a run with chunks of 8): 16..20 twice.
    let other = dir.join("other");
    run_ok(&["run", path(&s), "-o", path(&other), "--shard", "0/2"], 8);
    for f in [
        ".stride/chunks/part-000000000016.json",
        "runs/part-000000000016.parquet",
        "pedestrians/part-000000000016.parquet",
    ] {
        std::fs::copy(other.join("mc").join(f), data.join(f)).unwrap();
    }
    let o = stride(&["merge", path(&data)], 5);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("runs 16..20 are duplicated"),
        "{}",
        text(&o)
    );
}

/// A study slow enough (a few seconds on one thread) to be caught while running.
fn slow_text() -> String {
    study_text("0.005, 0.01", 100).replace("dt: 0.002", "dt: 0.0005")
}

fn spawn(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(args)
        .env("STRIDE_CHUNK_RUNS", "16")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Wait until a run has committed its first chunk (so it holds its lock).
fn wait_for_first_chunk(data: &Path, child: &mut std::process::Child) {
    let t0 = std::time::Instant::now();
    while !data.join("runs/part-000000000000.parquet").exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the first run ended early"
        );
        assert!(t0.elapsed().as_secs() < 60, "no first chunk after 60 s");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// Item 6: a second `stride run` (or a `merge`) into a folder being written is refused at
/// once, naming the folder; the first run completes unharmed.
#[test]
fn a_second_writer_is_refused() {
    let dir = tmp("lock");
    let s = write_study(&dir, &slow_text());
    let out = dir.join("out");
    let mut first = spawn(&["run", path(&s), "-o", path(&out), "--threads", "1"]);
    wait_for_first_chunk(&out.join("mc"), &mut first);
    for args in [
        vec!["run", path(&s), "-o", path(&out), "--resume"],
        vec![
            "run",
            path(&s),
            "-o",
            path(&out),
            "--shard",
            "1/4",
            "--resume",
        ],
        vec!["merge", path(&out.join("mc"))],
    ] {
        let t0 = std::time::Instant::now();
        let o = stride(&args, 16);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(
            text(&o).contains("is in use: another stride process"),
            "{args:?}: {}",
            text(&o)
        );
        assert!(t0.elapsed().as_secs() < 5, "refused at once");
    }
    let status = first.wait().unwrap();
    assert!(status.success());
    assert_eq!(read_dataset(&out.join("mc/runs")).unwrap().len(), 400);
}

/// Item 6: shards of disjoint slices write into one folder at the same time.
#[test]
fn disjoint_shards_run_side_by_side() {
    let dir = tmp("lock-shards");
    let s = write_study(&dir, &study_text("0.005, 0.01", 100));
    let out = dir.join("out");
    let mut children: Vec<_> = (0..2)
        .map(|i| {
            let shard = format!("{i}/2");
            spawn(&[
                "run",
                path(&s),
                "-o",
                path(&out),
                "--shard",
                &shard,
                "--threads",
                "1",
            ])
        })
        .collect();
    for c in &mut children {
        let o = c.wait().unwrap();
        assert!(o.success());
    }
    run_ok(&["merge", path(&out.join("mc"))], 16);
    assert_eq!(read_dataset(&out.join("mc/runs")).unwrap().len(), 400);
}

/// Item 5: every file is fsynced before its rename, and its folder after (seen with strace;
/// skipped where strace cannot trace).
#[test]
fn files_are_synced_before_and_after_their_rename() {
    let dir = tmp("fsync");
    let s = write_study(&dir, &study_text("0.005", 2));
    let out = dir.join("out");
    let log = dir.join("strace.log");
    let traced = Command::new("strace")
        .args([
            "-f",
            "-y",
            "-e",
            "trace=fsync,fdatasync,rename,renameat,renameat2",
            "-o",
        ])
        .arg(&log)
        .arg(env!("CARGO_BIN_EXE_stride"))
        .args(["run", path(&s), "-o", path(&out)])
        .env("STRIDE_CHUNK_RUNS", "2")
        .output();
    match traced {
        Ok(o) if o.status.success() => {}
        other => {
            eprintln!("strace unavailable, not checked: {other:?}");
            return;
        }
    }
    let log = std::fs::read_to_string(log).unwrap();
    let lines: Vec<&str> = log.lines().collect();
    let renames: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].contains("rename") && lines[i].contains(".tmp"))
        .collect();
    assert!(renames.len() >= 5, "parts, summary, manifest: {log}");
    for i in renames {
        let tmp = lines[i].split('"').nth(1).unwrap();
        let name = Path::new(tmp).file_name().unwrap().to_str().unwrap();
        assert!(
            lines[..i]
                .iter()
                .any(|l| l.contains("fsync") && l.contains(name)),
            "{tmp} synced before its rename"
        );
        let folder = Path::new(tmp)
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_str()
            .unwrap();
        assert!(
            lines[i..]
                .iter()
                .any(|l| l.contains("fsync") && l.trim_end().ends_with(&format!("{folder}>) = 0"))),
            "{tmp}: its folder synced after the rename"
        );
    }
}

/// Item 2: `--overwrite` is atomic: killed while it builds the new dataset, the old one is
/// untouched; a crash between the two renames of the swap is undone by the next run; a second
/// `--overwrite` completes and leaves nothing beside the folder.
#[test]
fn an_interrupted_overwrite_keeps_the_old_dataset() {
    let dir = tmp("swap");
    let old = write_study(&dir, &study_text("0.005, 0.01", 4));
    let out = dir.join("out");
    run_ok(&["run", path(&old), "-o", path(&out)], 16);
    let before = outputs(&out);
    let new = dir.join("slow.yaml");
    std::fs::write(&new, slow_text()).unwrap();
    let mut child = spawn(&[
        "run",
        path(&new),
        "-o",
        path(&out),
        "--overwrite",
        "--threads",
        "1",
    ]);
    wait_for_first_chunk(&out.join(".mc.stride-new"), &mut child);
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(outputs(&out), before, "the old dataset is whole");
    // A crash between the renames: the folder is aside; the next run puts it back.
    std::fs::rename(out.join("mc"), out.join(".mc.stride-old")).unwrap();
    let o = stride(&["run", path(&old), "-o", path(&out), "--resume"], 16);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(outputs(&out), before, "restored, nothing re-solved");
    run_ok(&["run", path(&new), "-o", path(&out), "--overwrite"], 16);
    assert_eq!(read_dataset(&out.join("mc/runs")).unwrap().len(), 400);
    let names: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["mc"]);
}
