//! One run, start to end: build the run's inputs from the study, solve, compute metrics, and
//! turn them into output rows. A failing run becomes a row with `status` and `error`.

use super::work::{Lap, Stages};
use crate::metrics::gait::pedestrian_metrics;
use crate::metrics::structural::{PointMetrics, UkNaFactors, response_metrics};
use crate::output::stream::{SeriesWriter, SpilledSeries};
use crate::output::{Cells, ColumnType, Row, Schema, Value};
use crate::pedestrian::bipedal::Dof;
use crate::pedestrian::linear::{Body, LinearPedestrian};
use crate::solver::bipedal::{
    self, BipedalPedestrian, DEFAULT_TRANSIENT_S, EventKind, GaitEvent, GaitResponse, GaitSettings,
};
use crate::solver::modal::{self, PedestrianResponse, SolverSettings};
use crate::solver::response::{Counters, GaitStatus, Response, SeriesSink};
use crate::structure::Surface;
use crate::study::build;
use crate::study::spec::{ModelSpec, ScenarioSpec};
use crate::study::{RunPlan, Study};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

/// The rows one run contributes to each table.
#[derive(Debug)]
pub struct RunResult {
    /// True if the run solved.
    pub ok: bool,
    /// Its row in `runs/`, by the positions of [`Pipeline::runs_schema`].
    pub run: Cells,
    /// Its rows in `pedestrians/`, by the positions of [`pedestrians_schema`].
    pub pedestrians: Vec<Cells>,
    /// Its time series, spilled to disk for its chunk's `series/` part (None unless recorded
    /// and solved).
    pub series: std::io::Result<Option<SpilledSeries>>,
    /// What the solver did (zero for a run that failed before solving).
    pub counters: Counters,
    /// Time of the per-run stages: build, solve, metrics, rows.
    pub stages: Stages,
}

/// What a solved run adds to its rows.
struct Solved {
    members: Vec<build::Member>,
    /// The bipedal parameter laws' warnings, joined.
    warnings: Option<String>,
    /// The metrics of each response point, with the columns they go to.
    points: Vec<(PointColumns, PointMetrics)>,
    /// Cells of the study's own columns by name (a guideline run's: `run::verdicts`).
    named: Row,
    /// The UK NA factors of the structure, when it has them.
    uk: Option<UkNaFactors>,
    pedestrians: Vec<Cells>,
    /// Touch-downs and toe-offs (bipedal runs), marked in the series.
    events: Vec<GaitEvent>,
    counters: Counters,
}

/// The columns of one response point in `runs/`.
#[derive(Clone, Copy, Debug)]
struct PointColumns {
    a_max: usize,
    a_rms: usize,
    a_rms_1s_max: usize,
    comfort: usize,
    uk_na_pass: Option<usize>,
}

/// Where each column of `runs/` sits, worked out once per study so that a run's row is
/// filled by position: identity, every varying input, status, and the structure metrics of
/// every response point of the structures the scenarios use.
#[derive(Debug)]
struct RunsLayout {
    schema: Schema,
    index: HashMap<String, usize>,
    case: Option<(usize, usize)>,
    /// Column of each slot (a varying input), by slot.
    inputs: Vec<usize>,
    status: usize,
    error: usize,
    warnings: usize,
    uk_na_limit: Option<usize>,
    points: HashMap<String, PointColumns>,
    derived: super::derived::DerivedColumns,
}

/// The identity columns every run row starts with, at these positions.
const RUN_ID: usize = 0;
const SCENARIO: usize = 1;
const SAMPLE: usize = 2;
const SEED: usize = 3;

