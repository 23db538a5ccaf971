//! Every study key that can vary is reachable: a study that gives each of them a grid loads,
//! and each gets its dotted path and a slot. The keys are read from the JSON Schema (which
//! is generated from the spec types), so a new spec field is covered without editing a list
//! here; a key that cannot vary is listed in `FIXED`.

use serde_json::Value;
use std::collections::BTreeSet;
use stride::study::Study;
use stride::study::check::Bound;
use stride::study::visit::{Variation, Visit};

/// Every key of every model and structure kind, each as a one-value grid (so the study stays
/// valid while every key varies).
const EVERY_KEY: &str = r#"study: every-key
solver: { dt: { grid: [0.001] }, integrator: { grid: [rk4] } }
structures:
  bridge:
    length: { grid: [40.0] }
    modes:
      - mass: { grid: [20000] }
        frequency: { grid: [2.0] }
        damping: { grid: [0.01] }
        shape: { sine: { length: 40 } }
    points: { mid: { grid: [20.0] } }
    uk_na: { k1: { grid: [1.0] }, k2: { grid: [1.0] }, k3: { grid: [1.0] }, k4: { grid: [1.0] } }
  ground:
    surface:
      sine: { acceleration: { grid: [0.5] }, frequency: { grid: [2.0] }, phase: { grid: [0] } }
cohorts:
  mf:
    mass: { grid: [75] }
    step_frequency: { grid: [2.0] }
    speed: { grid: [1.5] }
    model: { moving_force: {} }
    dlf: [{ grid: [0.4] }]
    dlf_phases: [{ grid: [0] }]
  smd:
    mass: { grid: [75] }
    step_frequency: { grid: [2.0] }
    step_length: { grid: [0.75] }
    model:
      smd:
        parameters: { grid: [gomez-2016] }
        damping_ratio: { grid: [0.15] }
        natural_frequency: { grid: [2.4] }
    dlf: { law: { grid: [young-2001] } }
  smd_values:
    mass: { grid: [75] }
    step_frequency: { grid: [2.0] }
    step_length: { grid: [0.75] }
    model:
      smd: { mass: { grid: [60] }, stiffness: { grid: [20000] }, damping: { grid: [1000] } }
    dlf: [{ grid: [0.4] }]
  walker:
    mass: { grid: [75] }
    height: { grid: [1.75] }
    speed: { grid: [1.3] }
    step_length: { grid: [0.7] }
    model:
      bipedal:
        dof: { grid: [2] }
        rest_length: { grid: [1.0] }
        leg_stiffness: { grid: [20000] }
        damping_ratio: { grid: [0.1] }
        attack_angle: { grid: [70] }
        vertical_velocity: { grid: [-0.2] }
        forward_velocity: { grid: [1.3] }
        energy: { grid: [initial] }
        foot_placement: { grid: [fixed_attack_angle] }
        initial_conditions: { grid: [given] }
        law: { grid: [ruiz-2021] }
scenarios:
  - name: linear
    structure: bridge
    duration: { grid: [10] }
    tail: { grid: [1] }
    transient: { grid: [1] }
    pedestrians:
      - cohort: mf
        count: { grid: [2] }
        group: { grid: [random_phase] }
        enter_at: { grid: [0] }
        direction: { grid: [backward] }
        stream:
          density: { grid: [0.5] }
          width: { grid: [2.0] }
          duration: { grid: [5] }
      - { cohort: mf, stream: { class: { grid: [setra-i] }, width: { grid: [2.0] }, duration: { grid: [5] } } }
      - { cohort: mf, stream: { flow: { grid: [0.5] }, duration: { grid: [5] } } }
      - cohort: smd
      - cohort: smd_values
  - name: walk
    structure: ground
    duration: { grid: [5] }
    pedestrians: [{ cohort: walker }]
  - name: code
    structure: bridge
    guideline:
      procedure: { grid: [uk-na-2008] }
      class: { grid: [c] }
      width: { grid: [2.0] }
      load: { grid: [walkers] }
      comfort: { grid: [cl2] }
      k: { grid: [1.0] }
      gamma: { grid: [0.2] }
"#;

