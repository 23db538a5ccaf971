//! Lanes (issue 15, item 2): runs of one scenario advanced together, one per lane, give the
//! bits the scalar exact scheme gives each run alone, at lane widths 4 and 8, with odd run
//! counts, mixed entry times, pacing histories and failing runs among them, compiled for the
//! baseline and for AVX2 (where the CPU has it); `stride run`
//! writes the same tables with `STRIDE_LANES=1`, 4 and 8 and any thread count.

use std::path::{Path, PathBuf};
use std::process::Command;
use stride::pedestrian::linear::LinearPedestrian;
use stride::solver::modal::{self, SolverSettings};
use stride::structure::{Structure, Surface};
use stride::study::Study;
use stride::study::build;

/// One run's solver inputs.
type Inputs = (Structure, Vec<LinearPedestrian>, SolverSettings);

/// The solver inputs of the first `runs` runs of every MF/SMD scenario of `study` that
/// builds, per scenario.
fn inputs(study: &Study, runs: u64) -> Vec<Vec<Inputs>> {
    let mut out = Vec::new();
    for (si, sp) in study.plans.iter().enumerate() {
        let scenario = &study.spec.scenarios[si];
        let mut of_scenario = Vec::new();
        for index in sp.first_run..sp.first_run + runs.min(sp.runs) {
            let plan = study.plan(index);
            let Ok(members) = build::members(study, &plan, scenario) else {
                continue;
            };
            let Ok((Surface::Modal(structure), _)) =
                build::surface(study, &scenario.structure.value, &plan.picks)
            else {
                continue;
            };
            let Ok(pedestrians) = members
                .iter()
                .map(|m| build::linear_pedestrian(study, scenario, m))
                .collect::<Result<Vec<_>, _>>()
            else {
                continue;
            };
            if pedestrians.is_empty() {
                continue;
            }
            let Ok(choice) =
                build::modal_solver(&study.spec.solver, &plan.picks, &structure, &pedestrians)
            else {
                continue;
            };
            let settings = SolverSettings {
                dt_s: choice.dt_s,
                integrator: choice.integrator,
                tail_s: scenario.tail.as_ref().map_or(0.0, |t| t.get(&plan.picks)),
                duration_s: scenario.duration.as_ref().map(|d| d.get(&plan.picks)),
                record_series: false,
            };
            of_scenario.push((structure, pedestrians, settings));
        }
        out.push(of_scenario);
    }
    out
}

/// A response (or error) as text that differs wherever a bit does (`{:?}` of f64 is its
/// shortest round trip, and tells −0 from 0).
fn bits(r: &Result<modal::ModalResponse, stride::solver::SolverError>) -> String {
    format!("{r:?}")
}

/// Lanes of width 4 and 8 against the scalar solve on `inputs`, bit for bit; the number of
/// runs that went in a batch of more than one.
fn lanes_match_scalar(inputs: &[Inputs], what: &str) -> usize {
    let jobs: Vec<modal::Job<'_>> = inputs.iter().map(|(s, p, o)| (s, &p[..], o)).collect();
    let scalar: Vec<String> = jobs
        .iter()
        .map(|(s, p, o)| bits(&modal::solve(s, p, o)))
        .collect();
    let mut laned = 0;
    for width in modal::LANE_WIDTHS {
        for isa in [modal::Isa::Baseline, modal::Isa::Avx2] {
            let got = modal::solve_batch_on(&jobs, width, isa);
            assert_eq!(got.len(), jobs.len());
            for (i, (g, s)) in got.iter().zip(&scalar).enumerate() {
                assert!(
                    bits(g) == *s,
                    "{what}: run {i} at width {width} ({isa:?}) differs from scalar"
                );
            }
        }
        laned += modal::lane_batches(&jobs, width)
            .into_iter()
            .filter(|&n| n > 1)
            .sum::<usize>();
    }
    laned
}

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("studies/{name}.yaml"))
}

/// Every shipped MF/SMD study as shipped and with its `solver:` line removed (the defaults):
/// the first 9 runs of each scenario (an odd count: a batch of 8 and one alone, or two of 4
/// and one), 3 of the crowd streams (their runs differ in group count, so few share lanes,
/// and each is hundreds of walkers).
#[test]
fn lanes_match_scalar_on_every_shipped_study() {
    let mut laned = 0;
    for (name, runs) in [
        ("aberfeldy-table25", 9),
        ("zlotnicka-group", 9),
        ("crowd-stream-montecarlo", 3),
        ("two-way-stream", 3),
        ("guidelines-aberfeldy", 9),
    ] {
        let path = shipped(name);
        let text = std::fs::read_to_string(&path).unwrap();
        let defaults: String = text
            .lines()
            .filter(|l| !l.starts_with("solver:"))
            .map(|l| format!("{l}\n"))
            .collect();
        for (variant, text) in [("as shipped", text.clone()), ("defaults", defaults)] {
            let study = Study::from_text(&path, text).unwrap();
            for (si, runs) in inputs(&study, runs).iter().enumerate() {
                laned += lanes_match_scalar(runs, &format!("{name} ({variant}) scenario {si}"));
            }
        }
    }
    // Shipped scenarios are mostly grids of one run a cell or cases, with other kinds of
    // group or other steps from run to run; the Monte Carlo ones share lanes.
    assert!(laned >= 8, "only {laned} runs went in lanes");
}