impl RunsLayout {
    fn new(study: &Study) -> Self {
        use ColumnType::*;
        let mut schema: Schema = vec![
            ("run_id".into(), Str),
            ("scenario".into(), Str),
            ("sample".into(), U32),
            ("seed".into(), U64),
        ];
        let at = |schema: &mut Schema, name: String, ty: ColumnType| {
            schema.push((name, ty));
            schema.len() - 1
        };
        let case = study.cases.is_some().then(|| {
            (
                at(&mut schema, "case".into(), U32),
                at(&mut schema, "case_label".into(), Str),
            )
        });
        let inputs = study
            .slots
            .iter()
            .map(|slot| {
                let ty = if slot.variation.is_numeric() {
                    F64
                } else {
                    Str
                };
                at(&mut schema, slot.path.clone(), ty)
            })
            .collect();
        let status = at(&mut schema, "status".into(), Str);
        let error = at(&mut schema, "error".into(), Str);
        let warnings = at(&mut schema, "warnings".into(), Str);
        let used: BTreeSet<&str> = study
            .spec
            .scenarios
            .iter()
            .map(|sc| sc.structure.value.as_str())
            .collect();
        let structures: Vec<_> = used
            .iter()
            .filter_map(|n| study.spec.structures.get(*n))
            .collect();
        let uk_na = structures.iter().any(|st| st.uk_na.is_some());
        let uk_na_limit = uk_na.then(|| at(&mut schema, "uk_na_limit".into(), F64));
        let mut points = HashMap::new();
        for st in &structures {
            for point in st.points.keys() {
                if points.contains_key(point) {
                    continue;
                }
                let columns = PointColumns {
                    a_max: at(&mut schema, format!("a_max_{point}"), F64),
                    a_rms: at(&mut schema, format!("a_rms_{point}"), F64),
                    a_rms_1s_max: at(&mut schema, format!("a_rms_1s_max_{point}"), F64),
                    comfort: at(&mut schema, format!("comfort_{point}"), Str),
                    uk_na_pass: st
                        .uk_na
                        .is_some()
                        .then(|| at(&mut schema, format!("uk_na_pass_{point}"), Bool)),
                };
                points.insert(point.clone(), columns);
            }
        }
        schema.extend(super::verdicts::runs_columns(study));
        // Checked at load: a study that got here compiles.
        let derived = crate::study::derived::compile(study).unwrap_or_default();
        schema.extend(derived.iter().map(|d| (d.name.clone(), F64)));
        let index = schema
            .iter()
            .enumerate()
            .map(|(i, (n, _))| (n.clone(), i))
            .collect();
        let derived = super::derived::DerivedColumns::new(derived, &index, |name| {
            PEDESTRIAN_COLUMNS.iter().position(|(_, n, _)| *n == name)
        });
        RunsLayout {
            schema,
            index,
            case,
            inputs,
            status,
            error,
            warnings,
            uk_na_limit,
            points,
            derived,
        }
    }

    /// The row of `plan` with its identity and varying inputs filled in.
    fn identity(&self, study: &Study, plan: &RunPlan) -> Cells {
        let mut row = Cells::new(self.schema.len());
        row.set(RUN_ID, Value::Str(plan.id_hex()));
        row.set(
            SCENARIO,
            Value::Str(study.plans[plan.scenario].name.clone()),
        );
        row.set(SAMPLE, Value::U32(plan.sample));
        row.set(SEED, Value::U64(study.spec.seed));
        if let (Some(c), Some(cases), Some((case, label))) = (plan.case, &study.cases, self.case) {
            row.set(case, Value::U32(c as u32));
            row.set(label, Value::Str(cases.labels[c].clone()));
        }
        for (slot, cell) in study.inputs(plan) {
            row.set(self.inputs[slot], super::cell_value(&cell));
        }
        row
    }

    /// Each point's metrics with the columns they go to.
    fn point_metrics(
        &self,
        points: &[crate::structure::ResponsePoint],
        metrics: Vec<PointMetrics>,
    ) -> Vec<(PointColumns, PointMetrics)> {
        points
            .iter()
            .zip(metrics)
            .map(|(p, m)| (self.points[&p.name], m))
            .collect()
    }

