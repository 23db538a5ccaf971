//! What a study's runs cost: the solver's counters summed over runs, and the wall time of each
//! stage of the batch. Counters are deterministic and travel with the data (each `runs/` part
//! records its own in the footer, so a merged or resumed dataset sums them all); stage times are
//! the process's own and go to the manifest and the log.

use crate::solver::Counters;
use std::collections::BTreeMap;
use std::time::Instant;

/// Footer key of a `runs/` part's summed counters.
pub const FOOTER_KEY: &str = "stride.counters";

/// Wall time spent in each stage, s, summed over the runs and chunks of one process. With
/// several threads, the per-run stages (build, solve, metrics, rows) add up the time of all
/// threads, so they can exceed the wall time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stages {
    /// Reading and checking the study file and the files it names.
    pub load_s: f64,
    /// Building each run's structure and pedestrians from the study.
    pub build_s: f64,
    /// Time integration.
    pub solve_s: f64,
    /// Structure metrics and gait figures.
    pub metrics_s: f64,
    /// Output rows of each run.
    pub rows_s: f64,
    /// Writing Parquet parts.
    pub write_s: f64,
    /// Reading the parts back for the summary and manifest.
    pub summary_s: f64,
}

impl Stages {
    /// Add `other`'s times to these.
    pub fn add(&mut self, other: &Stages) {
        self.load_s += other.load_s;
        self.build_s += other.build_s;
        self.solve_s += other.solve_s;
        self.metrics_s += other.metrics_s;
        self.rows_s += other.rows_s;
        self.write_s += other.write_s;
        self.summary_s += other.summary_s;
    }

    /// Each stage with its name (the manifest's `stage_seconds`).
    pub fn named(&self) -> [(&'static str, f64); 7] {
        [
            ("load", self.load_s),
            ("build", self.build_s),
            ("solve", self.solve_s),
            ("metrics", self.metrics_s),
            ("rows", self.rows_s),
            ("write", self.write_s),
            ("summary", self.summary_s),
        ]
    }
}

/// A stopwatch that charges the time since its last lap to a stage.
#[derive(Debug)]
pub struct Lap(Instant);

impl Lap {
    /// Start timing now.
    pub fn start() -> Self {
        Lap(Instant::now())
    }

    /// Seconds since the start or the last lap.
    pub fn elapsed_s(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }

