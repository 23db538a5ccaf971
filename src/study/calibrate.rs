//! `calibrate:` (docs/study-format.md "Calibration"): fit the study's free inputs (its random
//! and grid inputs) to targets case row by case row, as the thesis does (Sec. 3.4.1,
//! Fig. 38). Every candidate is a run of the study, planned and seeded as any run; this
//! module holds the spec and its load-time checks, `run::calibrate` the selection.

use super::located::StudyError;
use super::param::{Cell, Dist, Pick};
use super::spec::{ModelSpec, StudySpec, loc_of};
use super::visit::Variation;
use super::{RunPlan, Study};
use schemars::JsonSchema;
use serde::Deserialize;
use serde_saphyr::Spanned;
use sha2::{Digest, Sha256};
use statrs::distribution::ContinuousCDF;

/// `calibrate: { samples, method, valid, targets }`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CalibrateSpec {
    /// Candidates per case row and grid point: the Monte Carlo samples of the study.
    #[schemars(with = "u32")]
    pub samples: Spanned<u32>,
    /// `monte_carlo` (default): the best valid candidate of the draws; `nelder_mead`: those
    /// draws are a first stage whose best candidates start a local optimiser.
    #[serde(default)]
    pub method: Method,
    /// The optimiser's settings (`method: nelder_mead`; defaults without it).
    #[serde(default)]
    pub nelder_mead: NelderMeadSpec,
    /// Which candidates the dataset keeps: `all` (default: every candidate in `runs/` and
    /// `pedestrians/`, every optimiser evaluation in the optimiser tables) or `best` (only
    /// each row's chosen candidate, in `runs/` and `pedestrians/`).
    #[serde(default)]
    pub keep: Keep,
    /// Which candidates count: `gait_valid` (default: Fig. 38's rule) or `ok` (any run
    /// that did not fail).
    #[serde(default)]
    pub valid: Validity,
    /// What to match: metrics of the run against a case column or a value.
    #[schemars(with = "Vec<TargetSpec>")]
    pub targets: Spanned<Vec<TargetSpec>>,
}

/// How a calibration picks its candidates.
#[derive(Clone, Copy, Debug, Default, Deserialize, JsonSchema, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The thesis' procedure: the best valid draw by the weighted normalised distance.
    #[default]
    MonteCarlo,
    /// Nelder–Mead from the best Monte Carlo candidates, over the free random inputs within
    /// their ranges, until a row matches or its evaluations run out.
    NelderMead,
}

/// `nelder_mead: { starts, evaluations, step, simplex_tolerance }`.
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct NelderMeadSpec {
    /// Best valid Monte Carlo candidates the optimiser starts from, in turn (default 3).
    pub starts: u32,
    /// Optimiser runs per case row at most, over all its starts (default 200).
    pub evaluations: u32,
    /// Initial simplex edge, as a fraction of each input's range (default 0.05).
    pub step: f64,
    /// A start stops when its simplex is smaller than this fraction of every range
    /// (default 1e-4).
    pub simplex_tolerance: f64,
}

impl Default for NelderMeadSpec {
    fn default() -> Self {
        NelderMeadSpec {
            starts: 3,
            evaluations: 200,
            step: 0.05,
            simplex_tolerance: 1e-4,
        }
    }
}

/// What the candidate tables keep.
#[derive(Clone, Copy, Debug, Default, Deserialize, JsonSchema, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Keep {
    /// Every candidate (the cloud to plot).
    #[default]
    All,
    /// Only each row's chosen candidate (the disk of one run a row).
    Best,
}

/// Which candidate runs may be chosen.
#[derive(Clone, Copy, Debug, Default, Deserialize, JsonSchema, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Validity {
    /// The run is ok and the target pedestrian's `gait_valid` is true (Fig. 38).
    #[default]
    GaitValid,
    /// The run is ok.
    Ok,
}