    /// Write the solved run's metrics into its row: `uk_na_limit`, then per point `a_max_<p>`,
    /// `a_rms_<p>`, `a_rms_1s_max_<p>`, `comfort_<p>` and, with UK NA factors, `uk_na_pass_<p>`.
    fn metrics(&self, row: &mut Cells, solved: &Solved) {
        if let Some(w) = &solved.warnings {
            row.set(self.warnings, Value::Str(w.clone()));
        }
        if let (Some(u), Some(at)) = (&solved.uk, self.uk_na_limit) {
            row.set(at, Value::F64(u.limit_mps2()));
        }
        for (name, v) in &solved.named {
            match self.index.get(name) {
                Some(&at) => row.set(at, v.clone()),
                None => {
                    tracing::error!(column = %name, "cell of a column outside the runs schema dropped")
                }
            }
        }
        for (c, m) in &solved.points {
            row.set(c.a_max, Value::F64(m.a_max_mps2));
            row.set(c.a_rms, Value::F64(m.a_rms_mps2));
            row.set(c.a_rms_1s_max, Value::F64(m.a_rms_1s_max_mps2));
            row.set(c.comfort, Value::Str(m.comfort.name().into()));
            if let (Some(u), Some(at)) = (&solved.uk, c.uk_na_pass) {
                row.set(at, Value::Bool(u.passes(m.a_max_mps2)));
            }
        }
    }
}

/// One study's runs, each solved into rows of the study's tables.
#[derive(Debug)]
pub struct Pipeline<'a> {
    study: &'a Study,
    runs: RunsLayout,
    /// Lane width of the MF/SMD solver ([`modal::solve_batch`]; 1 solves each run alone).
    lanes: usize,
}

/// The runner's [`SeriesWriter`] is where a solve streams its series.
impl SeriesSink for SeriesWriter {
    fn channels(&mut self, names: Vec<String>) {
        self.begin(names);
    }

    fn sample(&mut self, t_s: f64, values: &[f64]) {
        self.push(t_s, values);
    }
}

impl<'a> Pipeline<'a> {
    /// The pipeline of `study`, its `runs/` columns laid out.
    pub fn new(study: &'a Study) -> Self {
        Pipeline {
            study,
            runs: RunsLayout::new(study),
            lanes: 1,
        }
    }

    /// This pipeline solving MF/SMD runs `lanes` at a time in [`execute_batch`](Self::execute_batch).
    pub fn with_lanes(self, lanes: usize) -> Self {
        Pipeline { lanes, ..self }
    }

    /// The lane width.
    pub fn lanes(&self) -> usize {
        self.lanes
    }

    /// Columns of `runs/` parts: identity, every varying input, status, and the structure
    /// metrics of every response point of the structures the scenarios use.
    pub fn runs_schema(&self) -> &Schema {
        &self.runs.schema
    }

