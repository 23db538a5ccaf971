//! What a report reads from a finished dataset: the manifest, the summary in long form, the
//! peak metrics of every Monte Carlo group, the pedestrians' gait columns and a bounded
//! number of recorded runs' time series.

use crate::output::{self, Table, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// Summary columns that are statistics, not group keys.
const STATS: [&str; 16] = [
    "scenario",
    "case_label",
    "metric",
    "count",
    "runs",
    "failed",
    "mean",
    "std",
    "min",
    "p05",
    "p50",
    "p95",
    "max",
    "p_exceed_0_5",
    "p_exceed_1_0",
    "p_exceed_2_5",
];

/// The case rows as a plot axis (`case_label`, drawn as categories).
pub const CASE: &str = "case";

/// The scenarios as a plot axis, when the study has neither grid nor cases (one group per
/// scenario, e.g. one model per scenario): drawn as categories.
pub const SCENARIO: &str = "scenario";

/// Recorded runs plotted at most (each gets its own figures).
pub const MAX_RECORDED_RUNS: usize = 4;

/// A grid coordinate: numeric or a label.
#[derive(Clone, Debug, PartialEq, PartialOrd)]
pub enum Coord {
    /// A number.
    Num(f64),
    /// A label (e.g. a traffic class).
    Label(String),
}

impl Coord {
    /// As text for legends and captions.
    pub fn text(&self) -> String {
        match self {
            Coord::Num(v) => format!("{v}"),
            Coord::Label(s) => s.clone(),
        }
    }
}

/// A summary group: scenario, case and grid coordinates.
#[derive(Clone, Debug, PartialEq, PartialOrd)]
pub struct Group {
    /// Scenario name.
    pub scenario: String,
    /// Case label, with `cases:`.
    pub case: Option<String>,
    /// Grid coordinates by axis name with the `scenarios.<name>.` prefix removed (so
    /// scenarios sharing an axis share a plot), in column order.
    pub axes: Vec<(String, Coord)>,
}

impl Group {
    /// Scenario, case and the coordinates other than `but`, for a legend.
    pub fn label(&self, but: Option<&str>) -> String {
        let mut parts: Vec<String> = (but != Some(SCENARIO))
            .then(|| self.scenario.clone())
            .into_iter()
            .collect();
        parts.extend(self.case.clone().filter(|_| but != Some(CASE)));
        parts.extend(
            self.axes
                .iter()
                .filter(|(a, _)| Some(a.as_str()) != but)
                .map(|(a, c)| format!("{}={}", short_axis(a), c.text())),
        );
        parts.join(" ")
    }

    /// The coordinate on `axis` ([`CASE`]: the case label, [`SCENARIO`]: the scenario).
    pub fn at(&self, axis: &str) -> Option<Coord> {
        match axis {
            CASE => return self.case.clone().map(Coord::Label),
            SCENARIO => return Some(Coord::Label(self.scenario.clone())),
            _ => {}
        }
        self.axes
            .iter()
            .find(|(a, _)| a == axis)
            .map(|(_, c)| c.clone())
    }
}

/// The last two parts of a dotted path (`pedestrians.0.count` → `0.count`), for legends.
pub fn short_axis(path: &str) -> String {
    let parts: Vec<&str> = path.rsplitn(3, '.').collect();
    match parts.as_slice() {
        [last, prev, _] => format!("{prev}.{last}"),
        _ => path.to_string(),
    }
}

/// An axis path as plotted: `scenarios.<scenario>.` removed.
pub fn axis_name(path: &str, scenario: &str) -> String {
    path.strip_prefix(&format!("scenarios.{scenario}."))
        .unwrap_or(path)
        .to_string()
}

/// One row of `summary.parquet`.
#[derive(Clone, Debug)]
pub struct SummaryRow {
    /// The group.
    pub group: Group,
    /// Metric name, e.g. `a_max_p16` or `pedestrians.dlf1`.
    pub metric: String,
    /// Values summarised.
    pub count: u64,
    /// Statistics by column name (`mean`, `p95`, `p_exceed_1_0`, …).
    pub stats: BTreeMap<String, f64>,
}

fn str_at(t: &Table, col: &str, r: usize) -> Option<String> {
    match t.column(col)?.get(r)? {
        Some(Value::Str(s)) => Some(s.clone()),
        _ => None,
    }
}

fn f64_at(t: &Table, col: &str, r: usize) -> Option<f64> {
    t.column(col)?.get(r)?.as_ref()?.as_f64()
}

/// Group key columns of a summary table: every column that is not a statistic.
fn key_columns(t: &Table) -> Vec<String> {
    t.names()
        .iter()
        .filter(|n| !STATS.contains(&n.as_str()) && !n.starts_with("p_exceed_"))
        .cloned()
        .collect()
}

/// The group of row `r` of a table holding `scenario`, maybe `case_label`, and `keys`.
fn group_at(t: &Table, keys: &[String], r: usize) -> Group {
    let scenario = str_at(t, "scenario", r).unwrap_or_default();
    let axes = keys
        .iter()
        .filter_map(|k| {
            let c = match t.column(k)?.get(r)?.as_ref()? {
                Value::Str(s) => Coord::Label(s.clone()),
                v => Coord::Num(v.as_f64()?),
            };
            Some((axis_name(k, &scenario), c))
        })
        .collect();
    Group {
        case: str_at(t, "case_label", r),
        scenario,
        axes,
    }
}

/// Read `summary.parquet` and return its rows with the dotted key columns it has.
pub fn summary(dir: &Path) -> Result<(Vec<SummaryRow>, Vec<String>), String> {
    let path = dir.join("summary.parquet");
    let t = output::read_parquet(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let keys = key_columns(&t);
    let stats: Vec<&String> = t
        .names()
        .iter()
        .filter(|n| {
            !keys.contains(n) && !["scenario", "case_label", "metric"].contains(&n.as_str())
        })
        .collect();
    let rows = (0..t.len())
        .map(|r| SummaryRow {
            group: group_at(&t, &keys, r),
            metric: str_at(&t, "metric", r).unwrap_or_default(),
            count: f64_at(&t, "count", r).unwrap_or(0.0) as u64,
            stats: stats
                .iter()
                .filter_map(|s| Some(((*s).clone(), f64_at(&t, s, r)?)))
                .collect(),
        })
        .collect();
    Ok((rows, keys))
}

/// Every value of each peak metric (`a_max_*`) per group, read part by part from `runs/`,
/// for the groups with more than one sample; and the UK NA limit of each group, if any.
pub type Samples = BTreeMap<(String, usize), Vec<f64>>;

/// Peak-metric values of the Monte Carlo groups (`groups`, indexed) from `runs/`, keyed by
/// (metric, group index), with the UK NA limit seen in each group.
pub fn samples(
    dir: &Path,
    keys: &[String],
    groups: &[Group],
    metrics: &[String],
) -> Result<(Samples, BTreeMap<usize, f64>), String> {
    let mut out: Samples = BTreeMap::new();
    let mut uk = BTreeMap::new();
    // Groups hold floats (no `Ord`): looked up by their debug text, the same for equal groups.
    let index: BTreeMap<String, usize> = groups
        .iter()
        .enumerate()
        .map(|(i, g)| (format!("{g:?}"), i))
        .collect();
    let io = |e: std::io::Error| format!("{}: {e}", dir.join("runs").display());
    for (_, path) in output::part_files(&dir.join("runs")).map_err(io)? {
        let t = output::read_parquet(&path).map_err(io)?;
        for r in 0..t.len() {
            if str_at(&t, "status", r).as_deref() != Some("ok") {
                continue;
            }
            let Some(&i) = index.get(&format!("{:?}", group_at(&t, keys, r))) else {
                continue;
            };
            for m in metrics {
                if let Some(v) = f64_at(&t, m, r) {
                    out.entry((m.clone(), i)).or_default().push(v);
                }
            }
            if let Some(l) = f64_at(&t, "uk_na_limit", r) {
                uk.insert(i, l);
            }
        }
    }
    Ok((out, uk))
}

/// One pedestrian row's gait figures.
#[derive(Clone, Debug)]
pub struct Gait {
    /// Scenario.
    pub scenario: String,
    /// Cohort.
    pub cohort: String,
    /// `walking`, `fell`, `backwards` or `stalled`.
    pub status: String,
    /// Fig. 38 validity.
    pub valid: Option<bool>,
    /// Step frequency, Hz.
    pub fs: Option<f64>,
    /// First-harmonic DLF.
    pub dlf1: Option<f64>,
}

/// The bipedal rows (`bm1`, `bm2`) of `pedestrians/`.
pub fn gait(dir: &Path) -> Result<Vec<Gait>, String> {
    let io = |e: std::io::Error| format!("{}: {e}", dir.join("pedestrians").display());
    let mut out = Vec::new();
    for (_, path) in output::part_files(&dir.join("pedestrians")).map_err(io)? {
        let t = output::read_parquet(&path).map_err(io)?;
        for r in 0..t.len() {
            if !matches!(str_at(&t, "model", r).as_deref(), Some("bm1" | "bm2")) {
                continue;
            }
            let valid = match t.column("gait_valid").and_then(|c| c[r].clone()) {
                Some(Value::Bool(b)) => Some(b),
                _ => None,
            };
            out.push(Gait {
                scenario: str_at(&t, "scenario", r).unwrap_or_default(),
                cohort: str_at(&t, "cohort", r).unwrap_or_default(),
                status: str_at(&t, "status", r).unwrap_or_default(),
                valid,
                fs: f64_at(&t, "fs", r),
                dlf1: f64_at(&t, "dlf1", r),
            });
        }
    }
    Ok(out)
}

/// A recorded run's channels: name → (t, value) samples in time order.
#[derive(Clone, Debug, Default)]
pub struct Recorded {
    /// Run id.
    pub run_id: String,
    /// Channels in the order written.
    pub channels: Vec<(String, Vec<(f64, f64)>)>,
}

/// The first [`MAX_RECORDED_RUNS`] recorded runs of `series/`, in run order.
pub fn recorded(dir: &Path) -> Result<Vec<Recorded>, String> {
    let io = |e: std::io::Error| format!("{}: {e}", dir.join("series").display());
    let mut out: Vec<Recorded> = Vec::new();
    for (_, path) in output::part_files(&dir.join("series")).map_err(io)? {
        let t = output::read_parquet(&path).map_err(io)?;
        for r in 0..t.len() {
            let (Some(id), Some(ch), Some(x), Some(y)) = (
                str_at(&t, "run_id", r),
                str_at(&t, "channel", r),
                f64_at(&t, "t", r),
                f64_at(&t, "value", r),
            ) else {
                continue;
            };
            if out.last().is_none_or(|l| l.run_id != id) {
                if out.len() == MAX_RECORDED_RUNS {
                    return Ok(out);
                }
                out.push(Recorded {
                    run_id: id,
                    channels: Vec::new(),
                });
            }
            let run = out.last_mut().expect("pushed above");
            if run.channels.last().is_none_or(|(c, _)| *c != ch) {
                run.channels.push((ch, Vec::new()));
            }
            run.channels
                .last_mut()
                .expect("pushed above")
                .1
                .push((x, y));
        }
    }
    Ok(out)
}

/// Entry time and speed of each pedestrian row of the given runs, for the on-structure window.
pub fn entries(dir: &Path, runs: &[&str]) -> Result<BTreeMap<String, Vec<(f64, f64)>>, String> {
    let io = |e: std::io::Error| format!("{}: {e}", dir.join("pedestrians").display());
    let mut out: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for (_, path) in output::part_files(&dir.join("pedestrians")).map_err(io)? {
        let t = output::read_parquet(&path).map_err(io)?;
        for r in 0..t.len() {
            let Some(id) = str_at(&t, "run_id", r).filter(|id| runs.contains(&id.as_str())) else {
                continue;
            };
            if let (Some(at), Some(v)) = (f64_at(&t, "enter_at", r), f64_at(&t, "v", r)) {
                out.entry(id).or_default().push((at, v));
            }
        }
    }
    Ok(out)
}

/// The run's scenario, from `runs/` (for the structure length).
pub fn scenarios_of(dir: &Path, runs: &[&str]) -> Result<BTreeMap<String, String>, String> {
    let io = |e: std::io::Error| format!("{}: {e}", dir.join("runs").display());
    let mut out = BTreeMap::new();
    for (_, path) in output::part_files(&dir.join("runs")).map_err(io)? {
        let t = output::read_parquet(&path).map_err(io)?;
        for r in 0..t.len() {
            if let (Some(id), Some(s)) = (str_at(&t, "run_id", r), str_at(&t, "scenario", r))
                && runs.contains(&id.as_str())
            {
                out.insert(id, s);
            }
        }
    }
    Ok(out)
}

/// A walker on a moving or coupled surface (a `pedestrians/` row with a `td_phase`), with
/// the group of its run.
#[derive(Clone, Debug)]
pub struct SurfaceWalker {
    /// Its run's scenario, case and grid coordinates (from `runs/`).
    pub group: Group,
    /// Cohort.
    pub cohort: String,
    /// Circular mean of the surface phase at the steady touch-downs, degrees.
    pub td_phase: f64,
    /// First-harmonic DLF.
    pub dlf1: Option<f64>,
}

/// The walkers with a `td_phase` in `pedestrians/`, each joined by `run_id` to its run's
/// group in `runs/` (`keys`: the summary's key columns). Only the columns needed are read.
pub fn surface_walkers(dir: &Path, keys: &[String]) -> Result<Vec<SurfaceWalker>, String> {
    let io = |t: &str| {
        let shown = dir.join(t).display().to_string();
        move |e: std::io::Error| format!("{shown}: {e}")
    };
    let mut rows = Vec::new();
    for (_, path) in output::part_files(&dir.join("pedestrians")).map_err(io("pedestrians"))? {
        let only = ["run_id", "cohort", "td_phase", "dlf1"];
        let t = output::read_parquet_columns(&path, Some(&only)).map_err(io("pedestrians"))?;
        for r in 0..t.len() {
            if let (Some(id), Some(td)) = (str_at(&t, "run_id", r), f64_at(&t, "td_phase", r)) {
                let cohort = str_at(&t, "cohort", r).unwrap_or_default();
                rows.push((id, cohort, td, f64_at(&t, "dlf1", r)));
            }
        }
    }
    if rows.is_empty() {
        return Ok(Vec::new());
    }
    let wanted: std::collections::BTreeSet<&str> = rows.iter().map(|r| r.0.as_str()).collect();
    let mut groups: BTreeMap<String, Group> = BTreeMap::new();
    for (_, path) in output::part_files(&dir.join("runs")).map_err(io("runs"))? {
        let t = output::read_parquet(&path).map_err(io("runs"))?;
        for r in 0..t.len() {
            if let Some(id) = str_at(&t, "run_id", r).filter(|id| wanted.contains(id.as_str())) {
                groups.insert(id, group_at(&t, keys, r));
            }
        }
    }
    Ok(rows
        .into_iter()
        .filter_map(|(id, cohort, td_phase, dlf1)| {
            Some(SurfaceWalker {
                group: groups.get(&id)?.clone(),
                cohort,
                td_phase,
                dlf1,
            })
        })
        .collect())
}
