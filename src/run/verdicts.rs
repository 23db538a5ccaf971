//! Guideline runs (a scenario's `guideline:`): the procedure on every mode, its inputs,
//! the governing response and the verdict, as columns of the run row; and the verdict table
//! (`verdicts.parquet`, the terminal lines) read back from those rows.

use crate::guideline::{Limit, LoadInputs, ModeResult, Procedure, assess, verdicts};
use crate::metrics::structural::{ComfortClass, UkNaFactors};
use crate::output::{ColumnType, Row, Schema, Value};
use crate::structure::Structure;
use crate::study::names::Named;
use crate::study::spec::ScenarioSpec;
use crate::study::{RunPlan, Study, guideline};

/// Per-mode input columns of a guideline run, `<name>_mode<i>` (1-based), with their units.
const MODE_COLUMNS: [(&str, ColumnType); 10] = [
    ("setra_range", ColumnType::U32),
    ("hivoss_critical", ColumnType::Bool),
    ("guideline_n", ColumnType::F64),
    ("guideline_n_eq", ColumnType::F64),
    ("guideline_psi", ColumnType::F64),
    ("guideline_load", ColumnType::F64),
    ("guideline_k", ColumnType::F64),
    ("guideline_gamma", ColumnType::F64),
    ("guideline_lambda", ColumnType::F64),
    ("guideline_s_eff", ColumnType::F64),
];

/// Per-point columns besides `a_max_<point>` and `comfort_<point>`.
const POINT_COLUMNS: [(&str, ColumnType); 4] = [
    ("guideline_mode", ColumnType::U32),
    ("guideline_build_up", ColumnType::F64),
    ("guideline_pass", ColumnType::Bool),
    ("guideline_margin", ColumnType::F64),
];