/// Seven runs a scenario (a batch of 4 and one of 3 at width 4), three modes or one, MF and
/// SMD groups entering at drawn times, a pacing history, and runs that fail: some draws give
/// Silva–Pimentel a negative body mass (the run fails while building), some an SMD body too
/// stiff for the step (it fails in the solver).
const STUDY: &str = r#"study: lanes
seed: 7
solver: { dt: 0.004 }
structures:
  deck:
    length: 40.0
    modes:
      - { mass: 20000, frequency: 1.8, damping: 0.006, shape: { sine: { length: 40 } } }
      - { mass: 25000, frequency: 4.1, damping: 0.01, shape: { sine: { length: 40, half_waves: 2 } } }
      - { mass: 30000, frequency: 7.0, damping: 0.01, shape: { sine: { length: 40, half_waves: 3 } } }
    points: { mid: 20.0, quarter: 10.0 }
  one:
    length: 30.0
    modes:
      - { mass: { uniform: [8000, 12000] }, frequency: { uniform: [1.7, 2.1] }, damping: 0.008, shape: { sine: { length: 30 } } }
    points: { mid: 15.0 }
cohorts:
  mf:
    mass: { normal: { mean: 75, sd: 10 } }
    step_frequency: { uniform: [1.6, 2.2] }
    speed: 1.3
    model: { moving_force: {} }
    dlf: [0.4, 0.1, 0.1]
  smd:
    mass: { normal: { mean: 75, sd: 10 } }
    step_frequency: { uniform: [1.5, 3.3] }
    speed: 1.4
    model: { smd: { parameters: silva-pimentel-2011 } }
    dlf: [0.4]
  stiff:
    mass: 80
    step_frequency: 1.9
    speed: 1.5
    model: { smd: { mass: 80, stiffness: { uniform: [20000, 30000000] }, damping: 900 } }
    dlf: [0.4]
  paced:
    mass: 70
    step_frequency: 1.9
    speed: 1.4
    pacing: { history: [[0, 1.8], [5, 2.0], [12, 1.9]] }
    model: { moving_force: {} }
    dlf: [0.4, 0.1]
scenarios:
  - name: three-modes
    structure: deck
    pedestrians:
      - { cohort: smd, enter_at: { uniform: [0, 4] } }
      - { cohort: mf, enter_at: { uniform: [0, 4] }, count: 3 }
      - { cohort: paced, enter_at: 1.0, direction: backward }
  - name: one-mode
    structure: one
    tail: 2.0
    pedestrians:
      - { cohort: smd, enter_at: { uniform: [0, 2] } }
      - { cohort: stiff, enter_at: { uniform: [0, 2] } }
monte_carlo: { samples: 7 }
"#;

#[test]
fn lanes_match_scalar_with_odd_counts_entries_histories_and_failures() {
    let path = Path::new("lanes.yaml");
    let study = Study::from_text(path, STUDY.to_string()).unwrap();
    let mut laned = 0;
    let mut failed = 0;
    for (si, runs) in inputs(&study, 7).iter().enumerate() {
        laned += lanes_match_scalar(runs, &format!("scenario {si}"));
        let jobs: Vec<modal::Job<'_>> = runs.iter().map(|(s, p, o)| (s, &p[..], o)).collect();
        failed += modal::solve_batch(&jobs, 4)
            .iter()
            .filter(|r| r.is_err())
            .count();
    }
    assert!(laned >= 8, "only {laned} runs went in lanes");
    assert!(failed >= 1, "no run failed in the solver");
}

/// `stride run` of the study file `path` with `STRIDE_LANES=lanes` and `threads` threads; the
/// bytes of its runs and pedestrians parts (their footers name the study file, so every run
/// reads the same one), and how many runs failed.
fn run_tables(path: &Path, lanes: &str, threads: &str) -> (Vec<u8>, usize) {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_stride"))
        .env("STRIDE_LANES", lanes)
        .args(["run", "--threads", threads, "-o"])
        .arg(dir.path().join("out"))
        .arg(path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.code() == Some(1) || out.status.success(),
        "{stderr}"
    );
    let data = dir.path().join("out").join("lanes");
    let mut bytes = Vec::new();
    for table in ["runs", "pedestrians"] {
        let mut parts: Vec<PathBuf> = std::fs::read_dir(data.join(table))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        parts.sort();
        for p in parts {
            bytes.extend(std::fs::read(p).unwrap());
        }
    }
    let runs = stride::output::read_dataset(&data.join("runs")).unwrap();
    let failed = format!("{runs:?}").matches("Str(\"failed\")").count();
    (bytes, failed)
}

