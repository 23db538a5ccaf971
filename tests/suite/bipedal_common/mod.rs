//! Shared helpers for the bipedal integration tests: reference tables and parameter sets.

mod crowd;

pub use crowd::*;

use std::collections::HashMap;
use stride::pedestrian::bipedal::{BipedalParams, Dof, Energy, FootPlacement};
use stride::solver::bipedal::{BipedalPedestrian, InitialConditions};
use stride::structure::Direction;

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
