//! Fast by default (issue 15, item 1): a study without `solver.integrator` and `solver.dt`
//! gets the exact scheme with the quadratic load hold at the rule's step, within 0.1 % of
//! RK4 at a tenth of that step on peak and RMS; `validate` says which, and a user step beyond
//! the rule is a warning with the expected error, not a refusal.

use crate::cli_errors::BASE;
use std::path::Path;
use std::process::Command;
use stride::metrics::structural::response_metrics;
use stride::solver::modal::{Integrator, SolverSettings, solve};
use stride::structure::Surface;
use stride::study::Study;
use stride::study::build::{self, ModalChoice};

/// `stride validate` on `text`: exit code and stdout.
fn validate(text: &str) -> (i32, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.yaml");
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_stride"))
        .arg("validate")
        .arg(&path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    (out.status.code().unwrap_or(-1), format!("{stdout}{stderr}"))
}

#[test]
fn validate_prints_the_default_scheme_and_step() {
    let (code, out) = validate(&BASE.replace("solver: { dt: 0.001 }\n", ""));
    assert_eq!(code, 0, "{out}");
    // 2 Hz mode, one harmonic at 2 Hz, MF: the larger of the interpolated peak's
    // 5 (ω h)⁶/1024 (3.0e-4) and the RMS integral's (17/5760) (2 ω h)³ h / 1 s (2.9e-4), and the
    // load's quadratic hold (ω h)⁴/960 (1.6e-4) make 0.046 % at 50 ms, the largest default
    // step (the samples alone would have allowed 5 ms); printed to two figures.
    assert!(
        out.contains(
            "solver (run 0): exact_quadratic, dt 0.05 s (default rule; expected error 0.046 % of RK4 at dt/10)"
        ),
        "{out}"
    );
}

#[test]
fn a_user_step_beyond_the_rule_warns_with_its_error() {
    let (code, out) = validate(&coarse());
    assert_eq!(code, 0, "a large dt is no longer refused: {out}");
    assert!(
        out.contains("warning: solver.dt: dt = 0.05 s is beyond the default rule"),
        "{out}"
    );
    // The peak's 5 (ω h)⁶/1024 at the 5 Hz mode (ω h = 1.57) and the load's (ω h)⁴/960 at
    // 2 Hz, 50 ms: 7.35 %; 20 ms holds it (0.030 %; 25 ms expects 0.12 %).
    assert!(out.contains("off by up to 7.35 %"), "{out}");
    assert!(out.contains("dt ≤ 0.02 s holds it"), "{out}");
}

/// A peer's coarse case: the 40 m beam's mode at 5 Hz, stepped at 50 ms (the largest `dt`
/// a study may give).
fn coarse() -> String {
    BASE.replace("dt: 0.001", "dt: 0.05")
        .replace("frequency: 2.0, damping", "frequency: 5.0, damping")
}

/// The first `runs` runs of every MF/SMD scenario of `path`: the default choice against RK4
/// at a tenth of its step, peak, RMS and 1-s running RMS at every point and every SMD body's
/// peak within the tolerance (the body peak, before it was read between samples, missed it on
/// Złotnicka's SMD runs at 5 ms: −1.1e-3).
fn default_holds_tolerance(path: &Path, runs: u64) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("solver:"))
        .map(|l| format!("{l}\n"))
        .collect();
    let study = Study::from_text(path, text).unwrap();
    let mut checked = 0;
    for (si, sp) in study.plans.iter().enumerate() {
        let scenario = &study.spec.scenarios[si];
        for index in sp.first_run..sp.first_run + runs.min(sp.runs) {
            let plan = study.plan(index);
            let members = build::members(&study, &plan, scenario).unwrap();
            let Ok((Surface::Modal(structure), _)) =
                build::surface(&study, &scenario.structure.value, &plan.picks)
            else {
                continue;
            };
            if members.is_empty() {
                continue;
            }
            let Ok(pedestrians) = members
                .iter()
                .map(|m| build::linear_pedestrian(&study, scenario, m))
                .collect::<Result<Vec<_>, _>>()
            else {
                continue;
            };
            let choice: ModalChoice =
                build::modal_solver(&study.spec.solver, &plan.picks, &structure, &pedestrians)
                    .unwrap();
            assert_eq!(choice.integrator, Integrator::ExactQuadratic);
            assert!(choice.default_dt);
            let tail_s = scenario.tail.as_ref().map_or(0.0, |t| t.get(&plan.picks));
            let duration_s = scenario.duration.as_ref().map(|d| d.get(&plan.picks));
            let metrics = |integrator, dt_s| {
                let settings = SolverSettings {
                    dt_s,
                    integrator,
                    tail_s,
                    duration_s,
                    record_series: false,
                };
                let response = solve(&structure, &pedestrians, &settings).unwrap();
                let bodies: Vec<f64> = response
                    .pedestrians
                    .iter()
                    .filter_map(|p| p.body_acceleration_max_mps2)
                    .collect();
                (response_metrics(&response).unwrap(), bodies)
            };
            let (ours, our_bodies) = metrics(choice.integrator, choice.dt_s);
            let (fine, fine_bodies) = metrics(Integrator::Rk4, choice.dt_s / 10.0);
            for (o, f) in our_bodies.iter().zip(&fine_bodies) {
                let body = o / f - 1.0;
                eprintln!(
                    "{} {} run {index}: dt {} s, body peak {body:+.2e}",
                    path.display(),
                    sp.name,
                    choice.dt_s
                );
                assert!(
                    body.abs() <= 1e-3,
                    "{} run {index}: body peak {body:+.2e}",
                    sp.name
                );
            }
            for (o, f) in ours.iter().zip(&fine) {
                let peak = o.a_max_mps2 / f.a_max_mps2 - 1.0;
                let rms = o.a_rms_mps2 / f.a_rms_mps2 - 1.0;
                let rms_1s = o.a_rms_1s_max_mps2 / f.a_rms_1s_max_mps2 - 1.0;
                eprintln!(
                    "{} {} run {index}: dt {} s, peak {peak:+.2e}, rms {rms:+.2e}, 1-s rms {rms_1s:+.2e} (expected ≤ {:.2e})",
                    path.display(),
                    sp.name,
                    choice.dt_s,
                    choice.expected_error
                );
                assert!(
                    peak.abs() <= 1e-3,
                    "{} run {index}: peak {peak:+.2e}",
                    sp.name
                );
                assert!(rms.abs() <= 1e-3, "{} run {index}: rms {rms:+.2e}", sp.name);
                assert!(
                    rms_1s.abs() <= 1e-3,
                    "{} run {index}: 1-s rms {rms_1s:+.2e}",
                    sp.name
                );
            }
            checked += 1;
        }
    }
    checked
}

