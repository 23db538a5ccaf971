//! Whole crossings with the solver's common cases. Target: ≤ 50 ns per step for one
//! mode and one MF or SMD pedestrian. Criterion's element throughput is steps per second.
//!
//! The shapes are tabulated once before timing (`ModeShape::Sampled`), as the study runner
//! does; `setup/eq44_tabulate` times that one-off cost on its own.
//!
//! - Aberfeldy (Table 18): 63 m at 1.404 m/s ≈ 44.9 s, 44 872 steps at dt 1e-3, MF and SMD.
//! - Złotnicka group of 16 SMD pedestrians (Fig. 45): 68 m at 1.51 m/s, 45 033 steps.
//! - Each case with RK4 and, as `<case>_exact`, with the exact propagator (one sample per
//!   step; within 0.1 % of RK4 at dt 1e-4, tests/suite/linear_exact.rs).
//! - And, as `<case>_default`, with the default: `exact_quadratic` at the rule's step
//!   (docs/models.md "Default step"). Every variant's throughput counts steps of 1 ms, so
//!   its elements per second are 1 ms crossing-steps per second.
//! - Lanes: 8 Aberfeldy crossings (MF, and SMD) with their own f_s and mass, solved one by
//!   one (`lanes_<case>_scalar`) and together in lanes of 4 and 8 (`lanes_<case>_w4`,
//!   `_w8`), with the default scheme; the bench also prints ns per 1 ms crossing-step of
//!   each, beside RK4 at 1 ms, with the ratios measured in the same run, in this thread's
//!   CPU time (so that other work on a shared machine does not count).
//! - A crowd on Aberfeldy: 100 pedestrians (MF and SMD alternating) arriving about every 3 s,
//!   ≈ 15 on the structure at a time, 345 s: the per-step cost should follow the ≈ 15 on the
//!   structure, not the 100 created.

#[path = "../tests/suite/linear_support/mod.rs"]
mod linear_support;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use linear_support::{aberfeldy, group, zlotnicka};
use std::hint::black_box;
use std::time::Instant;
use stride::pedestrian::linear::LinearPedestrian;
use stride::solver::modal::rule::{DEFAULT_TOLERANCE, StepBounds};
use stride::solver::modal::{Integrator, LANE_WIDTHS, SolverSettings, solve, solve_batch};
use stride::structure::{ModeShape, SHAPE_DX_M, Structure};

/// `structure` with every shape replaced by its table, as the study runner passes it.
fn sampled(mut structure: Structure) -> Structure {
    for mode in &mut structure.modes {
        mode.shape = ModeShape::Sampled(mode.shape.tabulate(structure.length_m, SHAPE_DX_M));
    }
    structure
}

/// 100 pedestrians with headways 1–5 s (mean 3 s by a deterministic low-discrepancy jitter), MF and SMD
/// alternating, each at 1.56 Hz and 1.404 m/s.
fn crowd() -> Vec<LinearPedestrian> {
    (0..100)
        .map(|k| {
            let jitter = (f64::from(k) * 0.618_034).fract();
            LinearPedestrian {
                enter_at_s: 3.0 * f64::from(k) + 2.0 * jitter,
                ..group(80.0, 1, 1.56, 1.404, 0.26, k % 2 == 1)
            }
        })
        .collect()
}

fn crossing(c: &mut Criterion) {
    let cases = [
        (
            "aberfeldy_mf",
            sampled(aberfeldy()),
            vec![group(80.0, 1, 1.56, 1.404, 0.26, false)],
        ),
        (
            "aberfeldy_smd",
            sampled(aberfeldy()),
            vec![group(80.0, 1, 1.56, 1.404, 0.27, true)],
        ),
        (
            "zlotnicka_smd_16",
            sampled(zlotnicka()),
            vec![group(72.3, 16, 2.07, 1.51, 0.273, true)],
        ),
        ("aberfeldy_crowd_100", sampled(aberfeldy()), crowd()),
    ];
    let mut bench = c.benchmark_group("crossing");
    bench.sample_size(10);
    for (name, structure, walkers) in cases {
        let rule = StepBounds::of(&structure, &walkers)
            .default_step(Integrator::ExactQuadratic, DEFAULT_TOLERANCE);
        let variants = [
            ("", Integrator::Rk4, 1e-3),
            ("_exact", Integrator::Exact, 1e-3),
            ("_default", Integrator::ExactQuadratic, rule),
        ];
        // Every variant counts steps of 1 ms (the RK4 run's), so the throughputs compare
        // as crossings per second.
        let mut steps_1ms = 0;
        for (suffix, integrator, dt_s) in variants {
            let settings = SolverSettings {
                integrator,
                dt_s,
                ..SolverSettings::default()
            };
            let steps = solve(&structure, &walkers, &settings)
                .expect("benchmark case solves")
                .points[0]
                .acceleration_mps2
                .len()
                - 1;
            if dt_s == 1e-3 {
                steps_1ms = steps;
            }
            bench.throughput(Throughput::Elements(steps_1ms as u64));
            bench.bench_function(format!("{name}{suffix}"), |b| {
                b.iter(|| solve(black_box(&structure), &walkers, &settings))
            });
        }
    }
    bench.finish();
}