/// The `runs/` columns guideline scenarios add (none when the study has no guideline).
pub fn runs_columns(study: &Study) -> Schema {
    let guided: Vec<&ScenarioSpec> = study
        .spec
        .scenarios
        .iter()
        .filter(|s| s.guideline.is_some())
        .collect();
    if guided.is_empty() {
        return Schema::new();
    }
    let modes = guided
        .iter()
        .filter_map(|s| study.spec.structures.get(&s.structure.value))
        .map(|s| s.modes.len())
        .max()
        .unwrap_or(0);
    let mut s: Schema = vec![
        ("guideline_procedure".into(), ColumnType::Str),
        ("guideline_class".into(), ColumnType::Str),
        ("guideline_load_case".into(), ColumnType::Str),
        ("guideline_limit".into(), ColumnType::F64),
    ];
    for i in 1..=modes {
        for (name, t) in MODE_COLUMNS {
            s.push((format!("{name}_mode{i}"), t));
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    for sc in &guided {
        for point in study.spec.structures[&sc.structure.value].points.keys() {
            if seen.insert(point.clone()) {
                for (name, t) in POINT_COLUMNS {
                    s.push((format!("{name}_{point}"), t));
                }
            }
        }
    }
    s
}

/// The inputs of one mode's load as (n, n′, Ψ, load, k, γ, λ, S_eff); None where the load
/// has no such input.
fn inputs(load: &Option<LoadInputs>) -> [Option<f64>; 8] {
    match load {
        Some(LoadInputs::Crowd(c)) => [
            Some(c.n),
            Some(c.n_eq_per_m2),
            Some(c.psi),
            Some(c.load_n_per_m2),
            None,
            None,
            None,
            None,
        ],
        Some(LoadInputs::Group(g)) => [
            Some(f64::from(g.n)),
            None,
            None,
            Some(g.amplitude_n),
            Some(g.k),
            Some(g.gamma),
            None,
            Some(g.s_eff_m),
        ],
        Some(LoadInputs::UkCrowd(c)) => [
            Some(c.n),
            None,
            None,
            Some(c.load_n_per_m2),
            Some(c.k),
            Some(c.gamma),
            Some(c.lambda),
            Some(c.s_eff_m),
        ],
        None => [None; 8],
    }
}

/// Solve a guideline scenario's run on `structure`: the row's metric columns and warnings.
pub fn run_row(
    study: &Study,
    plan: &RunPlan,
    scenario: &ScenarioSpec,
    structure: &Structure,
    uk: Option<&UkNaFactors>,
) -> Result<Row, String> {
    let g = scenario
        .guideline
        .as_ref()
        .ok_or("not a guideline scenario")?;
    // The build-up runs RK4 (`guideline::time_domain_peaks`): at 1 ms unless the study sets dt.
    let dt_s = study.spec.solver.dt.as_ref().map_or_else(
        || crate::solver::modal::SolverSettings::default().dt_s,
        |d| d.get(&plan.picks),
    );
    let (request, comfort) = guideline::request(g, &plan.picks, dt_s);
    let key = format!("scenarios.{}.guideline", scenario.name.value);
    let modes = assess(structure, &request).map_err(|e| format!("`{key}`: {e}"))?;
    let limit = match (request.procedure, uk) {
        (Procedure::UkNa2008, Some(u)) => Limit::UkNa(u.limit_mps2()),
        (Procedure::UkNa2008, None) => {
            return Err(format!(
                "`{key}`: the UK NA verdict needs the structure's `uk_na` factors"
            ));
        }
        _ => Limit::Comfort(comfort),
    };
    let mut row: Row = vec![
        (
            "guideline_procedure".into(),
            Value::Str(request.procedure.name().into()),
        ),
        (
            "guideline_class".into(),
            Value::Str(request.class.name().into()),
        ),
        (
            "guideline_load_case".into(),
            Value::Str(match request.procedure {
                Procedure::UkNa2008 => request.load.name().into(),
                _ => "equivalent_crowd".into(),
            }),
        ),
        ("guideline_limit".into(), Value::F64(limit.value_mps2())),
    ];
    let warnings: Vec<String> = modes.iter().flat_map(|m| m.warnings(&request)).collect();
    if !warnings.is_empty() {
        row.push(("warnings".into(), Value::Str(warnings.join("; "))));
    }
    for m in &modes {
        mode_columns(&mut row, m);
    }
    for ((p, point), v) in
        structure
            .points
            .iter()
            .enumerate()
            .zip(verdicts(&modes, structure.points.len(), limit))
    {
        let Some((mode, v)) = v else { continue };
        let name = &point.name;
        row.push((format!("a_max_{name}"), Value::F64(v.a_max_mps2)));
        row.push((
            format!("comfort_{name}"),
            Value::Str(ComfortClass::from_peak(v.a_max_mps2).name().into()),
        ));
        row.push((
            format!("guideline_mode_{name}"),
            Value::U32(mode as u32 + 1),
        ));
        if let Some(b) = modes[mode].build_up_mps2.get(p) {
            row.push((format!("guideline_build_up_{name}"), Value::F64(*b)));
        }
        row.push((format!("guideline_pass_{name}"), Value::Bool(v.pass)));
        row.push((format!("guideline_margin_{name}"), Value::F64(v.margin)));
    }
    Ok(row)
}

fn mode_columns(row: &mut Row, m: &ModeResult) {
    let i = m.mode + 1;
    row.push((
        format!("setra_range_mode{i}"),
        Value::U32(m.setra_range.number()),
    ));
    row.push((
        format!("hivoss_critical_mode{i}"),
        Value::Bool(m.hivoss_critical),
    ));
    for ((name, _), v) in MODE_COLUMNS[2..].iter().zip(inputs(&m.load)) {
        if let Some(v) = v {
            row.push((format!("{name}_mode{i}"), Value::F64(v)));
        }
    }
}

/// `verdicts.parquet`: one row per guideline run and response point.
pub const FILE: &str = "verdicts.parquet";

/// Columns of `verdicts.parquet`.
fn verdicts_schema() -> Schema {
    use ColumnType::*;
    [
        ("structure", Str),
        ("scenario", Str),
        ("run_id", Str),
        ("procedure", Str),
        ("class", Str),
        ("load", Str),
        ("point", Str),
        ("mode", U32),
        ("frequency", F64),
        ("a_max", F64),
        ("limit", F64),
        ("pass", Bool),
        ("margin", F64),
        ("k", F64),
        ("gamma", F64),
    ]
    .into_iter()
    .map(|(n, t)| (n.to_string(), t))
    .collect()
}

/// The verdict table of a study's runs (None when it has no guideline scenario, and then the
/// runs, which `runs` reads, are not read at all): per structure × procedure × class × load and
/// response point, the governing mode, its peak, the limit, pass/fail and the margin, with the
/// UK NA k and γ used.
pub fn table(
    study: &Study,
    runs: impl FnOnce() -> std::io::Result<crate::output::Table>,
) -> std::io::Result<Option<crate::output::Table>> {
    if study.spec.scenarios.iter().all(|s| s.guideline.is_none()) {
        return Ok(None);
    }
    let runs = &runs()?;
    let mut out = crate::output::Table::with_schema(&verdicts_schema());
    let cell = |col: &str, r: usize| runs.column(col).and_then(|c| c[r].clone());
    for r in 0..runs.len() {
        let Some(Value::Str(scenario)) = cell("scenario", r) else {
            continue;
        };
        let Some(sc) = study
            .spec
            .scenarios
            .iter()
            .find(|s| s.name.value == scenario)
        else {
            continue;
        };
        if sc.guideline.is_none() || cell("status", r) != Some(Value::Str("ok".into())) {
            continue;
        }
        let structure = &sc.structure.value;
        for point in study.spec.structures[structure].points.keys() {
            let Some(Value::U32(mode)) = cell(&format!("guideline_mode_{point}"), r) else {
                continue;
            };
            let mut row: Row = vec![
                ("structure".into(), Value::Str(structure.clone())),
                ("scenario".into(), Value::Str(scenario.clone())),
                ("point".into(), Value::Str(point.clone())),
                ("mode".into(), Value::U32(mode)),
            ];
            let from = [
                ("run_id", "run_id".to_string()),
                ("procedure", "guideline_procedure".into()),
                ("class", "guideline_class".into()),
                ("load", "guideline_load_case".into()),
                ("a_max", format!("a_max_{point}")),
                ("limit", "guideline_limit".into()),
                ("pass", format!("guideline_pass_{point}")),
                ("margin", format!("guideline_margin_{point}")),
                ("k", format!("guideline_k_mode{mode}")),
                ("gamma", format!("guideline_gamma_mode{mode}")),
            ];
            for (name, col) in from {
                if let Some(v) = cell(&col, r) {
                    row.push((name.into(), v));
                }
            }
            let modes = &study.spec.structures[structure].modes;
            if let Some(m) = modes.get((mode as usize).wrapping_sub(1))
                && let Some(f) = m.frequency.as_fixed()
            {
                row.push(("frequency".into(), Value::F64(*f)));
            }
            out.push(row);
        }
    }
    Ok(Some(out))
}

/// The verdict table on the terminal, in `stride check` style.
pub fn render(t: &crate::output::Table) -> String {
    let text = |col: &str, r: usize| match t.column(col).and_then(|c| c[r].clone()) {
        Some(Value::Str(s)) => s,
        Some(Value::F64(v)) => format!("{v:.4}"),
        Some(Value::U32(v)) => v.to_string(),
        Some(Value::Bool(b)) => if b { "pass" } else { "FAIL" }.into(),
        _ => "-".into(),
    };
    let cols = [
        "pass",
        "structure",
        "procedure",
        "class",
        "load",
        "point",
        "mode",
        "a_max",
        "limit",
        "margin",
        "k",
        "gamma",
    ];
    let rows: Vec<Vec<String>> = std::iter::once(
        cols.map(|c| {
            if c == "pass" {
                String::new()
            } else {
                c.to_string()
            }
        })
        .to_vec(),
    )
    .chain((0..t.len()).map(|r| cols.iter().map(|c| text(c, r)).collect()))
    .collect();
    let mut width = vec![0usize; cols.len()];
    for row in &rows {
        for (w, c) in width.iter_mut().zip(row) {
            *w = (*w).max(c.chars().count());
        }
    }
    let mut out = String::from("verdicts (a_max and limit in m/s², margin = 1 − a_max / limit)\n");
    for row in &rows {
        let mut l = String::from(" ");
        for (i, (c, w)) in row.iter().zip(&width).enumerate() {
            let pad = " ".repeat(w - c.chars().count());
            l += &if i >= 6 {
                format!(" {pad}{c}")
            } else {
                format!(" {c}{pad}")
            };
        }
        out += l.trim_end();
        out.push('\n');
    }
    let fails = (0..t.len())
        .filter(|&r| t.column("pass").and_then(|c| c[r].clone()) == Some(Value::Bool(false)))
        .count();
    out += &format!("  {} of {} verdict(s) pass\n", t.len() - fails, t.len());
    out
}
