//! Load-time checks of a parsed study, with located errors: the physical bound of every
//! numeric key (declared next to the key, in [`super::visit`]), references between
//! scenarios, structures and cohorts, model/surface combinations, response points on the
//! path, and the time step against the highest frequency.

use super::Study;
use super::located::StudyError;
use super::names::{Named, Scheme};
use super::param::{Cell, Param};
use super::spec::{ModelSpec, StructureSpec, loc_of};

/// A physical bound on a numeric key, declared next to the key where it is visited
/// ([`super::visit`]) and checked on every listed value at load time.
#[derive(Clone, Copy, Debug)]
pub struct Bound {
    ok: fn(f64) -> bool,
    what: &'static str,
}

impl Bound {
    /// Any value (names, phases, velocities, values of other keys' units).
    pub const NONE: Bound = Bound::new(|_| true, "");
    /// Masses, kg.
    pub const MASS: Bound = Bound::new(|v| v > 0.0, "a mass must be > 0 kg");
    /// Frequencies, Hz.
    pub const FREQUENCY: Bound = Bound::new(|v| v > 0.0, "a frequency must be > 0 Hz");
    /// Modal damping ratio ζ (fraction of critical).
    pub const MODAL_DAMPING: Bound = Bound::new(
        |v| (0.0..1.0).contains(&v),
        "a modal damping ratio must be in [0, 1) (a fraction: 0.84 % is 0.0084)",
    );
    /// SMD damping c_p, N·s/m.
    pub const SMD_DAMPING: Bound = Bound::new(|v| v >= 0.0, "an SMD damping must be >= 0 N s/m");
    /// Damping ratios of bodies and legs (fraction).
    pub const DAMPING_RATIO: Bound = Bound::new(
        |v| (0.0..1.0).contains(&v),
        "a damping ratio must be in [0, 1) (a fraction: 12 % is 0.12)",
    );
    /// SMD stiffness k_p, N/m.
    pub const STIFFNESS: Bound = Bound::new(|v| v >= 0.0, "a stiffness must be >= 0 N/m");
    /// SMD natural frequency f_np, Hz.
    pub const NATURAL_FREQUENCY: Bound =
        Bound::new(|v| v > 0.0, "a natural frequency must be > 0 Hz");
    /// Step frequency f_s, Hz.
    pub const STEP_FREQUENCY: Bound = Bound::new(|v| v > 0.0, "a step frequency must be > 0 Hz");
    /// Walking speed, m/s.
    pub const SPEED: Bound = Bound::new(|v| v >= 0.0, "a speed must be >= 0 m/s");
    /// Step length d_s, m.
    pub const STEP_LENGTH: Bound = Bound::new(|v| v > 0.0, "a step length must be > 0 m");
    /// Body height, m.
    pub const HEIGHT: Bound = Bound::new(|v| v > 0.0, "a height must be > 0 m");
    /// Walking path length, m.
    pub const LENGTH: Bound = Bound::new(|v| v > 0.0, "a length must be > 0 m");
    /// Time step, s: above 0.05 s no gait or mode of the thesis is resolved.
    pub const DT: Bound = Bound::new(|v| v > 0.0 && v <= 0.05, "dt must be in (0, 0.05] s");
    /// Pedestrians per entry.
    pub const COUNT: Bound = Bound::new(|v| v >= 1.0, "count must be at least 1");
    /// Durations, s.
    pub const DURATION: Bound = Bound::new(|v| v > 0.0, "a duration must be > 0 s");
    /// Free decay after the last pedestrian, s.
    pub const TAIL: Bound = Bound::new(|v| v >= 0.0, "a tail must be >= 0 s");
    /// Gait transient, s.
    pub const TRANSIENT: Bound = Bound::new(|v| v >= 0.0, "a transient must be >= 0 s");
    /// Entry time, s.
    pub const ENTER_AT: Bound = Bound::new(|v| v >= 0.0, "an entry time must be >= 0 s");
    /// Crowd density, persons/m².
    pub const DENSITY: Bound = Bound::new(|v| v > 0.0, "a crowd density must be > 0 persons/m²");
    /// Flow rate, persons/s.
    pub const FLOW: Bound = Bound::new(|v| v > 0.0, "a flow rate must be > 0 persons/s");
    /// Deck width, m.
    pub const WIDTH: Bound = Bound::new(|v| v > 0.0, "a deck width must be > 0 m");
    /// Leg rest length L_p, m.
    pub const REST_LENGTH: Bound = Bound::new(|v| v > 0.0, "a leg rest length must be > 0 m");
    /// Leg stiffness k_leg, N/m.
    pub const LEG_STIFFNESS: Bound = Bound::new(|v| v > 0.0, "a leg stiffness must be > 0 N/m");
    /// Attack angle θ0, degrees from the horizontal.
    pub const ATTACK_ANGLE: Bound = Bound::new(
        |v| v > 0.0 && v < 90.0,
        "an attack angle must be in (0, 90) degrees from the horizontal",
    );
    /// Bipedal model version.
    pub const DOF: Bound = Bound::new(|v| v == 1.0 || v == 2.0, "dof must be 1 (BM1) or 2 (BM2)");
    /// Surface acceleration amplitude, m/s².
    pub const ACCELERATION: Bound =
        Bound::new(|v| v >= 0.0, "an acceleration amplitude must be >= 0 m/s²");
    /// Site usage factor k1 (Table 7).
    pub const K1: Bound = Bound::new(|v| v > 0.0, "k1 must be > 0 (Table 7)");
    /// Route redundancy factor k2 (Table 8).
    pub const K2: Bound = Bound::new(|v| v > 0.0, "k2 must be > 0 (Table 8)");
    /// Structure height factor k3 (Table 9).
    pub const K3: Bound = Bound::new(|v| v > 0.0, "k3 must be > 0 (Table 9)");
    /// Exposure factor k4.
    pub const K4: Bound = Bound::new(|v| v > 0.0, "k4 must be > 0");

