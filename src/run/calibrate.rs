//! The selection of a calibration (`calibrate:`, docs/study-format.md "Calibration"): from the
//! solved candidate runs of a complete dataset, per scenario and case row the best valid
//! candidate by the weighted normalised distance to the targets, written as
//! `calibration.parquet`. It reads the parts back in run order, so it is the same whatever
//! the threads, shards or resumes that wrote them.

use super::check::CheckRow;
use crate::output::{self, ColumnType, Provenance, Schema, Table, Value};
use crate::study::Study;
use crate::study::calibrate::{Target, Validity, free_inputs};
use crate::study::param::Cell;
use crate::study::visit::Variation;
use std::collections::{BTreeMap, HashMap};
use std::io;
use std::path::Path;

/// The metric prefix of `expect:` entries about a calibration (`calibration.matched`).
pub const EXPECT_MATCHED: &str = "calibration.matched";

/// The best candidate of one problem so far.
#[derive(Default)]
struct Problem {
    candidates: u64,
    valid: u64,
    /// Run index, distance and achieved values of the best valid candidate.
    best: Option<(u64, f64, Vec<f64>)>,
}

/// Weighted normalised distance: sqrt(Σ w (Δ/tol)² / Σ w), and whether every |Δ| ≤ tol.
fn distance(targets: &[Target], row: usize, achieved: &[f64]) -> (f64, bool) {
    let (mut sum, mut weights, mut matched) = (0.0, 0.0, true);
    for (t, a) in targets.iter().zip(achieved) {
        let delta = a - t.values[row];
        sum += t.weight * (delta / t.tolerance).powi(2);
        weights += t.weight;
        // A hair of slack so that a value printed at the bound (0.225 vs 0.22) is in.
        matched &= delta.abs() <= t.tolerance * (1.0 + 1e-9);
    }
    ((sum / weights).sqrt(), matched)
}

