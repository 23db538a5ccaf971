//! The study file as written (docs/study-format.md): serde types with every scalar a
//! [`Param`], parsed with `deny_unknown_fields` so a typo points at its own line.

use super::located::Loc;
use super::names::{Grouping, Named, Scheme, SmdSet, TrafficClass};
use super::param::{Cell, Param, ParamValue};
use crate::pedestrian::bipedal::{FootPlacement, laws::Law};
use crate::pedestrian::linear::DlfLaw;
use crate::solver::bipedal::InitialConditions;
use crate::structure::Direction;
use schemars::JsonSchema;
use serde::Deserialize;
use serde_saphyr::Spanned;
use std::collections::BTreeMap;

/// A name written in the study (cohort, structure, law), with its location.
pub type Name = Spanned<String>;

/// The whole study file.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Study name; output goes to `<out>/<study>/`.
    #[schemars(with = "String")]
    pub study: Spanned<String>,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// Master seed: every run's random stream derives from it.
    #[serde(default)]
    pub seed: u64,
    /// Integrator settings.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Structures and surfaces by name.
    pub structures: BTreeMap<String, StructureSpec>,
    /// Pedestrian cohorts by name.
    pub cohorts: BTreeMap<String, CohortSpec>,
    /// Scenarios: which pedestrians walk on which structure.
    pub scenarios: Vec<ScenarioSpec>,
    /// Monte Carlo samples per grid point.
    #[serde(default)]
    pub monte_carlo: MonteCarloSpec,
    /// Published tables as rows of values that change together.
    #[serde(default)]
    pub cases: Option<CasesSpec>,
    /// Correlated random inputs (Gaussian copula of their normal scores).
    #[serde(default)]
    pub correlations: Vec<CorrelationSpec>,
    /// Published values checked by `stride check`.
    #[serde(default)]
    pub expect: Vec<ExpectSpec>,
    /// Fit the free inputs to targets, case row by case row (`calibration.parquet`).
    #[serde(default)]
    pub calibrate: Option<super::calibrate::CalibrateSpec>,
    /// Per-run metrics as expressions of the run's metrics and inputs (`runs/` columns).
    #[serde(default)]
    pub derived: BTreeMap<String, super::derived::DerivedSpec>,
    /// The study's walking-test records and their layout, read by `stride gait --config
    /// STUDY` (docs/records.md "Configuration"); `stride run` does not read them.
    #[serde(default)]
    pub records: Option<serde_json::Value>,
}

/// Integrator settings (`solver:`).
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Time step, s; absent: the largest step the default rule gives for the run's
    /// frequencies (docs/models.md "Default step").
    #[serde(default)]
    pub dt: Option<Param<f64>>,
    /// `rk4` (every model); `exact` (exact oscillator propagators, load and SMD coupling held
    /// linear) or `exact_quadratic` (both held quadratic; the default for MF/SMD runs); `ab4`
    /// (Adams–Bashforth 4 between gait events, RK4 across them; the default for bipedal runs).
    #[serde(default)]
    pub integrator: Option<Param<Scheme>>,
    /// Keep every Nth sample of the recorded time series (default 1: every sample), for users
    /// who want less of a long run.
    #[serde(default)]
    pub series_every: SeriesEvery,
}

/// A decimation of the recorded series: every Nth sample from the first, N ≥ 1.
#[derive(Clone, Copy, Debug, JsonSchema)]
#[serde(transparent)]
pub struct SeriesEvery(#[schemars(range(min = 1))] pub u32);

impl Default for SeriesEvery {
    fn default() -> Self {
        SeriesEvery(1)
    }
}

impl<'de> Deserialize<'de> for SeriesEvery {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match u32::deserialize(d)? {
            0 => Err(serde::de::Error::custom(
                "`series_every: 0` keeps no sample: give a whole number of samples ≥ 1 (1 keeps every sample)",
            )),
            n => Ok(SeriesEvery(n)),
        }
    }
}

