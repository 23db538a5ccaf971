//! Issue 13, item 7: `expect:` compares a statistic of the selected runs (p95, max,
//! p_exceed_…), not only their mean.

use std::path::Path;
use stride::output::{Value, read_dataset};
use stride::run::check::compare;
use stride::run::{RunOptions, Shard, run_study};
use stride::study::Study;
use stride::study::spec::ExpectValue;

const STUDY: &str = r#"study: stats
seed: 7
solver: { dt: 0.002 }
structures:
  deck:
    length: 30.0
    modes:
      - { mass: 20000, frequency: 2.0, damping: 0.01, shape: { sine: { length: 30 } } }
    points: { mid: 15.0 }
cohorts:
  walker:
    mass: 75
    step_frequency: { uniform: [1.7, 2.3] }
    step_length: 0.7
    model: { moving_force: {} }
    dlf: [0.4]
scenarios:
  - { name: cross, structure: deck, pedestrians: [{ cohort: walker }] }
monte_carlo: { samples: 40 }
expect:
  - { scenario: cross, metric: a_max_mid, value: 1.0, rel_tol: 0.5 }
  - { scenario: cross, metric: a_max_mid, statistic: p95, value: 1.0, rel_tol: 0.5 }
  - { scenario: cross, metric: a_max_mid, statistic: max, value: 1.0, rel_tol: 0.5 }
  - { scenario: cross, metric: a_max_mid, statistic: p_exceed_0_1, value: 0.5, abs_tol: 0.5 }
"#;

/// numpy.quantile's default (linear between order statistics).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

#[test]
fn expectations_compare_the_statistic_they_name() {
    let path = std::env::temp_dir().join("stats.yaml");
    let study = Study::from_text(&path, STUDY.to_string()).unwrap_or_else(|e| panic!("{e}"));
    let opts = RunOptions {
        out: std::env::temp_dir().join(format!("stride-stats-{}", std::process::id())),
        threads: None,
        series: false,
        shard: Shard::default(),
        resume: false,
        overwrite: false,
        verbose: false,
    };
    let report = run_study(&study, &opts).unwrap();
    let runs = read_dataset(&report.dir.join("runs")).unwrap();
    let peds = read_dataset(&report.dir.join("pedestrians")).unwrap();
    let a: Vec<f64> = runs
        .column("a_max_mid")
        .unwrap()
        .iter()
        .map(|v| match v {
            Some(Value::F64(x)) => *x,
            other => panic!("a_max_mid {other:?}"),
        })
        .collect();
    let mut sorted = a.clone();
    sorted.sort_by(f64::total_cmp);
    let rows = compare(&study, &runs, &peds);
    let got: Vec<f64> = rows.iter().map(|r| r.got.unwrap()).collect();
    let mean = a.iter().sum::<f64>() / a.len() as f64;
    let exceed = a.iter().filter(|v| **v > 0.1).count() as f64 / a.len() as f64;
    assert_eq!(got[0], mean);
    assert!((got[1] - quantile(&sorted, 0.95)).abs() < 1e-12, "{got:?}");
    assert_eq!(got[2], sorted[sorted.len() - 1]);
    assert_eq!(got[3], exceed);
    assert!(got[1] > got[0] && got[2] >= got[1]);
    assert!(
        rows[1].metric.contains("Quantile(0.95)"),
        "{}",
        rows[1].metric
    );
}

#[test]
fn an_unknown_statistic_is_refused() {
    let text = STUDY.replace("statistic: p95", "statistic: median");
    let path = Path::new("stats.yaml");
    let e = Study::from_text(path, text).unwrap_err().to_string();
    assert!(e.contains("unknown statistic `median`"), "{e}");
    assert!(e.contains("expect.1.statistic"), "{e}");
}

/// Item 7: the shipped crowd Monte Carlo asserts its p95 against the Sétra equivalent crowd
/// (Eq. 7) of its own deck and class; each such `value:` is what stride's guideline code gives
/// on the study's structure (steady resonant peak of mode 1 at the expectation's point, deck
/// width 2.5 m of the streams), to the four figures written.
#[test]
fn the_crowd_study_p95_values_are_the_setra_equivalent_crowd() {
    use stride::guideline::{Class, EquivalentCrowd, Procedure};
    use stride::structure::Surface;
    use stride::study::spec::CellSpec;
    use stride::study::statistic::Statistic;
    let study = Study::load(Path::new("studies/crowd-stream-montecarlo.yaml")).unwrap();
    let Surface::Modal(s) = stride::study::build::surface(&study, "footbridge", &[])
        .unwrap()
        .0
    else {
        panic!("the footbridge is modal")
    };
    let p95: Vec<_> = study
        .spec
        .expect
        .iter()
        .filter(|e| e.statistic == Some(Statistic::Quantile(0.95)))
        .collect();
    assert!(p95.len() >= 2, "p95 expectations for classes II and III");
    for e in p95 {
        let class =
            e.at.iter()
                .find_map(|(k, v)| match v {
                    CellSpec::Str(c) if k.ends_with("stream.class") => Some(c.as_str()),
                    _ => None,
                })
                .expect("an expectation at a stream class");
        let class = match class {
            "setra-ii" => Class::Ii,
            "setra-iii" => Class::Iii,
            other => panic!("class {other}"),
        };
        let d = class
            .density_per_m2(Procedure::Setra2006, s.length_m * 2.5)
            .unwrap();
        let crowd = EquivalentCrowd::for_mode(&s, 0, d, 2.5);
        let point = e
            .metric
            .value
            .strip_prefix("a_max_")
            .expect("a_max_<point>");
        let p = s.points.iter().position(|q| q.name == point).unwrap();
        let code = crowd.steady_peaks(&s, 0)[p];
        let ExpectValue::Num(value) = e.value else {
            panic!("{}: a number, not a case column", e.metric.value)
        };
        assert!(
            (code - value).abs() <= 5e-4,
            "{}: Sétra {class:?} gives {code}, the study says {}",
            e.metric.value,
            value
        );
    }
}
