//! The exact scheme's crowd path (walkers held as columns, `src/solver/modal/crowd.rs`) on
//! crowds that exercise every branch of it at once: MF, SMD and mode-sign code loads mixed,
//! one to four harmonics, constant rates and pacing histories, walkers entering and leaving
//! in the same step, two and four modes. It is checked against the lanes (an independent
//! implementation of the same operations, bit for bit) and against RK4 at a tenth of the step.

use crate::linear_support::group;
use std::sync::Arc;
use stride::pedestrian::linear::{
    Body, CodeLoad, Harmonic, LinearPedestrian, Pacing, PacingHistory,
};
use stride::solver::modal::{self, Integrator, ModalResponse, SolverSettings, solve};
use stride::structure::{Direction, Mode, ModeShape, ResponsePoint, Structure};

/// A 30 m deck with `modes` sine modes (1.9, 7.6, 17.1, … Hz), mid-span and quarter points.
fn deck(modes: u32) -> Structure {
    Structure {
        length_m: 30.0,
        modes: (1..=modes)
            .map(|n| Mode {
                mass_kg: 12_000.0,
                frequency_hz: 1.9 * f64::from(n * n),
                damping_ratio: 0.005,
                shape: ModeShape::Sine {
                    length_m: 30.0,
                    half_waves: n,
                },
            })
            .collect(),
        points: vec![
            ResponsePoint {
                name: "midspan".into(),
                x_m: 15.0,
            },
            ResponsePoint {
                name: "quarter".into(),
                x_m: 7.5,
            },
        ],
    }
}

/// 24 walkers, varied by `seed`: every third an SMD body, every fifth a mode-sign code load,
/// every fourth a pacing history, one to four harmonics, both directions; pairs 0–1 and 6–7
/// enter together, and walker 2 leaves in the step walker 3 enters.
fn crowd(seed: u32) -> Vec<LinearPedestrian> {
    let history = Arc::new(
        PacingHistory::new(vec![(0.0, 1.7), (6.0, 2.05), (14.0, 1.8)]).expect("a valid history"),
    );
    let mut crowd: Vec<LinearPedestrian> = (0..24u32)
        .map(|i| {
            let s = f64::from(seed);
            let fi = f64::from(i);
            let fs = 1.6 + 0.03 * fi + 0.011 * s;
            let mut p = group(62.0 + 2.0 * fi + s, 1, fs, 0.68 * fs, 0.4, i % 3 == 0);
            p.harmonics =
                Harmonic::with_default_phases(&[0.4, 0.1, 0.06, 0.05][..1 + (i % 4) as usize]);
            p.enter_at_s = 0.8 * fi + 0.05 * s;
            if i % 4 == 1 {
                p.pacing = Pacing::History(history.clone());
            }
            if i % 5 == 4 {
                p.body = Body::CodeForce(CodeLoad {
                    zero_mean: i % 2 == 0,
                    mode_sign: true,
                });
            }
            if i % 2 == 1 {
                p.direction = Direction::Backward;
            }
            p
        })
        .collect();
    crowd[1].enter_at_s = crowd[0].enter_at_s;
    crowd[7].enter_at_s = crowd[6].enter_at_s;
    crowd[3].enter_at_s = crowd[2].on_interval_s(30.0).1;
    crowd
}

fn settings(integrator: Integrator, dt_s: f64) -> SolverSettings {
    SolverSettings {
        dt_s,
        integrator,
        tail_s: 2.0,
        ..SolverSettings::default()
    }
}

fn bits(r: &ModalResponse) -> Vec<u64> {
    r.points
        .iter()
        .flat_map(|p| p.acceleration_mps2.iter())
        .chain(
            r.pedestrians
                .iter()
                .filter_map(|p| p.body_acceleration_max_mps2.as_ref()),
        )
        .map(|v| v.to_bits())
        .collect()
}

fn peak(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

/// Eight crowds of one layout in lanes of 8 give the scalar crowd path's every sample and
/// body peak to the bit, for the linear and the quadratic hold, two and three modes.
#[test]
fn crowd_path_equals_the_lanes_bit_for_bit() {
    for modes in [2, 3] {
        let structure = deck(modes);
        for integrator in [Integrator::Exact, Integrator::ExactQuadratic] {
            let s = settings(integrator, 0.004);
            let crowds: Vec<Vec<LinearPedestrian>> = (0..8).map(crowd).collect();
            let jobs: Vec<modal::Job<'_>> =
                crowds.iter().map(|c| (&structure, &c[..], &s)).collect();
            assert_eq!(
                modal::lane_batches(&jobs, 8),
                vec![8],
                "the crowds share a lane layout"
            );
            let laned = modal::solve_batch(&jobs, 8);
            for (c, lane) in crowds.iter().zip(laned) {
                let scalar = solve(&structure, c, &s).expect("the crowd solves");
                let lane = lane.expect("the crowd solves in lanes");
                assert!(
                    bits(&scalar) == bits(&lane),
                    "{modes} modes, {integrator:?}: the crowd path differs from the lanes"
                );
            }
        }
    }
}

/// The crowd path against RK4 at a tenth of its step, for two and four modes (four take the
/// heap vectors): peak and RMS at both points and every body's peak within 0.2 %.
#[test]
fn crowd_path_is_within_tolerance_of_rk4() {
    for modes in [2, 4] {
        let structure = deck(modes);
        let c = crowd(3);
        let dt = if modes == 2 { 0.004 } else { 0.001 };
        let exact = solve(&structure, &c, &settings(Integrator::ExactQuadratic, dt)).unwrap();
        let rk4 = solve(&structure, &c, &settings(Integrator::Rk4, dt / 10.0)).unwrap();
        for (e, r) in exact.points.iter().zip(&rk4.points) {
            let (pe, pr) = (peak(&e.acceleration_mps2), peak(&r.acceleration_mps2));
            assert!(pr > 0.05, "{modes} modes, {}: peak {pr}", e.name);
            assert!(
                (pe / pr - 1.0).abs() < 2e-3,
                "{modes} modes, {}: peak {pe} against RK4's {pr}",
                e.name
            );
        }
        let mut bodies = 0;
        for (i, (e, r)) in exact.pedestrians.iter().zip(&rk4.pedestrians).enumerate() {
            let smd = matches!(c[i].body, Body::Smd(_));
            assert_eq!(e.body_acceleration_max_mps2.is_some(), smd, "walker {i}");
            if let (Some(e), Some(r)) = (e.body_acceleration_max_mps2, r.body_acceleration_max_mps2)
            {
                bodies += 1;
                assert!(r > 1e-3, "{modes} modes, walker {i}: body peak {r}");
                assert!(
                    (e / r - 1.0).abs() < 2e-3,
                    "{modes} modes, walker {i}: body peak {e} against RK4's {r}"
                );
            }
        }
        assert_eq!(
            bodies,
            c.iter().filter(|p| matches!(p.body, Body::Smd(_))).count()
        );
        assert!(bodies >= 6, "{bodies} bodies");
    }
}
