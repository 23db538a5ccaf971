//! Bad input: every class of error exits with code 2 and names the file, line, column and
//! key path (docs/study-format.md, "Errors").

use std::path::PathBuf;
use std::process::Command;

/// A small valid study; each test breaks one thing in it.
pub(crate) const BASE: &str = r#"study: t
seed: 1
solver: { dt: 0.001 }
structures:
  bridge:
    length: 40.0
    modes:
      - { mass: 20000, frequency: 2.0, damping: 0.01, shape: { sine: { length: 40 } } }
    points: { mid: 20.0 }
cohorts:
  walker:
    mass: 75
    step_frequency: 2.0
    speed: 1.5
    model: { moving_force: {} }
    dlf: [0.4]
scenarios:
  - name: cross
    structure: bridge
    pedestrians: [{ cohort: walker }]
"#;

struct Outcome {
    code: i32,
    stderr: String,
}

fn validate(text: &str, name: &str) -> Outcome {
    let dir = std::env::temp_dir().join(format!("stride-cli-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path: PathBuf = dir.join(name);
    std::fs::write(&path, text).unwrap();
    validate_file(&path)
}

/// `stride validate` on a study file.
fn validate_file(path: &std::path::Path) -> Outcome {
    let out = Command::new(env!("CARGO_BIN_EXE_stride"))
        .arg("validate")
        .arg(path)
        .output()
        .unwrap();
    Outcome {
        code: out.status.code().unwrap_or(-1),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Break BASE by replacing `from` with `to`, and check exit code 2, `file:line:col` and key.
fn assert_error(name: &str, from: &str, to: &str, line: u32, key: &str, says: &str) {
    assert!(BASE.contains(from), "test setup: `{from}` not in BASE");
    assert_located(&BASE.replacen(from, to, 1), name, line, key, says);
}

/// Validate `text` as file `name`: exit code 2, `name:line:`, the key path and `says`.
pub(crate) fn assert_located(text: &str, name: &str, line: u32, key: &str, says: &str) {
    let o = validate(text, name);
    assert_eq!(o.code, 2, "exit code for {name}: {}", o.stderr);
    assert!(!o.stderr.contains("panicked"), "{name}: {}", o.stderr);
    assert!(
        o.stderr.contains(&format!("{name}:{line}:")),
        "{name}: no `{name}:{line}:` in\n{}",
        o.stderr
    );
    assert!(
        o.stderr.contains(&format!("key: {key}")),
        "{name}: no key `{key}` in\n{}",
        o.stderr
    );
    assert!(
        o.stderr.contains(says),
        "{name}: no `{says}` in\n{}",
        o.stderr
    );
}

#[test]
fn base_study_is_valid() {
    let o = validate(BASE, "base.yaml");
    assert_eq!(o.code, 0, "{}", o.stderr);
}

#[test]
fn unknown_key() {
    assert_error(
        "typo.yaml",
        "    mass: 75",
        "    mas: 75",
        12,
        "cohorts.walker.mas",
        "unknown field `mas`",
    );
}

#[test]
fn wrong_type() {
    assert_error(
        "type.yaml",
        "step_frequency: 2.0",
        "step_frequency: fast",
        13,
        "cohorts.walker.step_frequency",
        "expected a number",
    );
}

#[test]
fn yaml_syntax() {
    // The parser notices the unclosed `[` on the next line that cannot continue it.
    let o = validate(&BASE.replacen("dlf: [0.4]", "dlf: [0.4", 1), "syntax.yaml");
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(o.stderr.contains("syntax.yaml:17:10"), "{}", o.stderr);
    assert!(o.stderr.contains("illegal placement"), "{}", o.stderr);
}

#[test]
fn non_positive_mass() {
    assert_error(
        "mass.yaml",
        "    mass: 75",
        "    mass: -75",
        12,
        "cohorts.walker.mass",
        "mass must be > 0",
    );
}

#[test]
fn damping_out_of_range() {
    assert_error(
        "damping.yaml",
        "damping: 0.01",
        "damping: 1.5",
        8,
        "structures.bridge.modes.0.damping",
        "[0, 1)",
    );
}

#[test]
fn non_positive_frequency() {
    assert_error(
        "freq.yaml",
        "frequency: 2.0",
        "frequency: 0",
        8,
        "structures.bridge.modes.0.frequency",
        "frequency must be > 0",
    );
}

#[test]
fn response_point_off_path() {
    assert_error(
        "point.yaml",
        "mid: 20.0",
        "mid: 50.0",
        9,
        "structures.bridge.points.mid",
        "off the walking path",
    );
}

#[test]
fn unknown_structure() {
    assert_error(
        "structure.yaml",
        "structure: bridge",
        "structure: brige",
        19,
        "scenarios.cross.structure",
        "no structure named `brige`",
    );
}

#[test]
fn unknown_cohort() {
    assert_error(
        "cohort.yaml",
        "cohort: walker",
        "cohort: walkr",
        20,
        "scenarios.cross.pedestrians.0.cohort",
        "no cohort named `walkr`",
    );
}

#[test]
fn grid_typo() {
    assert_error(
        "grid.yaml",
        "    mass: 75",
        "    mass: { gird: [70, 80] }",
        12,
        "cohorts.walker.mass",
        "unknown field `gird`",
    );
}

#[test]
fn bad_mode_shape_expression() {
    assert_error(
        "expr.yaml",
        "shape: { sine: { length: 40 } }",
        "shape: { expr: \"sin(k*x)\" }",
        8,
        "structures.bridge.modes.0.shape",
        "unknown name `k`",
    );
}

#[test]
fn unknown_law_name() {
    assert_error(
        "law.yaml",
        "dlf: [0.4]",
        "dlf: young-2010",
        16,
        "cohorts.walker.dlf.law",
        "unknown name `young-2010`",
    );
}

#[test]
fn unknown_case_column() {
    let text = format!(
        "{BASE}cases:\n  columns: [cohorts.walker.weight]\n  rows:\n    - {{ label: a, values: [70] }}\n"
    );
    assert_located(
        &text,
        "case.yaml",
        22,
        "cohorts.walker.weight",
        "names no parameter of the study",
    );
}

#[test]
fn missing_file() {
    let out = Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(["validate", "no/such/study.yaml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/study.yaml"));
}

#[test]
fn unknown_name_in_value_expression() {
    assert_error(
        "value-expr.yaml",
        "    speed: 1.5",
        "    speed: { expr: \"0.8 * v_exp\" }",
        14,
        "cohorts.walker.speed",
        "`v_exp` names no value of the study",
    );
}

#[test]
fn expressions_in_a_cycle() {
    let text = BASE
        .replacen("    mass: 75", "    mass: { expr: \"50 * speed\" }", 1)
        .replacen("    speed: 1.5", "    speed: { expr: \"mass / 50\" }", 1);
    assert_located(&text, "cycle.yaml", 12, "cohorts.walker.mass", "cycle");
}

#[test]
fn correlation_of_a_fixed_value() {
    let text = format!(
        "{BASE}correlations:\n  - {{ between: [cohorts.walker.mass, cohorts.walker.speed], rho: 0.5 }}\n"
    );
    assert_located(
        &text,
        "corr.yaml",
        22,
        "correlations.0.between.0",
        "give it a distribution",
    );
}

/// A parse error inside a scenario names the scenario as later errors do (not its index).
#[test]
fn random_draw_of_a_whole_number_key() {
    assert_error(
        "count.yaml",
        "pedestrians: [{ cohort: walker }]",
        "pedestrians: [{ cohort: walker, count: { uniform: [1, 4] } }]",
        20,
        "scenarios.cross.pedestrians.0.count",
        "use grid or choice",
    );
}

#[test]
fn integrator_for_another_model() {
    assert_error(
        "ab4.yaml",
        "solver: { dt: 0.001 }",
        "solver: { dt: 0.001, integrator: ab4 }",
        3,
        "solver.integrator",
        "integrator `ab4` does not apply to the moving-force and SMD pedestrians of scenario `cross`",
    );
    let bipedal = BASE
        .replacen(
            "solver: { dt: 0.001 }",
            "solver: { dt: 0.001, integrator: exact }",
            1,
        )
        .replacen(
            "    model: { moving_force: {} }\n    dlf: [0.4]",
            "    model: { bipedal: { dof: 1, law: ruiz-2022 } }",
            1,
        );
    assert_located(
        &bipedal,
        "exact.yaml",
        3,
        "solver.integrator",
        "integrator `exact` does not apply to the bipedal pedestrians of scenario `cross`",
    );
}

/// A bad value in a cases CSV is pointed at in the CSV: file, line, column, key and the case.
#[test]
fn bad_value_in_cases_csv() {
    let dir = std::env::temp_dir().join(format!("stride-cli-errors-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("cases.csv"),
        "label,cohorts.walker.mass,cohorts.walker.speed\nlight,60,1.4\nheavy,ninety,1.5\n",
    )
    .unwrap();
    let study = dir.join("csv.yaml");
    std::fs::write(&study, format!("{BASE}cases:\n  csv: cases.csv\n")).unwrap();
    let Outcome { code, stderr } = validate_file(&study);
    assert_eq!(code, 2, "{stderr}");
    for says in [
        "cases.csv:3:7",
        "key: cohorts.walker.mass",
        "case value `ninety`",
        "(case `heavy`)",
        "heavy,ninety,1.5",
    ] {
        assert!(stderr.contains(says), "no `{says}` in\n{stderr}");
    }
    std::fs::write(
        dir.join("cases.csv"),
        "label,cohorts.walker.mass,cohorts.walker.weight\nlight,60,1\n",
    )
    .unwrap();
    let Outcome { stderr, .. } = validate_file(&study);
    assert!(
        stderr.contains("cases.csv:1:27") && stderr.contains("names no parameter"),
        "{stderr}"
    );
}

#[test]
fn case_column_on_an_expression() {
    let text = format!(
        "{}cases:\n  columns: [cohorts.walker.speed]\n  rows:\n    - {{ label: a, values: [1.2] }}\n",
        BASE.replacen(
            "speed: 1.5",
            "speed: { expr: \"0.75 * step_frequency\" }",
            1
        )
    );
    assert_located(
        &text,
        "case-expr.yaml",
        22,
        "cohorts.walker.speed",
        "this key is an expression",
    );
}

/// `stride ARGS` with its stdout a pipe whose reading end is closed at once, as
/// `stride … | head -0` does: the exit code and stderr.
fn with_closed_stdout(args: &[&std::ffi::OsStr]) -> Outcome {
    let mut child = Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    Outcome {
        code: out.status.code().unwrap_or(-1),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Item 10 of issue 10: every subcommand exits quietly, with its own code (0 here), when
/// the reader of its output has gone.
#[test]
fn a_closed_pipe_is_not_a_panic() {
    let dir = std::env::temp_dir().join(format!("stride-cli-pipe-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let study = dir.join("pipe.yaml");
    let expect = "expect:\n  - { scenario: cross, metric: a_max_mid, value: 0, abs_tol: 1000 }\n";
    std::fs::write(
        &study,
        format!("{}{expect}", BASE.replacen("study: t", "study: pipe", 1)),
    )
    .unwrap();
    let out = dir.join("out");
    let (s, o) = (study.as_os_str(), out.as_os_str());
    let merged = out.join("pipe");
    let cases: [(&str, Vec<&std::ffi::OsStr>); 6] = [
        ("validate", vec!["validate".as_ref(), s]),
        ("schema", vec!["schema".as_ref()]),
        ("expand", vec!["expand".as_ref(), s]),
        ("run", vec!["run".as_ref(), s, "-o".as_ref(), o]),
        ("merge", vec!["merge".as_ref(), merged.as_os_str()]),
        ("check", vec!["check".as_ref(), s, "-o".as_ref(), o]),
    ];
    for (name, args) in cases {
        let r = with_closed_stdout(&args);
        assert!(
            !r.stderr.contains("panicked"),
            "stride {name} panicked:\n{}",
            r.stderr
        );
        assert_eq!(r.code, 0, "stride {name}: {}", r.stderr);
        assert!(r.stderr.is_empty(), "stride {name} said:\n{}", r.stderr);
    }
}

/// Item 13 of issue 10: the YAML reader's refusals in stride's words, located, with the key
/// path (a missing key: its mapping's path and its name).
#[test]
fn yaml_refusals_in_strides_words() {
    let twice = format!("{BASE}seed: 2\n");
    assert_located(&twice, "twice.yaml", 21, "seed", "`seed` is written twice");
    let o = validate(&twice, "twice.yaml");
    assert!(!o.stderr.contains("DuplicateKeyPolicy"), "{}", o.stderr);
    let no_structure = BASE.replacen("    structure: bridge\n", "", 1);
    assert_located(
        &no_structure,
        "no-structure.yaml",
        18,
        "scenarios.cross.structure",
        "missing key `structure`",
    );
    let no_name = BASE.replacen("study: t\n", "", 1);
    assert_located(&no_name, "no-name.yaml", 1, "study", "missing key `study`");
    assert_located("[\n", "bracket.yaml", 1, "(top level)", "unclosed bracket");
}
