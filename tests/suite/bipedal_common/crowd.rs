//! The Aberfeldy footbridge, the Table 42 set 3 walker and a staggered crowd of such walkers,
//! shared by the bipedal tests and `benches/gait.rs` (which includes this file alone).

use stride::pedestrian::bipedal::{BipedalParams, Dof, Energy, FootPlacement};
use stride::solver::bipedal::{BipedalPedestrian, InitialConditions};
use stride::structure::{Direction, Mode, ModeShape, ResponsePoint, ShapeExpr, Structure, Surface};

/// Table 42 set 3 (80 kg, L_p 1.17 m, k_leg 15.6 kN/m, ξ 3 %, d_s 0.68 m, v 1.06 m/s), starting from the Ruiz 2022 θ0 and ż0 (h = 1.75 m, v = 1.06 m/s).
pub fn table42_set3(foot_placement: FootPlacement) -> BipedalParams {
    BipedalParams {
        mass_kg: 80.0,
        dof: Dof::One,
        rest_length_m: 1.17,
        leg_stiffness_n_per_m: 15_600.0,
        damping_ratio: 0.03,
        attack_angle_deg: 71.51,
        vertical_velocity_mps: -0.188,
        forward_velocity_mps: 1.06,
        step_length_m: 0.68,
        energy: Energy::Initial,
        foot_placement,
    }
}

/// Aberfeldy first mode (Table 18), shape Eq. 44, response at mid-span (31.5 m).
pub fn aberfeldy() -> Surface {
    let shape =
        ShapeExpr::parse("0.11867 - 1845.64/(4*pi*(x-31.881)^2 + 513.413*pi)").expect("Eq. 44");
    Surface::Modal(Structure {
        length_m: 63.0,
        modes: vec![Mode {
            mass_kg: 2547.0,
            frequency_hz: 1.59,
            damping_ratio: 0.0084,
            shape: ModeShape::Expr(shape),
        }],
        points: vec![ResponsePoint {
            name: "midspan".to_string(),
            x_m: 31.5,
        }],
    })
}

/// Table 42 set 3 with the fixed step length, started from its converged rigid-ground
/// touch-down state (the shipped `bm1-aberfeldy.yaml` walker, θ0 ≈ 68.78°, ż0 ≈ −0.244 m/s),
/// so that a crowd of it needs no convergence walk per walker.
pub fn converged_bm1() -> BipedalParams {
    let params = table42_set3(FootPlacement::FixedStepLength);
    let start = stride::solver::bipedal::converge_start(&params, &Default::default())
        .expect("Table 42 set 3 converges");
    BipedalParams {
        attack_angle_deg: start.attack_angle_deg,
        vertical_velocity_mps: start.vertical_velocity_mps,
        ..params
    }
}

/// `n` walkers of `params` entering about `spacing_s` apart (each entry delayed by a
/// deterministic low-discrepancy jitter of up to half the spacing, so that no two walkers
/// step in phase), all from x = 0 going forward with the given start.
pub fn staggered(params: BipedalParams, n: usize, spacing_s: f64) -> Vec<BipedalPedestrian> {
    (0..n)
        .map(|k| {
            let k = k as f64;
            BipedalPedestrian {
                params,
                x0_m: 0.0,
                direction: Direction::Forward,
                entry_time_s: spacing_s * (k + 0.5 * (k * 0.618_034).fract()),
                initial: InitialConditions::Given,
            }
        })
        .collect()
}
