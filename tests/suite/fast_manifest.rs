//! The manifest records each scenario's scheme and step (issue 15): what `stride validate`
//! prints for the scenario's first run, as fields a reader can compare.

use crate::cli_errors::BASE;
use std::process::Command;

/// `stride run` of `text` into a temporary folder; the parsed `manifest.json`.
pub(crate) fn manifest_of(text: &str) -> serde_json::Value {
    manifest_with(text, &[])
}

/// As [`manifest_of`], with `args` added to the command line.
pub(crate) fn manifest_with(text: &str, args: &[&str]) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.yaml");
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_stride"))
        .arg("run")
        .arg(&path)
        .arg("-o")
        .arg(dir.path().join("out"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("out").join("t").join("manifest.json"));
    serde_json::from_str(&text.unwrap()).unwrap()
}

#[test]
fn manifest_records_the_default_scheme_and_step() {
    let m = manifest_of(&BASE.replace("solver: { dt: 0.001 }\n", ""));
    let solvers = m["solvers"].as_array().expect("a `solvers` list");
    assert_eq!(solvers.len(), 1, "{m}");
    let s = &solvers[0];
    assert_eq!(s["scenario"], "cross");
    assert_eq!(s["scheme"], "exact_quadratic");
    // The rule's 50 ms at 2 Hz, as `validate` prints it (fast_defaults.rs).
    assert_eq!(s["dt_s"], 0.05);
    assert_eq!(s["dt_from"], "default rule");
    let e = s["expected_error"].as_f64().unwrap();
    assert!(e > 0.0 && e <= 1e-3, "{s}");
}

#[test]
fn manifest_records_a_user_scheme_and_step() {
    let m = manifest_of(&BASE.replace("{ dt: 0.001 }", "{ integrator: rk4, dt: 0.001 }"));
    let s = &m["solvers"][0];
    assert_eq!(s["scheme"], "rk4", "{m}");
    assert_eq!(s["dt_s"], 0.001);
    assert_eq!(s["dt_from"], "solver.dt");
}
