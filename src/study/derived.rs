//! `derived:` per-run metrics written as expressions of the run's own metrics and inputs,
//! e.g. Table A.1's DLF1 error of a model against the measured value of its crossing:
//! `dlf1_err_pct: { pedestrian: 0, expr: "round(100 * (dlf1 - dlf1_exp) / dlf1_exp)" }`.
//! Each becomes a `runs/` column, so a published column of a table is reproduced as a
//! column, not left to a script after the run.
//!
//! A plain name is a metric of pedestrian `pedestrian` (the `pedestrians` columns below),
//! else a numeric `runs/` column of the run: a varying input by its dotted path (a case
//! column by its header) or a structure metric (`a_max_<point>`, …). `{name}` in braces is
//! always the `runs/` column, for a case column that shares a pedestrian metric's name.
//!
//! Its companion is `expect: { value: { column: NAME } }`, which compares each case row with
//! that row's own published value (checked here at load: a case column, `rows` in range).

use super::Study;
use super::StudyError;
use super::spec::{ExpectSpec, ExpectValue, StudySpec, loc_of};
use crate::structure::expr::Expr;
use schemars::JsonSchema;
use serde::Deserialize;
use serde_saphyr::Spanned;
use std::collections::BTreeMap;

/// One derived metric as written.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DerivedSpec {
    /// The expression (the grammar of `expr` scalars) of the run's metrics and inputs.
    #[schemars(with = "String")]
    pub expr: Spanned<String>,
    /// The pedestrian (index in the run) whose `pedestrians` columns plain names read.
    #[serde(default)]
    pub pedestrian: Option<u32>,
}

/// The numeric `pedestrians` columns a derived metric may read (`run::pipeline` writes them).
pub const PEDESTRIAN_METRICS: &[&str] = &[
    "enter_at",
    "phase0",
    "mass",
    "fs",
    "v",
    "step_length",
    "dlf1",
    "dlf2",
    "dlf3",
    "dlf4",
    "grf_max",
    "ds_duration",
    "td_phase",
    "steps",
    "theta0",
    "zdot0",
    "xdot0",
    "e0",
    "smd_mass",
    "smd_stiffness",
    "smd_damping",
    "body_a_max",
];

/// Where a name of a derived metric takes its value in a run.
#[derive(Clone, Debug, PartialEq)]
pub enum Input {
    /// A column of the metric's pedestrian row.
    Pedestrian(String),
    /// A column of the run's `runs/` row.
    Run(String),
}

/// A compiled derived metric: its column, expression and the value of each of its names.
#[derive(Clone, Debug)]
pub struct Derived {
    /// The `runs/` column it fills.
    pub name: String,
    /// Pedestrian index of its pedestrian metrics.
    pub pedestrian: Option<u32>,
    /// Where each name of the expression is read, in the expression's order.
    pub inputs: Vec<Input>,
    expr: Expr,
}

impl Derived {
    /// The value from the value of each input, by its position in [`Derived::inputs`] (None
    /// when one is missing or the result is not finite: the column is then null for that run).
    pub fn eval(&self, value: impl Fn(usize) -> Option<f64>) -> Option<f64> {
        let vars: Option<Vec<f64>> = (0..self.inputs.len()).map(value).collect();
        vars.map(|v| self.expr.eval(&v)).filter(|v| v.is_finite())
    }
}

/// The numeric `runs/` columns of the study a derived metric may read: every numeric varying
/// input and the structure metrics of the response points the scenarios' structures have.
fn run_columns(study: &Study) -> Vec<String> {
    let mut out: Vec<String> = study
        .slots
        .iter()
        .filter(|s| s.variation.is_numeric())
        .map(|s| s.path.clone())
        .collect();
    for sc in &study.spec.scenarios {
        let Some(st) = study.spec.structures.get(&sc.structure.value) else {
            continue;
        };
        if st.uk_na.is_some() {
            out.push("uk_na_limit".into());
        }
        for p in st.points.keys() {
            out.extend(["a_max_", "a_rms_", "a_rms_1s_max_"].map(|m| format!("{m}{p}")));
        }
    }
    out.sort();
    out.dedup();
    out
}

/// The `runs/` columns that are not numeric inputs or metrics: identity, status, every
/// input by its path, and the families of the structure and guideline columns.
fn taken(study: &Study, name: &str) -> bool {
    const FIXED: [&str; 9] = [
        "run_id",
        "scenario",
        "sample",
        "seed",
        "case",
        "case_label",
        "status",
        "error",
        "warnings",
    ];
    const FAMILIES: [&str; 7] = [
        "a_max_",
        "a_rms_",
        "comfort_",
        "uk_na_",
        "guideline_",
        "setra_",
        "hivoss_",
    ];
    FIXED.contains(&name)
        || FAMILIES.iter().any(|f| name.starts_with(f))
        || study.slots.iter().any(|s| s.path == name)
}

