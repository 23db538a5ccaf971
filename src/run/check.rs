//! `stride check`: compare a study's results with the published values of its `expect:`
//! list and render a table of expected vs got with sources.

use crate::output::{Table, Value};
use crate::study::Study;
use crate::study::spec::{CellSpec, ExpectSpec, ExpectValue};
use crate::study::statistic::Statistic;
use crate::study::visit::cell_text;
use std::collections::HashSet;

/// One expectation's outcome.
#[derive(Clone, Debug)]
pub struct CheckRow {
    /// Scenario name.
    pub scenario: String,
    /// Selection (case, grid coordinates, pedestrian) as text.
    pub selection: String,
    /// Metric column.
    pub metric: String,
    /// Published value.
    pub expected: f64,
    /// Mean over the matching ok runs, if any.
    pub got: Option<f64>,
    /// Matching runs.
    pub n: usize,
    /// Tolerance as text.
    pub tolerance: String,
    /// Where the value was published.
    pub source: String,
    /// Within tolerance.
    pub pass: bool,
    /// With `value: { column }`: each case row outside the tolerance, with its value and the
    /// published one.
    pub misses: Vec<String>,
}

fn matches_cell(v: Option<&Value>, c: &CellSpec) -> bool {
    match (v, c) {
        (Some(Value::Str(s)), CellSpec::Str(t)) => s == t,
        (Some(v), CellSpec::Num(x)) => v
            .as_f64()
            .is_some_and(|a| (a - x).abs() <= 1e-9 * x.abs().max(1.0)),
        _ => false,
    }
}

fn cell(t: &Table, col: &str, row: usize) -> Option<Value> {
    t.column(col).and_then(|c| c[row].clone())
}

fn selected_runs(e: &ExpectSpec, runs: &Table) -> Vec<usize> {
    (0..runs.len())
        .filter(
            |&r| matches!(cell(runs, "scenario", r), Some(Value::Str(s)) if s == e.scenario.value),
        )
        .filter(|&r| matches!(cell(runs, "status", r), Some(Value::Str(s)) if s == "ok"))
        .filter(|&r| match &e.case {
            None => true,
            Some(CellSpec::Num(i)) => cell(runs, "case", r).and_then(|v| v.as_f64()) == Some(*i),
            Some(c @ CellSpec::Str(_)) => matches_cell(cell(runs, "case_label", r).as_ref(), c),
        })
        .filter(|&r| {
            e.at.iter()
                .all(|(path, c)| matches_cell(cell(runs, path, r).as_ref(), c))
        })
        .collect()
}

/// The metric's values of the selected runs `rows` (runs rows), from `runs` or, for a
/// pedestrian, from `peds`.
fn metric_values(e: &ExpectSpec, rows: &[usize], runs: &Table, peds: &Table) -> Vec<f64> {
    match e.pedestrian {
        None => rows
            .iter()
            .filter_map(|&r| cell(runs, &e.metric.value, r).and_then(|v| v.as_f64()))
            .collect(),
        Some(p) => {
            let ids: HashSet<String> = rows
                .iter()
                .filter_map(|&r| match cell(runs, "run_id", r) {
                    Some(Value::Str(s)) => Some(s),
                    _ => None,
                })
                .collect();
            (0..peds.len())
                .filter(
                    |&r| matches!(cell(peds, "run_id", r), Some(Value::Str(s)) if ids.contains(&s)),
                )
                .filter(|&r| {
                    cell(peds, "pedestrian", r).and_then(|v| v.as_f64()) == Some(f64::from(p))
                })
                .filter_map(|r| cell(peds, &e.metric.value, r).and_then(|v| v.as_f64()))
                .collect()
        }
    }
}

/// The tolerance of `e` around the published `value`.
fn tolerance(e: &ExpectSpec, value: f64) -> f64 {
    e.abs_tol
        .unwrap_or(0.0)
        .max(e.rel_tol.unwrap_or(0.0) * value.abs())
}

/// Whether `got` is within the tolerance of `e` around `value`.
fn within(e: &ExpectSpec, got: f64, value: f64) -> bool {
    (got - value).abs() <= tolerance(e, value) + 1e-12
}

/// A `value: { column }` expectation: per case row of the selected runs (in case order), the
/// statistic of its runs against the row's own value of `column`. Gives the rows within
/// tolerance, the rows compared, and a line for each row that is not.
fn per_case(
    e: &ExpectSpec,
    column: &str,
    rows: &[usize],
    runs: &Table,
    peds: &Table,
) -> (usize, usize, Vec<String>) {
    let mut by_case: std::collections::BTreeMap<u64, Vec<usize>> = Default::default();
    for &r in rows {
        if let Some(c) = cell(runs, "case", r).and_then(|v| v.as_f64()) {
            by_case.entry(c as u64).or_default().push(r);
        }
    }
    let mut within_rows = 0;
    let mut misses = Vec::new();
    for group in by_case.values() {
        let label = match cell(runs, "case_label", group[0]) {
            Some(Value::Str(s)) => s,
            _ => String::new(),
        };
        let value = cell(runs, column, group[0]).and_then(|v| v.as_f64());
        let got = statistic(
            e.statistic.unwrap_or(Statistic::Mean),
            &metric_values(e, group, runs, peds),
        );
        match (got, value) {
            (Some(g), Some(v)) if within(e, g, v) => within_rows += 1,
            (g, v) => misses.push(format!(
                "{label}: {} against {}",
                g.map_or("no value".into(), |g| format!("{g:.4}")),
                v.map_or("no value".into(), |v| format!("{v}")),
            )),
        }
    }
    (within_rows, by_case.len(), misses)
}

