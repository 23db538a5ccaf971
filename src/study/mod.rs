//! Study files: parsing with located errors, validation, and expansion into seeded runs.
//!
//! A study is parsed once into [`spec::StudySpec`] (every scalar a [`param::Param`]); every
//! varying parameter gets a slot; [`Study::plan`] turns a run index into the run's picks
//! without materialising the whole run list, so a million-run study costs no memory here.

pub mod build;
pub mod calibrate;
mod case_files;
pub mod check;
pub(crate) mod correlate;
pub mod derived;
pub(crate) mod expr;
pub mod guideline;
pub mod inputs;
pub(crate) mod keypath;
pub mod located;
pub mod names;
pub mod param;
mod ranges;
pub(crate) mod shapes;
pub mod spec;
pub mod statistic;
pub mod visit;

use check::Bound;
use located::{Loc, StudyError};
use param::{Cell, Pick};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sha2::{Digest, Sha256};
use spec::{CellSpec, StudySpec};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use visit::{Variation, Visit};

/// The JSON Schema of study files, generated from the same types serde reads.
pub fn json_schema() -> String {
    let schema = schemars::generate::SchemaSettings::draft07()
        .into_generator()
        .into_root_schema_for::<StudySpec>();
    serde_json::to_string_pretty(&schema).expect("a schema serialises") + "\n"
}

/// A varying parameter of the study.
#[derive(Clone, Debug)]
pub struct SlotInfo {
    /// Dotted key path, also the output column name.
    pub path: String,
    /// Where it was written.
    pub loc: Loc,
    /// How it varies.
    pub variation: Variation,
}

/// Case rows after loading (inline or CSV).
#[derive(Clone, Debug)]
pub struct Cases {
    /// Label per row (`case_label` column); the row number if none was given.
    pub labels: Vec<String>,
    /// The dotted paths the rows set.
    pub columns: Vec<String>,
}

/// A case column that sets no key of the study: a per-row value for `expr` scalars.
#[derive(Clone, Debug)]
struct CaseVar {
    name: String,
    loc: Loc,
    cells: Vec<Cell>,
}

/// Where the case table was written (the study file or its CSV): errors about a column or a
/// value point there.
struct CaseOrigin {
    file: PathBuf,
    text: String,
    /// Column names, and where each is written.
    columns: Vec<(String, Loc)>,
    /// Per row, where each of its values is.
    cells: Vec<Vec<Loc>>,
    /// The table's file when the errors point at the study instead (a Parquet file has no
    /// lines): named in every message, with the row.
    within: Option<String>,
    /// Whether the table is a calibration's output or `stride gait`'s crossings (its plain
    /// columns may go unread).
    calibration: bool,
}

impl CaseOrigin {
    /// An error at `loc` of the case table's file.
    fn error(&self, loc: Loc, key: &str, msg: impl Into<String>) -> StudyError {
        let msg = match &self.within {
            Some(file) => format!("{file}: {}", msg.into()),
            None => msg.into(),
        };
        StudyError::new(&self.file, loc, key, msg).with_source(&self.text)
    }

    /// An error about the value of column `path` in `row` (the row's label named).
    fn cell_error(&self, path: &str, row: usize, labels: &[String], msg: String) -> StudyError {
        let j = self.columns.iter().position(|(c, _)| c == path);
        let loc = j.map_or(Loc::default(), |j| self.cells[row][j]);
        let label = labels
            .get(row)
            .map_or(String::new(), |l| match &self.within {
                Some(_) => format!(" (row {}, case `{l}`)", row + 1),
                None => format!(" (case `{l}`)"),
            });
        self.error(loc, path, format!("{msg}{label}"))
    }
}

/// The runs of one scenario.
#[derive(Clone, Debug)]
pub struct ScenarioPlan {
    /// Scenario name.
    pub name: String,
    /// Grid axes (slot ids), first axis varies slowest.
    pub axes: Vec<usize>,
    /// Random and choice slots drawn per sample.
    pub random: Vec<usize>,
    /// Expression slots evaluated per run, in evaluation order.
    pub exprs: Vec<usize>,
    /// Whether the case rows multiply this scenario.
    pub uses_cases: bool,
    /// Runs of this scenario.
    pub runs: u64,
    /// Index of its first run in the study.
    pub first_run: u64,
}

/// One run: a grid point × case × Monte Carlo sample of a scenario.
#[derive(Clone, Debug)]
pub struct RunPlan {
    /// Position in the study's run order.
    pub index: u64,
    /// Stable id: a hash of (scenario, case, grid coordinates by value, sample).
    pub id: u64,
    /// Scenario index.
    pub scenario: usize,
    /// Case row, if the scenario uses cases.
    pub case: Option<usize>,
    /// Monte Carlo sample index.
    pub sample: u32,
    /// Per slot: what this run picked (unused slots hold `Index(0)`).
    pub picks: Vec<Pick>,
}

impl RunPlan {
    /// The id as 16 hex digits (the `run_id` column).
    pub fn id_hex(&self) -> String {
        format!("{:016x}", self.id)
    }
}

