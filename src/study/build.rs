//! From the parsed study to the numerical core: physical checks with located errors, and
//! (per run) the structures and pedestrians the solver takes.

use super::located::StudyError;
use super::param::{Cell, Param, Pick};
use super::spec::{
    CohortSpec, DlfSpec, EnergyValue, ModelSpec, PacingSpec, ScenarioSpec, ShapeSpec, SmdSpec,
    StructureSpec, StudySpec, SurfaceSpec, loc_of,
};
use super::{RunPlan, Study};
use crate::metrics::structural::UkNaFactors;
use crate::pedestrian::bipedal::{BipedalParams, Dof, Energy, FootPlacement, laws};
use crate::pedestrian::crowd;
use crate::pedestrian::linear::{
    Body, DlfLaw, Harmonic, LinearPedestrian, Pacing, PacingHistory, RangedSet, SmdBody, SmdLaw,
};
use crate::solver::bipedal::{BipedalPedestrian, GaitIntegrator, InitialConditions};
use crate::solver::modal::Integrator;
use crate::structure::{
    Mode, ModeShape, ResponsePoint, SHAPE_DX_M, ShapeExpr, SineMotion, Structure, Surface,
};
use rand::RngExt;
use std::collections::BTreeMap;
use std::path::Path;

/// A physical bound on a numeric parameter, chosen by the last key of its path.
struct Rule {
    key: &'static str,
    /// Only where the path contains this segment (e.g. `modes`), if set.
    within: Option<&'static str>,
    ok: fn(f64) -> bool,
    what: &'static str,
}

const RULES: &[Rule] = &[
    Rule {
        key: "mass",
        within: None,
        ok: |v| v > 0.0,
        what: "a mass must be > 0 kg",
    },
    Rule {
        key: "frequency",
        within: None,
        ok: |v| v > 0.0,
        what: "a frequency must be > 0 Hz",
    },
    Rule {
        key: "damping",
        within: Some("modes"),
        ok: |v| (0.0..1.0).contains(&v),
        what: "a modal damping ratio must be in [0, 1) (a fraction: 0.84 % is 0.0084)",
    },
    Rule {
        key: "damping",
        within: Some("smd"),
        ok: |v| v >= 0.0,
        what: "an SMD damping must be >= 0 N s/m",
    },
    Rule {
        key: "damping_ratio",
        within: None,
        ok: |v| (0.0..1.0).contains(&v),
        what: "a damping ratio must be in [0, 1) (a fraction: 12 % is 0.12)",
    },
    Rule {
        key: "stiffness",
        within: None,
        ok: |v| v >= 0.0,
        what: "a stiffness must be >= 0 N/m",
    },
    Rule {
        key: "natural_frequency",
        within: None,
        ok: |v| v > 0.0,
        what: "a natural frequency must be > 0 Hz",
    },
    Rule {
        key: "step_frequency",
        within: None,
        ok: |v| v > 0.0,
        what: "a step frequency must be > 0 Hz",
    },
    Rule {
        key: "speed",
        within: None,
        ok: |v| v >= 0.0,
        what: "a speed must be >= 0 m/s",
    },
    Rule {
        key: "step_length",
        within: None,
        ok: |v| v > 0.0,
        what: "a step length must be > 0 m",
    },
    Rule {
        key: "height",
        within: None,
        ok: |v| v > 0.0,
        what: "a height must be > 0 m",
    },
    Rule {
        key: "length",
        within: None,
        ok: |v| v > 0.0,
        what: "a length must be > 0 m",
    },
    Rule {
        key: "dt",
        within: None,
        ok: |v| v > 0.0 && v <= 0.05,
        what: "dt must be in (0, 0.05] s",
    },
    Rule {
        key: "count",
        within: None,
        ok: |v| v >= 1.0,
        what: "count must be at least 1",
    },
    Rule {
        key: "duration",
        within: None,
        ok: |v| v > 0.0,
        what: "a duration must be > 0 s",
    },
    Rule {
        key: "tail",
        within: None,
        ok: |v| v >= 0.0,
        what: "a tail must be >= 0 s",
    },
    Rule {
        key: "transient",
        within: None,
        ok: |v| v >= 0.0,
        what: "a transient must be >= 0 s",
    },
    Rule {
        key: "enter_at",
        within: None,
        ok: |v| v >= 0.0,
        what: "an entry time must be >= 0 s",
    },
    Rule {
        key: "density",
        within: None,
        ok: |v| v > 0.0,
        what: "a crowd density must be > 0 persons/m²",
    },
    Rule {
        key: "flow",
        within: None,
        ok: |v| v > 0.0,
        what: "a flow rate must be > 0 persons/s",
    },
    Rule {
        key: "width",
        within: None,
        ok: |v| v > 0.0,
        what: "a deck width must be > 0 m",
    },
    Rule {
        key: "rest_length",
        within: None,
        ok: |v| v > 0.0,
        what: "a leg rest length must be > 0 m",
    },
    Rule {
        key: "leg_stiffness",
        within: None,
        ok: |v| v > 0.0,
        what: "a leg stiffness must be > 0 N/m",
    },
    Rule {
        key: "attack_angle",
        within: None,
        ok: |v| v > 0.0 && v < 90.0,
        what: "an attack angle must be in (0, 90) degrees from the horizontal",
    },
    Rule {
        key: "dof",
        within: None,
        ok: |v| v == 1.0 || v == 2.0,
        what: "dof must be 1 (BM1) or 2 (BM2)",
    },
    Rule {
        key: "acceleration",
        within: None,
        ok: |v| v >= 0.0,
        what: "an acceleration amplitude must be >= 0 m/s²",
    },
    Rule {
        key: "k1",
        within: None,
        ok: |v| v > 0.0,
        what: "k1 must be > 0 (Table 7)",
    },
    Rule {
        key: "k2",
        within: None,
        ok: |v| v > 0.0,
        what: "k2 must be > 0 (Table 8)",
    },
    Rule {
        key: "k3",
        within: None,
        ok: |v| v > 0.0,
        what: "k3 must be > 0 (Table 9)",
    },
    Rule {
        key: "k4",
        within: None,
        ok: |v| v > 0.0,
        what: "k4 must be > 0",
    },
];

