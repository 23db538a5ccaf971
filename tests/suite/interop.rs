//! pandas/polars/DuckDB interop: run a shipped study and a Monte Carlo study, then
//! read their outputs with pyarrow, polars and DuckDB (`tests/interop.py`). `.ci/run` installs
//! those from PyPI; without them the test is skipped locally and fails in CI.

use std::process::Command;

#[test]
fn python_readers_see_rows_types_provenance_and_summary() {
    let have = Command::new("python3")
        .args(["-c", "import pyarrow, polars, duckdb"])
        .status()
        .is_ok_and(|s| s.success());
    if !have {
        assert!(
            std::env::var("CI").is_err(),
            "CI must install pyarrow, polars and duckdb (see .ci/run)"
        );
        eprintln!(
            "skipped: python3 with pyarrow, polars and duckdb not found (pip install pyarrow polars duckdb)"
        );
        return;
    }
    let root = env!("CARGO_MANIFEST_DIR");
    let out = std::env::temp_dir().join(format!("stride-interop-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    for study in ["studies/zlotnicka-group.yaml", "tests/data/mc-crowd.yaml"] {
        let o = Command::new(env!("CARGO_BIN_EXE_stride"))
            .args([
                "run",
                &format!("{root}/{study}"),
                "-o",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{study}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = Command::new("python3")
        .arg(format!("{root}/tests/interop.py"))
        .arg(out.join("zlotnicka-group"))
        .arg(out.join("mc-crowd"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    println!("{text}");
    assert!(
        o.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
