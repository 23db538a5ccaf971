//! The selection of a calibration (`calibrate:`, docs/study-format.md "Calibration"): from the
//! solved candidate runs of a complete dataset, per scenario and case row the best valid
//! candidate by the weighted normalised distance to the targets, written as
//! `calibration.parquet`. It reads the parts back in run order, so it is the same whatever
//! the threads, shards or resumes that wrote them.

use super::check::CheckRow;
use super::pipeline::{Pipeline, RunResult, pedestrians_schema};
use crate::output::{self, CalibrationCounts, Cells, ColumnType, Provenance, Schema, Table, Value};
use crate::study::calibrate::{Keep, Method, Target, Validity, free_inputs};
use crate::study::param::Cell;
use crate::study::visit::Variation;
use crate::study::{RunPlan, Study};
use rayon::prelude::*;
use std::collections::{BTreeMap, HashMap};
use std::io;
use std::path::Path;

mod nelder_mead;

/// The metric prefix of `expect:` entries about a calibration (`calibration.matched`).
pub const EXPECT_MATCHED: &str = "calibration.matched";

/// What one candidate was to its row.
enum Verdict {
    /// Valid, with the achieved value of each target.
    Valid(Vec<f64>),
    /// Not a valid gait, or refused by its pedestrian model: the method at work.
    Rejected,
    /// A run error that is not about the candidate's gait (solver, time step, …).
    Error,
}

/// Whether a failed candidate's error is its pedestrian model refusing or losing the gait
/// of its inputs (a `cohorts.…` key: not a double support, no converged start, a fall).
pub(super) fn refused_by_model(error: &str) -> bool {
    error.starts_with("cohorts.")
}

/// A valid candidate among a row's nearest.
#[derive(Clone)]
struct Near {
    /// Its plan (a Monte Carlo run's or an optimiser evaluation's).
    plan: RunPlan,
    distance: f64,
    achieved: Vec<f64>,
    /// Whether the optimiser made it (its rows are in the optimiser tables).
    optimised: bool,
}

/// One calibration problem (a scenario × case row).
#[derive(Default)]
struct Problem {
    candidates: u64,
    valid: u64,
    rejected: u64,
    errors: u64,
    optimiser: u64,
    /// The nearest valid candidates, nearest first (the first in run order on a tie).
    nearest: Vec<Near>,
    /// The optimiser's evaluations, in order.
    evaluated: Vec<(RunPlan, RunResult)>,
}

impl Problem {
    /// Count a candidate, and keep it among the `keep` nearest if it is valid.
    fn offer(
        &mut self,
        verdict: Verdict,
        plan: impl FnOnce() -> RunPlan,
        near: Near0,
        keep: usize,
    ) {
        self.candidates += 1;
        let achieved = match verdict {
            Verdict::Valid(a) => a,
            Verdict::Rejected => return self.rejected += 1,
            Verdict::Error => return self.errors += 1,
        };
        self.valid += 1;
        let at = self
            .nearest
            .partition_point(|n| n.distance <= near.distance);
        if at < keep {
            self.nearest.insert(
                at,
                Near {
                    plan: plan(),
                    distance: near.distance,
                    achieved,
                    optimised: near.optimised,
                },
            );
            self.nearest.truncate(keep);
        }
    }
}