/// Check what can be checked before running (bounds are checked while parsing, by
/// [`check_bounds`]): references between scenarios, structures and cohorts, model/surface combinations,
/// response points on the path, and the time step against the highest frequency.
pub fn validate(study: &Study) -> Result<(), StudyError> {
    check_references(study)?;
    check_structures(study)?;
    Ok(())
}

/// The first physical bound that a listed value of the parameter at `path` breaks.
pub fn check_bounds(path: &str, cells: &[Cell]) -> Option<String> {
    let segments: Vec<&str> = path.split('.').collect();
    let last = segments.last()?;
    if let Some(known) = known_names(&segments) {
        return cells.iter().find_map(|c| match c {
            Cell::Str(name) if !known.contains(&name.as_str()) => Some(format!(
                "unknown name `{name}` (known: {})",
                known.join(", ")
            )),
            _ => None,
        });
    }
    RULES
        .iter()
        .filter(|r| r.key == *last && r.within.is_none_or(|w| segments.contains(&w)))
        .find_map(|rule| {
            cells.iter().find_map(|c| match c {
                Cell::Num(v) if !(rule.ok)(*v) => Some(format!("{} (got {v})", rule.what)),
                _ => None,
            })
        })
}

/// The names a named parameter accepts, by where it is written.
fn known_names(segments: &[&str]) -> Option<Vec<&'static str>> {
    let last = *segments.last()?;
    let within = |s: &str| segments.contains(&s);
    Some(match last {
        "integrator" => {
            let mut names: Vec<&'static str> = MODAL_INTEGRATORS.iter().map(|s| s.0).collect();
            for (n, _) in GAIT_INTEGRATORS {
                if !names.contains(&n) {
                    names.push(n);
                }
            }
            names
        }
        "parameters" if within("smd") => SmdLaw::NAMES.to_vec(),
        "law" if within("dlf") => DlfLaw::ALL.map(DlfLaw::name).to_vec(),
        "law" if within("bipedal") => vec!["ruiz-2021", "ruiz-2022", "ruiz-2023", "lin-2023"],
        "foot_placement" => vec!["fixed_step_length", "fixed_attack_angle"],
        "initial_conditions" => vec!["given", "converge"],
        "group" if within("pedestrians") => vec!["synchronised", "random_phase"],
        "class" if within("stream") => crowd::CLASSES.to_vec(),
        _ => return None,
    })
}