/// Every shipped MF/SMD study, its `solver:` line removed: the first two runs of each
/// scenario (the 4 000-run crowd and the Monte Carlo streams are drawn per run).
#[test]
fn default_step_holds_the_tolerance_on_every_shipped_study() {
    let mut checked = 0;
    for name in [
        "aberfeldy-table25",
        "zlotnicka-group",
        "crowd-stream-montecarlo",
        "two-way-stream",
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("studies/{name}.yaml"));
        checked += default_holds_tolerance(&path, 2);
    }
    assert!(checked >= 20, "only {checked} runs checked");
}

/// `stride validate` on the shipped study `name` with its `solver:` line removed: the default
/// step of each scenario's first run, in scenario order.
fn shipped_default_steps(name: &str) -> Vec<f64> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("studies/{name}.yaml"));
    let text: String = std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("solver:"))
        .map(|l| format!("{l}\n"))
        .collect();
    let (code, out) = validate(&text);
    assert_eq!(code, 0, "{out}");
    out.lines()
        .filter_map(|l| {
            l.split_once(": exact_quadratic, dt ")?
                .1
                .split_once(" s (default rule;")
        })
        .map(|(dt, _)| dt.parse().unwrap())
        .collect()
}

/// With the peak read between samples and the RMS integrated from edge to edge, the step
/// follows the schemes' own errors, each at its own frequency: Aberfeldy's and Złotnicka's MF
/// runs reach the 50 ms cap; their SMD runs take 40 or 25 ms by the coupling's h⁴ term (the
/// Gomez, Shahabpoor 1–2 and Silva bodies 40 ms, the stiffer or more damped ones 25 ms; until
/// session 13 every one had the 25 ms cap, which the RMS's edges set); the crowd's runs, MF
/// and SMD, are held at 12.5 ms by the peak read between samples at its 7.6 Hz mode
/// (docs/models.md "Default step": the quartic's 5 (ω h)⁶/1024 is 2.2e-4 at 12.5 ms, 3.7e-3 at 20 ms; with the
/// parabola's 3 (ω h)⁴/128 they took 8 ms, and 5 ms before the ladder had its 8 rung). With
/// the coupling held linear, the Aberfeldy SMD runs got 2.5–5 ms, Złotnicka's 4–5 ms and the
/// crowd's SMD runs 1.25 ms.
#[test]
fn shipped_studies_get_the_default_steps_of_the_rule() {
    // MF (1.59 Hz), then the Gomez, Shahabpoor, Jiménez-Alonso, Silva and Toso bodies.
    assert_eq!(
        shipped_default_steps("aberfeldy-table25"),
        [
            0.05, 0.04, 0.04, 0.04, 0.04, 0.04, 0.04, 0.025, 0.025, 0.025, 0.04, 0.04, 0.05
        ]
    );
    assert_eq!(shipped_default_steps("zlotnicka-group"), [0.05, 0.025]);
    // The interpolated peak at the 7.6 Hz mode (the load at 4 harmonics, the bodies' coupling
    // at that mode, whose resonance they damp, are below it).
    assert_eq!(
        shipped_default_steps("crowd-stream-montecarlo"),
        [0.0125, 0.0125]
    );
    assert_eq!(shipped_default_steps("two-way-stream"), [0.0125, 0.0125]);
}

