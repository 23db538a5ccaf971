//! One 20 s BM1 rigid-ground gait at dt 1e-4 (200 000 steps), Table A.4 slow crossing 1, with
//! each scheme. Reference: a straightforward Python implementation needs 3.8 s (target ≥ 500×,
//! ≤ 7.6 ms). Measured on the 2-core 2.1 GHz development machine (docs/findings.md): `ab4`
//! 6.1–6.9 ms (≈ 550–620×, 221 instructions a step), `rk4` 15.5–17.2 ms (≈ 220–245×, 284
//! instructions a step), `ab4` 2.4–2.6× faster within one run. RK4's time is latency: each
//! stage's acceleration waits on a chain through √ and 1/L of its stage position, and a step
//! holds two such chains in a row; Adams–Bashforth 4 has one evaluation a step.
//!
//! After criterion's figures, both schemes are timed alternately in the same process and the
//! report (times, ratios to the Python figure, ab4 over rk4) goes to `target/stride-bench-gait.md`.
//!
//! Crowds (issue 15): 50 BM1 walkers (Table 42 set 3 from its converged start, the shipped
//! `bm1-aberfeldy.yaml` walker) entering about 0.6 s apart, with the default `ab4` at 1 ms, as
//! one run against the same 50 walkers as 50 runs of one, on rigid ground (60 s) and on
//! Aberfeldy (until the last has crossed). Target: the crowd costs at most twice the 50 lone
//! walkers. The report adds both times, their ratio and the share of walker-steps taken by
//! Adams–Bashforth 4 (`Counters::walker_ab4_steps`).

#[path = "../tests/suite/bipedal_common/crowd.rs"]
mod crowd;

use criterion::{Criterion, criterion_group};
use std::hint::black_box;
use stride::metrics::gait::pedestrian_metrics;
use stride::pedestrian::bipedal::{BipedalParams, Dof, Energy, FootPlacement};
use stride::solver::bipedal::{
    BipedalPedestrian, GaitIntegrator, GaitSettings, InitialConditions, simulate,
};
use stride::solver::response::Counters;
use stride::structure::{Direction, Surface};

/// The 3.8 s a straightforward Python implementation takes for the same gait (the reference).
const PYTHON_S: f64 = 3.8;

/// The benchmarked walker: Table A.4 slow crossing 1, BM1, given initial conditions.
fn walker() -> BipedalPedestrian {
    let params = BipedalParams {
        mass_kg: 71.7,
        dof: Dof::One,
        rest_length_m: 1.16,
        leg_stiffness_n_per_m: 19_110.0,
        damping_ratio: 0.0401,
        attack_angle_deg: 71.53,
        vertical_velocity_mps: -0.20,
        forward_velocity_mps: 1.04,
        step_length_m: 1.04 / 1.73,
        energy: Energy::Initial,
        foot_placement: FootPlacement::FixedStepLength,
    };
    BipedalPedestrian {
        params,
        x0_m: 0.0,
        direction: Direction::Forward,
        entry_time_s: 0.0,
        initial: InitialConditions::Given,
    }
}

const SCHEMES: [(&str, GaitIntegrator); 2] =
    [("rk4", GaitIntegrator::Rk4), ("ab4", GaitIntegrator::Ab4)];

/// One 20 s gait at dt 1e-4 with `integrator`; its DLF1 (kept from the optimiser).
fn gait(ped: &BipedalPedestrian, integrator: GaitIntegrator) -> f64 {
    let settings = GaitSettings {
        dt_s: 1e-4,
        duration_s: Some(20.0),
        integrator,
        ..GaitSettings::default()
    };
    let r = simulate(&Surface::Rigid, black_box(&[*ped]), &settings).expect("valid run");
    pedestrian_metrics(&r.pedestrians[0], r.dt_s)
        .map(|m| m.dlf[0])
        .unwrap_or(0.0)
}

fn bm1_rigid_20s(c: &mut Criterion) {
    let ped = walker();
    for (name, integrator) in SCHEMES {
        c.bench_function(&format!("bm1_rigid_20s_dt1e-4_{name}"), |b| {
            b.iter(|| black_box(gait(&ped, integrator)))
        });
    }
}

/// Walkers in the crowd case.
const CROWD: usize = 50;

