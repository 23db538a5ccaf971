//! Issue 13, items 4 and 5: `guideline:` in a study, grid axes over class and load, the
//! verdict columns, and the located refusals of bad input.

use crate::cli_errors::assert_located;
use crate::runner::{stride, tmp, write_study};
use stride::output::{Value, read_dataset, read_parquet};

/// The 50 m deck of guideline_core, with a Sétra grid over classes and a UK NA scenario.
const STUDY: &str = r#"study: mc
seed: 1
solver: { dt: 0.001 }
structures:
  deck:
    length: 50.0
    modes:
      - { mass: 75000, frequency: 2.0, damping: 0.005, shape: { sine: { length: 50 } } }
    points: { mid: 25.0 }
    uk_na: { k1: 1.0, k2: 1.0, k3: 1.0 }
  ground: { surface: rigid }
cohorts:
  walker: { mass: 75, step_frequency: 2.0, speed: 1.5, model: { moving_force: {} }, dlf: [0.4] }
scenarios:
  - name: setra
    structure: deck
    guideline: { procedure: setra-2006, class: { grid: [i, ii] }, width: 3.0 }
  - name: uk
    structure: deck
    guideline: { procedure: uk-na-2008, class: c, load: { grid: [crowd, walkers] }, width: 3.0 }
"#;

fn f64_of(v: &Option<Value>) -> f64 {
    v.as_ref().and_then(Value::as_f64).expect("a number")
}

/// The class and load grid axes give one run each; a_max is the closed form of
/// guideline_core (Sétra I 5.385, II 1.988 m/s²; UK NA class C crowd 1.1131 m/s²), judged
/// against CL2 (1.0 m/s²) and Eq. 2 (1.0 m/s²), with the margin 1 − a/limit; the class C
/// walkers (0.344 m/s²) pass; the UK NA runs carry the k they used (0.997 at 2.0 Hz).
#[test]
fn guideline_grid_runs_and_verdict_columns() {
    let dir = tmp("guideline");
    let study = write_study(&dir, STUDY);
    let out = dir.join("out");
    let o = stride(
        &["run", study.to_str().unwrap(), "-o", out.to_str().unwrap()],
        64,
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("1 of 4 verdict(s) pass"), "{stdout}");
    assert!(stdout.contains("FAIL deck      setra-2006 ii"), "{stdout}");
    let runs = read_dataset(&out.join("mc").join("runs")).unwrap();
    assert_eq!(runs.len(), 4);
    let a: Vec<f64> = runs
        .column("a_max_mid")
        .unwrap()
        .iter()
        .map(f64_of)
        .collect();
    let want = [5.385, 1.988, 1.1131];
    for (got, want) in a.iter().zip(want) {
        assert!(((got - want) / want).abs() < 0.005, "a_max {got} vs {want}");
    }
    let pass: Vec<_> = runs.column("guideline_pass_mid").unwrap().to_vec();
    let fails = Some(Value::Bool(false));
    assert_eq!(
        pass,
        [fails.clone(), fails.clone(), fails, Some(Value::Bool(true))]
    );
    let margin = f64_of(&runs.column("guideline_margin_mid").unwrap()[1]);
    assert!((margin - (1.0 - a[1])).abs() < 1e-12);
    let k = &runs.column("guideline_k_mode1").unwrap()[2];
    assert_eq!(k, &Some(Value::F64(0.997)));
    let range = &runs.column("setra_range_mode1").unwrap()[0];
    assert_eq!(range, &Some(Value::U32(1)));
    let build_up = f64_of(&runs.column("guideline_build_up_mid").unwrap()[1]);
    assert!(
        ((build_up - a[1]) / a[1]).abs() < 0.002,
        "build-up {build_up}"
    );
}

fn refused(from: &str, to: &str, name: &str, line: u32, key: &str, says: &str) {
    assert!(STUDY.contains(from), "test setup: `{from}` not in STUDY");
    assert_located(&STUDY.replacen(from, to, 1), name, line, key, says);
}

#[test]
fn a_class_the_procedure_does_not_have_is_located() {
    refused(
        "class: { grid: [i, ii] }",
        "class: { grid: [i, tc3] }",
        "class.yaml",
        17,
        "scenarios.setra.guideline.class",
        "class `tc3` does not exist for `setra-2006`",
    );
}

#[test]
fn a_width_of_zero_is_located() {
    refused(
        "[i, ii] }, width: 3.0",
        "[i, ii] }, width: 0",
        "width.yaml",
        17,
        "scenarios.setra.guideline.width",
        "a deck width must be > 0 m",
    );
}

#[test]
fn a_procedure_on_a_rigid_surface_is_located() {
    refused(
        "  - name: uk\n    structure: deck",
        "  - name: uk\n    structure: ground",
        "rigid.yaml",
        19,
        "scenarios.uk.structure",
        "is a surface with none",
    );
}

