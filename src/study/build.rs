//! Building one run's inputs: the structures and pedestrians the solver takes, read from
//! the study's params with the run's picks. Errors name the study key they are about.

use super::names::{Grouping, Named, Scheme};
use super::param::{Param, Pick};
use super::spec::{
    CohortSpec, DlfSpec, EnergyValue, ModelSpec, ScenarioSpec, SmdSpec, SolverSpec, SurfaceSpec,
};
use super::{RunPlan, Study};
use crate::metrics::structural::UkNaFactors;
use crate::pedestrian::bipedal::{BipedalParams, Dof, Energy, FootPlacement, laws};
use crate::pedestrian::crowd;
use crate::pedestrian::linear::{
    Body, Harmonic, LinearPedestrian, Pacing, RangedSet, SmdBody, SmdLaw,
};
use crate::solver::SolverError;
use crate::solver::bipedal::{BipedalPedestrian, GaitIntegrator, InitialConditions};
use crate::solver::modal::Integrator;
use crate::solver::modal::rule::{DEFAULT_TOLERANCE, StepBounds};
use crate::structure::{Direction, Mode, ResponsePoint, SineMotion, Structure, Surface};
use rand::RngExt;

/// A run's error (the `error` column): the study key it is about, so the user knows which
/// line of the study to change, and what went wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct RunError {
    /// Dotted key path, e.g. `cohorts.ts1.model.bipedal.energy`.
    pub key: String,
    /// What went wrong.
    pub message: String,
}

impl RunError {
    /// An error about the study key `key`.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        RunError {
            key: key.into(),
            message: message.into(),
        }
    }
}

impl From<RunError> for String {
    fn from(e: RunError) -> String {
        e.to_string()
    }
}

/// Names the study key of an error from the numerical core.
trait AtKey<T> {
    /// The error, about study key `key`.
    fn at(self, key: &str) -> Result<T, RunError>;
}

impl<T, E: ToString> AtKey<T> for Result<T, E> {
    fn at(self, key: &str) -> Result<T, RunError> {
        self.map_err(|e| RunError::new(key, e.to_string()))
    }
}

/// A solver's refusal as a run error at the study key it is about: the time step, the
/// scenario's run length, the structure's mode or point, or the pedestrian's cohort
/// (`members` are the run's pedestrians, in the solver's order).
pub fn solver_error(scenario: &ScenarioSpec, members: &[Member], e: SolverError) -> RunError {
    use SolverError as E;
    let at = |k: &str| format!("scenarios.{}.{k}", scenario.name.value);
    let structure = format!("structures.{}", scenario.structure.value);
    let cohort = |i: usize| {
        members.get(i).map_or_else(
            || at("pedestrians"),
            |m| format!("cohorts.{}", scenario.pedestrians[m.entry].cohort.value),
        )
    };
    let key = match &e {
        E::TimeStep { .. }
        | E::GaitTimeStep { .. }
        | E::StepTooLarge { .. }
        | E::Ab4Unstable { .. }
        | E::BlewUp { .. } => "solver.dt".to_string(),
        E::TooManySteps { .. }
        | E::Duration { .. }
        | E::DurationRequired
        | E::StandsStill
        | E::NoPedestriansNoDuration => at("duration"),
        E::Tail { .. } => at("tail"),
        E::Transient { .. } => at("transient"),
        E::NoPedestrians => at("pedestrians"),
        E::Length { .. } => format!("{structure}.length"),
        E::Mode { mode, .. } => format!("{structure}.modes.{}", mode.saturating_sub(1)),
        E::Shape { mode, .. } => format!("{structure}.modes.{}.shape", mode.saturating_sub(1)),
        E::PointOutside { name, .. } => format!("{structure}.points.{name}"),
        E::Prescribed { .. } => format!("{structure}.surface"),
        E::Entry { pedestrian, .. } => members.get(*pedestrian).map_or_else(
            || at("pedestrians"),
            |m| at(&format!("pedestrians.{}.enter_at", m.entry)),
        ),
        E::Pedestrian { pedestrian, .. } => format!("{}.model", cohort(*pedestrian)),
        E::NotConverged { pedestrian, .. } => {
            format!("{}.model.bipedal.initial_conditions", cohort(*pedestrian))
        }
    };
    RunError::new(key, e.to_string())
}

/// A run's fixed length (`duration` + `tail`) at its time step, held to the step limit
/// before solving (drawn durations are not checked at load).
pub fn check_steps(
    scenario: &ScenarioSpec,
    (duration_s, tail_s, dt_s): (Option<f64>, f64, f64),
) -> Result<(), RunError> {
    let Some(d) = duration_s else { return Ok(()) };
    super::check::steps(d + tail_s, dt_s).at(&format!("scenarios.{}.duration", scenario.name.value))
}