fn check_references(study: &Study) -> Result<(), StudyError> {
    let spec = &study.spec;
    let mut names = std::collections::BTreeSet::new();
    for s in &spec.scenarios {
        if !names.insert(s.name.value.as_str()) {
            return Err(study.error(
                loc_of(&s.name),
                "scenarios.name",
                format!("scenario `{}` is defined twice", s.name.value),
            ));
        }
        let Some(structure) = spec.structures.get(&s.structure.value) else {
            return Err(study
                .error(
                    loc_of(&s.structure),
                    &format!("scenarios.{}.structure", s.name.value),
                    format!("no structure named `{}`", s.structure.value),
                )
                .help(format!(
                    "defined structures: {}",
                    spec.structures
                        .keys()
                        .cloned()
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
        };
        if s.pedestrians.is_empty() {
            return Err(study.error(
                loc_of(&s.name),
                &format!("scenarios.{}.pedestrians", s.name.value),
                "a scenario needs at least one pedestrian",
            ));
        }
        let mut bipedal = 0;
        for (i, p) in s.pedestrians.iter().enumerate() {
            let key = format!("scenarios.{}.pedestrians.{i}.cohort", s.name.value);
            let Some(c) = spec.cohorts.get(&p.cohort.value) else {
                return Err(study
                    .error(
                        loc_of(&p.cohort),
                        &key,
                        format!("no cohort named `{}`", p.cohort.value),
                    )
                    .help(format!(
                        "defined cohorts: {}",
                        spec.cohorts.keys().cloned().collect::<Vec<_>>().join(", ")
                    )));
            };
            if matches!(c.model.value, ModelSpec::Bipedal(_)) {
                bipedal += 1;
            }
        }
        if bipedal != 0 && bipedal != s.pedestrians.len() {
            return Err(study
                .error(
                    loc_of(&s.name),
                    &format!("scenarios.{}.pedestrians", s.name.value),
                    "bipedal and MF/SMD pedestrians cannot share a scenario yet",
                )
                .help("split them into two scenarios"));
        }
        check_integrator(study, &s.name.value, bipedal != 0)?;
        if structure.surface.is_some() {
            if bipedal == 0 {
                return Err(study
                    .error(
                        loc_of(&s.structure),
                        &format!("scenarios.{}.structure", s.name.value),
                        "moving-force and SMD pedestrians need a modal structure (with `modes`), not a surface",
                    )
                    .help("use a bipedal model on rigid or prescribed surfaces"));
            }
            if s.duration.is_none() {
                return Err(study.error(
                    loc_of(&s.name),
                    &format!("scenarios.{}.duration", s.name.value),
                    "a scenario on a surface needs a `duration` (s)",
                ));
            }
        }
    }
    for (name, c) in &spec.cohorts {
        let key = format!("cohorts.{name}");
        let bip = matches!(c.model.value, ModelSpec::Bipedal(_));
        match (&c.dlf, bip) {
            (Some(d), true) => {
                return Err(study.error(
                    loc_of(d),
                    &format!("{key}.dlf"),
                    "bipedal models make their own forces: remove `dlf`",
                ));
            }
            (None, false) => {
                return Err(study
                    .error(
                        loc_of(&c.model),
                        &format!("{key}.dlf"),
                        "moving-force and SMD cohorts need `dlf` (list per harmonic, or a law name)",
                    )
                    .help("e.g. `dlf: [0.27]` or `dlf: young-2001`"));
            }
            _ => {}
        }
        let gait = [
            c.step_frequency.is_some(),
            c.speed.is_some(),
            c.step_length.is_some(),
        ]
        .iter()
        .filter(|b| **b)
        .count();
        if gait != 2 {
            return Err(study
                .error(
                    loc_of(&c.model),
                    &key,
                    format!("give exactly two of step_frequency, speed, step_length (got {gait})"),
                )
                .help("speed = step_frequency × step_length fixes the third"));
        }
    }
    for (i, e) in spec.expect.iter().enumerate() {
        if !names.contains(e.scenario.value.as_str()) {
            return Err(study.error(
                loc_of(&e.scenario),
                &format!("expect.{i}.scenario"),
                format!("no scenario named `{}`", e.scenario.value),
            ));
        }
        if e.rel_tol.is_none() && e.abs_tol.is_none() {
            return Err(study.error(
                loc_of(&e.metric),
                &format!("expect.{i}"),
                "an expectation needs `rel_tol` or `abs_tol`",
            ));
        }
    }
    Ok(())
}

/// The `solver.integrator` names MF/SMD runs take: `exact` is for their linear system only.
const MODAL_INTEGRATORS: [(&str, Integrator); 2] =
    [("rk4", Integrator::Rk4), ("exact", Integrator::Exact)];

/// The `solver.integrator` names bipedal runs take: `ab4` is for gaits only.
const GAIT_INTEGRATORS: [(&str, GaitIntegrator); 2] =
    [("rk4", GaitIntegrator::Rk4), ("ab4", GaitIntegrator::Ab4)];

/// The scheme `name` of `table`, for `kind` runs.
fn scheme<T: Copy>(table: &[(&str, T)], name: &str, kind: &str) -> Result<T, String> {
    table
        .iter()
        .find(|(n, _)| *n == name)
        .map(|s| s.1)
        .ok_or_else(|| {
            let names: Vec<&str> = table.iter().map(|s| s.0).collect();
            format!(
                "integrator `{name}` does not apply to {kind} runs ({})",
                names.join(" or ")
            )
        })
}

/// The MF/SMD scheme called `name`.
pub fn modal_integrator(name: &str) -> Result<Integrator, String> {
    scheme(&MODAL_INTEGRATORS, name, "MF/SMD")
}

/// The bipedal scheme called `name`.
pub fn gait_integrator(name: &str) -> Result<GaitIntegrator, String> {
    scheme(&GAIT_INTEGRATORS, name, "bipedal")
}

/// Every listed `solver.integrator` applies to a scenario's pedestrians (unknown names are
/// [`check_bounds`]' to report).
fn check_integrator(study: &Study, scenario: &str, bipedal: bool) -> Result<(), StudyError> {
    let (kind, applies): (&str, fn(&str) -> bool) = if bipedal {
        ("bipedal", |n| gait_integrator(n).is_ok())
    } else {
        ("moving-force and SMD", |n| modal_integrator(n).is_ok())
    };
    let integrator = &study.spec.solver.integrator;
    let known = known_names(&["integrator"]).unwrap_or_default();
    let Some(other) = integrator
        .listed_values()
        .into_iter()
        .find(|n| known.contains(&n.as_str()) && !applies(n))
    else {
        return Ok(());
    };
    let allowed: Vec<&str> = known.into_iter().filter(|n| applies(n)).collect();
    Err(study
        .error(
            integrator.loc,
            "solver.integrator",
            format!("integrator `{other}` does not apply to the {kind} pedestrians of scenario `{scenario}`"),
        )
        .help(format!("{kind} runs take {}", allowed.join(" or "))))
}

fn check_structures(study: &Study) -> Result<(), StudyError> {
    for (name, s) in &study.spec.structures {
        check_structure(study, name, s)?;
    }
    Ok(())
}

fn check_structure(study: &Study, name: &str, s: &StructureSpec) -> Result<(), StudyError> {
    let key = format!("structures.{name}");
    if s.surface.is_some() {
        if !s.modes.is_empty() || s.length.is_some() {
            let loc = s.surface.as_ref().map(loc_of).unwrap_or_default();
            return Err(study.error(
                loc,
                &key,
                "a structure has either `surface` or `length` + `modes`, not both",
            ));
        }
        return Ok(());
    }
    let Some(length) = &s.length else {
        return Err(study.error(
            Default::default(),
            &key,
            format!("structure `{name}` needs `length` (m) and `modes`, or a `surface`"),
        ));
    };
    if s.modes.is_empty() {
        return Err(study.error(
            length.loc,
            &format!("{key}.modes"),
            format!("structure `{name}` has no modes"),
        ));
    }
    let lengths = numbers(length);
    for (pname, x) in &s.points {
        for &xv in &numbers(x) {
            if lengths.iter().any(|&l| xv < 0.0 || xv > l) {
                return Err(study.error(
                    x.loc,
                    &format!("{key}.points.{pname}"),
                    format!(
                        "response point at {xv} m is off the walking path [0, {}] m",
                        lengths[0]
                    ),
                ));
            }
        }
    }
    let dts = numbers(&study.spec.solver.dt);
    for (i, m) in s.modes.iter().enumerate() {
        for f in numbers(&m.frequency) {
            for &dt in &dts {
                if dt * f > 0.02 {
                    return Err(study
                        .error(
                            study.spec.solver.dt.loc,
                            "solver.dt",
                            format!("dt = {dt} s is too large for mode {i} of `{name}` at {f} Hz (need dt·f ≤ 0.02)"),
                        )
                        .help(format!("use dt ≤ {:.1e} s", 0.02 / f)));
                }
            }
        }
    }
    Ok(())
}

fn numbers(p: &Param<f64>) -> Vec<f64> {
    p.listed_values().into_iter().copied().collect()
}

/// Build a mode shape as declared; CSV files are read relative to `dir`.
pub fn mode_shape(spec: &ShapeSpec, dir: &Path) -> Result<ModeShape, String> {
    Ok(match spec {
        ShapeSpec::Expr(e) => ModeShape::Expr(ShapeExpr::parse(e)?),
        ShapeSpec::Polynomial(c) => {
            if c.is_empty() {
                return Err("a polynomial needs at least one coefficient".into());
            }
            ModeShape::Polynomial(c.clone())
        }
        ShapeSpec::Sine(s) => {
            if s.length.is_nan() || s.length <= 0.0 || s.half_waves == 0 {
                return Err("sine needs length > 0 and half_waves >= 1".into());
            }
            ModeShape::Sine {
                length_m: s.length,
                half_waves: s.half_waves,
            }
        }
        ShapeSpec::Table(points) => {
            ModeShape::Table(table_points(points.iter().map(|p| (p[0], p[1])).collect())?)
        }
        ShapeSpec::Csv(name) => {
            let file = dir.join(name);
            let mut rdr = csv::Reader::from_path(&file)
                .map_err(|e| format!("cannot read mode shape CSV {}: {e}", file.display()))?;
            let header = rdr
                .headers()
                .map_err(|e| format!("{}: {e}", file.display()))?
                .clone();
            let col = |n: &str| header.iter().position(|h| h.trim() == n);
            let (Some(xi), Some(pi)) = (col("x"), col("phi")) else {
                return Err(format!(
                    "{}: needs columns `x` and `phi` (found: {})",
                    file.display(),
                    header.iter().collect::<Vec<_>>().join(", ")
                ));
            };
            let mut pts = Vec::new();
            for (i, rec) in rdr.records().enumerate() {
                let rec = rec.map_err(|e| format!("{}:{}: {e}", file.display(), i + 2))?;
                let num = |j: usize| {
                    rec.get(j)
                        .and_then(|v| v.trim().parse::<f64>().ok())
                        .ok_or_else(|| {
                            format!(
                                "{}:{}: not a number in column {}",
                                file.display(),
                                i + 2,
                                j + 1
                            )
                        })
                };
                pts.push((num(xi)?, num(pi)?));
            }
            ModeShape::Table(table_points(pts).map_err(|e| format!("{}: {e}", file.display()))?)
        }
        ShapeSpec::Mirror(m) => ModeShape::Mirror {
            about_m: m.about,
            shape: Box::new(mode_shape(&m.shape.value, dir)?),
        },
    })
}

fn table_points(mut pts: Vec<(f64, f64)>) -> Result<Vec<(f64, f64)>, String> {
    if pts.len() < 2 {
        return Err("a shape table needs at least two (x, phi) points".into());
    }
    if pts.iter().any(|p| !p.0.is_finite() || !p.1.is_finite()) {
        return Err("a shape table has a non-finite value".into());
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    if pts.windows(2).any(|w| w[0].0 == w[1].0) {
        return Err("a shape table has two points at the same x".into());
    }
    Ok(pts)
}

/// Every declared mode shape, checked over its structure's path and, where the length is
/// fixed, sampled once for all runs.
pub fn sample_shapes(
    study_path: &Path,
    text: &str,
    spec: &StudySpec,
) -> Result<BTreeMap<String, Vec<ModeShape>>, StudyError> {
    let dir = study_path.parent().unwrap_or(Path::new("."));
    let mut out = BTreeMap::new();
    for (name, s) in &spec.structures {
        let Some(length) = s
            .length
            .as_ref()
            .and_then(|l| l.listed_values().first().copied().copied())
        else {
            continue;
        };
        let mut shapes = Vec::new();
        for (i, m) in s.modes.iter().enumerate() {
            let key = format!("structures.{name}.modes.{i}.shape");
            let err = |msg: String| {
                StudyError::new(study_path, loc_of(&m.shape), key.as_str(), msg).with_source(text)
            };
            let shape = mode_shape(&m.shape.value, dir).map_err(err)?;
            let table = shape.tabulate(length, SHAPE_DX_M);
            if table.has_non_finite() {
                return Err(err(
                    "the shape is not finite everywhere on the path (check the expression)".into(),
                ));
            }
            if table.max_abs() == 0.0 {
                return Err(err("the shape is zero everywhere on the path".into()));
            }
            let fixed = s.length.as_ref().and_then(|l| l.as_fixed()).is_some();
            shapes.push(if fixed {
                ModeShape::Sampled(table)
            } else {
                shape
            });
        }
        out.insert(name.clone(), shapes);
    }
    Ok(out)
}

/// A cohort's gait after "any two of step_frequency, speed, step_length fix the third".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gait {
    /// Step frequency f_s, Hz.
    pub step_frequency_hz: f64,
    /// Speed v, m/s.
    pub speed_mps: f64,
    /// Step length d_s, m.
    pub step_length_m: f64,
}

/// A run's error: what went wrong and at which key (for the `error` column).
pub type RunError = String;

fn get(p: &Option<Param<f64>>, picks: &[Pick]) -> Option<f64> {
    p.as_ref().map(|p| p.get(picks))
}

/// The cohort's gait in this run.
pub fn gait(c: &CohortSpec, picks: &[Pick]) -> Result<Gait, RunError> {
    let (f, v, d) = (
        get(&c.step_frequency, picks),
        get(&c.speed, picks),
        get(&c.step_length, picks),
    );
    let g = match (f, v, d) {
        (Some(f), Some(v), None) => Gait {
            step_frequency_hz: f,
            speed_mps: v,
            step_length_m: v / f,
        },
        (Some(f), None, Some(d)) => Gait {
            step_frequency_hz: f,
            speed_mps: f * d,
            step_length_m: d,
        },
        (None, Some(v), Some(d)) => Gait {
            step_frequency_hz: v / d,
            speed_mps: v,
            step_length_m: d,
        },
        _ => return Err("give exactly two of step_frequency, speed, step_length".into()),
    };
    if [g.step_frequency_hz, g.speed_mps, g.step_length_m]
        .iter()
        .any(|x| !x.is_finite() || *x <= 0.0)
    {
        return Err(format!(
            "step frequency, speed and step length must be positive: f_s = {} Hz, v = {} m/s, d_s = {} m",
            g.step_frequency_hz, g.speed_mps, g.step_length_m
        ));
    }
    Ok(g)
}

/// A structure or surface in this run, with the UK NA factors if any.
pub fn surface(
    study: &Study,
    name: &str,
    picks: &[Pick],
) -> Result<(Surface, Option<UkNaFactors>), RunError> {
    let s = &study.spec.structures[name];
    if let Some(surf) = &s.surface {
        return Ok((
            match &surf.value {
                SurfaceSpec::Rigid => Surface::Rigid,
                SurfaceSpec::Sine(m) => Surface::Prescribed(SineMotion {
                    acceleration_mps2: m.acceleration.get(picks),
                    frequency_hz: m.frequency.get(picks),
                    phase_deg: m.phase.get(picks),
                }),
            },
            None,
        ));
    }
    let length_m = s
        .length
        .as_ref()
        .map(|l| l.get(picks))
        .ok_or("structure without length")?;
    let shapes = &study.shapes[name];
    let modes = s
        .modes
        .iter()
        .zip(shapes)
        .map(|(m, shape)| Mode {
            mass_kg: m.mass.get(picks),
            frequency_hz: m.frequency.get(picks),
            damping_ratio: m.damping.get(picks),
            shape: shape.clone(),
        })
        .collect();
    let points = s
        .points
        .iter()
        .map(|(n, x)| ResponsePoint {
            name: n.clone(),
            x_m: x.get(picks),
        })
        .collect();
    let uk = s.uk_na.as_ref().map(|u| UkNaFactors {
        k1: u.k1.get(picks),
        k2: u.k2.get(picks),
        k3: u.k3.get(picks),
        k4: u.k4.get(picks),
    });
    Ok((
        Surface::Modal(Structure {
            length_m,
            modes,
            points,
        }),
        uk,
    ))
}

/// One pedestrian (or synchronised group) of a scenario as the runs see it: its index in the
/// scenario's `pedestrians` list, its picks (its own draws for a stream member), its entry
/// time, and its place in its group.
pub struct Member {
    /// Index of the entry in `scenario.pedestrians`.
    pub entry: usize,
    /// The picks to read the cohort's parameters with.
    pub picks: Vec<Pick>,
    /// Entry time, s.
    pub enter_at_s: f64,
    /// Pedestrians walking as one, in step (a synchronised MF/SMD group); 1 otherwise.
    pub count: u32,
    /// Phase of this member's gait at entry relative to its group, rad (`random_phase`).
    pub phase0_rad: f64,
}

/// How the `count` pedestrians of a group walk together.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Grouping {
    /// In step: one load N·F(t) (the UK NA groups, Sec. 4.1.1.2).
    Synchronised,
    /// Each with its own phase, uniform on [0, 2π).
    RandomPhase,
}

/// The members of one arrival of entry `entry` (arrival `arrival` of a stream, 0 for a plain
/// entry) at `enter_at_s`: one synchronised MF/SMD group, or one member per pedestrian (a
/// bipedal group, or `random_phase`). A bipedal member's phase delays its entry by
/// φ0 / (2π f_s): its gait has no load phase to set.
fn group_members(
    study: &Study,
    plan: &RunPlan,
    (entry, arrival): (usize, u64),
    picks: Vec<Pick>,
    enter_at_s: f64,
) -> Result<Vec<Member>, RunError> {
    let p = &study.spec.scenarios[plan.scenario].pedestrians[entry];
    let c = &study.spec.cohorts[&p.cohort.value];
    let n = p.count.get(&picks);
    let grouping = match p.group.as_ref().map(|g| g.get(&picks)).as_deref() {
        None | Some("synchronised") => Grouping::Synchronised,
        Some("random_phase") => Grouping::RandomPhase,
        Some(other) => {
            return Err(format!(
                "group must be `synchronised` or `random_phase`, not `{other}`"
            ));
        }
    };
    let bipedal = matches!(c.model.value, ModelSpec::Bipedal(_));
    if grouping == Grouping::Synchronised && !bipedal {
        return Ok(vec![Member {
            entry,
            picks,
            enter_at_s,
            count: n,
            phase0_rad: 0.0,
        }]);
    }
    let mut rng = study.group_rng(plan, entry, arrival);
    // A bipedal member is delayed by its phase over one step period; a load just shifts.
    let step_hz = bipedal
        .then(|| gait(c, &picks).map(|g| g.step_frequency_hz))
        .transpose()?;
    Ok((0..n)
        .map(|_| {
            let phase0_rad = match grouping {
                Grouping::Synchronised => 0.0,
                Grouping::RandomPhase => rng.random::<f64>() * std::f64::consts::TAU,
            };
            Member {
                entry,
                picks: picks.clone(),
                enter_at_s: enter_at_s
                    + step_hz.map_or(0.0, |f| phase0_rad / (std::f64::consts::TAU * f)),
                count: 1,
                phase0_rad,
            }
        })
        .collect())
}

/// The pedestrians of a scenario in a run: one per plain entry, and one per arrival of a
/// stream (Poisson arrivals, each with its own draws of the cohort's random inputs).
pub fn members(
    study: &Study,
    plan: &RunPlan,
    scenario: &ScenarioSpec,
) -> Result<Vec<Member>, RunError> {
    let picks = &plan.picks;
    let mut out = Vec::new();
    for (entry, p) in scenario.pedestrians.iter().enumerate() {
        let enter_at = p.enter_at.get(picks);
        let Some(stream) = &p.stream else {
            out.extend(group_members(
                study,
                plan,
                (entry, 0),
                picks.clone(),
                enter_at,
            )?);
            continue;
        };
        let c = &study.spec.cohorts[&p.cohort.value];
        let rate = match (
            get(&stream.flow, picks),
            get(&stream.density, picks),
            &stream.class,
        ) {
            (Some(flow), None, None) => flow,
            (None, density, class) if density.is_some() != class.is_some() => {
                let rho = match (density, class) {
                    (Some(d), _) => d,
                    (_, Some(cl)) => {
                        let name = cl.get(picks);
                        crowd::class_density(&name).ok_or_else(|| {
                            format!(
                                "unknown traffic class `{name}` (known: {})",
                                crowd::CLASSES.join(", ")
                            )
                        })?
                    }
                    _ => unreachable!("one of density and class is set"),
                };
                let width = get(&stream.width, picks)
                    .ok_or("a stream from a density or class needs the deck `width` (m)")?;
                crowd::rate_from_density(rho, width, gait(c, picks)?.speed_mps)
            }
            _ => return Err("a stream takes exactly one of `flow`, `density`, `class`".into()),
        };
        let times = crowd::poisson_arrivals(
            &mut study.arrival_rng(plan, entry),
            rate,
            enter_at,
            stream.duration.get(picks),
        )?;
        for (k, t) in times.into_iter().enumerate() {
            let own = study.member_picks(plan, &p.cohort.value, entry, k as u64);
            out.extend(group_members(study, plan, (entry, k as u64), own, t)?);
        }
    }
    Ok(out)
}

/// The MF/SMD pedestrian of `member` in this run.
pub fn linear_pedestrian(
    study: &Study,
    scenario: &ScenarioSpec,
    member: &Member,
) -> Result<LinearPedestrian, RunError> {
    let picks = &member.picks;
    let p = &scenario.pedestrians[member.entry];
    let c = &study.spec.cohorts[&p.cohort.value];
    let mass_kg = c.mass.get(picks);
    let g = gait(c, picks)?;
    let pacing = match &c.pacing {
        None => Pacing::Constant {
            fs_hz: g.step_frequency_hz,
        },
        Some(ps) => Pacing::History(PacingHistory::new(pacing_points(&ps.value, study.dir())?)?),
    };
    let mut harmonics = match c.dlf.as_ref().map(|d| &d.value) {
        Some(DlfSpec::Values(v)) => {
            let dlfs: Vec<f64> = v.iter().map(|p| p.get(picks)).collect();
            let mut h = Harmonic::with_default_phases(&dlfs);
            if let Some(phases) = &c.dlf_phases {
                if phases.len() != h.len() {
                    return Err(format!(
                        "dlf_phases has {} values for {} harmonics",
                        phases.len(),
                        h.len()
                    ));
                }
                for (hi, ph) in h.iter_mut().zip(phases) {
                    hi.phase_rad = ph.get(picks).to_radians();
                }
            }
            h
        }
        Some(DlfSpec::Law(l)) => {
            let name = l.get(picks);
            let law = DlfLaw::from_name(&name).ok_or_else(|| {
                format!(
                    "unknown DLF law `{name}` (known: {})",
                    DlfLaw::ALL.map(DlfLaw::name).join(", ")
                )
            })?;
            law.harmonics(g.step_frequency_hz)?
        }
        None => return Err("no dlf".into()),
    };
    Harmonic::advance(&mut harmonics, member.phase0_rad);
    let body = match &c.model.value {
        ModelSpec::MovingForce(_) => Body::Force,
        ModelSpec::Smd(s) => Body::Smd(smd_body(s, mass_kg, g.step_frequency_hz, picks)?),
        ModelSpec::Bipedal(_) => return Err("a bipedal cohort in a linear scenario".into()),
    };
    Ok(LinearPedestrian {
        mass_kg,
        count: member.count,
        enter_at_s: member.enter_at_s,
        x0_m: 0.0,
        speed_mps: g.speed_mps,
        pacing,
        harmonics,
        body,
    })
}

fn smd_body(s: &SmdSpec, mass_kg: f64, fs_hz: f64, picks: &[Pick]) -> Result<SmdBody, RunError> {
    let explicit = (
        get(&s.mass, picks),
        get(&s.stiffness, picks),
        get(&s.damping, picks),
    );
    match (&s.parameters, explicit) {
        (Some(name), (None, None, None)) => {
            let ranged = match (
                get(&s.damping_ratio, picks),
                get(&s.natural_frequency, picks),
            ) {
                (Some(d), Some(f)) => Some(RangedSet {
                    damping_ratio: d,
                    natural_frequency_hz: f,
                }),
                (None, None) => None,
                _ => return Err("give both damping_ratio and natural_frequency".into()),
            };
            SmdLaw::from_name(&name.get(picks), ranged)?.body(mass_kg, fs_hz)
        }
        (None, (Some(m), Some(k), Some(c))) => {
            let body = SmdBody {
                mass_kg: m,
                stiffness_n_per_m: k,
                damping_n_s_per_m: c,
            };
            body.validate()?;
            Ok(body)
        }
        _ => Err(
            "an SMD model takes `parameters` (a named set) or all of mass, stiffness, damping"
                .into(),
        ),
    }
}

fn pacing_points(p: &PacingSpec, dir: &Path) -> Result<Vec<(f64, f64)>, RunError> {
    match p {
        PacingSpec::History(h) => Ok(h.iter().map(|r| (r[0], r[1])).collect()),
        PacingSpec::Csv(name) => {
            let file = dir.join(name);
            let mut rdr = csv::Reader::from_path(&file)
                .map_err(|e| format!("cannot read pacing CSV {}: {e}", file.display()))?;
            let header = rdr.headers().map_err(|e| e.to_string())?.clone();
            let col = |n: &str| header.iter().position(|h| h.trim() == n);
            let (Some(ti), Some(fi)) = (col("t"), col("fs")) else {
                return Err(format!("{}: needs columns `t` and `fs`", file.display()));
            };
            rdr.records()
                .enumerate()
                .map(|(i, rec)| {
                    let rec = rec.map_err(|e| e.to_string())?;
                    let num = |j: usize| rec.get(j).and_then(|v| v.trim().parse::<f64>().ok());
                    num(ti)
                        .zip(num(fi))
                        .ok_or_else(|| format!("{}:{}: not a number", file.display(), i + 2))
                })
                .collect()
        }
    }
}

/// The bipedal pedestrians of a scenario in this run (keys of docs/study-format.md "Bipedal").
/// A `law` supplies L_p, k_leg, ξ and θ0 from mass, height and speed (Tables 14–16); keys
/// written next to it override the law's values. Law validity warnings are returned.
pub fn bipedal_pedestrians(
    study: &Study,
    scenario: &ScenarioSpec,
    members: &[Member],
) -> Result<(Vec<BipedalPedestrian>, Vec<String>), RunError> {
    let mut warnings = Vec::new();
    let mut out = Vec::new();
    for m in members {
        let picks = &m.picks;
        let p = &scenario.pedestrians[m.entry];
        let c = &study.spec.cohorts[&p.cohort.value];
        let ModelSpec::Bipedal(b) = &c.model.value else {
            return Err("an MF/SMD cohort in a bipedal scenario".into());
        };
        let mass_kg = c.mass.get(picks);
        let g = gait(c, picks)?;
        let law = match &b.law {
            Some(name) => {
                let law = laws::Law::from_name(&name.get(picks))?;
                let height_m =
                    get(&c.height, picks).ok_or("a bipedal law needs the cohort's `height`")?;
                let inputs = laws::LawInputs {
                    mass_kg,
                    height_m,
                    speed_mps: g.speed_mps,
                    step_frequency_hz: g.step_frequency_hz,
                    dlf1: None,
                };
                let values = laws::evaluate(law, &inputs)?;
                warnings.extend(values.warnings.iter().cloned());
                Some(values)
            }
            None => None,
        };
        let need = |v: Option<f64>, from_law: Option<f64>, key: &str| {
            v.or(from_law)
                .ok_or_else(|| format!("bipedal model needs `{key}` (or a `law`)"))
        };
        let converge = match b
            .initial_conditions
            .as_ref()
            .map(|p| p.get(picks))
            .as_deref()
        {
            None | Some("given") => false,
            Some("converge") => true,
            Some(other) => {
                return Err(format!(
                    "initial_conditions must be `given` or `converge`, not `{other}`"
                ));
            }
        };
        let dof = match b.dof.get(picks) {
            1 => Dof::One,
            2 => Dof::Two,
            n => return Err(format!("dof must be 1 or 2, not {n}")),
        };
        let params = BipedalParams {
            mass_kg,
            dof,
            rest_length_m: need(
                get(&b.rest_length, picks),
                law.as_ref().map(|l| l.rest_length_m),
                "rest_length",
            )?,
            leg_stiffness_n_per_m: need(
                get(&b.leg_stiffness, picks),
                law.as_ref().map(|l| l.leg_stiffness_n_per_m),
                "leg_stiffness",
            )?,
            damping_ratio: need(
                get(&b.damping_ratio, picks),
                law.as_ref().and_then(|l| l.damping_ratio),
                "damping_ratio",
            )?,
            attack_angle_deg: need(
                get(&b.attack_angle, picks),
                law.as_ref().map(|l| l.attack_angle_deg),
                "attack_angle",
            )?,
            vertical_velocity_mps: match get(&b.vertical_velocity, picks) {
                Some(v) => v,
                None if converge => CONVERGE_START_ZDOT_MPS,
                None => return Err(
                    "bipedal model needs `vertical_velocity` (or `initial_conditions: converge`)"
                        .into(),
                ),
            },
            forward_velocity_mps: match dof {
                Dof::One => g.speed_mps,
                Dof::Two => get(&b.forward_velocity, picks).unwrap_or(g.speed_mps),
            },
            step_length_m: g.step_length_m,
            energy: match b.energy.as_ref().map(|e| e.get(picks)) {
                None | Some(EnergyValue::Initial) => Energy::Initial,
                Some(EnergyValue::Joules(j)) => Energy::Joules(j),
            },
            foot_placement: match b.foot_placement.as_ref().map(|f| f.get(picks)).as_deref() {
                None | Some("fixed_step_length") => FootPlacement::FixedStepLength,
                Some("fixed_attack_angle") => FootPlacement::FixedAttackAngle,
                Some(other) => {
                    return Err(format!(
                        "foot_placement must be fixed_step_length or fixed_attack_angle, not `{other}`"
                    ));
                }
            },
        };
        params.validate()?;
        out.push(BipedalPedestrian {
            params,
            x0_m: 0.0,
            entry_time_s: m.enter_at_s,
            initial: if converge {
                InitialConditions::Converged
            } else {
                InitialConditions::Given
            },
        });
    }
    Ok((out, warnings))
}

/// Start guess of ż0 for `initial_conditions: converge` when none is given, m/s (typical of
/// Tables A.4 and 42).
const CONVERGE_START_ZDOT_MPS: f64 = -0.2;