/// A parsed, validated study ready to expand.
#[derive(Debug)]
pub struct Study {
    /// The study file.
    pub path: PathBuf,
    /// Its contents.
    pub text: String,
    /// SHA-256 of the contents and of every file the study reads, hex
    /// ([`inputs::InputFiles::hash`]): what `--resume`, `merge` and footers compare.
    pub hash: String,
    /// The parsed study.
    pub spec: StudySpec,
    /// Varying parameters by slot.
    pub slots: Vec<SlotInfo>,
    /// Case rows, if any.
    pub cases: Option<Cases>,
    /// Runs per scenario.
    pub plans: Vec<ScenarioPlan>,
    /// Mode shapes per structure, sampled once.
    pub shapes: BTreeMap<String, Vec<crate::structure::ModeShape>>,
    /// Pacing histories by cohort, read once at load and shared by every run.
    pub pacing: BTreeMap<String, Arc<crate::pedestrian::linear::PacingHistory>>,
    /// Compiled `expr` scalars, each after those it reads.
    pub exprs: Vec<expr::RunExpr>,
    /// Compiled `uniform` ranges whose bounds are expressions of case columns.
    pub ranges: Vec<expr::RangeExpr>,
    /// Groups of correlated random inputs.
    pub copulas: Vec<correlate::Copula>,
    /// Wall time of loading: reading, parsing, checking and sampling the shapes, s.
    pub load_s: f64,
}