    const fn new(ok: fn(f64) -> bool, what: &'static str) -> Bound {
        Bound { ok, what }
    }

    /// The first listed value that breaks the bound, as an error message.
    pub fn check(&self, cells: &[Cell]) -> Option<String> {
        cells.iter().find_map(|c| match c {
            Cell::Num(v) if !(self.ok)(*v) => Some(format!("{} (got {v})", self.what)),
            _ => None,
        })
    }
}

/// Check what can be checked before running (bounds are checked while parsing, by
/// [`Bound::check`]): references between scenarios, structures and cohorts, model/surface combinations,
/// response points on the path, and the time step against the highest frequency.
pub fn validate(study: &Study) -> Result<(), StudyError> {
    check_references(study)?;
    check_structures(study)?;
    Ok(())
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

/// Every listed `solver.integrator` applies to a scenario's pedestrians.
fn check_integrator(study: &Study, scenario: &str, bipedal: bool) -> Result<(), StudyError> {
    let (kind, applies): (&str, fn(Scheme) -> bool) = if bipedal {
        ("bipedal", |s| s.gait().is_some())
    } else {
        ("moving-force and SMD", |s| s.modal().is_some())
    };
    let integrator = &study.spec.solver.integrator;
    let Some(other) = integrator
        .listed_values()
        .into_iter()
        .find(|s| !applies(**s))
    else {
        return Ok(());
    };
    let allowed: Vec<&str> = Scheme::all()
        .into_iter()
        .filter(|s| applies(*s))
        .map(Scheme::name)
        .collect();
    Err(study
        .error(
            integrator.loc,
            "solver.integrator",
            format!(
                "integrator `{}` does not apply to the {kind} pedestrians of scenario `{scenario}`",
                other.name()
            ),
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
