//! `--series` / `record: true`: time histories in long form (run_id, channel, t, value) with
//! the channels of Figs. 52–58 and 86–93 (CoM, GRF per leg and total, surface under each
//! foot, touch-down and toe-off marks) for bipedal runs, and accelerations for MF/SMD runs.

use std::collections::BTreeSet;
use stride::output::{Value, read_dataset};
use stride::run::{RunOptions, Shard, run_study};
use stride::study::Study;

fn channels(text: &str, name: &str) -> BTreeSet<String> {
    let dir = std::env::temp_dir().join(format!("stride-series-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let study = Study::from_text(&dir.join(format!("{name}.yaml")), text.to_string()).unwrap();
    let opts = RunOptions {
        out: dir.clone(),
        threads: Some(1),
        series: true,
        shard: Shard::default(),
        resume: false,
        overwrite: false,
        verbose: false,
    };
    let report = run_study(&study, &opts).unwrap();
    assert_eq!(report.failed, 0);
    let t = read_dataset(&report.dir.join("series")).unwrap();
    assert!(t.len() > 1000, "{} series rows", t.len());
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
