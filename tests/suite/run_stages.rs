//! What a whole run costs beside its solves (issue 15 item 4): the manifest's CPU time next to
//! its wall time, so that a reader sees whether the threads were kept busy.

use crate::cli_errors::BASE;
use crate::fast_manifest::manifest_with;

/// 100 moving-force crossings (RK4 at 1 ms) on two threads: the manifest's `cpu_time_s` is
/// there on Linux, above zero, and no more than the two threads could spend in the process's
/// time (its wall time, plus a second for start-up and loading, which `wall_time_s` leaves out).
#[test]
fn manifest_records_the_cpu_time_of_the_run() {
    let study = format!("{BASE}monte_carlo: {{ samples: 100 }}\n")
        .replace("mass: 75", "mass: { normal: { mean: 75, sd: 10 } }");
    let m = manifest_with(&study, &["--threads", "2"]);
    assert_eq!(m["runs"], 100, "{m}");
    let wall = m["wall_time_s"].as_f64().unwrap();
    if cfg!(target_os = "linux") {
        let cpu = m["cpu_time_s"].as_f64().expect("`cpu_time_s` on Linux");
        assert!(
            cpu > 0.0 && cpu <= 2.0 * (wall + 1.0),
            "cpu {cpu} s, wall {wall} s"
        );
    } else {
        assert!(m["cpu_time_s"].is_null(), "{m}");
    }
}