/// A structure (modal) or a surface (rigid, prescribed motion).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StructureSpec {
    /// Walking path on the structure, m.
    #[serde(default)]
    pub length: Option<Param<f64>>,
    /// Vertical modes.
    #[serde(default)]
    pub modes: Vec<ModeSpec>,
    /// Response points: name → position along the path, m.
    #[serde(default)]
    pub points: BTreeMap<String, Param<f64>>,
    /// UK NA to BS EN 1991-2 factors for the Eq. 2 limit check.
    #[serde(default)]
    pub uk_na: Option<UkNaSpec>,
    /// A surface instead of modes: `rigid` or `{ sine: {...} }`.
    #[serde(default)]
    #[schemars(with = "Option<SurfaceSpec>")]
    pub surface: Option<Spanned<SurfaceSpec>>,
}

/// Eq. 2 factors (Tables 7–9): a_limit = 1.0 k1 k2 k3 k4, within 0.5–2.0 m/s².
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UkNaSpec {
    /// Site usage factor k1 (Table 7).
    pub k1: Param<f64>,
    /// Route redundancy factor k2 (Table 8).
    pub k2: Param<f64>,
    /// Structure height factor k3 (Table 9).
    pub k3: Param<f64>,
    /// Exposure factor k4 (1.0 unless determined otherwise).
    #[serde(default = "one")]
    pub k4: Param<f64>,
}

fn one() -> Param<f64> {
    Param::fixed(1.0)
}

/// A surface with no modes.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SurfaceSpec {
    /// Motionless ground.
    Rigid,
    /// y(t) = d sin(2π f t + φ) (Eqs. 34–35).
    Sine(Box<SineSpec>),
}

/// Prescribed sinusoidal surface motion.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SineSpec {
    /// Acceleration amplitude, m/s².
    pub acceleration: Param<f64>,
    /// Frequency, Hz.
    pub frequency: Param<f64>,
    /// Phase at t = 0 (the first touch-down), degrees.
    #[serde(default = "zero")]
    pub phase: Param<f64>,
}

fn zero() -> Param<f64> {
    Param::fixed(0.0)
}

/// One vertical mode.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModeSpec {
    /// Modal mass for the shape as scaled, kg.
    pub mass: Param<f64>,
    /// Natural frequency, Hz.
    pub frequency: Param<f64>,
    /// Damping ratio (fraction of critical, e.g. 0.0084).
    pub damping: Param<f64>,
    /// Mode shape φ(x).
    #[schemars(with = "ShapeSpec")]
    pub shape: Spanned<ShapeSpec>,
}

/// A mode shape as written.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// Safe expression of x (m) with pi, sin, cos, exp, sqrt, ^.
    Expr(String),
    /// Σ c_k x^k.
    Polynomial(Vec<f64>),
    /// sin(n π x / L).
    Sine(SineShapeSpec),
    /// [[x, φ], ...], linear interpolation.
    Table(Vec<[f64; 2]>),
    /// A CSV file with columns x, phi (relative to the study file).
    Csv(String),
    /// shape(x) up to `about`, −shape(2·about − x) beyond.
    Mirror(MirrorSpec),
}

/// `sine: { length, half_waves }`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SineShapeSpec {
    /// Length L, m.
    pub length: f64,
    /// Number of half-waves n over L.
    #[serde(default = "one_u32")]
    pub half_waves: u32,
}

fn one_u32() -> u32 {
    1
}

/// `mirror: { about, shape }`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MirrorSpec {
    /// Mirror point, m.
    pub about: f64,
    /// The shape up to `about`.
    #[schemars(with = "ShapeSpec")]
    pub shape: Box<Spanned<ShapeSpec>>,
}

/// A pedestrian cohort: body, gait and model.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CohortSpec {
    /// Body mass, kg.
    pub mass: Param<f64>,
    /// Body height, m (used by bipedal parameter laws).
    #[serde(default)]
    pub height: Option<Param<f64>>,
    /// Step frequency f_s, Hz.
    #[serde(default)]
    pub step_frequency: Option<Param<f64>>,
    /// Walking speed, m/s.
    #[serde(default)]
    pub speed: Option<Param<f64>>,
    /// Step length d_s, m.
    #[serde(default)]
    pub step_length: Option<Param<f64>>,
    /// Pedestrian model.
    #[schemars(with = "ModelSpec")]
    pub model: Spanned<ModelSpec>,
    /// Rigid-surface DLFs for MF and SMD: a list per harmonic, or a Table 10 law.
    #[serde(default)]
    #[schemars(with = "Option<DlfSpec>")]
    pub dlf: Option<Spanned<DlfSpec>>,
    /// Phase θ_i of each listed harmonic, degrees (default 0 for the 1st, 90 for the others).
    #[serde(default)]
    pub dlf_phases: Option<Vec<Param<f64>>>,
    /// Time-varying step frequency (step losing): [[t, f_s], ...] or a CSV with columns t, fs.
    #[serde(default)]
    #[schemars(with = "Option<PacingSpec>")]
    pub pacing: Option<Spanned<PacingSpec>>,
}

