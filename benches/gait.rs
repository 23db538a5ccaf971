//! One 20 s BM1 rigid-ground gait at dt 1e-4 (200 000 steps), Table A.4 slow crossing 1, with
//! each scheme. Reference: a straightforward Python implementation needs 3.8 s (target ≥ 500×,
//! ≤ 7.6 ms). Measured on the 2-core 2.1 GHz development machine (docs/findings.md): `ab4`
//! 6.4–7.3 ms (≈ 520–590×, 221 instructions a step), `rk4` 15.5–17.2 ms (≈ 220–245×, 284
//! instructions a step), `ab4` 2.3–2.4× faster within one run. RK4's time is latency: each
//! stage's acceleration waits on a chain through √ and 1/L of its stage position, and a step
//! holds two such chains in a row; Adams–Bashforth 4 has one evaluation a step.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stride::pedestrian::bipedal::{BipedalParams, Dof, Energy, FootPlacement};
use stride::solver::bipedal::{
    BipedalPedestrian, GaitIntegrator, GaitSettings, InitialConditions, simulate,
};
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
    for (name, integrator) in [("rk4", GaitIntegrator::Rk4), ("ab4", GaitIntegrator::Ab4)] {
        let settings = GaitSettings {
            dt_s: 1e-4,
            duration_s: Some(20.0),
            integrator,
            ..GaitSettings::default()
        };
        c.bench_function(&format!("bm1_rigid_20s_dt1e-4_{name}"), |b| {
            b.iter(|| {
                let r = simulate(&Surface::Rigid, black_box(&[ped]), &settings, false)
                    .expect("valid run");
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
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bm1_rigid_20s
}
criterion_main!(benches);
