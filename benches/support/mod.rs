//! What the whole-run benchmarks share: one `stride run` of a study, timed, and its manifest.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A finished `stride run`: its wall time, dataset folder and manifest.
pub struct Finished {
    /// Wall time of the whole command, s.
    pub wall_s: f64,
    /// The dataset folder (`out/<study>`). Each bench compiles this module apart and reads
    /// what it needs: the calibration bench does not read the folder.
    #[allow(dead_code)]
    pub dir: PathBuf,
    /// `manifest.json`, parsed.
    pub manifest: serde_json::Value,
}

/// Run `stride run study -o out --threads threads` from an empty `out`; panics with stride's
/// stderr when it fails, since a benchmark of a failed run measures nothing.
pub fn stride_run(study: &Path, out: &Path, threads: u32) -> Finished {
    let _ = std::fs::remove_dir_all(out);
    let start = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(["run", study.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .args(["--threads", &threads.to_string()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let wall_s = start.elapsed().as_secs_f64();
    let dir = std::fs::read_dir(out)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let manifest =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    Finished {
        wall_s,
        dir,
        manifest,
    }
}