/// The calibration table of the dataset in `dir` (None without `calibrate:`).
pub fn table(study: &Study, dir: &Path) -> io::Result<Option<Table>> {
    let (Some(spec), Some(targets), Some(cases)) = (
        &study.spec.calibrate,
        study.calibration_targets(),
        &study.cases,
    ) else {
        return Ok(None);
    };
    let runs = output::read_dataset(&dir.join("runs"))?;
    let peds = output::read_dataset(&dir.join("pedestrians"))?;
    let col = |t: &Table, name: &str| t.column(name).map(<[Option<Value>]>::to_vec);
    let (ids, status) = (col(&runs, "run_id"), col(&runs, "status"));
    let ped_ids = col(&peds, "run_id");
    let ped_index = col(&peds, "pedestrian");
    let mut by_run: HashMap<(String, u32), usize> = HashMap::new();
    for r in 0..peds.len() {
        let id = ped_ids.as_ref().and_then(|c| c[r].clone());
        let p = ped_index.as_ref().and_then(|c| c[r].as_ref()?.as_f64());
        if let (Some(Value::Str(id)), Some(p)) = (id, p) {
            by_run.insert((id, p as u32), r);
        }
    }
    let metric_cols: Vec<Option<Vec<Option<Value>>>> = targets
        .iter()
        .map(|t| col(if t.pedestrian_metric { &peds } else { &runs }, &t.metric))
        .collect();
    let gait_valid = col(&peds, "gait_valid");
    let mut problems: BTreeMap<(usize, usize), Problem> = BTreeMap::new();
    for r in 0..runs.len() {
        let plan = study.plan(r as u64);
        let Some(case) = plan.case else { continue };
        let problem = problems.entry((plan.scenario, case)).or_default();
        problem.candidates += 1;
        let ok =
            matches!(status.as_ref().and_then(|c| c[r].as_ref()), Some(Value::Str(s)) if s == "ok");
        let id = match ids.as_ref().and_then(|c| c[r].as_ref()) {
            Some(Value::Str(s)) => s.clone(),
            _ => continue,
        };
        let ped_row = |p: u32| by_run.get(&(id.clone(), p)).copied();
        let valid_gait = |p: u32| {
            ped_row(p).is_some_and(|pr| {
                matches!(
                    gait_valid.as_ref().and_then(|c| c[pr].as_ref()),
                    Some(Value::Bool(true))
                )
            })
        };
        let valid = ok
            && match spec.valid {
                Validity::Ok => true,
                Validity::GaitValid => targets.iter().all(|t| valid_gait(t.pedestrian)),
            };
        let achieved: Vec<f64> = targets
            .iter()
            .zip(&metric_cols)
            .map(|(t, c)| {
                let row = if t.pedestrian_metric {
                    ped_row(t.pedestrian)
                } else {
                    Some(r)
                };
                row.and_then(|row| c.as_ref()?[row].as_ref()?.as_f64())
                    .unwrap_or(f64::NAN)
            })
            .collect();
        if !valid || achieved.iter().any(|a| !a.is_finite()) {
            continue;
        }
        problem.valid += 1;
        let (d, _) = distance(&targets, case, &achieved);
        if problem.best.as_ref().is_none_or(|(_, best, _)| d < *best) {
            problem.best = Some((r as u64, d, achieved));
        }
    }
    // Columns: identity, every free input of any scenario, each target achieved and wanted.
    let mut free: Vec<usize> = study.plans.iter().flat_map(free_inputs).collect();
    free.sort_unstable();
    free.dedup();
    let mut schema: Schema = vec![
        ("scenario".into(), ColumnType::Str),
        ("case".into(), ColumnType::U32),
        ("case_label".into(), ColumnType::Str),
        ("run_id".into(), ColumnType::Str),
    ];
    for &s in &free {
        let slot = &study.slots[s];
        let ty = if slot.variation.is_numeric() {
            ColumnType::F64
        } else {
            ColumnType::Str
        };
        schema.push((slot.path.clone(), ty));
    }
    for t in &targets {
        schema.push((t.metric.clone(), ColumnType::F64));
        schema.push((format!("target_{}", t.metric), ColumnType::F64));
    }
    for (name, ty) in [
        ("matched", ColumnType::Bool),
        ("distance", ColumnType::F64),
        ("candidates", ColumnType::U64),
        ("valid_candidates", ColumnType::U64),
    ] {
        schema.push((name.into(), ty));
    }
    let carried = case_columns(study);
    for (path, cells) in &carried {
        let ty = if cells.iter().all(|c| matches!(c, Cell::Num(_))) {
            ColumnType::F64
        } else {
            ColumnType::Str
        };
        schema.push((path.clone(), ty));
    }
    let mut out = Table::with_schema(&schema);
    for ((si, case), p) in &problems {
        let mut row: output::Row = vec![
            ("scenario".into(), Value::Str(study.plans[*si].name.clone())),
            ("case".into(), Value::U32(*case as u32)),
            ("case_label".into(), Value::Str(cases.labels[*case].clone())),
        ];
        for t in &targets {
            row.push((format!("target_{}", t.metric), Value::F64(t.values[*case])));
        }
        let mut matched = false;
        if let Some((index, d, achieved)) = &p.best {
            let plan = study.plan(*index);
            row.push(("run_id".into(), Value::Str(plan.id_hex())));
            for (slot, cell) in study.inputs(&plan) {
                if free.contains(&slot) {
                    row.push((study.slots[slot].path.clone(), super::cell_value(&cell)));
                }
            }
            for (t, a) in targets.iter().zip(achieved) {
                row.push((t.metric.clone(), Value::F64(*a)));
            }
            matched = distance(&targets, *case, achieved).1;
            row.push(("distance".into(), Value::F64(*d)));
        }
        row.push(("matched".into(), Value::Bool(matched)));
        row.push(("candidates".into(), Value::U64(p.candidates)));
        row.push(("valid_candidates".into(), Value::U64(p.valid)));
        for (path, cells) in &carried {
            row.push((path.clone(), super::cell_value(&cells[*case])));
        }
        out.push(row);
    }
    Ok(Some(out))
}

/// The case columns a calibration passes on, with their value on each case row: the
/// parameters the cases set (dotted paths: with the chosen free inputs, the whole parameter
/// set of the row, for a chained study), then the `cases.carry` columns (published values to
/// compare with, e.g. Table A.4's v, ξ and E0).
fn case_columns(study: &Study) -> Vec<(String, Vec<Cell>)> {
    let Some(cases) = &study.cases else {
        return Vec::new();
    };
    let carry = study.spec.cases.as_ref().map_or(&[][..], |c| &c.carry[..]);
    let params = cases.columns.iter().filter(|c| c.contains('.'));
    params
        .chain(carry.iter().map(|c| &c.value))
        .filter_map(|name| {
            let slot = study.slots.iter().find(|s| &s.path == name)?;
            match &slot.variation {
                Variation::Case(cells) => Some((name.clone(), cells.clone())),
                _ => None,
            }
        })
        .collect()
}

