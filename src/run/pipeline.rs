//! One run, start to end: build the run's inputs from the study, solve, compute metrics, and
//! turn them into output rows. A failing run becomes a row with `status` and `error`.

use crate::output::{Row, Value};
use crate::study::{RunPlan, Study};

/// The rows one run contributes to each table.
#[derive(Debug)]
pub struct RunResult {
    /// True if the run solved.
    pub ok: bool,
    /// Its row in `runs/`.
    pub run: Row,
    /// Its rows in `pedestrians/`.
    pub pedestrians: Vec<Row>,
    /// Its rows in `series/` (empty unless recorded).
    pub series: Vec<Row>,
}

/// The columns every run row starts with: identity and varying inputs.
fn identity(study: &Study, plan: &RunPlan) -> Row {
    let mut row: Row = vec![
        ("run_id".into(), Value::Str(plan.id_hex())),
        ("scenario".into(), Value::Str(study.plans[plan.scenario].name.clone())),
        ("sample".into(), Value::U32(plan.sample)),
        ("seed".into(), Value::U64(study.spec.seed)),
    ];
    if let (Some(c), Some(cases)) = (plan.case, &study.cases) {
        row.push(("case".into(), Value::U32(c as u32)));
        row.push(("case_label".into(), Value::Str(cases.labels[c].clone())));
    }
    for (slot, cell) in study.inputs(plan) {
        row.push((study.slots[slot].path.clone(), super::cell_value(&cell)));
    }
    row
}

/// Solve one run.
pub fn execute(study: &Study, plan: &RunPlan, _series: bool) -> RunResult {
    let mut run = identity(study, plan);
    run.push(("status".into(), Value::Str("failed".into())));
    run.push(("error".into(), Value::Str("solver not wired yet".into())));
    RunResult {
        ok: false,
        run,
        pedestrians: vec![],
        series: vec![],
    }
}