/// 8 crossings of Aberfeldy, f_s 1.50–1.64 Hz and mass 70–84 kg, MF or SMD.
fn eight(smd: bool) -> Vec<Vec<LinearPedestrian>> {
    (0..8)
        .map(|k| {
            let k = f64::from(k);
            vec![group(70.0 + 2.0 * k, 1, 1.50 + 0.02 * k, 1.404, 0.27, smd)]
        })
        .collect()
}

/// This thread's time on a CPU so far, s, from `/proc/thread-self/schedstat` (Linux; None
/// elsewhere). On a machine shared with other work, wall time counts their share too.
fn cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Best of `n` times of one call of `f`, s: each sample repeats `f` for about 0.2 s (the CPU
/// time counter moves at scheduler ticks) and counts this thread's CPU time where the system
/// gives it, else wall time.
fn best_of(n: usize, mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    f();
    let reps = (0.2 / t.elapsed().as_secs_f64().max(1e-6))
        .ceil()
        .clamp(1.0, 1e4) as usize;
    (0..n)
        .map(|_| {
            let (cpu, wall) = (cpu_s(), Instant::now());
            for _ in 0..reps {
                f();
            }
            let s = match (cpu, cpu_s()) {
                (Some(a), Some(b)) => b - a,
                _ => wall.elapsed().as_secs_f64(),
            };
            s / reps as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn lanes(c: &mut Criterion) {
    let structure = sampled(aberfeldy());
    let mut bench = c.benchmark_group("lanes");
    bench.sample_size(10);
    let mut table = String::from(
        "ns per 1 ms crossing-step (best of 5, thread CPU time, this run): case | RK4 1 ms | default scalar | lanes 4 | lanes 8 | default vs RK4 | lanes 4 vs scalar | lanes 8 vs scalar\n",
    );
    for (name, smd) in [("mf", false), ("smd", true)] {
        let runs = eight(smd);
        let rule = runs
            .iter()
            .map(|w| {
                StepBounds::of(&structure, w)
                    .default_step(Integrator::ExactQuadratic, DEFAULT_TOLERANCE)
            })
            .fold(f64::INFINITY, f64::min);
        let default = SolverSettings {
            integrator: Integrator::ExactQuadratic,
            dt_s: rule,
            ..SolverSettings::default()
        };
        let rk4 = SolverSettings::default();
        let jobs: Vec<_> = runs
            .iter()
            .map(|w| (&structure, &w[..], &default))
            .collect();
        // Crossing-steps of 1 ms over the 8 crossings.
        let steps_1ms: u64 = runs
            .iter()
            .map(|w| {
                let r = solve(&structure, w, &rk4).expect("benchmark case solves");
                r.points[0].acceleration_mps2.len() as u64 - 1
            })
            .sum();
        bench.throughput(Throughput::Elements(steps_1ms));
        bench.bench_function(format!("lanes_{name}_scalar"), |b| {
            b.iter(|| solve_batch(black_box(&jobs), 1))
        });
        for width in LANE_WIDTHS {
            bench.bench_function(format!("lanes_{name}_w{width}"), |b| {
                b.iter(|| solve_batch(black_box(&jobs), width))
            });
        }
        let ns = |s: f64| s * 1e9 / steps_1ms as f64;
        let t_rk4 = ns(best_of(5, || {
            for w in &runs {
                black_box(solve(&structure, w, &rk4).ok());
            }
        }));
        let t_scalar = ns(best_of(5, || {
            black_box(solve_batch(&jobs, 1));
        }));
        let t4 = ns(best_of(5, || {
            black_box(solve_batch(&jobs, 4));
        }));
        let t8 = ns(best_of(5, || {
            black_box(solve_batch(&jobs, 8));
        }));
        table += &format!(
            "  aberfeldy {name} (dt {rule} s) | {t_rk4:.2} | {t_scalar:.2} | {t4:.2} | {t8:.2} | {:.2}x | {:.2}x | {:.2}x\n",
            t_rk4 / t_scalar,
            t_scalar / t4,
            t_scalar / t8
        );
    }
    bench.finish();
    eprint!("{table}");
}

fn setup(c: &mut Criterion) {
    let structure = aberfeldy();
    let mut bench = c.benchmark_group("setup");
    bench.sample_size(10);
    bench.bench_function("eq44_tabulate", |b| {
        b.iter(|| black_box(&structure).shape_tables())
    });
    bench.finish();
}

criterion_group!(benches, crossing, lanes, setup);
criterion_main!(benches);
