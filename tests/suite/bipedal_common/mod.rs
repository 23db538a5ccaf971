//! Shared helpers for the bipedal integration tests: reference tables and parameter sets.

use std::collections::HashMap;
use stride::pedestrian::bipedal::{BipedalParams, Dof, Energy, FootPlacement};
use stride::solver::bipedal::{BipedalPedestrian, InitialConditions};
use stride::structure::{Direction, Mode, ModeShape, ResponsePoint, ShapeExpr, Structure, Surface};

/// Path of a published table in the repository (`data/thesis/`, see its README).
pub fn reference(name: &str) -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/data/thesis/").to_string() + name
}

/// Rows of a published table (CSV) as column → value maps.
pub fn read_table(name: &str) -> Vec<HashMap<String, String>> {
    let mut reader = csv::Reader::from_path(reference(name)).expect("reference table");
    let headers = reader.headers().expect("headers").clone();
    reader
        .records()
        .map(|r| {
            let r = r.expect("row");
            headers
                .iter()
                .zip(r.iter())
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

/// Numeric cell.
pub fn num(row: &HashMap<String, String>, col: &str) -> f64 {
    row[col]
        .parse()
        .unwrap_or_else(|_| panic!("{col} = {:?}", row[col]))
}

/// TS1 body mass, kg (Table 20 / Table A.4 caption).
pub const TS1_MASS_KG: f64 = 71.7;

/// BM1 or BM2 parameters of one Table A.4 row, fixed step length d_s = v / f_s.
pub fn table_a4_params(row: &HashMap<String, String>, dof: Dof) -> BipedalParams {
    let pre = match dof {
        Dof::One => "bm1",
        Dof::Two => "bm2",
    };
    let v = num(row, &format!("{pre}_v_m_s"));
    let fs = num(row, "target_fs_hz");
    BipedalParams {
        mass_kg: TS1_MASS_KG,
        dof,
        rest_length_m: num(row, "exp_lp_m"),
        leg_stiffness_n_per_m: num(row, "exp_kleg_kn_m") * 1000.0,
        damping_ratio: num(row, &format!("{pre}_xi_pct")) / 100.0,
        attack_angle_deg: num(row, &format!("{pre}_theta0_deg")),
        vertical_velocity_mps: num(row, &format!("{pre}_zdot0_m_s")),
        forward_velocity_mps: match dof {
            Dof::One => v,
            Dof::Two => num(row, "bm2_xdot0_m_s"),
        },
        step_length_m: v / fs,
        energy: Energy::Initial,
        foot_placement: FootPlacement::FixedStepLength,
    }
}

/// Label of a Table A.4 row, e.g. "slow 3".
pub fn label(row: &HashMap<String, String>) -> String {
    format!("{} {}", row["walking_scenario"], row["crossing"])
}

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

/// One pedestrian whose first touch-down is at x = 0, t = 0.
pub fn at_origin(params: BipedalParams, initial: InitialConditions) -> BipedalPedestrian {
    BipedalPedestrian {
        params,
        x0_m: 0.0,
        direction: Direction::Forward,
        entry_time_s: 0.0,
        initial,
    }
}

/// Table 40 set 1 (TS1 slow crossing 8, BM1), d_s = v / f_s.
pub fn table40_set1(foot_placement: FootPlacement) -> BipedalParams {
    BipedalParams {
        mass_kg: TS1_MASS_KG,
        dof: Dof::One,
        rest_length_m: 1.16,
        leg_stiffness_n_per_m: 18_660.0,
        damping_ratio: 0.127,
        attack_angle_deg: 72.1,
        vertical_velocity_mps: -0.203,
        forward_velocity_mps: 0.93,
        step_length_m: 0.93 / 1.61,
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