/// Whether some derived metric reads the name `column` (a case column that sets no key
/// then counts as used).
pub(super) fn reads_column(derived: &BTreeMap<String, DerivedSpec>, column: &str) -> bool {
    derived.values().any(|d| {
        Expr::parse(&d.expr.value).is_ok_and(|e| {
            e.names()
                .iter()
                .any(|n| n.trim_start_matches('{').trim_end_matches('}') == column)
        })
    })
}

/// Compile the study's derived metrics, in their order; an unknown name, a name clash with
/// another `runs/` column or an expression that does not parse is a located error.
pub fn compile(study: &Study) -> Result<Vec<Derived>, StudyError> {
    let columns = run_columns(study);
    let mut out: Vec<Derived> = Vec::new();
    for (name, d) in &study.spec.derived {
        let key = format!("derived.{name}");
        let at = loc_of(&d.expr);
        if taken(study, name) || columns.contains(name) || out.iter().any(|o| &o.name == name) {
            return Err(study
                .error(at, &key, format!("`{name}` is already a column of `runs`"))
                .help("give the derived metric a name of its own, e.g. `dlf1_err_pct`"));
        }
        let expr = Expr::parse(&d.expr.value).map_err(|e| {
            study.error(
                at,
                &format!("{key}.expr"),
                format!("cannot parse expression `{}`: {e}", d.expr.value),
            )
        })?;
        let inputs = expr
            .names()
            .iter()
            .map(|n| resolve(n, d.pedestrian.is_some(), &columns))
            .collect::<Result<Vec<_>, String>>()
            .map_err(|msg| {
                study
                    .error(at, &format!("{key}.expr"), msg)
                    .help(format!(
                        "with `pedestrian:` a plain name may be a pedestrian metric ({}); any name may be a numeric runs column: {}",
                        PEDESTRIAN_METRICS.join(", "),
                        columns.join(", ")
                    ))
            })?;
        out.push(Derived {
            name: name.clone(),
            pedestrian: d.pedestrian,
            inputs,
            expr,
        });
    }
    Ok(out)
}

/// Where `name` (as the expression writes it) is read.
fn resolve(name: &str, pedestrian: bool, columns: &[String]) -> Result<Input, String> {
    if let Some(inner) = name.strip_prefix('{') {
        let inner = inner.trim_end_matches('}');
        return if columns.iter().any(|c| c == inner) {
            Ok(Input::Run(inner.into()))
        } else {
            Err(format!("`{inner}` is no numeric column of `runs`"))
        };
    }
    if pedestrian && PEDESTRIAN_METRICS.contains(&name) {
        return Ok(Input::Pedestrian(name.into()));
    }
    if columns.iter().any(|c| c == name) {
        return Ok(Input::Run(name.into()));
    }
    Err(if !pedestrian && PEDESTRIAN_METRICS.contains(&name) {
        format!("`{name}` is a pedestrian metric: say whose with `pedestrian: 0`")
    } else {
        format!("`{name}` names no metric or input of the run")
    })
}

/// Whether an expectation reads case column `column` as its per-row value.
pub(super) fn expect_reads_column(expect: &[ExpectSpec], column: &str) -> bool {
    expect
        .iter()
        .any(|e| matches!(&e.value, ExpectValue::Column { column: c } if c.value == column))
}

/// Every `value: { column }` expectation's `rows` is between 1 and the number of case rows;
/// `rows` without a column is refused.
pub fn check_expectations(study: &Study) -> Result<(), StudyError> {
    for (i, e) in study.spec.expect.iter().enumerate() {
        let key = format!("expect.{i}");
        if let ExpectValue::Num(_) = e.value {
            if e.rows.is_some() {
                return Err(study
                    .error(loc_of(&e.metric), &format!("{key}.rows"), "`rows` counts case rows of a `value: { column }` expectation, and this one has one value")
                    .help("compare each case row with its own value: `value: { column: NAME }`"));
            }
            continue;
        }
        let Some(cases) = &study.cases else {
            continue;
        };
        let n = cases.labels.len();
        if let Some(r) = e.rows
            && (r == 0 || r as usize > n)
        {
            return Err(study.error(
                loc_of(&e.metric),
                &format!("{key}.rows"),
                format!("`rows: {r}` must be between 1 and the {n} case rows"),
            ));
        }
    }
    Ok(())
}

/// Every `value: { column }` expectation names a column of the cases `columns` (checked
/// before unused case columns are, so that a misspelt column is named as such).
pub(super) fn check_expect_columns(
    spec: &StudySpec,
    columns: &[String],
) -> Result<(), (super::Loc, String, String)> {
    for (i, e) in spec.expect.iter().enumerate() {
        let ExpectValue::Column { column } = &e.value else {
            continue;
        };
        if !columns.contains(&column.value) {
            let why = if spec.cases.is_none() {
                "`value: { column }` reads each case row's value, and the study has no `cases:`"
                    .to_string()
            } else {
                format!(
                    "the cases have no column `{}` (they have: {})",
                    column.value,
                    columns.join(", ")
                )
            };
            return Err((loc_of(column), format!("expect.{i}.value.column"), why));
        }
    }
    Ok(())
}
