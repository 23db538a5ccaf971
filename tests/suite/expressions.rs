//! Issue 10 item 11: expressions in a study read as in mathematics (docs/study-format.md,
//! "Expressions"): `^` binds tighter than a sign and groups to the right.

use std::path::Path;
use stride::study::Study;
use stride::study::param::Cell;

fn study(mass: &str, shape: &str) -> Result<Study, String> {
    let text = format!(
        r#"study: expr
seed: 1
solver: {{ dt: 0.001 }}
structures:
  bridge:
    length: 40.0
    modes:
      - {{ mass: 20000, frequency: 2.0, damping: 0.01, shape: {{ expr: "{shape}" }} }}
    points: {{ mid: 20.0 }}
cohorts:
  walker:
    mass: {{ expr: "{mass}" }}
    step_frequency: 2.0
    speed: 1.5
    model: {{ moving_force: {{}} }}
    dlf: [0.4]
scenarios:
  - name: cross
    structure: bridge
    pedestrians: [{{ cohort: walker }}]
"#
    );
    Study::from_text(Path::new("expr.yaml"), text).map_err(|e| e.to_string())
}

/// The walker's mass as the expression `mass` gives it.
fn mass(mass: &str) -> f64 {
    let s = study(mass, "sin(pi*x/40)").unwrap();
    let plan = s.plan(0);
    let (_, cell) = s
        .inputs(&plan)
        .into_iter()
        .find(|(slot, _)| s.slots[*slot].path == "cohorts.walker.mass")
        .expect("the mass is an input");
    match cell {
        Cell::Num(v) => v,
        Cell::Str(s) => panic!("a name: {s}"),
    }
}

#[test]
fn power_binds_tighter_than_a_sign_and_groups_right() {
    assert_eq!(mass("80 + -2^2"), 76.0);
    assert_eq!(mass("2^3^2 / 64 * 10"), 80.0);
    assert_eq!(mass("70 + (-2)^2"), 74.0);
    assert_eq!(mass("160 * 2^-1"), 80.0);
    assert_eq!(mass("90 - 3^2 - 1"), 80.0);
    assert_eq!(mass("50 + 10*e^0 + 20*cos(pi)^2"), 80.0);
}

#[test]
fn a_gaussian_mode_shape_decays() {
    let s = study("75", "exp(-((x - 20)/5)^2)").unwrap();
    let shape = &s.shapes["bridge"][0];
    assert_eq!(shape.value(20.0), 1.0);
    assert!(shape.value(40.0) < 1e-6, "{}", shape.value(40.0));
}

#[test]
fn what_reads_two_ways_is_refused_where_it_is_written() {
    let e = study("2(40 + 0)", "sin(pi*x/40)").unwrap_err();
    assert!(e.contains("expr.yaml:12:"), "{e}");
    assert!(e.contains("key: cohorts.walker.mass"), "{e}");
    assert!(
        e.contains("at character 2") && e.contains("write the operator"),
        "{e}"
    );
    let e = study("75", "sin x").unwrap_err();
    assert!(e.contains("in parentheses"), "{e}");
}