/// The crowd cases: name, surface, settings (the default `ab4` at 1 ms; 60 s on rigid ground,
/// until the last walker has crossed on Aberfeldy).
fn crowd_cases() -> [(&'static str, Surface, GaitSettings); 2] {
    let settings = GaitSettings {
        integrator: GaitIntegrator::Ab4,
        ..GaitSettings::default()
    };
    [
        (
            "rigid",
            Surface::Rigid,
            GaitSettings {
                duration_s: Some(60.0),
                ..settings
            },
        ),
        ("aberfeldy", crowd::aberfeldy(), settings),
    ]
}

/// The crowd as one run, or (`lone`) each walker as a run of its own; the summed counters.
fn crowd_runs(
    surface: &Surface,
    walkers: &[BipedalPedestrian],
    settings: &GaitSettings,
    lone: bool,
) -> Counters {
    let mut sum = Counters::default();
    let runs: Vec<&[BipedalPedestrian]> = if lone {
        walkers.chunks(1).collect()
    } else {
        vec![walkers]
    };
    for run in runs {
        let r = simulate(surface, black_box(run), settings).expect("valid run");
        sum.add(&r.counters);
    }
    sum
}

fn bm1_crowd(c: &mut Criterion) {
    let walkers = crowd::staggered(crowd::converged_bm1(), CROWD, 0.6);
    let mut group = c.benchmark_group("crowd");
    group.sample_size(10);
    for (name, surface, settings) in crowd_cases() {
        for (kind, lone) in [("crowd50", false), ("lone50", true)] {
            group.bench_function(format!("bm1_{kind}_{name}"), |b| {
                b.iter(|| crowd_runs(&surface, &walkers, &settings, lone))
            });
        }
    }
    group.finish();
}

/// The crowd lines of the report: best of 3 (crowd and lone alternated) per surface.
fn crowd_report() -> String {
    let walkers = crowd::staggered(crowd::converged_bm1(), CROWD, 0.6);
    let mut text = format!(
        "\n{CROWD} BM1 walkers (Table 42 set 3, converged start) entering ≈ 0.6 s apart, ab4 at 1 ms: one run against {CROWD} runs of one; best of 3, alternated (target: crowd ≤ 2× lone).\n\n| surface | crowd | {CROWD} lone | crowd / lone | walker-steps crowd / lone | crowd walker-steps by AB4 | lone walker-steps by AB4 |\n|---|---|---|---|---|---|---|\n"
    );
    for (name, surface, settings) in crowd_cases() {
        let mut best = [f64::INFINITY; 2];
        let mut counters = [Counters::default(); 2];
        for _ in 0..3 {
            for (i, lone) in [false, true].into_iter().enumerate() {
                let start = std::time::Instant::now();
                counters[i] = crowd_runs(&surface, &walkers, &settings, lone);
                best[i] = best[i].min(start.elapsed().as_secs_f64());
            }
        }
        let share = |c: &Counters| 100.0 * c.walker_ab4_steps as f64 / c.walker_steps as f64;
        text += &format!(
            "| {name} | {:.1} ms | {:.1} ms | {:.2} | {:.2} | {:.1} % | {:.1} % |\n",
            best[0] * 1e3,
            best[1] * 1e3,
            best[0] / best[1],
            counters[0].walker_steps as f64 / counters[1].walker_steps as f64,
            share(&counters[0]),
            share(&counters[1]),
        );
    }
    text
}

/// Both schemes alternated 15 times in this process, best of each (the least disturbed by other
/// load on a shared machine): the ratios of the report are measured in one run. Written to
/// `target/stride-bench-gait.md`.
fn report() {
    let ped = walker();
    let mut best = [f64::INFINITY; 2];
    for _ in 0..15 {
        for (b, (_, integrator)) in best.iter_mut().zip(SCHEMES) {
            let start = std::time::Instant::now();
            black_box(gait(&ped, integrator));
            *b = b.min(start.elapsed().as_secs_f64());
        }
    }
    let mut text = String::from(
        "# stride gait benchmark\n\n20 s BM1 rigid-ground gait at dt 1e-4 (200 000 steps), Table A.4 slow 1; best of 15, alternated.\n\n| scheme | time | ns/step | vs Python 3.8 s (target ≥ 500×) |\n|---|---|---|---|\n",
    );
    for ((name, _), t) in SCHEMES.iter().zip(best) {
        text += &format!(
            "| {name} | {:.2} ms | {:.1} | {:.0}× |\n",
            t * 1e3,
            t / 200_000.0 * 1e9,
            PYTHON_S / t
        );
    }
    text += &format!("\nab4 is {:.2}× faster than rk4.\n", best[0] / best[1]);
    text += &crowd_report();
    print!("{text}");
    let target = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target");
    let _ = std::fs::create_dir_all(&target);
    let _ = std::fs::write(target.join("stride-bench-gait.md"), &text);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bm1_rigid_20s, bm1_crowd
}

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    // `--profile-time` (a profiler attached): criterion's loop only.
    if !std::env::args().any(|a| a == "--profile-time") {
        report();
    }
}
