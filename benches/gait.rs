//! One 20 s BM1 rigid-ground gait at dt 1e-4 (200 000 steps), Table A.4 slow crossing 1.
//! Reference: a straightforward Python implementation needs 3.8 s (target ≥ 500×, ≤ 7.6 ms).
//! Measured on the 2-core 2.1 GHz development machine, quiet: 16.2 ms (≈ 234×, 81 ns a step,
//! from 30.3 ms before the lone-walker kernel), 295 instructions a step (callgrind, from 905). The
//! time is now set by latency, not instruction count: each RK4 stage's acceleration waits on a
//! chain through √ and 1/L of its stage position (≈ 70 cycles), and a step holds two such
//! chains in a row (k1 → k3 → next k1, and k2 → k4 → next k2), ≈ 175 cycles.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stride::pedestrian::bipedal::{BipedalParams, Dof, Energy, FootPlacement};
use stride::solver::bipedal::{BipedalPedestrian, GaitSettings, InitialConditions, simulate};
use stride::structure::Surface;

fn bm1_rigid_20s(c: &mut Criterion) {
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
    let ped = BipedalPedestrian {
        params,
        x0_m: 0.0,
        entry_time_s: 0.0,
        initial: InitialConditions::Given,
    };
    let settings = GaitSettings {
        dt_s: 1e-4,
        duration_s: Some(20.0),
        ..GaitSettings::default()
    };
    c.bench_function("bm1_rigid_20s_dt1e-4", |b| {
        b.iter(|| {
            let r =
                simulate(&Surface::Rigid, black_box(&[ped]), &settings, false).expect("valid run");
            black_box(
                r.pedestrians[0]
                    .metrics
                    .as_ref()
                    .map(|m| m.dlf[0])
                    .unwrap_or(0.0),
            )
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bm1_rigid_20s
}
criterion_main!(benches);