impl Study {
    /// Read, parse and validate a study file.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        let start = std::time::Instant::now();
        let text = inputs::read_text(path).map_err(|e| {
            StudyError::new(
                path,
                Loc::default(),
                "",
                format!("cannot read study file: {e}"),
            )
        })?;
        let mut study = Study::from_text(path, text)?;
        study.load_s = start.elapsed().as_secs_f64();
        Ok(study)
    }

    /// Parse and validate study text (`path` names it in errors and anchors relative files).
    /// Every refusal names a line, a column and a key path of the study (or of the file it
    /// concerns, such as a cases CSV).
    pub fn from_text(path: &Path, text: String) -> Result<Study, StudyError> {
        Study::parse_and_check(path, text.clone()).map_err(|e| locate_error(path, &text, e))
    }

    fn parse_and_check(path: &Path, text: String) -> Result<Study, StudyError> {
        let start = std::time::Instant::now();
        // Parse: syntax, types, unknown keys and unknown names fail here, located.
        let mut spec: StudySpec =
            serde_saphyr::from_str(&text).map_err(|e| parse_error(path, &text, &e))?;
        let err = |loc: Loc, key: &str, msg: String| {
            StudyError::new(path, loc, key, msg).with_source(&text)
        };
        check::study_name(&spec.study).map_err(|msg| {
            err(spec::loc_of(&spec.study), "study", msg)
                .help("the study name is the one folder of its results under -o: use letters, digits, `-`, `_` and `.`")
        })?;
        calibrate::prepare(&mut spec).map_err(|(loc, key, msg)| err(loc, &key, msg))?;
        let mut files = inputs::InputFiles::default();

        // A law written as a plain name (`dlf: young-2001`) is located where `dlf` is.
        for c in spec.cohorts.values_mut() {
            if let Some(d) = &mut c.dlf {
                let loc = spec::loc_of(d);
                if let spec::DlfSpec::Law(p) = &mut d.value
                    && p.loc.line == 0
                {
                    p.loc = loc;
                }
            }
        }
        // Record every param's path, then turn case columns into case params.
        spec.visit("", Bound::NONE, &mut |_| {});
        let (cases, case_vars, origin) = match load_cases(path, &text, &mut spec, &mut files)? {
            Some((c, v, o)) => (Some(c), v, Some(o)),
            None => (None, Vec::new(), None),
        };

        let case_columns = cases.as_ref().map_or(&[][..], |c| &c.columns[..]);
        calibrate::check_columns(&spec, case_columns)
            .map_err(|(loc, key, msg)| err(loc, &key, msg))?;
        derived::check_expect_columns(&spec, case_columns)
            .map_err(|(loc, key, msg)| err(loc, &key, msg))?;
        // Check every listed value against its key's bound; give every varying param a slot
        // and keep the fixed values by path (expressions may read them).
        let mut slots = Vec::new();
        let mut fixed = BTreeMap::new();
        let mut bound_error = None;
        spec.visit("", Bound::NONE, &mut |p| {
            let variation = p.variation();
            let mut cells = p.cells();
            if bound_error.is_none()
                && let Some(msg) = p.bound().check(&cells)
            {
                // A case value is pointed at in the table, on the first row that breaks it.
                let in_table = origin.as_ref().zip(cases.as_ref());
                bound_error = Some(match (in_table, matches!(variation, Variation::Case(_))) {
                    (Some((o, c)), true) => {
                        let row = (0..cells.len())
                            .find(|&r| p.bound().check(&cells[r..=r]).is_some())
                            .unwrap_or(0);
                        o.cell_error(p.path(), row, &c.labels, msg)
                    }
                    _ => err(p.loc(), p.path(), msg),
                });
            }
            if matches!(variation, Variation::Fixed) {
                if let Some(c) = cells.pop() {
                    fixed.insert(p.path().to_string(), c);
                }
            } else {
                p.set_slot(slots.len());
                slots.push(SlotInfo {
                    path: p.path().to_string(),
                    loc: p.loc(),
                    variation,
                });
            }
        });
        if let Some(e) = bound_error {
            return Err(e);
        }
        // Case columns that set no key are slots too, read by the expressions compiled here.
        let first_var = slots.len();
        slots.extend(case_vars.iter().map(|v| SlotInfo {
            path: v.name.clone(),
            loc: v.loc,
            variation: Variation::Case(v.cells.clone()),
        }));
        let names = expr::Names::new(&slots, fixed);
        let exprs = expr::compile(&slots, &names)
            .and_then(|exprs| expr::compile_ranges(&slots, &names).map(|ranges| (exprs, ranges)));
        let (exprs, ranges) = exprs.map_err(|e| {
            let s = &slots[e.slot];
            let help = e.unknown_name;
            let e = err(s.loc, &s.path, e.message);
            if help {
                e.help("name values by key (`step_frequency`, a case column) or by full path in braces (`{cohorts.c.mass}`)")
            } else {
                e
            }
        })?;
        // A case column that sets no key and feeds no expression is a typo.
        for (k, v) in case_vars.iter().enumerate() {
            let reads = |d: usize| d == first_var + k;
            if !exprs.iter().any(|e| e.deps().any(reads))
                && !ranges.iter().any(|r| r.deps().any(reads))
                && !calibrate::reads_column(&spec, &v.name)
                && !derived::reads_column(&spec.derived, &v.name)
                && !derived::expect_reads_column(&spec.expect, &v.name)
                && !origin.as_ref().is_some_and(|o| o.calibration)
                && !spec
                    .cases
                    .as_ref()
                    .is_some_and(|c| c.carry.iter().any(|k| k.value == v.name))
            {
                let msg = format!(
                    "case column `{}` names no parameter of the study, and no `expr` uses it",
                    v.name
                );
                let at = origin.as_ref().map_or_else(
                    || err(v.loc, &v.name, msg.clone()),
                    |o| o.error(v.loc, &v.name, msg.clone()),
                );
                return Err(at
                    .help("write the dotted path of a value that is set in the study, e.g. cohorts.ts1.speed (the key must be present, even as a placeholder), or list the column in `cases.carry` to keep it"));
            }
        }
        // Correlations join random slots; the sample count multiplies every scenario's runs.
        let copulas = correlations(&spec, &slots).map_err(|(loc, key, msg)| err(loc, &key, msg))?;
        let samples = spec.monte_carlo.samples.value;
        if samples == 0 {
            return Err(err(
                spec::loc_of(&spec.monte_carlo.samples),
                "monte_carlo.samples",
                "samples must be at least 1".into(),
            ));
        }

        // Number the runs.
        ranges::check(&slots, &ranges, cases.as_ref())
            .map_err(|(slot, msg)| err(slots[slot].loc, &slots[slot].path, msg))?;
        let plans = scenario_plans(&spec, &slots, &exprs, &ranges, cases.as_ref());
        check::run_count(&spec, &plans).map_err(|(loc, key, msg)| err(loc, &key, msg))?;
        // Sample the mode shapes once and read the pacing tables, then check what needs the
        // whole study.
        let shapes = shapes::sample_shapes(path, &text, &spec, &mut files)?;
        let pacing = inputs::pacing_tables(path, &text, &spec, &mut files)?;
        let study = Study {
            path: path.to_path_buf(),
            hash: files.hash(&text),
            text,
            spec,
            slots,
            cases,
            plans,
            shapes,
            pacing,
            exprs,
            ranges,
            copulas,
            load_s: 0.0,
        };
        check::validate(&study)?;
        calibrate::check(&study)?;
        derived::compile(&study)?;
        derived::check_expectations(&study)?;
        Ok(Study {
            load_s: start.elapsed().as_secs_f64(),
            ..study
        })
    }

    /// Total number of runs.
    pub fn run_count(&self) -> u64 {
        self.plans.iter().map(|p| p.runs).sum()
    }

    /// Directory that relative file names in the study are resolved against.
    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }

    /// A located error with the source line attached.
    pub fn error(&self, loc: Loc, key: &str, message: impl Into<String>) -> StudyError {
        StudyError::new(&self.path, loc, key, message).with_source(&self.text)
    }

    /// The run at `index` in run order: scenario, then case, then grid (first axis slowest),
    /// then sample. Its id and random draws depend only on the seed, the scenario, the case,
    /// the grid coordinates (by value) and the sample index.
    pub fn plan(&self, index: u64) -> RunPlan {
        let si = self
            .plans
            .iter()
            .rposition(|p| p.first_run <= index)
            .expect("index in range");
        let plan = &self.plans[si];
        let mut rest = index - plan.first_run;
        let samples = u64::from(self.spec.monte_carlo.samples.value);
        let sample = (rest % samples) as u32;
        rest /= samples;
        let mut picks = vec![Pick::Index(0); self.slots.len()];
        let mut key = Sha256::new();
        key.update(plan.name.as_bytes());
        for &a in plan.axes.iter().rev() {
            let n = grid_len(&self.slots[a].variation) as u64;
            let i = (rest % n) as usize;
            rest /= n;
            picks[a] = Pick::Index(i);
        }
        for &a in &plan.axes {
            let Pick::Index(i) = picks[a] else {
                unreachable!()
            };
            key.update([0u8]);
            key.update(self.slots[a].path.as_bytes());
            key.update([1u8]);
            key.update(
                grid_cell(&self.slots[a].variation, i)
                    .to_string()
                    .as_bytes(),
            );
        }
        let case = plan.uses_cases.then_some(rest as usize);
        if let (Some(c), Some(cases)) = (case, &self.cases) {
            key.update([2u8]);
            key.update(cases.labels[c].as_bytes());
            for (i, s) in self.slots.iter().enumerate() {
                if matches!(s.variation, Variation::Case(_)) {
                    picks[i] = Pick::Index(c);
                }
            }
        }
        key.update([3u8]);
        key.update(sample.to_le_bytes());
        let id = u64::from_le_bytes(key.finalize()[..8].try_into().expect("8 bytes"));
        self.draw_into(&plan.random, |path| stream_key(id, path), &mut picks);
        self.eval_exprs(plan, &mut picks);
        RunPlan {
            index,
            id,
            scenario: si,
            case,
            sample,
            picks,
        }
    }

    /// Draw the random slots `random` into `picks`, each from the ChaCha stream
    /// `stream(path)`; correlated slots mix their groups' normal scores (Gaussian copula).
    fn draw_into(&self, random: &[usize], stream: impl Fn(&str) -> u64, picks: &mut [Pick]) {
        let correlated = |r: &usize| self.copulas.iter().any(|c| c.slots.contains(r));
        for &r in random.iter().filter(|r| !correlated(r)) {
            picks[r] = self.draw(r, stream(&self.slots[r].path));
        }
        for c in &self.copulas {
            if !c.slots.iter().any(|s| random.contains(s)) {
                continue;
            }
            let eps: Vec<f64> = c
                .slots
                .iter()
                .map(|&s| {
                    self.rng(stream(&self.slots[s].path))
                        .sample(rand_distr::StandardNormal)
                })
                .collect();
            for (&s, z) in c.slots.iter().zip(c.correlate(&eps)) {
                if let (true, Variation::Random(d)) =
                    (random.contains(&s), &self.slots[s].variation)
                {
                    picks[s] = Pick::Num(d.from_standard_normal(z));
                }
            }
        }
        for r in self.ranges.iter().filter(|r| random.contains(&r.slot)) {
            let (low, high) = r.bounds(|i| self.num(i, picks[i]));
            if let Pick::Num(u) = picks[r.slot] {
                picks[r.slot] = Pick::Num(low + (high - low) * u);
            }
        }
    }

    /// Evaluate the scenario's expression slots into `picks`, in order.
    fn eval_exprs(&self, plan: &ScenarioPlan, picks: &mut [Pick]) {
        for e in self.exprs.iter().filter(|e| plan.exprs.contains(&e.slot)) {
            let v = e.eval(|i| self.num(i, picks[i]));
            picks[e.slot] = Pick::Num(v);
        }
    }

    /// The number slot `slot` takes with `pick` (NaN for a name), as expressions read it.
    fn num(&self, slot: usize, pick: Pick) -> f64 {
        match self.cell(slot, pick) {
            Some(Cell::Num(x)) => x,
            _ => f64::NAN,
        }
    }

    /// An expression of this run that gave no finite value, with its path (the run fails).
    pub fn bad_expr(&self, run: &RunPlan) -> Option<&str> {
        self.plans[run.scenario]
            .exprs
            .iter()
            .find(|&&s| matches!(run.picks[s], Pick::Num(x) if !x.is_finite()))
            .map(|&s| self.slots[s].path.as_str())
    }

    /// The study's generator on stream `stream`.
    fn rng(&self, stream: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(self.spec.seed);
        rng.set_stream(stream);
        rng
    }

    /// One draw of random slot `slot` from the ChaCha stream `stream`.
    fn draw(&self, slot: usize, stream: u64) -> Pick {
        let mut rng = self.rng(stream);
        match &self.slots[slot].variation {
            Variation::Random(d) => Pick::Num(d.sample(&mut rng)),
            Variation::Choice(values, weights) => {
                Pick::Index(pick_choice(&mut rng, values.len(), weights.as_deref()))
            }
            _ => unreachable!("random slots are random or choice"),
        }
    }

    /// The picks of member `member` of the stream of pedestrian entry `entry` in a run: the
    /// run's picks with the random inputs of `cohort` drawn again from the member's own
    /// streams (keyed by run id, entry, member and path), so each arrival of a crowd has its
    /// own mass, step frequency, ...
    pub fn member_picks(
        &self,
        run: &RunPlan,
        cohort: &str,
        entry: usize,
        member: u64,
    ) -> Vec<Pick> {
        let prefix = format!("cohorts.{cohort}.");
        let plan = &self.plans[run.scenario];
        let own: Vec<usize> = plan
            .random
            .iter()
            .copied()
            .filter(|&r| self.slots[r].path.starts_with(&prefix))
            .collect();
        let mut picks = run.picks.clone();
        let key = |path: &str| stream_key(run.id, &format!("{path}#{entry}#{member}"));
        self.draw_into(&own, key, &mut picks);
        self.eval_exprs(plan, &mut picks);
        picks
    }

    /// A ChaCha generator for the arrival process of pedestrian entry `entry` of a run.
    pub fn arrival_rng(&self, run: &RunPlan, entry: usize) -> ChaCha8Rng {
        self.rng(stream_key(run.id, &format!("arrivals#{entry}")))
    }

    /// A ChaCha generator for the member phases of a group (entry `entry`, arrival `arrival`).
    pub fn group_rng(&self, run: &RunPlan, entry: usize, arrival: u64) -> ChaCha8Rng {
        self.rng(stream_key(run.id, &format!("group#{entry}#{arrival}")))
    }

    /// The input cells of a run for the varying parameters that apply to its scenario.
    pub fn inputs(&self, run: &RunPlan) -> Vec<(usize, Cell)> {
        let plan = &self.plans[run.scenario];
        let mut out = Vec::new();
        for (i, s) in self.slots.iter().enumerate() {
            let applies = plan.axes.contains(&i)
                || plan.random.contains(&i)
                || plan.exprs.contains(&i)
                || (plan.uses_cases && matches!(s.variation, Variation::Case(_)));
            if !applies {
                continue;
            }
            if let Some(cell) = self.cell(i, run.picks[i]) {
                out.push((i, cell));
            }
        }
        out
    }

    /// The value slot `slot` takes with `pick`: a listed value or a draw.
    fn cell(&self, slot: usize, pick: Pick) -> Option<Cell> {
        match (&self.slots[slot].variation, pick) {
            (Variation::Grid(v) | Variation::Case(v) | Variation::Choice(v, _), Pick::Index(k)) => {
                Some(v[k].clone())
            }
            (_, Pick::Num(x)) => Some(Cell::Num(x)),
            _ => None,
        }
    }
}