    /// The cell of column `name` in a `runs/` row of this pipeline.
    pub fn run_cell<'r>(&self, row: &'r Cells, name: &str) -> Option<&'r Value> {
        self.runs.index.get(name).and_then(|&at| row.get(at))
    }

    /// Solve one run, its time series (when `series` or its scenario's `record` asks)
    /// streamed to a temporary file in `spill`; never panics on bad values drawn at run time.
    pub fn execute(&self, plan: &RunPlan, series: bool, spill: &Path) -> RunResult {
        let mut begun = self.begin(plan, series, spill);
        let solved = self.solve(&mut begun, None);
        self.conclude(begun, solved)
    }

    /// Solve `plans` as [`execute`](Self::execute) does each, their MF/SMD runs without series
    /// advanced together in lanes of this pipeline's width ([`modal::solve_batch`]): the
    /// same rows, in the same order.
    pub fn execute_batch(&self, plans: &[RunPlan], series: bool, spill: &Path) -> Vec<RunResult> {
        if self.lanes <= 1 || plans.len() < 2 {
            return plans
                .iter()
                .map(|p| self.execute(p, series, spill))
                .collect();
        }
        let begun: Vec<Begun<'_>> = plans.iter().map(|p| self.begin(p, series, spill)).collect();
        let lap = Lap::start();
        let batched: Vec<usize> = (0..begun.len())
            .filter(|&i| begun[i].writer.is_none() && matches!(begun[i].prep, Some(Prep::Modal(_))))
            .collect();
        let jobs: Vec<modal::Job<'_>> = batched
            .iter()
            .filter_map(|&i| match &begun[i].prep {
                Some(Prep::Modal(j)) => Some((&j.structure, &j.pedestrians[..], &j.settings)),
                _ => None,
            })
            .collect();
        let mut responses: Vec<Option<_>> = (0..begun.len()).map(|_| None).collect();
        for (&i, r) in batched.iter().zip(modal::solve_batch(&jobs, self.lanes)) {
            responses[i] = Some(r);
        }
        let share = lap.elapsed_s() / batched.len().max(1) as f64;
        let mut results = Vec::with_capacity(begun.len());
        for (mut b, response) in begun.into_iter().zip(responses) {
            if response.is_some() {
                b.stages.solve_s += share;
            }
            b.lap = Lap::start();
            let solved = self.solve(&mut b, response);
            results.push(self.conclude(b, solved));
        }
        results
    }

    /// The solve of a begun run: its MF/SMD `response` when solved in a batch, else solved
    /// here (its series streamed to its writer).
    fn solve(
        &self,
        b: &mut Begun<'_>,
        response: Option<Result<modal::ModalResponse, crate::solver::SolverError>>,
    ) -> Result<Solved, String> {
        match (b.prep.take(), response) {
            (Some(Prep::Done(solved)), _) => solved,
            (Some(Prep::Modal(job)), Some(response)) => self.finish_modal(job, response, b),
            (Some(Prep::Modal(job)), None) => {
                let sink = b.writer.as_mut().map(|w| w as &mut dyn SeriesSink);
                let r = modal::solve_into(&job.structure, &job.pedestrians, &job.settings, sink);
                b.lap.lap(&mut b.stages.solve_s);
                self.finish_modal(job, r, b)
            }
            (None, _) => Err("the run was not prepared".into()),
        }
    }

    /// A run up to its MF/SMD solve: its identity row, its series writer, and its inputs (or
    /// its whole solve, for the other kinds of run).
    fn begin<'p>(&self, plan: &'p RunPlan, series: bool, spill: &Path) -> Begun<'p> {
        let study = self.study;
        let mut stages = Stages::default();
        let mut lap = Lap::start();
        let run = self.runs.identity(study, plan);
        let scenario = &study.spec.scenarios[plan.scenario];
        let mut writer = (series || scenario.record).then(|| {
            let id = plan.id_hex();
            let every = study.spec.solver.series_every.0;
            // Named like a part's temporary, so a later run of this slice removes a leftover.
            let name = format!("{}.spill.tmp", crate::output::part_name(plan.index));
            SeriesWriter::new(spill.join(name), id, every)
        });
        let prep = self.prepare(
            plan,
            scenario,
            writer.as_mut().map(|w| w as &mut dyn SeriesSink),
            (&mut lap, &mut stages),
        );
        Begun {
            plan,
            run,
            writer,
            prep: Some(prep),
            lap,
            stages,
        }
    }

    /// The rows of a run begun by [`begin`](Self::begin), from what its solve gave.
    fn conclude(&self, begun: Begun<'_>, solved: Result<Solved, String>) -> RunResult {
        let Begun {
            plan,
            mut run,
            writer,
            mut lap,
            mut stages,
            ..
        } = begun;
        let scenario = &self.study.spec.scenarios[plan.scenario];
        let result = match solved {
            Ok(s) => {
                run.set(self.runs.status, Value::Str("ok".into()));
                run.set(self.runs.error, Value::Str(String::new()));
                self.runs.metrics(&mut run, &s);
                let run_id = plan.id_hex();
                let mut pedestrians = s.pedestrians;
                for (i, (row, m)) in pedestrians.iter_mut().zip(&s.members).enumerate() {
                    let cohort = &scenario.pedestrians[m.entry].cohort.value;
                    put(row, Ped::RunId, Value::Str(run_id.clone()));
                    put(row, Ped::Scenario, Value::Str(scenario.name.value.clone()));
                    put(row, Ped::Pedestrian, Value::U32(i as u32));
                    put(row, Ped::Entry, Value::U32(m.entry as u32));
                    put(row, Ped::Cohort, Value::Str(cohort.clone()));
                    put(row, Ped::EnterAt, Value::F64(m.enter_at_s));
                    put(row, Ped::Count, Value::U32(m.count));
                    put(row, Ped::Phase0, Value::F64(m.phase0_rad.to_degrees()));
                }
                self.runs.derived.fill(&mut run, &pedestrians);
                let series = writer.map(SeriesWriter::finish).transpose().map(|spilled| {
                    spilled.flatten().map(|mut sp| {
                        mark_events(&mut sp, &s.events);
                        sp
                    })
                });
                RunResult {
                    ok: true,
                    run,
                    pedestrians,
                    series,
                    counters: s.counters,
                    stages: Stages::default(),
                }
            }
            Err(e) => {
                if let Some(w) = writer {
                    w.discard();
                }
                run.set(self.runs.status, Value::Str("failed".into()));
                run.set(self.runs.error, Value::Str(e));
                RunResult {
                    ok: false,
                    run,
                    pedestrians: vec![],
                    series: Ok(None),
                    counters: Counters::default(),
                    stages: Stages::default(),
                }
            }
        };
        lap.lap(&mut stages.rows_s);
        RunResult { stages, ..result }
    }
}

