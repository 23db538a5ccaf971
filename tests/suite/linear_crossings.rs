//! Whole crossings of the thesis' footbridges with MF and SMD pedestrians (Sec. 4.1.1,
//! docs/models.md "Structures").

use crate::linear_support::{aberfeldy, group, zlotnicka};
use stride::metrics::structural::{PointMetrics, response_metrics};
use stride::pedestrian::linear::LinearPedestrian;
use stride::solver::modal::{SolverSettings, solve};
use stride::structure::Structure;

fn metrics(structure: &Structure, p: LinearPedestrian, dt_s: f64) -> PointMetrics {
    let settings = SolverSettings {
        dt_s,
        ..SolverSettings::default()
    };
    response_metrics(&solve(structure, &[p], &settings).unwrap()).unwrap()[0]
}

/// TS-P2 on Aberfeldy at f_s (step length 0.90 m, Table 18): MF with DLF 0.26, SMD with 0.27.
fn aberfeldy_pair(fs_hz: f64, dt_s: f64) -> (PointMetrics, PointMetrics) {
    let s = aberfeldy();
    let v = 0.90 * fs_hz;
    (
        metrics(&s, group(80.0, 1, fs_hz, v, 0.26, false), dt_s),
        metrics(&s, group(80.0, 1, fs_hz, v, 0.27, true), dt_s),
    )
}

fn within(name: &str, ours: f64, reference: f64, rel: f64) {
    let dev = ours / reference - 1.0;
    eprintln!(
        "{name}: ours {ours:.4}, reference {reference}, {:+.2} %",
        100.0 * dev
    );
    assert!(
        dev.abs() <= rel,
        "{name}: ours {ours:.4}, reference {reference} ± {:.0} %",
        100.0 * rel
    );
}

/// docs/findings.md: an independent implementation at constant f_s = 1.56 Hz, dt 1e-3, a_rms
/// over the main-span passage gets MF a_max 2.15, a_rms 0.86 and SMD (Silva & Pimentel) 2.52,
/// 1.05 m/s². Within 3 %. (Table 25's 2.40 / 2.15 used a measured, unpublished varying pacing
/// rate.)
#[test]
fn aberfeldy_constant_pacing_matches_independent_implementation() {
    let (mf, smd) = aberfeldy_pair(1.56, 1e-3);
    within("Aberfeldy MF a_max", mf.a_max_mps2, 2.15, 0.03);
    within("Aberfeldy MF a_rms", mf.a_rms_mps2, 0.86, 0.03);
    within("Aberfeldy SMD a_max", smd.a_max_mps2, 2.52, 0.03);
    within("Aberfeldy SMD a_rms", smd.a_rms_mps2, 1.05, 0.03);
}

/// Table 25 as the loose check of docs/findings.md (±20 %, pacing assumption stated above):
/// MF a_max 2.40, Silva & Pimentel a_max 2.15.
#[test]
fn aberfeldy_table25_loose() {
    let (mf, smd) = aberfeldy_pair(1.56, 1e-3);
    within("Table 25 MF a_max", mf.a_max_mps2, 2.40, 0.20);
    within("Table 25 SMD a_max", smd.a_max_mps2, 2.15, 0.20);
}

/// Halving dt from 1e-3 changes a_max by less than 0.5 % (MF and SMD).
#[test]
fn aberfeldy_step_convergence() {
    let (mf1, smd1) = aberfeldy_pair(1.56, 1e-3);
    let (mf2, smd2) = aberfeldy_pair(1.56, 5e-4);
    within("MF a_max dt/2 vs dt", mf2.a_max_mps2, mf1.a_max_mps2, 0.005);
    within(
        "SMD a_max dt/2 vs dt",
        smd2.a_max_mps2,
        smd1.a_max_mps2,
        0.005,
    );
}

/// docs/findings.md: with constant pacing SMD < MF appears only for f_s ≥ ~1.575 Hz: the
/// body's added mass lowers the coupled frequency from 1.59 Hz towards 1.56 Hz.
#[test]
fn aberfeldy_smd_below_mf_only_near_fn() {
    for fs in [1.56, 1.575, 1.59] {
        let (mf, smd) = aberfeldy_pair(fs, 1e-3);
        eprintln!(
            "f_s {fs}: MF a_max {:.3}, SMD a_max {:.3}",
            mf.a_max_mps2, smd.a_max_mps2
        );
        if fs < 1.57 {
            assert!(smd.a_max_mps2 > mf.a_max_mps2, "f_s {fs}");
        } else if fs > 1.58 {
            assert!(smd.a_max_mps2 < mf.a_max_mps2, "f_s {fs}");
        }
    }
}

/// Fig. 45 (Sec. 4.1.1.2; docs/models.md): N fully synchronised pedestrians of 72.3 kg, DLF 0.273,
/// 1.51 m/s, f_s 2.07 Hz on Złotnicka. MF peak 0.29 m/s² at N = 2 and 2.32 at N = 16
/// (within 5 %) and linear in N; SMD (Silva & Pimentel at 72.3 kg, 2.07 Hz) 20–30 % below MF
/// at N = 16 (thesis: 25 %) and within 5 % of MF at N = 2.
#[test]
fn zlotnicka_groups_fig45() {
    let s = zlotnicka();
    let peak =
        |n: u32, smd: bool| metrics(&s, group(72.3, n, 2.07, 1.51, 0.273, smd), 1e-3).a_max_mps2;
    let mf: Vec<f64> = [2, 4, 8, 16].iter().map(|&n| peak(n, false)).collect();
    let smd: Vec<f64> = [2, 4, 8, 16].iter().map(|&n| peak(n, true)).collect();
    eprintln!("N = 2, 4, 8, 16: MF {mf:.3?}, SMD {smd:.3?}");
    within("Fig. 45 MF N=2", mf[0], 0.29, 0.05);
    within("Fig. 45 MF N=16", mf[3], 2.32, 0.05);
    for (k, n) in [4.0, 8.0, 16.0].iter().enumerate() {
        within("MF linear in N", mf[k + 1], mf[0] * n / 2.0, 1e-9);
    }
    within("SMD vs MF N=2", smd[0], mf[0], 0.05);
    let reduction = 1.0 - smd[3] / mf[3];
    eprintln!("SMD reduction at N = 16: {:.1} %", 100.0 * reduction);
    assert!((0.20..=0.30).contains(&reduction), "reduction {reduction}");
}