/// The runs of each scenario: the slots that apply to it (its structure's, its cohorts',
/// its own, the solver's, and what their expressions read) make its grid axes, random draws
/// and case rows; runs = grid points × case rows × samples, numbered scenario by scenario.
fn scenario_plans(
    spec: &StudySpec,
    slots: &[SlotInfo],
    exprs: &[expr::RunExpr],
    ranges: &[expr::RangeExpr],
    cases: Option<&Cases>,
) -> Vec<ScenarioPlan> {
    let samples = spec.monte_carlo.samples.value;
    let mut plans = Vec::new();
    let mut first_run = 0u64;
    for s in &spec.scenarios {
        let name = s.name.value.clone();
        let mut prefixes = vec![
            "solver.".to_string(),
            format!("structures.{}.", s.structure.value),
            format!("scenarios.{name}."),
        ];
        prefixes.extend(
            s.pedestrians
                .iter()
                .map(|p| format!("cohorts.{}.", p.cohort.value)),
        );
        let relevant = |i: &usize| {
            prefixes
                .iter()
                .any(|pre| slots[*i].path.starts_with(pre.as_str()))
        };
        let mut ids = with_expr_inputs((0..slots.len()).filter(relevant).collect(), exprs);
        ranges::add_inputs(&mut ids, ranges);
        let axes: Vec<usize> = ids
            .iter()
            .copied()
            .filter(|&i| matches!(slots[i].variation, Variation::Grid(_)))
            .collect();
        let random: Vec<usize> = ids
            .iter()
            .copied()
            .filter(|&i| {
                matches!(
                    slots[i].variation,
                    Variation::Random(_) | Variation::Choice(..)
                )
            })
            .collect();
        // A calibration solves every scenario for every case row (each row is a problem).
        let uses_cases = spec.calibrate.is_some()
            || ids
                .iter()
                .any(|&i| matches!(slots[i].variation, Variation::Case(_)));
        let in_order = exprs.iter().map(|e| e.slot).filter(|e| ids.contains(e));
        let grid = axes
            .iter()
            .map(|&i| grid_len(&slots[i].variation) as u64)
            .fold(1u64, u64::saturating_mul);
        let n_cases = if uses_cases {
            cases.map_or(1, |c| c.labels.len() as u64)
        } else {
            1
        };
        // Saturating: an absurd product is refused by the run limit, not wrapped.
        let runs = grid
            .saturating_mul(n_cases)
            .saturating_mul(u64::from(samples));
        plans.push(ScenarioPlan {
            name,
            axes,
            random,
            exprs: in_order.collect(),
            uses_cases,
            runs,
            first_run,
        });
        first_run = first_run.saturating_add(runs);
    }
    plans
}