/// The columns of `pedestrians/` parts, by position (MF/SMD and bipedal rows fill different
/// ones); [`PEDESTRIAN_COLUMNS`] names and types them in the same order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ped {
    RunId,
    Scenario,
    Pedestrian,
    Entry,
    Cohort,
    EnterAt,
    Count,
    Phase0,
    Model,
    Status,
    Mass,
    Fs,
    V,
    StepLength,
    Dlf1,
    Dlf2,
    Dlf3,
    Dlf4,
    GrfMax,
    DsDuration,
    TdPhase,
    GaitValid,
    GaitError,
    Steps,
    Theta0,
    Zdot0,
    Xdot0,
    E0,
    SmdMass,
    SmdStiffness,
    SmdDamping,
    BodyAMax,
}

/// Name and type of each [`Ped`] column, in its order.
const PEDESTRIAN_COLUMNS: [(Ped, &str, ColumnType); 32] = {
    use ColumnType::*;
    [
        (Ped::RunId, "run_id", Str),
        (Ped::Scenario, "scenario", Str),
        (Ped::Pedestrian, "pedestrian", U32),
        (Ped::Entry, "entry", U32),
        (Ped::Cohort, "cohort", Str),
        (Ped::EnterAt, "enter_at", F64),
        (Ped::Count, "count", U32),
        (Ped::Phase0, "phase0", F64),
        (Ped::Model, "model", Str),
        (Ped::Status, "status", Str),
        (Ped::Mass, "mass", F64),
        (Ped::Fs, "fs", F64),
        (Ped::V, "v", F64),
        (Ped::StepLength, "step_length", F64),
        (Ped::Dlf1, "dlf1", F64),
        (Ped::Dlf2, "dlf2", F64),
        (Ped::Dlf3, "dlf3", F64),
        (Ped::Dlf4, "dlf4", F64),
        (Ped::GrfMax, "grf_max", F64),
        (Ped::DsDuration, "ds_duration", F64),
        (Ped::TdPhase, "td_phase", F64),
        (Ped::GaitValid, "gait_valid", Bool),
        (Ped::GaitError, "gait_error", Str),
        (Ped::Steps, "steps", U32),
        (Ped::Theta0, "theta0", F64),
        (Ped::Zdot0, "zdot0", F64),
        (Ped::Xdot0, "xdot0", F64),
        (Ped::E0, "e0", F64),
        (Ped::SmdMass, "smd_mass", F64),
        (Ped::SmdStiffness, "smd_stiffness", F64),
        (Ped::SmdDamping, "smd_damping", F64),
        (Ped::BodyAMax, "body_a_max", F64),
    ]
};

/// Set a pedestrian row's cell.
fn put(row: &mut Cells, column: Ped, value: Value) {
    row.set(column as usize, value);
}

/// An empty `pedestrians/` row.
fn pedestrian_row() -> Cells {
    Cells::new(PEDESTRIAN_COLUMNS.len())
}

/// Columns of `pedestrians/` parts (MF/SMD and bipedal rows fill different ones).
pub fn pedestrians_schema() -> Schema {
    PEDESTRIAN_COLUMNS
        .iter()
        .map(|(_, n, t)| (n.to_string(), *t))
        .collect()
}