/// The scheme and step of one MF/SMD run, and what the default rule expects of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModalChoice {
    /// `solver.integrator`, else [`Integrator::ExactQuadratic`].
    pub integrator: Integrator,
    /// `solver.dt`, else the rule's step for the integrator.
    pub dt_s: f64,
    /// Whether `dt_s` is the rule's (no `solver.dt`).
    pub default_dt: bool,
    /// The rule's step for the integrator, s.
    pub rule_dt_s: f64,
    /// Expected relative error of peak and RMS, and with SMD bodies of the body peak, against
    /// RK4 at dt/10.
    pub expected_error: f64,
}

impl ModalChoice {
    /// A warning when a user's step is beyond the rule: the error to expect, and the step
    /// that holds the tolerance.
    pub fn warning(&self) -> Option<String> {
        (self.expected_error > DEFAULT_TOLERANCE).then(|| {
            format!(
                "solver.dt: dt = {} s is beyond the default rule for this run: expect peak and RMS (with SMD bodies, the body peak too) off by up to {:.2} % (tolerance {} %); dt ≤ {} s holds it (docs/models.md \"Default step\")",
                self.dt_s,
                100.0 * self.expected_error,
                100.0 * DEFAULT_TOLERANCE,
                self.rule_dt_s
            )
        })
    }
}

/// The MF/SMD scheme and step of a run of `pedestrians` on `structure` (`solver.integrator`
/// and `solver.dt` where given; the load check refuses schemes of the other models).
pub fn modal_solver(
    solver: &SolverSpec,
    picks: &[Pick],
    structure: &Structure,
    pedestrians: &[LinearPedestrian],
) -> Result<ModalChoice, RunError> {
    let integrator = match &solver.integrator {
        Some(p) => {
            let scheme = p.get(picks);
            scheme
                .modal()
                .ok_or_else(|| not_for(scheme, "MF/SMD", "rk4, exact or exact_quadratic"))?
        }
        None => Integrator::ExactQuadratic,
    };
    let bounds = StepBounds::of(structure, pedestrians);
    let rule_dt_s = bounds.default_step(integrator, DEFAULT_TOLERANCE);
    let user_dt = solver.dt.as_ref().map(|d| d.get(picks));
    let dt_s = user_dt.unwrap_or(rule_dt_s);
    Ok(ModalChoice {
        integrator,
        dt_s,
        default_dt: user_dt.is_none(),
        rule_dt_s,
        expected_error: bounds.expected_error(integrator, dt_s),
    })
}

/// Step of bipedal runs without `solver.dt`, s: AB4 holds the tolerance there
/// (docs/models.md "Default step").
pub const DEFAULT_GAIT_DT_S: f64 = 1e-3;

/// The bipedal scheme and step (`solver.integrator` and `solver.dt` where given, else AB4
/// at [`DEFAULT_GAIT_DT_S`]; the load check refuses schemes of the other models).
pub fn gait_solver(solver: &SolverSpec, picks: &[Pick]) -> Result<(GaitIntegrator, f64), RunError> {
    let integrator = match &solver.integrator {
        Some(p) => {
            let scheme = p.get(picks);
            scheme
                .gait()
                .ok_or_else(|| not_for(scheme, "bipedal", "rk4 or ab4"))?
        }
        None => GaitIntegrator::Ab4,
    };
    let dt_s = solver
        .dt
        .as_ref()
        .map_or(DEFAULT_GAIT_DT_S, |d| d.get(picks));
    Ok((integrator, dt_s))
}

