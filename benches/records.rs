//! Processing one walking-test record (issue 12, docs/records.md "Speed"): a 10 s crossing
//! with 9 plates at 1 kHz and 8 markers at 100 Hz. Target: well under a second.
//!
//! - `records/process_10s_9plates_1khz`: `gaitlab::process` on the record in memory (filters,
//!   the 100 Hz grid, events, leg fits, the line spectrum).
//! - `records/csv_read_and_process_10s_9plates_1khz`: the same record from its CSV text
//!   (parse, pick plates and markers, process), what `stride gait` does but the Parquet
//!   writes.
//!
//! The crossing is synthetic but consistent: the CoM moves at 1.2 m/s with a 1 cm bounce, the
//! feet land every 1/1.8 s for 0.65 s, and each leg pushes as a spring (k 19 kN/m, L_p
//! 1.08 m) along the leg, laid on 3 × 3 plates of 2 m as in the round-trip test.
//!
//! Measured at opt-level 1 (`--profile test`) on the shared 2-core machine (load average
//! about 13): process 8.5 ms, CSV read and process 184 ms (docs/records.md).

use criterion::{Criterion, criterion_group, criterion_main};
use std::fmt::Write as _;
use std::hint::black_box;
use stride::gaitlab::{self, Crossing};
use stride::records::{self, config::GaitConfig};

const FORCE_HZ: f64 = 1000.0;
const MARKER_HZ: f64 = 100.0;
const DURATION_S: f64 = 10.0;
const SPEED: f64 = 1.2;
const STEP_HZ: f64 = 1.8;
const STANCE_S: f64 = 0.65;
const K_LEG: f64 = 19_000.0;
const LP_M: f64 = 1.08;
/// The CoM is at lab x = 0 at this time, the walkway runs from x = 0 to 6 m.
const AT_WALKWAY_S: f64 = 2.5;
const MARKERS: [&str; 8] = [
    "LHEE", "RHEE", "LTOE", "RTOE", "LASI", "RASI", "LPSI", "RPSI",
];

/// The CoM (x, z) at time t.
fn com(t: f64) -> [f64; 2] {
    let z = 1.0 + 0.01 * (2.0 * std::f64::consts::PI * STEP_HZ * t).cos();
    [SPEED * (t - AT_WALKWAY_S), z]
}

/// Foot n's touch-down time and its x (the CoM passes over it mid-stance); even n left.
fn foot(n: usize) -> (f64, f64) {
    let td = n as f64 / STEP_HZ;
    (td, com(td + 0.5 * STANCE_S)[0])
}

/// The record as `stride gait`'s CSV text.
fn csv_record() -> String {
    let samples = (DURATION_S * FORCE_HZ) as usize;
    let per_frame = (FORCE_HZ / MARKER_HZ) as usize;
    let mut out = String::from("time_s");
    for p in 1..=9 {
        write!(out, ",fp{p}_fz_n,fp{p}_fx_n").unwrap();
    }
    for m in MARKERS {
        write!(out, ",{m}_x_m,{m}_y_m,{m}_z_m").unwrap();
    }
    out.push('\n');
    let feet = (DURATION_S * STEP_HZ) as usize + 2;
    for j in 0..samples {
        let t = j as f64 / FORCE_HZ;
        let c = com(t);
        let mut plates = [[0.0; 2]; 9];
        // The last contact of each foot at t: its touch-down, x, and whether it still stands.
        let mut last = [None; 2];
        for n in 0..feet {
            let (td, x) = foot(n);
            if td <= t {
                last[n % 2] = Some((td, x, t < td + STANCE_S));
            }
        }
        for (side, contact) in last.iter().enumerate() {
            let Some((_, x, true)) = *contact else {
                continue;
            };
            let (rx, rz) = (c[0] - x, c[1]);
            let l = rx.hypot(rz);
            let push = (K_LEG * (LP_M - l)).max(0.0);
            if (0.0..6.0).contains(&x) {
                let plate = 3 * (x / 2.0) as usize + 2 * side;
                plates[plate][0] += push * rz / l;
                plates[plate][1] += push * rx / l;
            }
        }
        write!(out, "{t}").unwrap();
        for f in plates {
            write!(out, ",{},{}", f[0], f[1]).unwrap();
        }
        if j % per_frame == 0 {
            for (side, contact) in last.iter().enumerate() {
                let (x, lift) = match *contact {
                    Some((_, x, true)) => (x, 0.0),
                    Some((td, x, false)) => {
                        let u = ((t - td - STANCE_S) / (2.0 / STEP_HZ - STANCE_S)).clamp(0.0, 1.0);
                        (
                            x + u * 2.0 * SPEED / STEP_HZ,
                            0.1 * (std::f64::consts::PI * u).sin(),
                        )
                    }
                    None => (foot(side).1, 0.0),
                };
                write!(out, ",{},0.2,{}", x - 0.08, 0.05 + lift).unwrap();
                write!(out, ",{},-0.2,{}", x + 0.08, 0.04 + lift).unwrap();
            }
            for (dx, dy) in [(0.1, 0.12), (0.1, -0.12), (-0.1, 0.12), (-0.1, -0.12)] {
                write!(out, ",{},{dy},{}", c[0] + dx, c[1] - 0.1).unwrap();
            }
        } else {
            out.push_str(&",".repeat(3 * MARKERS.len()));
        }
        out.push('\n');
    }
    out
}

/// The CSV text read, its plates and markers picked, processed.
fn read_and_process(text: &str, config: &GaitConfig) -> Crossing {
    let raw = records::read_record("record.csv".as_ref(), text.as_bytes()).expect("a record");
    let trial = records::trial(raw, config).expect("a trial");
    gaitlab::process(&trial, &config.setup()).expect("processed")
}

fn bench(c: &mut Criterion) {
    let text = csv_record();
    // The default layout: plates 1, 4, 7 under the left foot, 3, 6, 9 under the right.
    let config = GaitConfig::default();
    let crossing = read_and_process(&text, &config);
    if let Err(e) = &crossing.figures {
        panic!("the bench's record gives no figures: {e}");
    }
    let raw = records::read_record("record.csv".as_ref(), text.as_bytes()).expect("a record");
    let trial = records::trial(raw, &config).expect("a trial");
    let setup = config.setup();
    c.bench_function("records/process_10s_9plates_1khz", |b| {
        b.iter(|| black_box(gaitlab::process(black_box(&trial), &setup)))
    });
    c.bench_function("records/csv_read_and_process_10s_9plates_1khz", |b| {
        b.iter(|| black_box(read_and_process(black_box(&text), &config)))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