/// A run begun: its identity row, series writer, inputs and stage times so far.
struct Begun<'p> {
    plan: &'p RunPlan,
    run: Cells,
    writer: Option<SeriesWriter>,
    prep: Option<Prep>,
    lap: Lap,
    stages: Stages,
}

/// A run's state before its MF/SMD solve: solved already (or failed), or the solver's inputs.
enum Prep {
    Done(Result<Solved, String>),
    Modal(ModalJob),
}

/// An MF/SMD run's solver inputs, and what its rows need besides the response.
struct ModalJob {
    members: Vec<build::Member>,
    uk: Option<UkNaFactors>,
    structure: crate::structure::Structure,
    pedestrians: Vec<LinearPedestrian>,
    settings: SolverSettings,
}

/// Solve one run with the solver of its pedestrians' model (the only place that dispatches on
/// it), then take the structure metrics and rows from the response the same way for both.
impl Pipeline<'_> {
    /// Everything of a run before the MF/SMD solve (bipedal and guideline runs solve here).
    fn prepare(
        &self,
        plan: &RunPlan,
        scenario: &ScenarioSpec,
        sink: Option<&mut dyn SeriesSink>,
        laps: (&mut Lap, &mut Stages),
    ) -> Prep {
        match self.prepare_or_fail(plan, scenario, sink, laps) {
            Ok(prep) => prep,
            Err(e) => Prep::Done(Err(e)),
        }
    }

    fn prepare_or_fail(
        &self,
        plan: &RunPlan,
        scenario: &ScenarioSpec,
        sink: Option<&mut dyn SeriesSink>,
        (lap, stages): (&mut Lap, &mut Stages),
    ) -> Result<Prep, String> {
        let study = self.study;
        let picks = &plan.picks;
        if let Some(path) = study.bad_expr(plan) {
            return Err(format!(
                "`{path}`: its expression gives no finite value in this run"
            ));
        }
        let (surface, uk) = build::surface(study, &scenario.structure.value, picks)?;
        if let (Some(_), Surface::Modal(structure)) = (&scenario.guideline, &surface) {
            let named = super::verdicts::run_row(study, plan, scenario, structure, uk.as_ref())?;
            lap.lap(&mut stages.solve_s);
            return Ok(Prep::Done(Ok(Solved {
                members: Vec::new(),
                warnings: None,
                points: Vec::new(),
                named,
                uk,
                pedestrians: Vec::new(),
                events: Vec::new(),
                counters: Counters::default(),
            })));
        }
        let members = build::members(study, plan, scenario)?;
        if let (true, None, Surface::Modal(structure)) =
            (members.is_empty(), &scenario.duration, &surface)
        {
            // Only streams, and none had an arrival: the structure stays at rest.
            let at_rest = vec![PointMetrics::at_rest(); structure.points.len()];
            return Ok(Prep::Done(Ok(Solved {
                members,
                warnings: None,
                points: self.runs.point_metrics(&structure.points, at_rest),
                named: Row::new(),
                uk,
                pedestrians: Vec::new(),
                events: Vec::new(),
                counters: Counters::default(),
            })));
        }
        let duration_s = scenario.duration.as_ref().map(|d| d.get(picks));
        let tail_s = scenario.tail.as_ref().map_or(0.0, |t| t.get(picks));
        let first = &study.spec.cohorts[&scenario.pedestrians[0].cohort.value];
        if matches!(first.model.value, ModelSpec::Bipedal(_)) {
            let mut warned = None;
            let (pedestrians, warnings) = build::bipedal_pedestrians(study, scenario, &members)?;
            for w in &warnings {
                tracing::warn!(run = %plan.id_hex(), "{w}");
            }
            if !warnings.is_empty() {
                warned = Some(warnings.join("; "));
            }
            let (integrator, dt_s) = build::gait_solver(&study.spec.solver, picks)?;
            build::check_steps(scenario, (duration_s, tail_s, dt_s))?;
            let settings = GaitSettings {
                dt_s,
                integrator,
                duration_s,
                tail_s,
                transient_s: scenario
                    .transient
                    .as_ref()
                    .map_or(DEFAULT_TRANSIENT_S, |t| t.get(picks)),
                ..GaitSettings::default()
            };
            lap.lap(&mut stages.build_s);
            let response = bipedal::simulate_into(&surface, &pedestrians, &settings, sink)
                .map_err(|e| build::solver_error(scenario, &members, e))?;
            lap.lap(&mut stages.solve_s);
            let rows = bipedal_rows(&pedestrians, &response);
            let events: Vec<GaitEvent> = response
                .pedestrians
                .iter()
                .flat_map(|o| o.events.iter().copied())
                .collect();
            let points = self.respond(&response, &surface)?;
            lap.lap(&mut stages.metrics_s);
            return Ok(Prep::Done(Ok(Solved {
                members,
                warnings: warned,
                points,
                named: Row::new(),
                uk,
                pedestrians: rows,
                events,
                counters: response.counters,
            })));
        }
        let Surface::Modal(structure) = surface else {
            return Err("moving-force and SMD pedestrians need a modal structure".into());
        };
        let pedestrians = members
            .iter()
            .map(|m| build::linear_pedestrian(study, scenario, m))
            .collect::<Result<Vec<_>, _>>()?;
        let choice = build::modal_solver(&study.spec.solver, picks, &structure, &pedestrians)?;
        build::check_steps(scenario, (duration_s, tail_s, choice.dt_s))?;
        let settings = SolverSettings {
            dt_s: choice.dt_s,
            integrator: choice.integrator,
            tail_s,
            duration_s,
            // The series stream to `sink`; none is kept in the response.
            record_series: false,
        };
        lap.lap(&mut stages.build_s);
        Ok(Prep::Modal(ModalJob {
            members,
            uk,
            structure,
            pedestrians,
            settings,
        }))
    }

    /// The rows' contents of an MF/SMD run from its response.
    fn finish_modal(
        &self,
        job: ModalJob,
        response: Result<modal::ModalResponse, crate::solver::SolverError>,
        begun: &mut Begun<'_>,
    ) -> Result<Solved, String> {
        let scenario = &self.study.spec.scenarios[begun.plan.scenario];
        let response = response.map_err(|e| build::solver_error(scenario, &job.members, e))?;
        let rows = linear_rows(&job.pedestrians, &response.pedestrians);
        let points = self.respond(&response, &Surface::Modal(job.structure))?;
        let counters = response.counters;
        modal::recycle(response);
        begun.lap.lap(&mut begun.stages.metrics_s);
        Ok(Solved {
            members: job.members,
            warnings: None,
            points,
            named: Row::new(),
            uk: job.uk,
            pedestrians: rows,
            events: Vec::new(),
            counters,
        })
    }

    /// The structure metrics of a response on a modal structure (none on rigid ground or a
    /// prescribed surface): one path for both solvers.
    fn respond<P>(
        &self,
        response: &Response<P>,
        surface: &Surface,
    ) -> Result<Vec<(PointColumns, PointMetrics)>, String> {
        Ok(match surface {
            Surface::Modal(structure) => self
                .runs
                .point_metrics(&structure.points, response_metrics(response)?),
            _ => Vec::new(),
        })
    }
}