/// DLFs: `[0.27, 0.1]`, a Table 10 law name `young-2001`, or `{ law: ... }` (the law may be
/// a grid axis: `{ law: { grid: [young-2001, setra-2006] } }`).
#[derive(Debug)]
pub enum DlfSpec {
    /// Explicit amplitudes per harmonic.
    Values(Vec<Param<f64>>),
    /// A Table 10 law by name.
    Law(Param<DlfLaw>),
}

impl JsonSchema for DlfSpec {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Dlf".into()
    }
    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let values = g.subschema_for::<Vec<Param<f64>>>();
        let law = g.subschema_for::<Param<DlfLaw>>();
        let name = g.subschema_for::<DlfLaw>();
        schemars::json_schema!({
            "description": "DLF amplitude per harmonic ([0.27, 0.1]), a Table 10 law name (young-2001), or { law: NAME-or-grid }",
            "anyOf": [values, name, { "type": "object", "properties": { "law": law }, "required": ["law"], "additionalProperties": false }]
        })
    }
}

impl<'de> Deserialize<'de> for DlfSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{self, MapAccess, SeqAccess, Visitor};
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = DlfSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a list of DLFs per harmonic ([0.27, 0.1]), a law name (young-2001), or { law: ... }")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<DlfSpec, E> {
                <DlfLaw as Named>::from_name(v)
                    .map(|law| DlfSpec::Law(Param::fixed(law)))
                    .map_err(E::custom)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<DlfSpec, A::Error> {
                let mut out = Vec::new();
                while let Some(p) = seq.next_element::<Param<f64>>()? {
                    out.push(p);
                }
                Ok(DlfSpec::Values(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<DlfSpec, A::Error> {
                match map.next_key::<String>()?.as_deref() {
                    Some("law") => {
                        let law = map.next_value::<Param<DlfLaw>>()?;
                        if let Some(k) = map.next_key::<String>()? {
                            return Err(de::Error::unknown_field(&k, &["law"]));
                        }
                        Ok(DlfSpec::Law(law))
                    }
                    Some(k) => Err(de::Error::unknown_field(k, &["law"])),
                    None => Err(de::Error::custom("empty dlf map: write { law: NAME }")),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// A pacing-rate history.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PacingSpec {
    /// [[t, f_s], ...] in s and Hz.
    History(Vec<[f64; 2]>),
    /// CSV file with columns t, fs (relative to the study file).
    Csv(String),
}

/// The pedestrian model of a cohort.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ModelSpec {
    /// Moving force (Eqs. 3–6).
    MovingForce(EmptySpec),
    /// Spring–mass–damper (Eqs. 9–17).
    Smd(Box<SmdSpec>),
    /// Damped bipedal inverted pendulum (BM1/BM2).
    Bipedal(Box<BipedalSpec>),
}

/// `{}`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EmptySpec {}

/// SMD body: a named set or explicit values.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SmdSpec {
    /// Named set of Tables 12–13.
    #[serde(default)]
    pub parameters: Option<Param<SmdSet>>,
    /// Body modal mass m_p, kg.
    #[serde(default)]
    pub mass: Option<Param<f64>>,
    /// Body stiffness k_p, N/m.
    #[serde(default)]
    pub stiffness: Option<Param<f64>>,
    /// Body damping c_p, N·s/m.
    #[serde(default)]
    pub damping: Option<Param<f64>>,
    /// ξ_p for gomez-2016 / shahabpoor-2016 (fraction).
    #[serde(default)]
    pub damping_ratio: Option<Param<f64>>,
    /// f_np for gomez-2016 / shahabpoor-2016, Hz.
    #[serde(default)]
    pub natural_frequency: Option<Param<f64>>,
}

/// BM1/BM2 keys as docs/study-format.md "Bipedal" lists them.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BipedalSpec {
    /// 1 = BM1, 2 = BM2.
    pub dof: Param<u32>,
    /// L_p, m.
    #[serde(default)]
    pub rest_length: Option<Param<f64>>,
    /// k_leg, N/m.
    #[serde(default)]
    pub leg_stiffness: Option<Param<f64>>,
    /// ξ (fraction).
    #[serde(default)]
    pub damping_ratio: Option<Param<f64>>,
    /// θ0, degrees from horizontal.
    #[serde(default)]
    pub attack_angle: Option<Param<f64>>,
    /// ż(0), m/s.
    #[serde(default)]
    pub vertical_velocity: Option<Param<f64>>,
    /// ẋ(0), m/s (BM2).
    #[serde(default)]
    pub forward_velocity: Option<Param<f64>>,
    /// E0: `initial` or joules (BM2).
    #[serde(default)]
    pub energy: Option<Param<EnergyValue>>,
    /// `fixed_step_length` (default) or `fixed_attack_angle`.
    #[serde(default)]
    pub foot_placement: Option<Param<FootPlacement>>,
    /// `given` (default) or `converge` (walk on rigid ground until the TD state repeats).
    #[serde(default)]
    pub initial_conditions: Option<Param<InitialConditions>>,
    /// A parameter law instead of values (Tables 14–16).
    #[serde(default)]
    pub law: Option<Param<Law>>,
}

/// BM2 target energy E0: `initial` (Eq. 30 at t = 0, the default) or a value in joules.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EnergyValue {
    /// E of the initial state.
    Initial,
    /// A given E0, J.
    Joules(f64),
}