/// `ids` with every slot an expression among them reads, directly or through other
/// expressions (a scenario varies what its expressions read), ascending.
fn with_expr_inputs(mut ids: Vec<usize>, exprs: &[expr::RunExpr]) -> Vec<usize> {
    for e in exprs.iter().rev() {
        if ids.contains(&e.slot) {
            ids.extend(e.deps());
        }
    }
    ids.sort_unstable();
    ids.dedup();
    ids
}

/// The `correlations:` of the study as copulas over random slots; an error names the entry.
fn correlations(
    spec: &StudySpec,
    slots: &[SlotInfo],
) -> Result<Vec<correlate::Copula>, (Loc, String, String)> {
    let mut pairs = Vec::new();
    for (i, c) in spec.correlations.iter().enumerate() {
        let key = format!("correlations.{i}");
        let between = &c.between.value;
        if between.len() != 2 {
            let msg = "`between` names exactly two inputs".to_string();
            return Err((spec::loc_of(&c.between), format!("{key}.between"), msg));
        }
        let mut pair = [0usize; 2];
        for (k, p) in between.iter().enumerate() {
            let here = (spec::loc_of(p), format!("{key}.between.{k}"));
            let slot = slots.iter().position(|s| s.path == p.value).ok_or_else(|| {
                let msg = format!(
                    "`{}` is not a random input of the study: give it a distribution, e.g. {{ normal: {{ mean, sd }} }}",
                    p.value
                );
                (here.0, here.1.clone(), msg)
            })?;
            if !matches!(slots[slot].variation, Variation::Random(_)) {
                let msg = format!(
                    "`{}` needs a distribution (uniform, normal, lognormal, truncated_normal) to be correlated",
                    p.value
                );
                return Err((here.0, here.1, msg));
            }
            pair[k] = slot;
        }
        let rho = c.rho.value;
        if pair[0] == pair[1] || !(rho > -1.0 && rho < 1.0) {
            let msg = format!("need two different inputs and -1 < rho < 1 (got rho = {rho})");
            return Err((spec::loc_of(&c.rho), format!("{key}.rho"), msg));
        }
        pairs.push((pair[0].min(pair[1]), pair[0].max(pair[1]), rho));
    }
    correlate::copulas(&pairs).map_err(|e| {
        let c = &spec.correlations[e.entry];
        (
            spec::loc_of(&c.between),
            format!("correlations.{}", e.entry),
            e.message,
        )
    })
}