fn not_for(scheme: Scheme, kind: &str, takes: &str) -> RunError {
    RunError::new(
        "solver.integrator",
        format!(
            "integrator `{}` does not apply to {kind} runs ({takes})",
            scheme.name()
        ),
    )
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

fn get(p: &Option<Param<f64>>, picks: &[Pick]) -> Option<f64> {
    p.as_ref().map(|p| p.get(picks))
}

/// The gait of cohort `name` in this run.
pub fn gait(name: &str, c: &CohortSpec, picks: &[Pick]) -> Result<Gait, RunError> {
    let key = format!("cohorts.{name}");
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
        _ => {
            return Err(RunError::new(
                key,
                "give exactly two of step_frequency, speed, step_length",
            ));
        }
    };
    if [g.step_frequency_hz, g.speed_mps, g.step_length_m]
        .iter()
        .any(|x| !x.is_finite() || *x <= 0.0)
    {
        return Err(RunError::new(
            key,
            format!(
                "step frequency, speed and step length must be positive: f_s = {} Hz, v = {} m/s, d_s = {} m",
                g.step_frequency_hz, g.speed_mps, g.step_length_m
            ),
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
    let length_key = format!("structures.{name}.length");
    let length_m = s
        .length
        .as_ref()
        .map(|l| l.get(picks))
        .ok_or_else(|| RunError::new(&length_key, "structure without length"))?;
    super::check::shape_samples(length_m).at(&length_key)?;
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
    /// The end it enters at (`direction`, read with its own picks).
    pub direction: Direction,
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
    let grouping = p
        .group
        .as_ref()
        .map_or(Grouping::Synchronised, |g| g.get(&picks));
    let direction = p
        .direction
        .as_ref()
        .map_or(Direction::Forward, |d| d.get(&picks));
    let bipedal = matches!(c.model.value, ModelSpec::Bipedal(_));
    if grouping == Grouping::Synchronised && !bipedal {
        return Ok(vec![Member {
            entry,
            picks,
            enter_at_s,
            count: n,
            phase0_rad: 0.0,
            direction,
        }]);
    }
    let mut rng = study.group_rng(plan, entry, arrival);
    // A bipedal member is delayed by its phase over one step period; a load just shifts.
    let step_hz = bipedal
        .then(|| gait(&p.cohort.value, c, &picks).map(|g| g.step_frequency_hz))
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
                direction,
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
    // The members of a run are held at once: at most the limit, whatever the arrivals.
    let within_limit = |n: usize, key: &str| {
        let limit = super::inputs::LIMITS.pedestrians;
        if n as u64 > limit {
            return Err(RunError::new(
                key,
                format!(
                    "this run has more than {limit} pedestrians, stride's limit a run (docs/study-format.md \"Limits\"): lower the count, flow, density or duration"
                ),
            ));
        }
        Ok(())
    };
    for (entry, p) in scenario.pedestrians.iter().enumerate() {
        let at = format!("scenarios.{}.pedestrians.{entry}", scenario.name.value);
        let key = format!("{at}.stream");
        let enter_at = p.enter_at.get(picks);
        let Some(stream) = &p.stream else {
            out.extend(group_members(
                study,
                plan,
                (entry, 0),
                picks.clone(),
                enter_at,
            )?);
            within_limit(out.len(), &format!("{at}.count"))?;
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
                    (_, Some(cl)) => cl.get(picks).density_per_m2(),
                    _ => unreachable!("one of density and class is set"),
                };
                let width = get(&stream.width, picks).ok_or_else(|| {
                    RunError::new(
                        format!("{key}.width"),
                        "a stream from a density or class needs the deck `width` (m)",
                    )
                })?;
                let speed_mps = gait(&p.cohort.value, c, picks)?.speed_mps;
                crowd::rate_from_density(rho, width, speed_mps)
            }
            _ => {
                return Err(RunError::new(
                    key,
                    "a stream takes exactly one of `flow`, `density`, `class`",
                ));
            }
        };
        let times = crowd::poisson_arrivals(
            &mut study.arrival_rng(plan, entry),
            rate,
            enter_at,
            stream.duration.get(picks),
        )
        .at(&key)?;
        for (k, t) in times.into_iter().enumerate() {
            let own = study.member_picks(plan, &p.cohort.value, entry, k as u64);
            out.extend(group_members(study, plan, (entry, k as u64), own, t)?);
            within_limit(out.len(), &key)?;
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
    let key = format!("cohorts.{}", p.cohort.value);
    let mass_kg = c.mass.get(picks);
    let g = gait(&p.cohort.value, c, picks)?;
    let pacing = match &c.pacing {
        None => Pacing::Constant {
            fs_hz: g.step_frequency_hz,
        },
        Some(_) => Pacing::History(study.pacing[&p.cohort.value].clone()),
    };
    let mut harmonics = match c.dlf.as_ref().map(|d| &d.value) {
        Some(DlfSpec::Values(v)) => {
            let dlfs: Vec<f64> = v.iter().map(|p| p.get(picks)).collect();
            let mut h = Harmonic::with_default_phases(&dlfs);
            if let Some(phases) = &c.dlf_phases {
                if phases.len() != h.len() {
                    return Err(RunError::new(
                        format!("{key}.dlf_phases"),
                        format!(
                            "dlf_phases has {} values for {} harmonics",
                            phases.len(),
                            h.len()
                        ),
                    ));
                }
                for (hi, ph) in h.iter_mut().zip(phases) {
                    hi.phase_rad = ph.get(picks).to_radians();
                }
            }
            h
        }
        Some(DlfSpec::Law(l)) => l
            .get(picks)
            .harmonics(g.step_frequency_hz)
            .at(&format!("{key}.dlf.law"))?,
        None => return Err(RunError::new(format!("{key}.dlf"), "no dlf")),
    };
    Harmonic::advance(&mut harmonics, member.phase0_rad);
    let body = match &c.model.value {
        ModelSpec::MovingForce(_) => Body::Force,
        ModelSpec::Smd(s) => Body::Smd(smd_body(
            s,
            (mass_kg, g.step_frequency_hz),
            picks,
            &format!("{key}.model.smd"),
        )?),
        ModelSpec::Bipedal(_) => {
            return Err(RunError::new(
                format!("{key}.model"),
                "a bipedal cohort in a linear scenario",
            ));
        }
    };
    Ok(LinearPedestrian {
        mass_kg,
        count: member.count,
        enter_at_s: member.enter_at_s,
        x0_m: 0.0,
        direction: member.direction,
        speed_mps: g.speed_mps,
        pacing,
        harmonics,
        body,
    })
}

/// The SMD body of `s` (at study key `key`) for a pedestrian of (mass, kg; step frequency, Hz).
fn smd_body(
    s: &SmdSpec,
    (mass_kg, fs_hz): (f64, f64),
    picks: &[Pick],
    key: &str,
) -> Result<SmdBody, RunError> {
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
                _ => {
                    return Err(RunError::new(
                        key,
                        "give both damping_ratio and natural_frequency",
                    ));
                }
            };
            let set_key = format!("{key}.parameters");
            SmdLaw::from_name(name.get(picks).name(), ranged)
                .at(&set_key)?
                .body(mass_kg, fs_hz)
                .at(&set_key)
        }
        (None, (Some(m), Some(k), Some(c))) => {
            let body = SmdBody {
                mass_kg: m,
                stiffness_n_per_m: k,
                damping_n_s_per_m: c,
            };
            body.validate().at(key)?;
            Ok(body)
        }
        _ => Err(RunError::new(
            key,
            "an SMD model takes `parameters` (a named set) or all of mass, stiffness, damping",
        )),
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
        let cohort = format!("cohorts.{}", p.cohort.value);
        let ModelSpec::Bipedal(b) = &c.model.value else {
            return Err(RunError::new(
                format!("{cohort}.model"),
                "an MF/SMD cohort in a bipedal scenario",
            ));
        };
        let key = format!("{cohort}.model.bipedal");
        let mass_kg = c.mass.get(picks);
        let g = gait(&p.cohort.value, c, picks)?;
        let law = match &b.law {
            Some(law) => {
                let height_m = get(&c.height, picks).ok_or_else(|| {
                    RunError::new(
                        format!("{cohort}.height"),
                        "a bipedal law needs the cohort's `height`",
                    )
                })?;
                let inputs = laws::LawInputs {
                    mass_kg,
                    height_m,
                    speed_mps: g.speed_mps,
                    step_frequency_hz: g.step_frequency_hz,
                    dlf1: None,
                };
                let values = laws::evaluate(law.get(picks), &inputs).at(&format!("{key}.law"))?;
                warnings.extend(values.warnings.iter().cloned());
                Some(values)
            }
            None => None,
        };
        let need = |v: Option<f64>, from_law: Option<f64>, name: &str| {
            v.or(from_law).ok_or_else(|| {
                RunError::new(
                    format!("{key}.{name}"),
                    format!("bipedal model needs `{name}` (or a `law`)"),
                )
            })
        };
        let initial = b
            .initial_conditions
            .as_ref()
            .map_or(InitialConditions::Given, |p| p.get(picks));
        let converge = initial == InitialConditions::Converged;
        let dof = match b.dof.get(picks) {
            1 => Dof::One,
            2 => Dof::Two,
            n => {
                return Err(RunError::new(
                    format!("{key}.dof"),
                    format!("dof must be 1 or 2, not {n}"),
                ));
            }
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
                None => {
                    return Err(RunError::new(
                        format!("{key}.vertical_velocity"),
                        "bipedal model needs `vertical_velocity` (or `initial_conditions: converge`)",
                    ));
                }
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
            foot_placement: b
                .foot_placement
                .as_ref()
                .map_or(FootPlacement::FixedStepLength, |f| f.get(picks)),
        };
        params.validate().at(&key)?;
        out.push(BipedalPedestrian {
            params,
            x0_m: 0.0,
            direction: m.direction,
            entry_time_s: m.enter_at_s,
            initial,
        });
    }
    Ok((out, warnings))
}