    /// Add the time since the start or the last lap to `stage`, and start the next lap.
    pub fn lap(&mut self, stage: &mut f64) {
        let now = Instant::now();
        *stage += (now - self.0).as_secs_f64();
        self.0 = now;
    }
}

/// Environment variable that sets the lane width of the MF/SMD solver (docs/performance.md
/// "Lanes"): 1 solves each run alone, 4 or 8 advance that many runs together.
pub const LANES_ENV: &str = "STRIDE_LANES";

/// Lane width when [`LANES_ENV`] is not set: with the AVX2 step loop and runs of like length
/// side by side (session 14), 8 is 8 % ahead of 4 on 100 000 SMD crossings and 5 % on MF ones
/// (docs/performance.md "Where issue 15 stands, session 14"; in session 13, on SSE2 alone, 4
/// was 5 % ahead).
pub const DEFAULT_LANES: usize = 8;

/// Most lane batches' worth of runs the runner hands the solver at once: among them it sorts
/// runs of one layout by length, so that a batch's lanes end close together (Aberfeldy
/// crossings of uniform pacing idled 2.9 % of their lane-steps in consecutive fours). With
/// lanes of 8, 32 runs, which holds the crowd study's memory where it was.
const LANE_GROUPS: usize = 4;

/// Runs handed to the solver at once out of a chunk of `runs` on `threads` threads with lanes
/// of `lanes`: [`LANE_GROUPS`] lane batches, fewer (down to one) where that would leave fewer
/// than four hand-overs a thread, so that a small study of long runs (bipedal walks,
/// calibrations) still spreads over every thread.
pub fn handover(lanes: usize, runs: u64, threads: usize) -> usize {
    let lanes = lanes.max(1);
    let share = runs / (4 * threads.max(1) as u64 * lanes as u64).max(1);
    lanes * (share.clamp(1, LANE_GROUPS as u64) as usize)
}

/// The lane width [`LANES_ENV`] asks for (default [`DEFAULT_LANES`]); an error naming the
/// variable for any other value than 1, 4 or 8. Lanes change no result, only the speed.
pub fn lanes_from_env() -> Result<usize, String> {
    let Ok(text) = std::env::var(LANES_ENV) else {
        return Ok(DEFAULT_LANES);
    };
    match text.trim().parse::<usize>() {
        Ok(n) if n == 1 || crate::solver::modal::LANE_WIDTHS.contains(&n) => Ok(n),
        _ => Err(format!(
            "{LANES_ENV}={text}: the lane width must be 1 (each run alone), 4 or 8"
        )),
    }
}

/// Counters as the footer value: `name=count` pairs joined by commas.
pub fn footer_value(c: &Counters) -> String {
    c.named()
        .iter()
        .map(|(n, v)| format!("{n}={v}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// Add the counts of a footer value to `into`; unknown or malformed pairs are skipped (a part
/// written by an older stride has none).
pub fn add_footer_value(value: &str, into: &mut BTreeMap<String, u64>) {
    for pair in value.split(',') {
        if let Some((name, count)) = pair.split_once('=')
            && let Ok(n) = count.parse::<u64>()
        {
            *into.entry(name.to_string()).or_default() += n;
        }
    }
}

/// Counters and stage times as the lines `--verbose` prints.
pub fn render(counters: &BTreeMap<String, u64>, stages: &Stages) -> String {
    let mut out = String::from("  stage times (s, summed over threads for per-run stages):");
    for (name, s) in stages.named() {
        out += &format!(" {name} {s:.3}");
    }
    out += "\n  counters:";
    for (name, n) in counters {
        out += &format!(" {name} {n}");
    }
    out + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Large chunks go in four lane batches at a time; a small one keeps four hand-overs a
    /// thread, down to one lane batch (or one run without lanes).
    #[test]
    fn handover_keeps_every_thread_busy() {
        assert_eq!(handover(8, 100_000, 2), 32);
        assert_eq!(handover(4, 100_000, 2), 16);
        assert_eq!(handover(8, 128, 2), 16);
        assert_eq!(handover(8, 40, 2), 8);
        assert_eq!(handover(1, 20, 2), 2);
        assert_eq!(handover(1, 3, 8), 1);
        assert_eq!(handover(0, 0, 0), 1);
    }

    #[test]
    fn footer_value_round_trips_and_sums() {
        let c = Counters {
            steps: 10,
            rk4_steps: 4,
            ab4_steps: 6,
            exact_steps: 0,
            gait_events: 3,
            root_iterations: 12,
            walker_steps: 20,
            walker_ab4_steps: 11,
        };
        let mut sum = BTreeMap::new();
        add_footer_value(&footer_value(&c), &mut sum);
        add_footer_value(&footer_value(&c), &mut sum);
        add_footer_value("garbage,steps=x", &mut sum);
        for (name, n) in c.named() {
            assert_eq!(sum[name], 2 * n, "{name}");
        }
        assert_eq!(sum.len(), 8);
    }

    #[test]
    fn stages_add_by_name() {
        let mut a = Stages {
            load_s: 1.0,
            solve_s: 2.0,
            ..Stages::default()
        };
        a.add(&Stages {
            solve_s: 0.5,
            write_s: 3.0,
            ..Stages::default()
        });
        assert_eq!(
            (a.load_s, a.solve_s, a.write_s, a.build_s),
            (1.0, 2.5, 3.0, 0.0)
        );
    }
}