/// Write `calibration.parquet` into `dir` (with the provenance footer, durably) if the study
/// calibrates; its manifest entry.
pub fn write(
    study: &Study,
    dir: &Path,
    prov: &Provenance,
) -> io::Result<Option<output::ManifestFile>> {
    let Some(t) = table(study, dir)? else {
        return Ok(None);
    };
    let checksum = output::write_parquet(&dir.join(FILE), &t, prov, &[])?;
    Ok(Some(output::ManifestFile {
        path: FILE.into(),
        checksum,
    }))
}

/// The calibration table's file name in the study's output folder.
pub const FILE: &str = "calibration.parquet";

/// Fill the `expect:` rows about the calibration (`metric: calibration.matched`: the number
/// of matched case rows of the scenario, or 1/0 for one `case`) from `calibration.parquet`.
pub fn fill_checks(study: &Study, dir: &Path, rows: &mut [CheckRow]) -> io::Result<()> {
    let wanted = study
        .spec
        .expect
        .iter()
        .any(|e| e.metric.value == EXPECT_MATCHED);
    if !wanted {
        return Ok(());
    }
    let t = output::read_parquet(&dir.join(FILE))?;
    let cell = |name: &str, r: usize| t.column(name).and_then(|c| c[r].clone());
    for (e, row) in study.spec.expect.iter().zip(rows.iter_mut()) {
        if e.metric.value != EXPECT_MATCHED {
            continue;
        }
        let selected: Vec<usize> = (0..t.len())
            .filter(|&r| cell("scenario", r) == Some(Value::Str(e.scenario.value.clone())))
            .filter(|&r| match &e.case {
                None => true,
                Some(crate::study::spec::CellSpec::Num(i)) => {
                    cell("case", r).and_then(|v| v.as_f64()) == Some(*i)
                }
                Some(crate::study::spec::CellSpec::Str(l)) => {
                    cell("case_label", r) == Some(Value::Str(l.clone()))
                }
            })
            .collect();
        let got = selected
            .iter()
            .filter(|&&r| cell("matched", r) == Some(Value::Bool(true)))
            .count() as f64;
        let crate::study::spec::ExpectValue::Num(value) = e.value else {
            continue;
        };
        let tol = e
            .abs_tol
            .unwrap_or(0.0)
            .max(e.rel_tol.unwrap_or(0.0) * value.abs());
        row.got = (!selected.is_empty()).then_some(got);
        row.n = selected.len();
        row.pass = row.got.is_some_and(|g| (g - value).abs() <= tol + 1e-12);
    }
    Ok(())
}

/// The calibration in a few lines for `stride run`: matched rows per scenario, and each row
/// that is not matched with its nearest candidate.
pub fn render(study: &Study, dir: &Path) -> io::Result<Option<String>> {
    let Some(targets) = study.calibration_targets() else {
        return Ok(None);
    };
    let t = output::read_parquet(&dir.join(FILE))?;
    let text = |name: &str, r: usize| match t.column(name).and_then(|c| c[r].clone()) {
        Some(Value::Str(s)) => s,
        Some(Value::U64(n)) => n.to_string(),
        Some(v) => v.as_f64().map_or(String::new(), |x| format!("{x:.4}")),
        None => "-".into(),
    };
    let mut per_scenario: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    let mut misses = String::new();
    for r in 0..t.len() {
        let entry = per_scenario.entry(text("scenario", r)).or_default();
        entry.1 += 1;
        if t.column("matched").and_then(|c| c[r].clone()) == Some(Value::Bool(true)) {
            entry.0 += 1;
            continue;
        }
        let got: Vec<String> = targets
            .iter()
            .map(|g| {
                let m = &g.metric;
                format!("{m} {} vs {}", text(m, r), text(&format!("target_{m}"), r))
            })
            .collect();
        misses += &format!(
            "  not matched: {} {} (nearest of {} valid: {})\n",
            text("scenario", r),
            text("case_label", r),
            text("valid_candidates", r),
            got.join(", ")
        );
    }
    let mut out = String::new();
    for (s, (matched, rows)) in &per_scenario {
        out += &format!("calibration {s}: {matched} of {rows} case rows matched\n");
    }
    Ok(Some(out + &misses))
}