/// Item 4: `verdicts.parquet` holds one row per guideline run and point, listed in the
/// manifest, with the governing mode, peak, limit, verdict and margin.
#[test]
fn verdicts_parquet() {
    let dir = tmp("verdicts");
    let study = write_study(&dir, STUDY);
    let out = dir.join("out");
    let o = stride(
        &["run", study.to_str().unwrap(), "-o", out.to_str().unwrap()],
        64,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = read_parquet(&out.join("mc").join("verdicts.parquet")).unwrap();
    assert_eq!(v.len(), 4);
    let pass: Vec<_> = v.column("pass").unwrap().to_vec();
    assert_eq!(pass[3], Some(Value::Bool(true)));
    assert_eq!(v.column("mode").unwrap()[0], Some(Value::U32(1)));
    assert_eq!(v.column("limit").unwrap()[2], Some(Value::F64(1.0)));
    let manifest = std::fs::read_to_string(out.join("mc").join("manifest.json")).unwrap();
    assert!(manifest.contains("verdicts.parquet"));
}

/// Item 5: the procedure, the class and the width as axes. No class name belongs to two
/// procedures, so procedure and class vary together as `cases:` rows (paired row by row, not
/// crossed), and the width is a grid over them: 3 rows × 2 widths = 6 runs, each the closed
/// form of its own procedure, class and width (Sétra II, HiVoSS TC3, UK NA class C crowd).
#[test]
fn procedure_class_and_width_are_axes() {
    let study = r#"study: axes
seed: 1
solver: { dt: 0.001 }
structures:
  deck:
    length: 50.0
    modes:
      - { mass: 75000, frequency: 2.0, damping: 0.005, shape: { sine: { length: 50 } } }
    points: { mid: 25.0 }
    uk_na: { k1: 1.0, k2: 1.0, k3: 1.0 }
cohorts: {}
scenarios:
  - name: code
    structure: deck
    guideline: { procedure: setra-2006, class: ii, width: { grid: [2.0, 3.0] } }
cases:
  columns: [scenarios.code.guideline.procedure, scenarios.code.guideline.class]
  rows:
    - { label: setra, values: [setra-2006, ii] }
    - { label: hivoss, values: [hivoss-2008, tc3] }
    - { label: uk, values: [uk-na-2008, c] }
"#;
    let dir = tmp("guideline-axes");
    let path = write_study(&dir, study);
    let out = dir.join("out");
    let o = stride(
        &["run", path.to_str().unwrap(), "-o", out.to_str().unwrap()],
        64,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let runs = read_dataset(&out.join("axes").join("runs")).unwrap();
    assert_eq!(runs.len(), 6);
    let text = |col: &str, r: usize| match &runs.column(col).unwrap()[r] {
        Some(Value::Str(s)) => s.clone(),
        v => panic!("{col}: {v:?}"),
    };
    // (procedure, class, width) → a_max by hand: Sétra II n′ = 10.8 √(0.005 · 0.8 S) / S,
    // HiVoSS TC3 the same at 0.5 P/m², a = 280 n′ b (2L/π) / (2 ξ m); UK NA class C crowd
    // a = 1.8 (280 / A) 0.997 √(γ N / λ) b (2L/π) / (2 ξ m), γ = 0.23 · 2π · 0.005 / 0.2,
    // λ = 2/π, N = 0.8 A.
    let two_l_pi = 100.0 / std::f64::consts::PI;
    let eq7 = |d: f64, b: f64| {
        let area = 50.0 * b;
        280.0 * 10.8 * (0.005 * d * area).sqrt() / area * b * two_l_pi / 750.0
    };
    let uk = |b: f64| {
        let area = 50.0 * b;
        let gamma = 0.23 * std::f64::consts::TAU * 0.005 / 0.2;
        1.8 * 280.0 / area
            * 0.997
            * (gamma * 0.8 * area / (2.0 / std::f64::consts::PI)).sqrt()
            * b
            * two_l_pi
            / 750.0
    };
    let mut seen = Vec::new();
    for r in 0..runs.len() {
        let (p, c) = (text("guideline_procedure", r), text("guideline_class", r));
        let b = f64_of(&runs.column("scenarios.code.guideline.width").unwrap()[r]);
        let want = match (p.as_str(), c.as_str()) {
            ("setra-2006", "ii") => eq7(0.8, b),
            ("hivoss-2008", "tc3") => eq7(0.5, b),
            ("uk-na-2008", "c") => uk(b),
            other => panic!("a run of {other:?}: procedure and class crossed"),
        };
        let got = f64_of(&runs.column("a_max_mid").unwrap()[r]);
        assert!(
            ((got - want) / want).abs() < 1e-3,
            "{p} {c} b = {b}: {got} vs {want}"
        );
        seen.push((p, c, b.to_bits()));
    }
    seen.sort();
    seen.dedup();
    assert_eq!(seen.len(), 6, "every row × width once: {seen:?}");
}