/// One target: `{ metric: dlf1, column: dlf1_exp }` or `{ metric: fs, value: 1.8 }`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// A pedestrian column (`fs`, `dlf1`, …) or a structure column (`a_max_<point>`).
    #[schemars(with = "String")]
    pub metric: Spanned<String>,
    /// The case column holding the target of each row.
    #[serde(default)]
    #[schemars(with = "Option<String>")]
    pub column: Option<Spanned<String>>,
    /// Or one target value for every row.
    #[serde(default)]
    pub value: Option<f64>,
    /// Matched when |achieved − target| ≤ tolerance; default half a unit of the last decimal
    /// the target prints (the most decimals among the column's rows).
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// Weight in the distance (default 1).
    #[serde(default = "one")]
    pub weight: f64,
    /// The pedestrian of the run whose metric it is (default 0).
    #[serde(default)]
    pub pedestrian: u32,
}

fn one() -> f64 {
    1.0
}

/// A target as the selection uses it.
#[derive(Clone, Debug)]
pub struct Target {
    /// Output column of the metric (pedestrian or structure column).
    pub metric: String,
    /// Whether it is a `pedestrians` column (else a `runs` column).
    pub pedestrian_metric: bool,
    /// Pedestrian index for a pedestrian metric.
    pub pedestrian: u32,
    /// Target per case row.
    pub values: Vec<f64>,
    /// Matching tolerance.
    pub tolerance: f64,
    /// Weight.
    pub weight: f64,
}

/// Gait columns every bipedal walker produces (`pedestrians` table).
const BIPEDAL: &[&str] = &[
    "fs",
    "v",
    "step_length",
    "dlf1",
    "dlf2",
    "dlf3",
    "dlf4",
    "grf_max",
    "ds_duration",
    "steps",
    "theta0",
    "zdot0",
];
/// Columns only BM2 adds.
const BM2: &[&str] = &["xdot0", "e0"];
/// Columns of moving-force and SMD rows.
const LINEAR: &[&str] = &["fs", "v", "dlf1"];
/// Columns only SMD rows add.
const SMD: &[&str] = &["smd_mass", "smd_stiffness", "smd_damping", "body_a_max"];

/// Before planning: a calibration's `samples` are the study's Monte Carlo samples.
pub(super) fn prepare(spec: &mut StudySpec) -> Result<(), (super::Loc, String, String)> {
    let Some(c) = &spec.calibrate else {
        return Ok(());
    };
    if spec.monte_carlo.samples.referenced.line() != 0 {
        return Err((
            loc_of(&spec.monte_carlo.samples),
            "monte_carlo.samples".into(),
            "a calibration draws `calibrate.samples` candidates: leave out `monte_carlo`".into(),
        ));
    }
    spec.monte_carlo.samples = c.samples.clone();
    Ok(())
}