fn grid_len(v: &Variation) -> usize {
    match v {
        Variation::Grid(c) => c.len(),
        _ => 1,
    }
}

fn grid_cell(v: &Variation, i: usize) -> Cell {
    match v {
        Variation::Grid(c) => c[i].clone(),
        _ => Cell::Num(0.0),
    }
}

fn stream_key(run_id: u64, path: &str) -> u64 {
    let mut h = Sha256::new();
    h.update(run_id.to_le_bytes());
    h.update(path.as_bytes());
    u64::from_le_bytes(h.finalize()[..8].try_into().expect("8 bytes"))
}

fn pick_choice(rng: &mut ChaCha8Rng, n: usize, weights: Option<&[f64]>) -> usize {
    match weights {
        None => rng.random_range(0..n),
        Some(w) => {
            let total: f64 = w.iter().sum();
            let mut u = rng.random::<f64>() * total;
            for (i, wi) in w.iter().enumerate() {
                if u < *wi {
                    return i;
                }
                u -= wi;
            }
            n - 1
        }
    }
}

/// `scenarios.<i>.…` with the scenario's name for its index, as every later error names it
/// (the key path of a parse error comes from the text, where list items are indices).
fn named_scenario(text: &str, key: String) -> String {
    if !key.starts_with("scenarios.") {
        return key;
    }
    name_scenarios(&scenario_names(text), key)
}

/// The `name` of each scenario of the study text, where it has one.
fn scenario_names(text: &str) -> Vec<Option<String>> {
    let Ok(doc) = serde_saphyr::from_str::<serde_json::Value>(text) else {
        return Vec::new();
    };
    doc["scenarios"].as_array().map_or_else(Vec::new, |list| {
        list.iter()
            .map(|s| s["name"].as_str().map(str::to_string))
            .collect()
    })
}

/// `key` with `scenarios.<i>` written `scenarios.<name>`, given the scenarios' `names`.
fn name_scenarios(names: &[Option<String>], key: String) -> String {
    let mut parts = key.splitn(3, '.');
    let (Some("scenarios"), Some(Ok(i))) = (parts.next(), parts.next().map(str::parse::<usize>))
    else {
        return key;
    };
    let rest = parts.next();
    match (names.get(i).and_then(Option::as_deref), rest) {
        (Some(name), Some(rest)) => format!("scenarios.{name}.{rest}"),
        (Some(name), None) => format!("scenarios.{name}"),
        (None, _) => key,
    }
}

/// The key path of an error outside any key (an empty file, a stray character at the top).
pub const TOP_LEVEL: &str = "(top level)";

/// `e` with what it lacks filled in from the study text: the line and column of its key
/// path, or the key path at its line and column. An error about a key that is not written
/// (a default) points at its deepest written parent, or at the top of the file.
fn locate_error(path: &Path, text: &str, mut e: StudyError) -> StudyError {
    if e.file != path {
        return e;
    }
    if e.key.is_empty() && e.loc.line > 0 {
        e.key = named_scenario(
            text,
            keypath::key_path_at(text, e.loc.line as usize, e.loc.column as usize),
        );
    }
    if e.key.is_empty() {
        e.key = TOP_LEVEL.into();
    }
    if e.loc.line == 0 && e.key != TOP_LEVEL {
        let names = scenario_names(text);
        let at = keypath::locate(text, &e.key, |p| name_scenarios(&names, p));
        let (line, column) = at.unwrap_or((1, 1));
        e.loc = Loc {
            line: line as u32,
            column: column as u32,
        };
        e = e.with_source(text);
    }
    e
}

/// A YAML or type error of the study file, in stride's words, at its line and column and key
/// path (a missing key is the key path of its mapping plus its name).
fn parse_error(path: &Path, text: &str, e: &serde_saphyr::Error) -> StudyError {
    let loc = e.location().map(Loc::from).unwrap_or_default();
    let raw = e.without_snippet().to_string();
    let problem = located::yaml_problem(e);
    let (line, column) = (loc.line as usize, loc.column as usize);
    let mut key = match problem.missing {
        Some(field) => match keypath::mapping_path_at(text, line, column) {
            m if m.is_empty() => field.to_string(),
            m => format!("{m}.{field}"),
        },
        None => keypath::key_path_at(text, line, column),
    };
    key = named_scenario(text, key);
    // A DLF law written as a plain name (`dlf: young-2001`) is the key `dlf.law`.
    if key.ends_with(".dlf") && problem.message.starts_with("unknown name") {
        key.push_str(".law");
    }
    let mut err = StudyError::new(path, loc, key, problem.message).with_source(text);
    if raw.contains("expected u32") || raw.contains("invalid u32") {
        err = err
            .help("this key takes a whole number (e.g. 4), or a grid or choice of whole numbers");
    } else if let Some(h) = problem.help {
        err = err.help(h);
    }
    err
}