/// `pedestrians/` columns of MF/SMD groups: model, mass, pacing, speed, DLF1, the SMD body and
/// its peak acceleration.
fn linear_rows(pedestrians: &[LinearPedestrian], responses: &[PedestrianResponse]) -> Vec<Cells> {
    pedestrians
        .iter()
        .zip(responses)
        .map(|(p, r)| {
            let model = if matches!(p.body, Body::Force) {
                "moving_force"
            } else {
                "smd"
            };
            let mut row = pedestrian_row();
            put(&mut row, Ped::Model, Value::Str(model.into()));
            put(&mut row, Ped::Mass, Value::F64(p.mass_kg));
            put(&mut row, Ped::Fs, Value::F64(p.pacing.rate_hz(0.0)));
            put(&mut row, Ped::V, Value::F64(p.speed_mps));
            let dlf1 = p.harmonics.first().map_or(0.0, |h| h.dlf);
            put(&mut row, Ped::Dlf1, Value::F64(dlf1));
            if let Body::Smd(b) = p.body {
                put(&mut row, Ped::SmdMass, Value::F64(b.mass_kg));
                put(&mut row, Ped::SmdStiffness, Value::F64(b.stiffness_n_per_m));
                put(&mut row, Ped::SmdDamping, Value::F64(b.damping_n_s_per_m));
            }
            if let Some(a) = r.body_acceleration_max_mps2 {
                put(&mut row, Ped::BodyAMax, Value::F64(a));
            }
            row
        })
        .collect()
}