#[test]
fn stride_run_writes_the_same_tables_at_every_lane_width() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lanes.yaml");
    std::fs::write(&path, STUDY).unwrap();
    let (scalar, failed) = run_tables(&path, "1", "1");
    assert!(failed >= 2, "the study should have failing runs");
    for (lanes, threads) in [("4", "1"), ("8", "2"), ("4", "2")] {
        let (got, _) = run_tables(&path, lanes, threads);
        assert!(
            got == scalar,
            "STRIDE_LANES={lanes}, {threads} thread(s): the parts differ from scalar"
        );
    }
}

#[test]
fn a_bad_lane_width_is_refused_with_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lanes.yaml");
    std::fs::write(&path, STUDY).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_stride"))
        .env("STRIDE_LANES", "3")
        .args(["run", "-o"])
        .arg(dir.path().join("out"))
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("STRIDE_LANES=3"), "{stderr}");
}

/// `exact_quadratic` at 5 ms, the step of the lanes' edge cases below.
fn quadratic_at_5ms() -> SolverSettings {
    SolverSettings {
        dt_s: 0.005,
        integrator: modal::Integrator::ExactQuadratic,
        ..SolverSettings::default()
    }
}

/// Runs whose walking load is so large (walkers of about 10³⁰⁵ kg, which the solver accepts)
/// that the response overflows mid-crossing, each at its own step, among runs that do not
/// (MF and SMD, the default scheme at 5 ms): lanes advance a block of steps at a time, and
/// must still report each run's first non-finite step, `BlewUp` at the scalar run's time,
/// and the bits of the runs beside it.
#[test]
fn lanes_report_the_scalar_blow_up_step_wherever_it_falls_in_a_block() {
    use crate::linear_support::{aberfeldy, group};
    use stride::pedestrian::linear::{Body, SmdLaw};
    let (structure, settings) = (aberfeldy(), quadratic_at_5ms());
    let masses = [
        75.0, 1.0e305, 1.2e305, 75.0, 1.5e305, 1.3e305, 2.0e305, 80.0, 1.1e305,
    ];
    for smd in [false, true] {
        let inputs: Vec<Inputs> = masses
            .iter()
            .enumerate()
            .map(|(k, &mass_kg)| {
                let fs_hz = 1.5 + 0.02 * k as f64;
                let mut walker = group(75.0, 100, fs_hz, 1.4, 0.3, smd);
                walker.mass_kg = mass_kg;
                if smd {
                    walker.body = Body::Smd(SmdLaw::SilvaPimentel2011.body(75.0, fs_hz).unwrap());
                }
                (structure.clone(), vec![walker], settings.clone())
            })
            .collect();
        let mut blown: Vec<String> = inputs
            .iter()
            .filter_map(|(s, p, o)| match modal::solve(s, p, o) {
                Err(e @ stride::solver::SolverError::BlewUp { .. }) => Some(e.to_string()),
                _ => None,
            })
            .collect();
        assert_eq!(blown.len(), 6, "smd {smd}: {blown:?}");
        blown.dedup();
        assert!(
            blown.len() >= 4,
            "smd {smd}: too few distinct blow-up times: {blown:?}"
        );
        let laned = lanes_match_scalar(&inputs, &format!("blow-ups (smd {smd})"));
        assert!(laned >= 8, "smd {smd}: only {laned} runs went in lanes");
    }
}

/// A lane batch reuses the acceleration buffers the runs before it handed back
/// (`modal::recycle`), instead of faulting fresh pages in every batch, and its responses keep
/// their bits.
#[test]
fn lane_batches_reuse_the_buffers_handed_back() {
    use crate::linear_support::{aberfeldy, group};
    let (structure, settings) = (aberfeldy(), quadratic_at_5ms());
    let inputs: Vec<Inputs> = (0..8)
        .map(|k| {
            let walker = group(70.0 + k as f64, 1, 1.5 + 0.02 * k as f64, 1.4, 0.3, true);
            (structure.clone(), vec![walker], settings.clone())
        })
        .collect();
    let jobs: Vec<modal::Job<'_>> = inputs.iter().map(|(s, p, o)| (s, &p[..], o)).collect();
    let first = modal::solve_batch(&jobs, 8);
    let want: Vec<String> = first.iter().map(bits).collect();
    let mut handed: Vec<*const f64> = first
        .iter()
        .map(|r| r.as_ref().unwrap().points[0].acceleration_mps2.as_ptr())
        .collect();
    for r in first {
        modal::recycle(r.unwrap());
    }
    let second = modal::solve_batch(&jobs, 8);
    let got: Vec<String> = second.iter().map(bits).collect();
    assert!(got == want, "a reused buffer changed a response");
    let mut reused: Vec<*const f64> = second
        .iter()
        .map(|r| r.as_ref().unwrap().points[0].acceleration_mps2.as_ptr())
        .collect();
    handed.sort();
    reused.sort();
    assert_eq!(
        reused, handed,
        "the second batch did not take the buffers handed back"
    );
}