/// Start guess of ż0 for `initial_conditions: converge` when none is given, m/s (typical of
/// Tables A.4 and 42).
const CONVERGE_START_ZDOT_MPS: f64 = -0.2;

/// The scheme and step a run takes, as `validate` prints them and the manifest records them.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverChoice {
    /// The scheme (`solver.integrator`'s name).
    pub scheme: Scheme,
    /// Time step, s.
    pub dt_s: f64,
    /// Whether the step is the default's (no `solver.dt`).
    pub default_dt: bool,
    /// Expected relative error of peak and RMS, and with SMD bodies of the body peak, against
    /// RK4 at dt/10 (MF/SMD runs).
    pub expected_error: Option<f64>,
    /// Why this step may be too large, when it is a user's beyond the rule.
    pub warning: Option<String>,
}

impl SolverChoice {
    /// Where the step comes from: `default rule` or `solver.dt`.
    pub fn dt_from(&self) -> &'static str {
        if self.default_dt {
            "default rule"
        } else {
            "solver.dt"
        }
    }
}

/// The scheme and step of scenario `index`'s first run (the default rule sets each run's own
/// step from its own values); `Err` with the reason when that run has no solver to choose.
pub fn first_run_choice(
    study: &Study,
    index: usize,
) -> Result<Result<SolverChoice, &'static str>, RunError> {
    let plan = study.plan(study.plans[index].first_run);
    let scenario = &study.spec.scenarios[index];
    let members = members(study, &plan, scenario)?;
    let Some(first) = members.first() else {
        return Ok(Err("no pedestrians in its first run"));
    };
    let cohort = &study.spec.cohorts[&scenario.pedestrians[first.entry].cohort.value];
    if matches!(cohort.model.value, ModelSpec::Bipedal(_)) {
        let (integrator, dt_s) = gait_solver(&study.spec.solver, &plan.picks)?;
        let scheme = match integrator {
            GaitIntegrator::Rk4 => Scheme::Rk4,
            GaitIntegrator::Ab4 => Scheme::Ab4,
        };
        return Ok(Ok(SolverChoice {
            scheme,
            dt_s,
            default_dt: study.spec.solver.dt.is_none(),
            expected_error: None,
            warning: None,
        }));
    }
    let (Surface::Modal(structure), _) = surface(study, &scenario.structure.value, &plan.picks)?
    else {
        return Ok(Err(
            "moving-force and SMD pedestrians need a modal structure",
        ));
    };
    let pedestrians = members
        .iter()
        .map(|m| linear_pedestrian(study, scenario, m))
        .collect::<Result<Vec<_>, _>>()?;
    let choice = modal_solver(&study.spec.solver, &plan.picks, &structure, &pedestrians)?;
    let scheme = match choice.integrator {
        Integrator::Rk4 => Scheme::Rk4,
        Integrator::Exact => Scheme::Exact,
        Integrator::ExactQuadratic => Scheme::ExactQuadratic,
    };
    Ok(Ok(SolverChoice {
        scheme,
        dt_s: choice.dt_s,
        default_dt: choice.default_dt,
        expected_error: Some(choice.expected_error),
        warning: choice.warning(),
    }))
}

/// `x` to two significant figures, in fixed notation: the default steps' expected errors span
/// 1e-6 to 1e-1 %, and a fixed two decimals would print most of them as 0.00.
fn two_figures(x: f64) -> String {
    if x <= 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (1.0 - x.log10().floor()).clamp(0.0, 12.0) as usize;
    format!("{x:.decimals$}")
}

/// The scheme and step of scenario `index`'s first run as `validate` prints them, and the
/// warning `validate` and `run` give when its `solver.dt` is beyond the rule (the default
/// rule sets each run's own step from its own values).
pub fn first_run_solver(study: &Study, index: usize) -> Result<(String, Option<String>), RunError> {
    Ok(match first_run_choice(study, index)? {
        Err(why) => (why.to_string(), None),
        Ok(c) => {
            let text = match c.expected_error {
                Some(e) => format!(
                    "{}, dt {} s ({}; expected error {} % of RK4 at dt/10)",
                    c.scheme.name(),
                    c.dt_s,
                    c.dt_from(),
                    two_figures(100.0 * e)
                ),
                None => format!("{}, dt {} s", c.scheme.name(), c.dt_s),
            };
            (text, c.warning)
        }
    })
}