/// Every target `column` is a column of the cases (checked before unused case columns are,
/// so that a misspelt target column is named as such).
pub(super) fn check_columns(
    spec: &StudySpec,
    columns: &[String],
) -> Result<(), (super::Loc, String, String)> {
    let Some(c) = &spec.calibrate else {
        return Ok(());
    };
    for (i, t) in c.targets.value.iter().enumerate() {
        if let Some(col) = &t.column
            && !columns.contains(&col.value)
        {
            return Err((
                loc_of(col),
                format!("calibrate.targets.{i}.column"),
                format!(
                    "the cases have no column `{}` (they have: {})",
                    col.value,
                    columns.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// Whether the calibration reads case column `name` (so it is not an unused column).
pub(super) fn reads_column(spec: &StudySpec, name: &str) -> bool {
    spec.calibrate.as_ref().is_some_and(|c| {
        c.targets
            .value
            .iter()
            .any(|t| t.column.as_ref().is_some_and(|col| col.value == name))
    })
}

/// The load-time checks: cases to calibrate, known target columns, metrics the models
/// produce, and a free input in every scenario.
pub(super) fn check(study: &Study) -> Result<(), StudyError> {
    let Some(c) = &study.spec.calibrate else {
        return Ok(());
    };
    let Some(cases) = &study.cases else {
        return Err(study
            .error(
                loc_of(&c.samples),
                "calibrate",
                "a calibration needs `cases:`: each case row is one calibration problem",
            )
            .help("give the targets and the experimental inputs one row per crossing, e.g. `cases: { csv: cases/table_a1.csv }`"));
    };
    if c.targets.value.is_empty() {
        return Err(study.error(
            loc_of(&c.targets),
            "calibrate.targets",
            "a calibration needs at least one target, e.g. { metric: dlf1, column: dlf1_exp }",
        ));
    }
    targets(study, c, cases.labels.len())?;
    let nm = &c.nelder_mead;
    let sane = nm.starts >= 1
        && nm.evaluations >= 1
        && nm.step > 0.0
        && nm.step <= 1.0
        && nm.simplex_tolerance > 0.0
        && nm.simplex_tolerance.is_finite();
    if !sane {
        return Err(study
            .error(
                loc_of(&c.samples),
                "calibrate.nelder_mead",
                "`starts` and `evaluations` must be at least 1, `step` in (0, 1] and `simplex_tolerance` positive",
            )
            .help("e.g. `nelder_mead: { starts: 3, evaluations: 200, step: 0.05, simplex_tolerance: 1e-4 }`"));
    }
    for (i, (s, plan)) in study.spec.scenarios.iter().zip(&study.plans).enumerate() {
        if c.method == Method::NelderMead && study.optimised_inputs(i).is_empty() {
            return Err(study
                .error(
                    loc_of(&c.samples),
                    "calibrate.method",
                    format!(
                        "scenario `{}` has no random numeric input for `nelder_mead` to move (grid and choice inputs stay at their Monte Carlo values)",
                        s.name.value
                    ),
                )
                .help("give an input to fit a range, e.g. `damping_ratio: { uniform: [0.03, 0.13] }`, or use `method: monte_carlo`"));
        }
        if free_inputs(plan).is_empty() {
            return Err(study
                .error(
                    loc_of(&c.samples),
                    "calibrate",
                    format!(
                        "scenario `{}` has no free input to calibrate: every input is fixed or set by the cases",
                        s.name.value
                    ),
                )
                .help("give the inputs to fit a range, e.g. `damping_ratio: { uniform: [0.03, 0.13] }`, or a grid"));
        }
        let produced = produced(study, s);
        for (i, t) in c.targets.value.iter().enumerate() {
            if !produced.contains(&t.metric.value) {
                return Err(study
                    .error(
                        loc_of(&t.metric),
                        &format!("calibrate.targets.{i}.metric"),
                        format!(
                            "scenario `{}` does not produce `{}`",
                            s.name.value, t.metric.value
                        ),
                    )
                    .help(format!(
                        "its models and structure give: {}",
                        produced.join(", ")
                    )));
            }
        }
    }
    Ok(())
}

/// The free inputs of a scenario: its random and grid slots (not those the cases set).
pub fn free_inputs(plan: &super::ScenarioPlan) -> Vec<usize> {
    let mut v: Vec<usize> = plan.random.iter().chain(&plan.axes).copied().collect();
    v.sort_unstable();
    v
}

/// The metric columns a scenario fills: its pedestrians' gait or load columns, and the
/// structure columns of its response points.
fn produced(study: &Study, s: &super::spec::ScenarioSpec) -> Vec<String> {
    let mut out: Vec<&str> = Vec::new();
    for p in &s.pedestrians {
        let Some(cohort) = study.spec.cohorts.get(&p.cohort.value) else {
            continue;
        };
        match &cohort.model.value {
            ModelSpec::Bipedal(b) => {
                out.extend(BIPEDAL);
                if b.dof.listed_values().iter().any(|d| **d == 2) {
                    out.extend(BM2);
                }
            }
            ModelSpec::Smd(_) => out.extend(LINEAR.iter().chain(SMD)),
            ModelSpec::MovingForce(_) => out.extend(LINEAR),
        }
    }
    let mut out: Vec<String> = out.into_iter().map(String::from).collect();
    if let Some(st) = study.spec.structures.get(&s.structure.value) {
        for point in st.points.keys() {
            out.extend(["a_max_", "a_rms_", "a_rms_1s_max_"].map(|m| format!("{m}{point}")));
        }
    }
    out.sort();
    out.dedup();
    out
}

/// The targets with their values per case row and tolerances; an unknown column, a target
/// with neither or both of `column` and `value`, or a bad tolerance or weight is an error.
fn targets(study: &Study, c: &CalibrateSpec, rows: usize) -> Result<Vec<Target>, StudyError> {
    let mut out = Vec::new();
    for (i, t) in c.targets.value.iter().enumerate() {
        let key = format!("calibrate.targets.{i}");
        let values = match (&t.column, t.value) {
            (Some(col), None) => {
                let slot = study.slots.iter().find(|s| s.path == col.value);
                let Some(Variation::Case(cells)) = slot.map(|s| &s.variation) else {
                    let columns = study
                        .cases
                        .as_ref()
                        .map_or(String::new(), |c| c.columns.join(", "));
                    return Err(study
                        .error(
                            loc_of(col),
                            &format!("{key}.column"),
                            format!("the cases have no column `{}`", col.value),
                        )
                        .help(format!("name one of the case columns: {columns}")));
                };
                cells
                    .iter()
                    .map(|c| match c {
                        Cell::Num(x) => *x,
                        Cell::Str(_) => f64::NAN,
                    })
                    .collect()
            }
            (None, Some(v)) => vec![v; rows],
            _ => {
                return Err(study.error(
                    loc_of(&t.metric),
                    &key,
                    "give a target either `column` (a case column) or `value`, not both or neither",
                ));
            }
        };
        if let Some(row) = values.iter().position(|v| !v.is_finite()) {
            let label = study.cases.as_ref().map_or("", |c| c.labels[row].as_str());
            return Err(study.error(
                loc_of(&t.metric),
                &key,
                format!("the target of case `{label}` is not a number"),
            ));
        }
        let tolerance = t.tolerance.unwrap_or_else(|| printed_half_unit(&values));
        if !(tolerance > 0.0 && tolerance.is_finite() && t.weight > 0.0 && t.weight.is_finite()) {
            return Err(study.error(
                loc_of(&t.metric),
                &key,
                "`tolerance` and `weight` must be positive numbers",
            ));
        }
        if c.targets.value[..i]
            .iter()
            .any(|o| o.metric.value == t.metric.value)
        {
            return Err(study.error(
                loc_of(&t.metric),
                &format!("{key}.metric"),
                format!("`{}` is targeted twice", t.metric.value),
            ));
        }
        out.push(Target {
            pedestrian_metric: !t.metric.value.starts_with("a_"),
            metric: t.metric.value.clone(),
            pedestrian: t.pedestrian,
            values,
            tolerance,
            weight: t.weight,
        });
    }
    Ok(out)
}

/// Half a unit of the last decimal the values print (the most decimals among them):
/// 0.22 and 0.3 → 0.005.
fn printed_half_unit(values: &[f64]) -> f64 {
    let decimals = values
        .iter()
        .map(|v| {
            let s = format!("{v}");
            s.split_once('.').map_or(0, |(_, d)| d.len())
        })
        .max()
        .unwrap_or(0);
    0.5 * 10f64.powi(-(decimals.min(15) as i32))
}

impl Study {
    /// The calibration's targets, checked at load (None without `calibrate:`).
    pub fn calibration_targets(&self) -> Option<Vec<Target>> {
        let c = self.spec.calibrate.as_ref()?;
        let rows = self.cases.as_ref().map_or(1, |c| c.labels.len());
        targets(self, c, rows).ok()
    }
}

impl Study {
    /// The inputs the optimiser moves in scenario `scenario`: its random numeric inputs.
    pub fn optimised_inputs(&self, scenario: usize) -> Vec<usize> {
        self.plans[scenario]
            .random
            .iter()
            .copied()
            .filter(|&s| matches!(self.slots[s].variation, Variation::Random(_)))
            .collect()
    }

    /// The range of random input `slot` in `run` as the optimiser sees it: its distribution
    /// and, for a range of case expressions, its bounds on the run's row.
    fn unit_range(&self, run: &RunPlan, slot: usize) -> Option<(&Dist, (f64, f64))> {
        let Variation::Random(d) = &self.slots[slot].variation else {
            return None;
        };
        let bounds = self
            .ranges
            .iter()
            .find(|r| r.slot == slot)
            .map_or((0.0, 1.0), |r| r.bounds(|i| self.num(i, run.picks[i])));
        Some((d, bounds))
    }

    /// Where candidate `run` sits in the unit cube of `inputs`: each input's quantile in its
    /// distribution (its fraction of a uniform range).
    pub fn unit_point(&self, run: &RunPlan, inputs: &[usize]) -> Vec<f64> {
        let phi = statrs::distribution::Normal::standard();
        inputs
            .iter()
            .map(|&slot| {
                let x = self.num(slot, run.picks[slot]);
                let Some((d, (lo, hi))) = self.unit_range(run, slot) else {
                    return 0.5;
                };
                let u = match *d {
                    Dist::Uniform { low, high } => (x - low) / (high - low),
                    Dist::UniformOf { .. } => (x - lo) / (hi - lo),
                    Dist::Normal { mean, sd } => phi.cdf((x - mean) / sd),
                    Dist::LogNormal { mean, sd } => {
                        let s2 = (1.0 + (sd / mean).powi(2)).ln();
                        phi.cdf((x.ln() - mean.ln() + s2 / 2.0) / s2.sqrt())
                    }
                    Dist::TruncatedNormal { mean, sd, min, max } => {
                        let (a, b) = (phi.cdf((min - mean) / sd), phi.cdf((max - mean) / sd));
                        (phi.cdf((x - mean) / sd) - a) / (b - a)
                    }
                };
                if u.is_finite() {
                    u.clamp(0.0, 1.0)
                } else {
                    0.5
                }
            })
            .collect()
    }

    /// Evaluation `k` of the optimiser from candidate `base`: the same scenario, case and grid
    /// point with `inputs` at unit point `u` (clamped into the cube; a normal's tails at
    /// quantiles 1e-9 and 1 − 1e-9), expressions evaluated again. Its id hashes the base id
    /// and `k`, so it is seeded as every run is; its sample is `calibrate.samples + k`.
    pub fn refined_plan(&self, base: &RunPlan, k: u32, inputs: &[usize], u: &[f64]) -> RunPlan {
        let phi = statrs::distribution::Normal::standard();
        let mut picks = base.picks.clone();
        for (&slot, &ui) in inputs.iter().zip(u) {
            let ui = ui.clamp(0.0, 1.0);
            if let Some((d, (lo, hi))) = self.unit_range(base, slot) {
                let x = match *d {
                    Dist::Uniform { low, high } => low + (high - low) * ui,
                    Dist::UniformOf { .. } => lo + (hi - lo) * ui,
                    _ => d.from_standard_normal(phi.inverse_cdf(ui.clamp(1e-9, 1.0 - 1e-9))),
                };
                picks[slot] = Pick::Num(x);
            }
        }
        self.eval_exprs(&self.plans[base.scenario], &mut picks);
        let mut key = Sha256::new();
        key.update(base.id.to_le_bytes());
        key.update(b"nelder_mead");
        key.update(k.to_le_bytes());
        RunPlan {
            index: base.index,
            id: u64::from_le_bytes(key.finalize()[..8].try_into().expect("8 bytes")),
            scenario: base.scenario,
            case: base.case,
            sample: self.spec.monte_carlo.samples.value + k,
            picks,
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn tolerance_is_half_the_last_printed_decimal() {
        assert_eq!(super::printed_half_unit(&[0.22, 0.3]), 0.005);
        assert_eq!(super::printed_half_unit(&[2.0]), 0.5);
        assert!((super::printed_half_unit(&[1.125]) - 0.0005).abs() < 1e-15);
    }
}
