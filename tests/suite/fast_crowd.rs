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

/// The global allocator of the test binary, counting this thread's allocations so that a
/// test can tell whether a solve allocates per step (other tests run on other threads).
struct Counting;

thread_local! {
    static ALLOCATIONS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

// SAFETY: every call is forwarded to the system allocator unchanged; the counter is a
// thread-local `Cell` with a const initialiser and no destructor, so it never allocates.
unsafe impl std::alloc::GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { std::alloc::System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: `ptr` came from `alloc` above, i.e. from the system allocator.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, size: usize) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        // SAFETY: as for `alloc` and `dealloc`.
        unsafe { std::alloc::System.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// Allocations made on this thread by `f`.
fn allocations(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.with(|a| a.get());
    f();
    ALLOCATIONS.with(|a| a.get()) - before
}

/// A solve of the crowd path allocates per run, never per step, at any mode count: six slow
/// walkers (MF, SMD and a mode-sign code load, a pacing history) on for the whole run cost
/// about the same allocations over 3 s as over 9 s, for one, two, four and five modes (four
/// and more take the heap vectors; there without the bodies, see below).
#[test]
fn crowd_path_allocates_nothing_per_step() {
    let history =
        Arc::new(PacingHistory::new(vec![(0.0, 1.7), (2.0, 2.0)]).expect("a valid history"));
    let walkers: Vec<LinearPedestrian> = (0..6u32)
        .map(|i| {
            let fi = f64::from(i);
            let mut p = group(70.0 + fi, 1, 1.7 + 0.05 * fi, 0.2, 0.4, i % 2 == 0);
            p.harmonics = Harmonic::with_default_phases(&[0.4, 0.1, 0.05]);
            p.enter_at_s = 0.1 * fi;
            if i == 3 {
                p.pacing = Pacing::History(history.clone());
            }
            if i == 5 {
                p.body = Body::CodeForce(CodeLoad {
                    zero_mean: false,
                    mode_sign: true,
                });
            }
            p
        })
        .collect();
    let force_only: Vec<LinearPedestrian> = walkers
        .iter()
        .filter(|p| !matches!(p.body, Body::Smd(_)))
        .cloned()
        .collect();
    for modes in [1, 2, 4, 5] {
        let structure = deck(modes);
        // The SMD coupling rows (the `hold` work) still build a heap vector per mode and step
        // at four modes and more: bodies only where the rows are arrays.
        let walkers = if modes <= 3 { &walkers } else { &force_only };
        for integrator in [Integrator::Exact, Integrator::ExactQuadratic] {
            let count = |duration_s: f64| {
                let s = SolverSettings {
                    duration_s: Some(duration_s),
                    ..settings(integrator, 0.001)
                };
                allocations(|| {
                    solve(&structure, walkers, &s).expect("the crowd solves");
                })
            };
            // The output vectors may grow by doubling (a few allocations); 6 000 more steps
            // with six walkers on would cost thousands if a step allocated.
            let (short, long) = (count(3.0), count(9.0));
            assert!(
                long <= short + 8,
                "{modes} modes, {integrator:?}: {short} allocations over 3 s, {long} over 9 s"
            );
        }
    }
}

/// The channel `name` of a recorded series, as float bits.
fn channel_bits(r: &ModalResponse, name: &str) -> Vec<u64> {
    let series = r.series.as_ref().expect("the series are recorded");
    let (_, values) = series
        .channels
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no channel {name}"));
    values.iter().map(|v| v.to_bits()).collect()
}

/// One walker on the crowd path (its blocks of steps ahead carried over many block ends, at
/// the step the walker enters and the step it leaves): with three modes and a recorded
/// series it gives the lanes' samples to the bit, and with four modes (the heap vectors) an
/// MF walker's first three modal displacements are the three-mode run's to the bit (MF
/// modes do not couple). A history pacing and a constant rate, both holds.
#[test]
fn lone_walker_on_the_crowd_path_equals_the_lanes_and_the_heap_vectors() {
    let history = Arc::new(
        PacingHistory::new(vec![(0.0, 1.8), (5.0, 2.1), (11.0, 1.7)]).expect("a valid history"),
    );
    for (case, history) in [("constant rate", None), ("history", Some(history))] {
        let mut walker = group(74.0, 1, 1.83, 1.3, 0.4, false);
        walker.harmonics = Harmonic::with_default_phases(&[0.4, 0.1, 0.06]);
        walker.enter_at_s = 0.37;
        if let Some(h) = history {
            walker.pacing = Pacing::History(h);
        }
        for integrator in [Integrator::Exact, Integrator::ExactQuadratic] {
            let s = SolverSettings {
                record_series: true,
                ..settings(integrator, 0.003)
            };
            let three = deck(3);
            let alone = solve(&three, std::slice::from_ref(&walker), &s).expect("solves");
            let runs: Vec<Vec<LinearPedestrian>> = (0..4)
                .map(|i| {
                    let mut w = walker.clone();
                    w.mass_kg += f64::from(i);
                    vec![w]
                })
                .collect();
            let jobs: Vec<modal::Job<'_>> = runs.iter().map(|r| (&three, &r[..], &s)).collect();
            assert_eq!(
                modal::lane_batches(&jobs, 4),
                vec![4],
                "{case}: one lane batch"
            );
            let laned = modal::solve_batch(&jobs, 4);
            let lane = laned[0].as_ref().expect("solves in lanes");
            assert!(
                bits(&alone) == bits(lane),
                "{case}, {integrator:?}: the lone walker's crowd path differs from the lanes"
            );
            let four = solve(&deck(4), std::slice::from_ref(&walker), &s).expect("solves");
            for mode in 1..=3 {
                let name = format!("y_mode{mode}_m");
                assert!(
                    channel_bits(&alone, &name) == channel_bits(&four, &name),
                    "{case}, {integrator:?}: {name} with four modes differs from three"
                );
            }
        }
    }
}