/// Evaluate every expectation of the study against its `runs` and `pedestrians` tables.
pub fn compare(study: &Study, runs: &Table, peds: &Table) -> Vec<CheckRow> {
    study
        .spec
        .expect
        .iter()
        .map(|e| {
            let rows = selected_runs(e, runs);
            let (expected, got, n, pass, misses) = match &e.value {
                ExpectValue::Num(value) => {
                    let values = metric_values(e, &rows, runs, peds);
                    let got = statistic(e.statistic.unwrap_or(Statistic::Mean), &values);
                    let pass = got.is_some_and(|g| within(e, g, *value));
                    (*value, got, values.len(), pass, Vec::new())
                }
                ExpectValue::Column { column } => {
                    let (ok, n, misses) = per_case(e, &column.value, &rows, runs, peds);
                    let wanted = e.rows.map_or(n, |r| r as usize);
                    let got = (n > 0).then_some(ok as f64);
                    (wanted as f64, got, n, n > 0 && ok >= wanted, misses)
                }
            };
            let mut sel: Vec<String> = Vec::new();
            if let Some(c) = &e.case {
                sel.push(format!("case {}", cell_text(c)));
            }
            sel.extend(
                e.at.iter().map(|(k, v)| {
                    format!("{}={}", k.rsplit('.').next().unwrap_or(k), cell_text(v))
                }),
            );
            if let Some(p) = e.pedestrian {
                sel.push(format!("ped {p}"));
            }
            let mut tolerance = match (e.rel_tol, e.abs_tol) {
                (Some(r), None) => format!("±{:.0}%", r * 100.0),
                (None, Some(a)) => format!("±{a}"),
                (Some(r), Some(a)) => format!("±max({:.0}%, {a})", r * 100.0),
                (None, None) => "exact".into(),
            };
            let mut metric = match &e.statistic {
                Some(s) if *s != Statistic::Mean => format!("{} ({s:?})", e.metric.value),
                _ => e.metric.value.clone(),
            };
            if let ExpectValue::Column { column } = &e.value {
                metric = format!("{metric} = {}: rows within", column.value);
                tolerance += " a row";
            }
            CheckRow {
                scenario: e.scenario.value.clone(),
                selection: sel.join(" "),
                metric,
                expected,
                got,
                n,
                tolerance,
                source: e.source.clone().unwrap_or_default(),
                pass,
                misses,
            }
        })
        .collect()
}

/// `statistic` of `values` (None when there are none); the mean in the runs' order, as
/// before statistics existed.
pub fn statistic(statistic: Statistic, values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let n = values.len() as f64;
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let q = |p: f64| crate::output::summary::quantile(&sorted, p);
    Some(match statistic {
        Statistic::Mean => values.iter().sum::<f64>() / n,
        Statistic::Min => q(0.0),
        Statistic::Max => q(1.0),
        Statistic::Quantile(p) => q(p),
        Statistic::Exceed(limit) => values.iter().filter(|v| **v > limit).count() as f64 / n,
    })
}

/// A plain-text table of the comparison.
pub fn render(study: &Study, rows: &[CheckRow]) -> String {
    let cells: Vec<[String; 9]> = rows
        .iter()
        .map(|r| {
            let (got, diff) = match r.got {
                Some(g) => (
                    format!("{g:.4}"),
                    format!(
                        "{:+.1}%",
                        100.0 * (g - r.expected) / r.expected.abs().max(1e-12)
                    ),
                ),
                None => ("-".into(), "no runs".into()),
            };
            [
                if r.pass { "ok" } else { "MISS" }.to_string(),
                r.scenario.clone(),
                r.selection.clone(),
                r.metric.clone(),
                format!("{:.4}", r.expected),
                got,
                diff,
                r.tolerance.clone(),
                r.source.clone(),
            ]
        })
        .collect();
    let header = [
        "",
        "scenario",
        "selection",
        "metric",
        "expected",
        "got",
        "diff",
        "tolerance",
        "source",
    ]
    .map(String::from);
    let mut width = [0usize; 9];
    for row in std::iter::once(&header).chain(&cells) {
        for (w, c) in width.iter_mut().zip(row) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |row: &[String; 9]| {
        let mut l = String::from(" ");
        for (i, (c, w)) in row.iter().zip(width).enumerate() {
            let pad = " ".repeat(w - c.chars().count());
            // Numbers right-aligned, text left-aligned; the last column is not padded.
            l += &match i {
                4..=7 => format!(" {pad}{c}"),
                8 => format!("  {c}"),
                _ => format!(" {c}{pad}"),
            };
        }
        l.trim_end().to_string() + "\n"
    };
    let mut out = format!("{} ({})\n", study.spec.study.value, study.path.display());
    out += &line(&header);
    for row in &cells {
        out += &line(row);
    }
    for r in rows.iter().filter(|r| !r.misses.is_empty()) {
        out += &format!(
            "  {} {}: {} of {} case rows outside {}:\n",
            r.scenario,
            r.metric.trim_end_matches(": rows within"),
            r.misses.len(),
            r.n,
            r.tolerance.trim_end_matches(" a row")
        );
        for m in &r.misses {
            out += &format!("    {m}\n");
        }
    }
    let missed = rows.iter().filter(|r| !r.pass).count();
    out += &format!(
        "  {} of {} expectation(s) met\n",
        rows.len() - missed,
        rows.len()
    );
    out
}