/// The case rows, the columns that set no key (values for expressions), and where the table
/// was written.
fn load_cases(
    path: &Path,
    text: &str,
    spec: &mut StudySpec,
    files: &mut inputs::InputFiles,
) -> Result<Option<(Cases, Vec<CaseVar>, CaseOrigin)>, StudyError> {
    let Some(cases) = &spec.cases else {
        return Ok(None);
    };
    let carry: Vec<(String, Loc)> = cases
        .carry
        .iter()
        .map(|c| (c.value.clone(), spec::loc_of(c)))
        .collect();
    // Inline rows: each value located at its row.
    let mut origin = CaseOrigin {
        file: path.to_path_buf(),
        text: text.to_string(),
        columns: cases
            .columns
            .iter()
            .map(|c| (c.value.clone(), spec::loc_of(c)))
            .collect(),
        cells: Vec::new(),
        within: None,
        calibration: false,
    };
    let mut labels = Vec::new();
    let mut rows: Vec<Vec<CellSpec>> = Vec::new();
    for (i, r) in cases.rows.iter().enumerate() {
        labels.push(r.value.label.clone().unwrap_or_else(|| i.to_string()));
        rows.push(r.value.values.clone());
        origin
            .cells
            .push(vec![spec::loc_of(r); r.value.values.len()]);
    }
    // Or a CSV table: read it, then point errors at its header and fields.
    if let Some(csv_name) = &cases.csv {
        let dir = path.parent().unwrap_or(Path::new("."));
        let file = dir.join(&csv_name.value);
        let csv_text = files.read(dir, &csv_name.value).map_err(|e| {
            StudyError::new(
                path,
                spec::loc_of(csv_name),
                "cases.csv",
                format!("cases CSV: {e}"),
            )
            .with_source(text)
        })?;
        if !origin.columns.is_empty() {
            return Err(StudyError::new(
                path,
                spec::loc_of(csv_name),
                "cases.csv",
                "give either `columns` + `rows` or `csv`, not both",
            )
            .with_source(text));
        }
        origin = CaseOrigin {
            file,
            text: csv_text,
            columns: Vec::new(),
            cells: Vec::new(),
            within: None,
            calibration: false,
        };
        let cerr = |line: u32, msg: String| origin.error(Loc { line, column: 1 }, "cases.csv", msg);
        let mut rdr = csv::Reader::from_reader(origin.text.as_bytes());
        let header = rdr.headers().map_err(|e| cerr(1, e.to_string()))?.clone();
        let mut records = Vec::new();
        for (i, rec) in rdr.records().enumerate() {
            records.push(rec.map_err(|e| cerr(i as u32 + 2, e.to_string()))?);
        }
        // The `label` (or `case_label`) column names the rows; every other column is a key
        // path or a plain name.
        let label_col = label_column(header.iter());
        // Column of each field on its line, 1-based (exact for unquoted fields).
        let columns_of = |rec: &csv::StringRecord| {
            let mut at = 1;
            rec.iter()
                .map(|f| {
                    let c = at;
                    at += f.chars().count() as u32 + 1;
                    c
                })
                .collect::<Vec<u32>>()
        };
        let keep = |j: &usize| Some(*j) != label_col;
        let header_cols = columns_of(&header);
        origin.columns = header
            .iter()
            .enumerate()
            .filter(|(j, _)| keep(j))
            .map(|(j, h)| {
                let loc = Loc {
                    line: 1,
                    column: header_cols[j],
                };
                (h.to_string(), loc)
            })
            .collect();
        // One row per record: numbers where they parse, names otherwise.
        for (i, rec) in records.iter().enumerate() {
            let line = i as u32 + 2;
            labels.push(
                label_col.map_or_else(|| i.to_string(), |c| rec.get(c).unwrap_or("").to_string()),
            );
            let cols = columns_of(rec);
            let kept = || rec.iter().enumerate().filter(|(j, _)| keep(j));
            rows.push(
                kept()
                    .map(|(_, v)| {
                        v.trim()
                            .parse::<f64>()
                            .map_or_else(|_| CellSpec::Str(v.trim().to_string()), CellSpec::Num)
                    })
                    .collect(),
            );
            origin.cells.push(
                kept()
                    .map(|(j, _)| Loc {
                        line,
                        column: cols[j],
                    })
                    .collect(),
            );
        }
    }
    if let Some(name) = &cases.parquet {
        if !origin.columns.is_empty() || cases.csv.is_some() {
            return Err(StudyError::new(
                path,
                spec::loc_of(name),
                "cases.parquet",
                "give one of `columns` + `rows`, `csv` or `parquet`",
            )
            .with_source(text));
        }
        let at = spec::loc_of(name);
        let dir = path.parent().unwrap_or(Path::new("."));
        let sheet = files
            .read_bytes(dir, &name.value)
            .and_then(case_files::read_parquet)
            .map_err(|e| {
                StudyError::new(path, at, "cases.parquet", format!("cases Parquet: {e}"))
                    .with_source(text)
                    .help("name a Parquet file relative to the study's folder, e.g. a calibration's `calibration.parquet`")
            })?;
        let label_col = label_column(sheet.header.iter().map(String::as_str));
        let keep = |j: usize| Some(j) != label_col;
        origin.within = Some(format!("in {}", dir.join(&name.value).display()));
        origin.columns = (0..sheet.header.len())
            .filter(|&j| keep(j))
            .map(|j| (sheet.header[j].clone(), at))
            .collect();
        for (i, row) in sheet.rows.into_iter().enumerate() {
            labels.push(label_col.map_or_else(
                || i.to_string(),
                |c| match &row[c] {
                    CellSpec::Str(s) => s.clone(),
                    CellSpec::Num(x) => x.to_string(),
                },
            ));
            origin.cells.push(vec![at; origin.columns.len()]);
            rows.push(
                row.into_iter()
                    .enumerate()
                    .filter(|(j, _)| keep(*j))
                    .map(|(_, c)| c)
                    .collect(),
            );
        }
    }
    // A calibration's output or `stride gait`'s crossings: their bookkeeping columns are not
    // case values of this study.
    let names: Vec<&str> = origin.columns.iter().map(|c| c.0.as_str()).collect();
    if let Some((row, why)) = case_files::failed_crossing(&names, &rows) {
        return Err(origin
            .cell_error("status", row, &labels, why)
            .help("leave out the failed crossings' rows (`status` = failed) before using the table as `cases:`"));
    }
    if let Some(kept) = case_files::stride_output_read(&names) {
        retain_kept(&mut origin.columns, &kept);
        origin.cells.iter_mut().for_each(|c| retain_kept(c, &kept));
        rows.iter_mut().for_each(|r| retain_kept(r, &kept));
        origin.calibration = true;
    }
    // Every row has one value per column.
    if rows.is_empty() {
        return Err(
            StudyError::new(path, Loc::default(), "cases", "`cases` has no rows").with_source(text),
        );
    }
    let columns = &origin.columns;
    for (vals, locs) in rows.iter().zip(&origin.cells) {
        if vals.len() != columns.len() {
            let loc = locs.first().copied().unwrap_or_default();
            return Err(origin.error(
                Loc { column: 1, ..loc },
                "cases.rows",
                format!(
                    "row has {} values but there are {} columns",
                    vals.len(),
                    columns.len()
                ),
            ));
        }
    }
    // Each column becomes the case values of the param it names, or (a plain name) a value
    // for expressions.
    let mut vars = Vec::new();
    for (j, (col, loc)) in columns.iter().enumerate() {
        let cells: Vec<CellSpec> = rows.iter().map(|v| v[j].clone()).collect();
        let empty = cells
            .iter()
            .position(|c| matches!(c, CellSpec::Str(s) if s.is_empty()));
        let mut found = false;
        let mut failure = None;
        spec.visit("", Bound::NONE, &mut |p| {
            if p.path() == col {
                found = true;
                failure = match empty {
                    Some(row) => Some((Some(row), "no value on this row (a calibration writes none for a row without a valid candidate)".to_string())),
                    None => p.set_case(&cells).err(),
                };
            }
        });
        match failure {
            Some((Some(row), e)) => return Err(origin.cell_error(col, row, &labels, e)),
            Some((None, e)) => return Err(origin.error(*loc, col, e)),
            None => {}
        }
        let plain = col.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && col.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_');
        if !found && plain {
            vars.push(CaseVar {
                name: col.clone(),
                loc: *loc,
                cells: cells
                    .iter()
                    .map(|c| match c {
                        CellSpec::Num(x) => Cell::Num(*x),
                        CellSpec::Str(s) => Cell::Str(s.clone()),
                    })
                    .collect(),
            });
        } else if !found {
            return Err(origin.error(*loc, col, format!("case column `{col}` names no parameter of the study"))
                .help("write the dotted path of a value that is set in the study, e.g. cohorts.ts1.speed (the key must be present, even as a placeholder)"));
        }
    }
    // A carried column is a plain column of the table.
    for (name, loc) in &carry {
        if !vars.iter().any(|v| &v.name == name) {
            return Err(StudyError::new(
                path,
                *loc,
                "cases.carry",
                format!(
                    "the cases have no plain column `{name}` to carry (they have: {})",
                    vars.iter()
                        .map(|v| v.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
            .with_source(text));
        }
    }
    let cases = Cases {
        labels,
        columns: columns.iter().map(|c| c.0.clone()).collect(),
    };
    Ok(Some((cases, vars, origin)))
}

/// Keep the items of `v` whose position is `true` in `kept`.
fn retain_kept<T>(v: &mut Vec<T>, kept: &[bool]) {
    let mut j = 0;
    v.retain(|_| {
        j += 1;
        kept.get(j - 1).copied().unwrap_or(true)
    });
}

/// The column that labels the rows: `label`, else `case_label`.
fn label_column<'a>(header: impl Iterator<Item = &'a str> + Clone) -> Option<usize> {
    case_files::LABELS
        .iter()
        .find_map(|l| header.clone().position(|h| h == *l))
}