/// Keys that hold no param: names, files, shapes, published values, the run layout. Each
/// entry is `Definition.key` in the schema (`StudySpec` for the top level).
const FIXED: &[&str] = &[
    "StudySpec.study",
    "StudySpec.description",
    "StudySpec.seed",
    "StudySpec.monte_carlo",
    "StudySpec.cases",
    "StudySpec.correlations",
    "StudySpec.expect",
    "MonteCarloSpec.samples",
    "CasesSpec.columns",
    "CasesSpec.rows",
    "CasesSpec.csv",
    "CasesSpec.parquet",
    "CasesSpec.carry",
    "CaseRowSpec.label",
    "CaseRowSpec.values",
    "CorrelationSpec.between",
    "CorrelationSpec.rho",
    "ExpectSpec.scenario",
    "ExpectSpec.case",
    "ExpectSpec.at",
    "ExpectSpec.pedestrian",
    "ExpectSpec.metric",
    "ExpectSpec.statistic",
    "ExpectSpec.value",
    "ExpectSpec.rel_tol",
    "ExpectSpec.abs_tol",
    "ExpectSpec.source",
    "StudySpec.calibrate",
    "StudySpec.records",
    "CalibrateSpec.keep",
    "CalibrateSpec.method",
    "CalibrateSpec.nelder_mead",
    "CalibrateSpec.samples",
    "CalibrateSpec.targets",
    "CalibrateSpec.valid",
    "NelderMeadSpec.evaluations",
    "NelderMeadSpec.simplex_tolerance",
    "NelderMeadSpec.starts",
    "NelderMeadSpec.step",
    "TargetSpec.column",
    "TargetSpec.metric",
    "TargetSpec.pedestrian",
    "TargetSpec.tolerance",
    "TargetSpec.value",
    "TargetSpec.weight",
    "StudySpec.derived",
    "DerivedSpec.expr",
    "DerivedSpec.pedestrian",
    "ExpectSpec.rows",
    "ExpectValue.column",
    "ScenarioSpec.name",
    "ScenarioSpec.structure",
    "ScenarioSpec.record",
    "SolverSpec.series_every",
    "PedestrianSpec.cohort",
    "ModeSpec.shape",
    "ShapeSpec.expr",
    "ShapeSpec.polynomial",
    "ShapeSpec.sine",
    "ShapeSpec.table",
    "ShapeSpec.csv",
    "ShapeSpec.mirror",
    "SineShapeSpec.length",
    "SineShapeSpec.half_waves",
    "MirrorSpec.about",
    "MirrorSpec.shape",
    "CohortSpec.pacing",
    "PacingSpec.history",
    "PacingSpec.csv",
    "ModelSpec.moving_force",
];

/// Whether `v` (with `$ref`s into `defs` followed) holds a param.
fn holds_param(v: &Value, defs: &serde_json::Map<String, Value>, seen: &mut Vec<String>) -> bool {
    match v {
        Value::Object(o) => o.iter().any(|(k, v)| match (k.as_str(), v) {
            ("$ref", Value::String(r)) => {
                let name = r.trim_start_matches("#/definitions/").to_string();
                if name.starts_with("Param_") {
                    return true;
                }
                if seen.contains(&name) {
                    return false;
                }
                seen.push(name.clone());
                defs.get(&name).is_some_and(|d| holds_param(d, defs, seen))
            }
            _ => holds_param(v, defs, seen),
        }),
        Value::Array(a) => a.iter().any(|v| holds_param(v, defs, seen)),
        _ => false,
    }
}

/// Every `Definition.key` of the schema below `v`, with whether it holds a param.
fn keys(
    context: &str,
    v: &Value,
    defs: &serde_json::Map<String, Value>,
    out: &mut Vec<(String, bool)>,
) {
    match v {
        Value::Object(o) => {
            if let Some(Value::Object(props)) = o.get("properties") {
                for (k, p) in props {
                    out.push((
                        format!("{context}.{k}"),
                        holds_param(p, defs, &mut Vec::new()),
                    ));
                }
            }
            for (k, v) in o {
                if k != "properties" && k != "definitions" {
                    keys(context, v, defs, out);
                }
            }
        }
        Value::Array(a) => a.iter().for_each(|v| keys(context, v, defs, out)),
        _ => {}
    }
}

#[test]
fn every_key_that_can_vary_gets_a_path_and_a_slot() {
    let path = std::env::temp_dir().join("every-key.yaml");
    let mut study =
        Study::from_text(&path, EVERY_KEY.to_string()).unwrap_or_else(|e| panic!("{e}"));

    // Every param the study writes varies and has a slot under its own path (the defaults
    // it leaves out stay fixed).
    let slots: BTreeSet<String> = study.slots.iter().map(|s| s.path.clone()).collect();
    let mut varied = 0;
    study.spec.visit("", Bound::NONE, &mut |p| {
        if matches!(p.variation(), Variation::Fixed) {
            assert_eq!(p.loc().line, 0, "{} is written but does not vary", p.path());
            return;
        }
        assert!(slots.contains(p.path()), "{} has no slot", p.path());
        varied += 1;
    });
    assert_eq!(varied, slots.len());

    // Every key of the schema is a fixed key or the segment of some slot's path.
    let schema: Value = serde_json::from_str(&stride::study::json_schema()).unwrap();
    let defs = schema["definitions"].as_object().unwrap();
    let mut all = Vec::new();
    keys("StudySpec", &schema, defs, &mut all);
    for (name, def) in defs.iter().filter(|(n, _)| !n.starts_with("Param_")) {
        keys(name, def, defs, &mut all);
    }
    let mut missing = Vec::new();
    for (key, varies) in &all {
        let field = key.rsplit('.').next().unwrap();
        if FIXED.contains(&key.as_str()) {
            assert!(!varies, "{key} is listed as fixed but holds a param");
            continue;
        }
        let reached = slots.iter().any(|s| s.split('.').any(|seg| seg == field));
        if !varies || !reached {
            missing.push(key.clone());
        }
    }
    assert!(
        missing.is_empty(),
        "keys neither fixed nor reached by a slot (give them a grid in EVERY_KEY, or list them in FIXED): {missing:?}"
    );
}