/// The bipedal default, AB4 at 1 ms, against RK4 at 0.1 ms on the shipped coupled walks
/// (BM1 on Aberfeldy, both foot placements): structure peak and RMS within 0.1 %.
#[test]
fn bipedal_default_holds_the_tolerance_on_the_shipped_walks() {
    use stride::solver::bipedal::{GaitIntegrator, GaitSettings, simulate};
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/bm1-aberfeldy.yaml");
    let text: String = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("solver:"))
        .map(|l| format!("{l}\n"))
        .collect();
    let study = Study::from_text(&path, text).unwrap();
    let mut checked = 0;
    for (si, sp) in study.plans.iter().enumerate() {
        let scenario = &study.spec.scenarios[si];
        let plan = study.plan(sp.first_run);
        let (surface, _) = build::surface(&study, &scenario.structure.value, &plan.picks).unwrap();
        if !matches!(surface, Surface::Modal(_)) {
            continue;
        }
        let members = build::members(&study, &plan, scenario).unwrap();
        let (pedestrians, _) = build::bipedal_pedestrians(&study, scenario, &members).unwrap();
        let (integrator, dt_s) = build::gait_solver(&study.spec.solver, &plan.picks).unwrap();
        assert_eq!((integrator, dt_s), (GaitIntegrator::Ab4, 1e-3));
        let metrics = |integrator, dt_s| {
            let settings = GaitSettings {
                dt_s,
                integrator,
                ..GaitSettings::default()
            };
            response_metrics(&simulate(&surface, &pedestrians, &settings).unwrap()).unwrap()[0]
        };
        let (ours, fine) = (
            metrics(integrator, dt_s),
            metrics(GaitIntegrator::Rk4, 1e-4),
        );
        let peak = ours.a_max_mps2 / fine.a_max_mps2 - 1.0;
        let rms = ours.a_rms_mps2 / fine.a_rms_mps2 - 1.0;
        eprintln!(
            "bm1-aberfeldy {}: peak {peak:+.2e}, rms {rms:+.2e}",
            sp.name
        );
        assert!(peak.abs() <= 1e-3 && rms.abs() <= 1e-3, "{}", sp.name);
        checked += 1;
    }
    assert_eq!(checked, 2);
}

/// A peer's case replayed at the peer's coarse step runs, with the warning on stderr.
#[test]
fn run_at_a_step_beyond_the_rule_solves_and_warns() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.yaml");
    std::fs::write(&path, coarse()).unwrap();
    let out_dir = dir.path().join("out");
    let o = crate::runner::stride(
        &[
            "run",
            path.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ],
        1,
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("scenario `cross`: solver.dt: dt = 0.05 s is beyond the default rule"),
        "{stderr}"
    );
}