/// A candidate's distance and origin, before it is known to be kept.
struct Near0 {
    distance: f64,
    optimised: bool,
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

/// The verdict on a candidate from its status, error, achieved targets and the `gait_valid`
/// of each target's pedestrian.
fn judge(
    validity: Validity,
    ok: bool,
    error: &str,
    achieved: Vec<f64>,
    gait_valid: impl Fn(u32) -> bool,
    targets: &[Target],
) -> Verdict {
    if !ok {
        return if refused_by_model(error) {
            Verdict::Rejected
        } else {
            Verdict::Error
        };
    }
    let valid = match validity {
        Validity::Ok => true,
        Validity::GaitValid => targets.iter().all(|t| gait_valid(t.pedestrian)),
    };
    if valid && achieved.iter().all(|a| a.is_finite()) {
        Verdict::Valid(achieved)
    } else {
        Verdict::Rejected
    }
}

/// A calibration's outcome: `calibration.parquet`, the counts, and the optimiser's
/// evaluations to keep (`optimiser_runs.parquet`, `optimiser_pedestrians.parquet`) or, with
/// `keep: best`, each row's chosen candidate.
pub struct Calibration {
    /// One row per scenario × case row.
    pub table: Table,
    /// Candidates over all rows.
    pub counts: CalibrationCounts,
    /// The optimiser evaluations kept, in row and evaluation order (None for `monte_carlo`
    /// and with `keep: best`).
    kept: Option<Vec<RunResult>>,
    /// With `keep: best`, the chosen candidate of each row that has one, in row order.
    best: Option<Vec<Chosen>>,
}

/// A row's chosen candidate, to keep in `runs/` and `pedestrians/` (`keep: best`).
pub enum Chosen {
    /// A Monte Carlo candidate: its rows are in the candidate parts.
    Candidate(RunPlan),
    /// An optimiser evaluation, with its rows.
    Optimised(RunPlan, Box<RunResult>),
}

/// The calibration of the complete dataset in `dir`, its candidates' parts in `parts` (None
/// without `calibrate:`): the Monte Carlo candidates read back part by part (only the
/// columns it needs), then, for `nelder_mead`, each row refined by the optimiser (rows in
/// parallel, each in a fixed order, so the result does not depend on the threads).
pub fn table(study: &Study, dir: &Path, parts: &Path) -> io::Result<Option<Calibration>> {
    let (Some(spec), Some(targets), Some(cases)) = (
        &study.spec.calibrate,
        study.calibration_targets(),
        &study.cases,
    ) else {
        return Ok(None);
    };
    let starts = match spec.method {
        Method::MonteCarlo => 1,
        Method::NelderMead => spec.nelder_mead.starts as usize,
    };
    let mut run_cols = vec!["run_id", "status", "error"];
    let mut ped_cols = vec!["run_id", "pedestrian", "gait_valid"];
    for t in &targets {
        let cols = if t.pedestrian_metric {
            &mut ped_cols
        } else {
            &mut run_cols
        };
        cols.push(&t.metric);
    }
    let mut problems: BTreeMap<(usize, usize), Problem> = BTreeMap::new();
    for (first, path) in output::part_files(&parts.join("runs"))? {
        let runs = output::read_parquet_columns(&path, Some(&run_cols))?;
        let peds_path = parts.join("pedestrians").join(output::part_name(first));
        let peds = output::read_parquet_columns(&peds_path, Some(&ped_cols))?;
        let text =
            |t: &Table, name: &str, r: usize| match t.column(name).and_then(|c| c[r].as_ref()) {
                Some(Value::Str(s)) => s.clone(),
                _ => String::new(),
            };
        let number = |t: &Table, name: &str, r: usize| {
            t.column(name)
                .and_then(|c| c[r].as_ref()?.as_f64())
                .unwrap_or(f64::NAN)
        };
        let mut by_run: HashMap<(String, u32), usize> = HashMap::new();
        for r in 0..peds.len() {
            let p = number(&peds, "pedestrian", r);
            if p.is_finite() {
                by_run.insert((text(&peds, "run_id", r), p as u32), r);
            }
        }
        for r in 0..runs.len() {
            let index = first + r as u64;
            let plan = study.plan(index);
            let Some(case) = plan.case else { continue };
            let id = text(&runs, "run_id", r);
            let ped_row = |p: u32| by_run.get(&(id.clone(), p)).copied();
            let achieved: Vec<f64> = targets
                .iter()
                .map(|t| match t.pedestrian_metric {
                    true => {
                        ped_row(t.pedestrian).map_or(f64::NAN, |pr| number(&peds, &t.metric, pr))
                    }
                    false => number(&runs, &t.metric, r),
                })
                .collect();
            let gait_valid = |p: u32| {
                ped_row(p).is_some_and(|pr| {
                    matches!(
                        peds.column("gait_valid").and_then(|c| c[pr].as_ref()),
                        Some(Value::Bool(true))
                    )
                })
            };
            let ok = text(&runs, "status", r) == "ok";
            let verdict = judge(
                spec.valid,
                ok,
                &text(&runs, "error", r),
                achieved,
                gait_valid,
                &targets,
            );
            let d = match &verdict {
                Verdict::Valid(a) => distance(&targets, case, a).0,
                _ => f64::INFINITY,
            };
            let near = Near0 {
                distance: d,
                optimised: false,
            };
            problems.entry((plan.scenario, case)).or_default().offer(
                verdict,
                || plan,
                near,
                starts,
            );
        }
    }
    let refine = spec.method == Method::NelderMead;
    if refine {
        let pipeline = Pipeline::new(study);
        let spill = dir.join(super::dataset::META).join("spill");
        let mut list: Vec<(&(usize, usize), &mut Problem)> = problems.iter_mut().collect();
        list.par_iter_mut().for_each(|((_, case), p)| {
            optimise(study, &pipeline, &spill, &targets, *case, p);
        });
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
        ("rejected", ColumnType::U64),
        ("run_errors", ColumnType::U64),
        ("optimiser_runs", ColumnType::U64),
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
    let mut counts = CalibrationCounts::default();
    let keep_best = spec.keep == Keep::Best;
    let mut kept = (refine && !keep_best).then(Vec::new);
    let mut chosen_rows = keep_best.then(Vec::new);
    for ((si, case), mut p) in problems {
        let mut row: output::Row = vec![
            ("scenario".into(), Value::Str(study.plans[si].name.clone())),
            ("case".into(), Value::U32(case as u32)),
            ("case_label".into(), Value::Str(cases.labels[case].clone())),
        ];
        for t in &targets {
            row.push((format!("target_{}", t.metric), Value::F64(t.values[case])));
        }
        let mut matched = false;
        let best = p.nearest.first();
        if let Some(n) = best {
            row.push(("run_id".into(), Value::Str(n.plan.id_hex())));
            for (slot, cell) in study.inputs(&n.plan) {
                if free.contains(&slot) {
                    row.push((study.slots[slot].path.clone(), super::cell_value(&cell)));
                }
            }
            for (t, a) in targets.iter().zip(&n.achieved) {
                row.push((t.metric.clone(), Value::F64(*a)));
            }
            matched = distance(&targets, case, &n.achieved).1;
            row.push(("distance".into(), Value::F64(n.distance)));
        }
        row.push(("matched".into(), Value::Bool(matched)));
        for (name, n) in [
            ("candidates", p.candidates),
            ("valid_candidates", p.valid),
            ("rejected", p.rejected),
            ("run_errors", p.errors),
            ("optimiser_runs", p.optimiser),
        ] {
            row.push((name.into(), Value::U64(n)));
        }
        for (path, cells) in &carried {
            row.push((path.clone(), super::cell_value(&cells[case])));
        }
        counts.rows += 1;
        counts.matched += u64::from(matched);
        counts.candidates += p.candidates;
        counts.valid += p.valid;
        counts.rejected += p.rejected;
        counts.run_errors += p.errors;
        counts.optimiser_runs += p.optimiser;
        out.push(row);
        if let Some(kept) = &mut kept {
            kept.extend(p.evaluated.into_iter().map(|(_, r)| r));
        } else if let (Some(rows), Some(n)) = (&mut chosen_rows, p.nearest.first()) {
            let at = p
                .evaluated
                .iter()
                .position(|(plan, _)| plan.id == n.plan.id);
            rows.push(match at {
                Some(at) if n.optimised => {
                    let (plan, result) = p.evaluated.swap_remove(at);
                    Chosen::Optimised(plan, Box::new(result))
                }
                _ => Chosen::Candidate(n.plan.clone()),
            });
        }
    }
    Ok(Some(Calibration {
        table: out,
        counts,
        kept,
        best: chosen_rows,
    }))
}

/// The verdict on an optimiser evaluation from its rows.
fn judge_result(study: &Study, pipeline: &Pipeline, targets: &[Target], r: &RunResult) -> Verdict {
    let Some(spec) = &study.spec.calibrate else {
        return Verdict::Error;
    };
    let schema = pedestrians_schema();
    let at = |name: &str| schema.iter().position(|(n, _)| n == name);
    let ped = |p: u32, name: &str| -> Option<&Value> {
        r.pedestrians
            .get(p as usize)
            .and_then(|row: &Cells| row.get(at(name)?))
    };
    let achieved = targets
        .iter()
        .map(|t| {
            let cell = match t.pedestrian_metric {
                true => ped(t.pedestrian, &t.metric),
                false => pipeline.run_cell(&r.run, &t.metric),
            };
            cell.and_then(Value::as_f64).unwrap_or(f64::NAN)
        })
        .collect();
    let error = match pipeline.run_cell(&r.run, "error") {
        Some(Value::Str(s)) => s.as_str(),
        _ => "",
    };
    let gait_valid = |p: u32| matches!(ped(p, "gait_valid"), Some(Value::Bool(true)));
    judge(spec.valid, r.ok, error, achieved, gait_valid, targets)
}

/// Refine one row with Nelder–Mead: from each of its nearest Monte Carlo candidates in turn,
/// over the scenario's random inputs in the unit cube of their ranges, minimising the
/// distance (an invalid candidate is +∞), until the row is matched, its evaluations are
/// spent, or a start's simplex has shrunk below the tolerance.
fn optimise(
    study: &Study,
    pipeline: &Pipeline,
    spill: &Path,
    targets: &[Target],
    case: usize,
    p: &mut Problem,
) {
    let Some(spec) = &study.spec.calibrate else {
        return;
    };
    let nm = spec.nelder_mead;
    let starts: Vec<Near> = p.nearest.clone();
    let matched = |p: &Problem| {
        p.nearest
            .first()
            .is_some_and(|n| distance(targets, case, &n.achieved).1)
    };
    let mut k = 0u32;
    for start in &starts {
        if matched(p) || k >= nm.evaluations {
            break;
        }
        let inputs = study.optimised_inputs(start.plan.scenario);
        let x0 = study.unit_point(&start.plan, &inputs);
        nelder_mead::minimise(&x0, start.distance, nm.step, nm.simplex_tolerance, |u| {
            if matched(p) || k >= nm.evaluations {
                return None;
            }
            let plan = study.refined_plan(&start.plan, k, &inputs, u);
            k += 1;
            let result = pipeline.execute(&plan, false, spill);
            let verdict = judge_result(study, pipeline, targets, &result);
            let d = match &verdict {
                Verdict::Valid(a) => distance(targets, case, a).0,
                _ => f64::INFINITY,
            };
            p.optimiser += 1;
            let near = Near0 {
                distance: d,
                optimised: true,
            };
            p.offer(verdict, || plan.clone(), near, 1);
            p.evaluated.push((plan, result));
            Some(d)
        });
    }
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

/// What [`write`] wrote.
pub struct Written {
    /// The files, as the manifest lists them.
    pub files: Vec<output::ManifestFile>,
    /// The candidates counted.
    pub counts: CalibrationCounts,
    /// With `keep: best`, the plans of the rows kept in `runs/`, in their order.
    pub kept: Option<Vec<RunPlan>>,
}

/// Write `calibration.parquet` into `dir` (with the provenance footer, durably) if the study
/// calibrates, from the candidates' parts in `parts`; with `nelder_mead` and `keep: all` the
/// optimiser's evaluations in `optimiser_runs.parquet` and `optimiser_pedestrians.parquet`
/// (the `runs`/`pedestrians` columns); with `keep: best` each row's chosen candidate in
/// `runs/`, `pedestrians/` (and `series/`).
pub fn write(
    study: &Study,
    dir: &Path,
    parts: &Path,
    prov: &Provenance,
) -> io::Result<Option<Written>> {
    let Some(c) = table(study, dir, parts)? else {
        return Ok(None);
    };
    let mut files = vec![output::ManifestFile {
        path: FILE.into(),
        checksum: output::write_parquet(&dir.join(FILE), &c.table, prov, &[])?,
    }];
    let mut kept = None;
    if let Some(best) = c.best {
        let (written, plans) = super::keep::write_best(study, dir, parts, best, prov)?;
        files.extend(written);
        kept = Some(plans);
    }
    if let Some(kept) = c.kept {
        let pipeline = Pipeline::new(study);
        let peds_schema = pedestrians_schema();
        let mut runs = output::Columns::with_schema(pipeline.runs_schema());
        let mut peds = output::Columns::with_schema(&peds_schema);
        for r in kept {
            runs.push(r.run);
            r.pedestrians.into_iter().for_each(|p| peds.push(p));
        }
        for (name, t) in [
            (OPTIMISER_RUNS, &mut runs),
            (OPTIMISER_PEDESTRIANS, &mut peds),
        ] {
            let checksum = output::write_batch(&dir.join(name), &t.to_batch(), prov, &[])?;
            files.push(output::ManifestFile {
                path: name.into(),
                checksum,
            });
        }
    }
    Ok(Some(Written {
        files,
        counts: c.counts,
        kept,
    }))
}

/// The optimiser's evaluations in the `runs` columns (with `method: nelder_mead`).
pub const OPTIMISER_RUNS: &str = "optimiser_runs.parquet";
/// Their walkers in the `pedestrians` columns.
pub const OPTIMISER_PEDESTRIANS: &str = "optimiser_pedestrians.parquet";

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

/// The run errors among a calibration's candidates (None for another study): from
/// `calibration.parquet` when the study is complete, else this shard's failed runs that
/// their model did not refuse. Rejected candidates are not among them, so they do not make
/// the exit code 1.
pub fn run_errors(study: &Study, report: &super::RunReport) -> io::Result<Option<u64>> {
    if study.spec.calibrate.is_none() {
        return Ok(None);
    }
    if report.finalized {
        let t = output::read_parquet_columns(&report.dir.join(FILE), Some(&["run_errors"]))?;
        let column = t.column("run_errors").unwrap_or_default();
        let sum = column
            .iter()
            .filter_map(|v| v.as_ref()?.as_f64())
            .sum::<f64>();
        return Ok(Some(sum as u64));
    }
    Ok(Some(report.failed - report.rejected))
}

/// The calibration in a few lines for `stride run` and `stride check`: per scenario the
/// matched rows and the candidates (valid, rejected, run errors; the optimiser's share), and
/// each row that is not matched with its nearest candidate.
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
    let count = |name: &str, r: usize| {
        t.column(name)
            .and_then(|c| c[r].as_ref()?.as_f64())
            .unwrap_or(0.0) as u64
    };
    let mut per_scenario: BTreeMap<String, CalibrationCounts> = BTreeMap::new();
    let mut misses = String::new();
    for r in 0..t.len() {
        let c = per_scenario.entry(text("scenario", r)).or_default();
        c.rows += 1;
        c.candidates += count("candidates", r);
        c.valid += count("valid_candidates", r);
        c.rejected += count("rejected", r);
        c.run_errors += count("run_errors", r);
        c.optimiser_runs += count("optimiser_runs", r);
        if t.column("matched").and_then(|c| c[r].clone()) == Some(Value::Bool(true)) {
            c.matched += 1;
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
    for (s, c) in &per_scenario {
        let optimiser = if c.optimiser_runs > 0 {
            format!(", {} of them by the optimiser", c.optimiser_runs)
        } else {
            String::new()
        };
        out += &format!(
            "calibration {s}: {} of {} case rows matched; {} candidates{optimiser}: {} valid, {} rejected, {} run errors\n",
            c.matched, c.rows, c.candidates, c.valid, c.rejected, c.run_errors
        );
    }
    Ok(Some(out + &misses))
}

#[cfg(test)]
mod tests {
    use super::{Verdict, judge};
    use crate::study::calibrate::{Target, Validity};

    #[test]
    fn a_model_refusal_is_a_rejection_and_a_solver_error_is_not() {
        let t = [Target {
            metric: "fs".into(),
            pedestrian_metric: true,
            pedestrian: 0,
            values: vec![1.8],
            tolerance: 0.005,
            weight: 1.0,
        }];
        let v = |ok, error: &str, valid| {
            judge(Validity::GaitValid, ok, error, vec![1.8], |_| valid, &t)
        };
        let refused = "cohorts.ts1.model.bipedal: bipedal start is not a double support";
        assert!(matches!(v(false, refused, false), Verdict::Rejected));
        assert!(matches!(
            v(false, "solver.dt: the solution blew up", false),
            Verdict::Error
        ));
        assert!(matches!(v(true, "", false), Verdict::Rejected));
        assert!(matches!(v(true, "", true), Verdict::Valid(_)));
    }
}