/// `pedestrians/` columns of bipedal pedestrians: model, status, start state and the gait
/// figures `metrics::gait` computes from each walker's trace (or why there are none).
fn bipedal_rows(pedestrians: &[BipedalPedestrian], response: &GaitResponse) -> Vec<Cells> {
    pedestrians
        .iter()
        .zip(&response.pedestrians)
        .map(|(p, o)| {
            let model = if p.params.dof == Dof::One {
                "bm1"
            } else {
                "bm2"
            };
            let mut row = pedestrian_row();
            put(&mut row, Ped::Model, Value::Str(model.into()));
            let status = status_name(&o.status).into();
            put(&mut row, Ped::Status, Value::Str(status));
            put(&mut row, Ped::Mass, Value::F64(p.params.mass_kg));
            put(&mut row, Ped::Theta0, Value::F64(o.start.attack_angle_deg));
            put(
                &mut row,
                Ped::Zdot0,
                Value::F64(o.start.vertical_velocity_mps),
            );
            put(
                &mut row,
                Ped::Xdot0,
                Value::F64(o.start.forward_velocity_mps),
            );
            if let Some(e) = o.start.energy_j {
                put(&mut row, Ped::E0, Value::F64(e));
            }
            match pedestrian_metrics(o, response.dt_s) {
                Ok(m) => {
                    put(&mut row, Ped::Steps, Value::U32(m.steps as u32));
                    put(&mut row, Ped::Fs, Value::F64(m.fs_hz));
                    put(&mut row, Ped::V, Value::F64(m.v_mps));
                    put(&mut row, Ped::StepLength, Value::F64(m.step_length_m));
                    let dlf = [Ped::Dlf1, Ped::Dlf2, Ped::Dlf3, Ped::Dlf4];
                    for (c, d) in dlf.into_iter().zip(m.dlf) {
                        put(&mut row, c, Value::F64(d));
                    }
                    put(&mut row, Ped::GrfMax, Value::F64(m.grf_max_n));
                    put(&mut row, Ped::DsDuration, Value::F64(m.ds_duration_s));
                    let valid = m.gait_valid && o.status.is_walking();
                    put(&mut row, Ped::GaitValid, Value::Bool(valid));
                    if let Some(ph) = m.td_phase_deg {
                        put(&mut row, Ped::TdPhase, Value::F64(ph));
                    }
                }
                Err(e) => {
                    put(&mut row, Ped::GaitValid, Value::Bool(false));
                    put(&mut row, Ped::GaitError, Value::Str(e));
                }
            }
            row
        })
        .collect()
}

fn status_name(s: &GaitStatus) -> &'static str {
    match s {
        GaitStatus::Walking => "walking",
        GaitStatus::Fell { .. } => "fell",
        GaitStatus::Backwards { .. } => "backwards",
        GaitStatus::Stalled { .. } => "stalled",
    }
}

/// Mark touch-downs and toe-offs in the series as 0/1 channels per pedestrian and foot event
/// (`p{i}_td`, `p{i}_to`), each at the kept sample nearest to it, so the long table keeps one
/// row per sample.
fn mark_events(s: &mut SpilledSeries, events: &[GaitEvent]) {
    let Some((t0, t1)) = s.first_times() else {
        return;
    };
    let dt = t1 - t0;
    let mut channels: BTreeMap<String, BTreeSet<usize>> = BTreeMap::new();
    for e in events {
        let kind = match e.kind {
            EventKind::TouchDown => "td",
            EventKind::ToeOff => "to",
        };
        let marks = channels
            .entry(format!("p{}_{kind}", e.pedestrian))
            .or_default();
        let i = ((e.t_s - t0) / dt).round() as usize;
        if i < s.samples() {
            marks.insert(i);
        }
    }
    for (name, at) in channels {
        s.mark(name, at);
    }
}
