//! Whole crossings with the solver's common cases. Target: ≤ 50 ns per step for one mode and
//! one MF or SMD pedestrian. Criterion's element throughput is steps per second.
//!
//! - Aberfeldy (Table 18): 63 m at 1.404 m/s ≈ 44.9 s, 44 872 steps at dt 1e-3, MF and SMD.
//! - Złotnicka group of 16 SMD pedestrians (Fig. 45): 68 m at 1.51 m/s, 45 033 steps.

#[path = "../tests/linear_support/mod.rs"]
mod linear_support;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use linear_support::{aberfeldy, group, zlotnicka};
use std::hint::black_box;
use stride::solver::modal::{SolverSettings, solve};

fn crossing(c: &mut Criterion) {
    let settings = SolverSettings::default();
    let cases = [
        (
            "aberfeldy_mf",
            aberfeldy(),
            group(80.0, 1, 1.56, 1.404, 0.26, false),
        ),
        (
            "aberfeldy_smd",
            aberfeldy(),
            group(80.0, 1, 1.56, 1.404, 0.27, true),
        ),
        (
            "zlotnicka_smd_16",
            zlotnicka(),
            group(72.3, 16, 2.07, 1.51, 0.273, true),
        ),
    ];
    let mut bench = c.benchmark_group("crossing");
    for (name, structure, walker) in cases {
        let steps = (structure.length_m / walker.speed_mps / settings.dt_s).ceil() as u64;
        bench.throughput(Throughput::Elements(steps));
        bench.bench_function(name, |b| {
            b.iter(|| {
                solve(
                    black_box(&structure),
                    std::slice::from_ref(&walker),
                    &settings,
                )
            })
        });
    }
    bench.finish();
}

criterion_group!(benches, crossing);
criterion_main!(benches);