impl JsonSchema for EnergyValue {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Energy".into()
    }
    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({ "description": "`initial` or joules", "anyOf": [{ "const": "initial" }, { "type": "number" }] })
    }
}

impl<'de> Deserialize<'de> for EnergyValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{self, Visitor};
        struct V;
        impl Visitor<'_> for V {
            type Value = EnergyValue;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("`initial` or an energy in joules")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<EnergyValue, E> {
                if v == "initial" {
                    Ok(EnergyValue::Initial)
                } else {
                    Err(E::invalid_value(de::Unexpected::Str(v), &self))
                }
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<EnergyValue, E> {
                Ok(EnergyValue::Joules(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<EnergyValue, E> {
                Ok(EnergyValue::Joules(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<EnergyValue, E> {
                Ok(EnergyValue::Joules(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

impl ParamValue for EnergyValue {
    fn from_f64(v: f64) -> Option<Self> {
        Some(EnergyValue::Joules(v))
    }
    fn cell(&self) -> Cell {
        match self {
            EnergyValue::Initial => Cell::Str("initial".into()),
            EnergyValue::Joules(j) => Cell::Num(*j),
        }
    }
}

/// A scenario: one structure and its pedestrians.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Scenario name (output `scenario` column).
    #[schemars(with = "String")]
    pub name: Spanned<String>,
    /// Structure or surface name.
    #[schemars(with = "String")]
    pub structure: Name,
    /// Pedestrians (none in a `guideline` scenario).
    #[serde(default)]
    pub pedestrians: Vec<PedestrianSpec>,
    /// Fixed duration, s (required on rigid and prescribed surfaces).
    #[serde(default)]
    pub duration: Option<Param<f64>>,
    /// Time after the last pedestrian leaves, s.
    #[serde(default)]
    pub tail: Option<Param<f64>>,
    /// Gait transient excluded from gait figures, s (default 5).
    #[serde(default)]
    pub transient: Option<Param<f64>>,
    /// Record time series for this scenario (as `--series`).
    #[serde(default)]
    pub record: bool,
    /// A design-guideline procedure instead of pedestrians (docs/study-format.md "Design
    /// guidelines").
    #[serde(default)]
    pub guideline: Option<GuidelineSpec>,
}

/// `guideline: { procedure, class, width, load }`: a code's load on every mode of the
/// structure, each at its own frequency, and its verdict.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GuidelineSpec {
    /// `hivoss-2008`, `setra-2006` or `uk-na-2008`.
    pub procedure: Param<crate::guideline::Procedure>,
    /// HiVoSS `tc1`–`tc5`, Sétra `i`–`iii` (`iv` asks no check), UK NA `a`–`d`.
    pub class: Param<crate::guideline::Class>,
    /// Deck width b, m.
    pub width: Param<f64>,
    /// UK NA load case: `crowd` (default), `walkers` or `joggers`.
    #[serde(default)]
    pub load: Option<Param<crate::guideline::UkNaLoad>>,
    /// HiVoSS/Sétra verdict: the Table 6 class whose upper bound is the limit (default
    /// `cl2`, 1.0 m/s²).
    #[serde(default)]
    pub comfort: Option<Param<crate::metrics::structural::ComfortClass>>,
    /// UK NA k(f_v) instead of the digitised Fig. NA.8.
    #[serde(default)]
    pub k: Option<Param<f64>>,
    /// UK NA γ instead of the digitised Fig. NA.9.
    #[serde(default)]
    pub gamma: Option<Param<f64>>,
}

/// A pedestrian entry of a scenario.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PedestrianSpec {
    /// Cohort name.
    #[schemars(with = "String")]
    pub cohort: Name,
    /// N identical pedestrians walking together at one point.
    #[serde(default = "one_count")]
    pub count: Param<u32>,
    /// How the `count` walk: `synchronised` (default, in step) or `random_phase` (each
    /// with its own gait phase, uniform on 0–360°).
    #[serde(default)]
    pub group: Option<Param<Grouping>>,
    /// Entry time, s (for a stream: arrivals start after it).
    #[serde(default = "zero")]
    pub enter_at: Param<f64>,
    /// The end they enter at: `forward` (default, at x = 0 towards +x) or `backward` (at
    /// x = L towards 0). A crowd flowing both ways is two stream entries, one per direction.
    #[serde(default)]
    pub direction: Option<Param<Direction>>,
    /// A stream of pedestrians (a crowd) instead of one entry: Poisson arrivals, each
    /// arrival (a group of `count`) with its own draws from the cohort's distributions.
    #[serde(default)]
    pub stream: Option<StreamSpec>,
}

/// Poisson arrivals from a crowd density (persons/m², or a traffic class of Tables 3–5) or
/// a flow rate (persons/s), for a duration.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StreamSpec {
    /// Crowd density on the deck, persons/m²; arrival rate = density × width × speed.
    #[serde(default)]
    pub density: Option<Param<f64>>,
    /// Traffic class instead of a density: hivoss-tc2..tc5, setra-i..iii, uk-na-b..d.
    #[serde(default)]
    pub class: Option<Param<TrafficClass>>,
    /// Flow rate instead of a density, persons/s.
    #[serde(default)]
    pub flow: Option<Param<f64>>,
    /// Deck width, m (with `density` or `class`).
    #[serde(default)]
    pub width: Option<Param<f64>>,
    /// Arrivals happen during this time after `enter_at`, s.
    pub duration: Param<f64>,
}

fn one_count() -> Param<u32> {
    Param::fixed(1)
}

/// `monte_carlo: { samples: N }`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloSpec {
    /// Random draws per grid point.
    #[schemars(with = "u32")]
    pub samples: Spanned<u32>,
}

impl Default for MonteCarloSpec {
    fn default() -> Self {
        MonteCarloSpec {
            samples: Spanned::new(
                1,
                serde_saphyr::Location::UNKNOWN,
                serde_saphyr::Location::UNKNOWN,
            ),
        }
    }
}

/// A correlation between two random inputs, e.g. step frequency and speed:
/// `{ between: [cohorts.crowd.step_frequency, cohorts.crowd.speed], rho: 0.6 }`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CorrelationSpec {
    /// Dotted paths of two inputs with a random distribution.
    #[schemars(with = "[String; 2]")]
    pub between: Spanned<Vec<Spanned<String>>>,
    /// Correlation coefficient of their normal scores, in (−1, 1).
    #[schemars(with = "f64")]
    pub rho: Spanned<f64>,
}

/// Case rows.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CasesSpec {
    /// Dotted paths of the parameters set by each row; a plain name (`v_exp`) is a value for
    /// `expr` scalars only.
    #[serde(default)]
    #[schemars(with = "Vec<String>")]
    pub columns: Vec<Spanned<String>>,
    /// Inline rows.
    #[serde(default)]
    #[schemars(with = "Vec<CaseRowSpec>")]
    pub rows: Vec<Spanned<CaseRowSpec>>,
    /// Or a CSV file: header = dotted paths (plus an optional `label` or `case_label`).
    #[serde(default)]
    #[schemars(with = "Option<String>")]
    pub csv: Option<Spanned<String>>,
    /// Or a Parquet file, e.g. a calibration's `calibration.parquet`: its chosen inputs (dotted
    /// paths) set the parameters, `case_label` names the rows.
    #[serde(default)]
    #[schemars(with = "Option<String>")]
    pub parquet: Option<Spanned<String>>,
    /// Plain case columns kept although nothing reads them (published values to compare
    /// with): each is a `runs` column and, in a calibration, a `calibration.parquet` column.
    #[serde(default)]
    #[schemars(with = "Vec<String>")]
    pub carry: Vec<Spanned<String>>,
}

/// One inline case row.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CaseRowSpec {
    /// Row label, e.g. `A.4 slow 1`.
    #[serde(default)]
    pub label: Option<String>,
    /// One value per column.
    pub values: Vec<CellSpec>,
}

/// A case cell: number or name.
#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(untagged)]
pub enum CellSpec {
    /// A number.
    Num(f64),
    /// A name.
    Str(String),
}

/// A published value to compare with.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExpectSpec {
    /// Scenario name.
    #[schemars(with = "String")]
    pub scenario: Name,
    /// Case row, by index or label.
    #[serde(default)]
    pub case: Option<CellSpec>,
    /// Grid coordinates selecting runs: dotted path → value.
    #[serde(default)]
    pub at: BTreeMap<String, CellSpec>,
    /// Pedestrian index, for gait metrics.
    #[serde(default)]
    pub pedestrian: Option<u32>,
    /// Output column name, e.g. `a_max_midspan` or `dlf1`.
    #[schemars(with = "String")]
    pub metric: Name,
    /// Statistic of the selected runs' values compared with `value`: `mean` (default),
    /// `min`, `max`, `p95`, `p50`, … or `p_exceed_0_5`, …
    #[serde(default)]
    pub statistic: Option<super::statistic::Statistic>,
    /// Published value: a number, or `{ column: NAME }` for each case row's own value.
    pub value: ExpectValue,
    /// With `value: { column }`: the case rows that must be within tolerance (default all).
    #[serde(default)]
    pub rows: Option<u32>,
    /// Relative tolerance (fraction).
    #[serde(default)]
    pub rel_tol: Option<f64>,
    /// Absolute tolerance, in the metric's unit.
    #[serde(default)]
    pub abs_tol: Option<f64>,
    /// Where the value was published.
    #[serde(default)]
    pub source: Option<String>,
}

/// Location helper for spanned values.
pub fn loc_of<T>(s: &Spanned<T>) -> Loc {
    Loc::from(s.referenced)
}

/// An expectation's published value: one number, or a case column holding each row's.
#[derive(Debug, JsonSchema)]
#[serde(untagged)]
pub enum ExpectValue {
    /// One value for the selected runs.
    Num(f64),
    /// `{ column: NAME }`: each case row compared with its own value of this case column.
    Column {
        /// A case column (a plain name or a dotted path the cases set).
        #[schemars(with = "String")]
        column: Name,
    },
}

impl<'de> Deserialize<'de> for ExpectValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{self, MapAccess, Visitor};
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ExpectValue;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number or { column: NAME }")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ExpectValue, E> {
                Ok(ExpectValue::Num(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ExpectValue, E> {
                Ok(ExpectValue::Num(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ExpectValue, E> {
                Ok(ExpectValue::Num(v as f64))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ExpectValue, A::Error> {
                match map.next_key::<String>()?.as_deref() {
                    Some("column") => {
                        let column = map.next_value::<Name>()?;
                        if let Some(k) = map.next_key::<String>()? {
                            return Err(de::Error::unknown_field(&k, &["column"]));
                        }
                        Ok(ExpectValue::Column { column })
                    }
                    Some(k) => Err(de::Error::unknown_field(k, &["column"])),
                    None => Err(de::Error::custom("empty value map: write { column: NAME }")),
                }
            }
        }
        d.deserialize_any(V)
    }
}
