mod bipedal_common;
use bipedal_common::*;
use stride::pedestrian::bipedal::Dof;
use stride::solver::bipedal::*;
use stride::structure::Surface;

#[test]
fn explore() {
    let settings = GaitSettings {
        duration_s: Some(20.0),
        ..GaitSettings::default()
    };
    for dof in [Dof::One, Dof::Two] {
        for row in read_table("tableA4_ts1_calibrated.csv") {
            let p = table_a4_params(&row, dof);
            let ped = BipedalPedestrian {
                params: p,
                x0_m: 0.0,
                entry_time_s: 0.0,
                initial: InitialConditions::Given,
            };
            let r = simulate(&Surface::Rigid, &[ped], &settings, false).unwrap();
            let o = &r.pedestrians[0];
            match &o.metrics {
                Ok(m) => println!(
                    "{dof:?} {:10} fs {:.3}/{} dlf1 {:.3}/{} dlf2 {:.3} max {:.1}/{} valid {} minax {:.1} th {:.2}",
                    label(&row),
                    m.fs_hz,
                    row["target_fs_hz"],
                    m.dlf[0],
                    row["target_dlf1"],
                    m.dlf[1],
                    m.grf_max_n,
                    row[if dof == Dof::One {
                        "bm1_max_force_n"
                    } else {
                        "bm2_max_force_n"
                    }],
                    m.gait_valid,
                    m.min_axial_n,
                    o.steps.last().unwrap().attack_angle_deg
                ),
                Err(e) => println!("{:10} {:?} {e}", label(&row), o.status),
            }
        }
    }
}
