//! The `stride` command line: parses arguments and calls the library. Exit codes: 0 ok,
//! 1 an expectation missed or runs failed, 2 bad input.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use stride::run::{RunOptions, Shard};

/// stride — declarative batch studies of walking human–structure interaction.
///
/// A study file (YAML) declares structures, pedestrian cohorts, scenarios and their
/// variation (grids, cases, Monte Carlo). stride expands it into seeded, reproducible runs,
/// solves them in parallel and writes Parquet tables for pandas, polars, DuckDB or R.
///
/// Start with `stride validate studies/aberfeldy-table25.yaml`, then `stride run` it and
/// open results/<study>/runs/ in your dataframe tool. `stride check` compares a study's
/// results with the published values in its `expect:` list.
#[derive(Parser, Debug)]
#[command(
    name = "stride",
    version,
    about,
    long_about,
    arg_required_else_help = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Options shared by `run` and `check`.
#[derive(Args, Debug)]
struct Exec {
    /// Output folder; the study writes into <OUT>/<study name>/.
    #[arg(short, long, default_value = "results")]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Also write time histories to series/ (as `record: true` on every scenario).
    #[arg(long)]
    series: bool,
    /// When done, print the time of each stage (load, build, solve, metrics, rows, write,
    /// summary) and the solver's counters (steps by scheme, gait events, event-location
    /// iterations). The same figures are in manifest.json and in the `RUST_LOG=info` log.
    #[arg(short, long)]
    verbose: bool,
    /// Replace results of another study version (or file) in OUT/<study>/: the new dataset is
    /// built beside the old one and swapped in when complete. Not with --resume or --shard.
    #[arg(long)]
    overwrite: bool,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run every run of a study and write Parquet tables to OUT/<study>/.
    ///
    /// Output: runs/part-*.parquet (one row per run: inputs that vary, status, structure
    /// metrics per response point), pedestrians/part-*.parquet (one row per run and
    /// pedestrian), series/ (with --series), summary.parquet, manifest.json. See the README,
    /// "Outputs".
    Run {
        /// The study file.
        study: PathBuf,
        #[command(flatten)]
        exec: Exec,
        /// Solve only shard I of N (0-based), e.g. 0/4; defaults from SLURM_ARRAY_TASK_ID and
        /// SLURM_ARRAY_TASK_COUNT, or JOB_COMPLETION_INDEX and STRIDE_SHARD_COUNT. Then run
        /// `stride merge OUT/<study>` once all shards are done.
        #[arg(long, value_parser = Shard::parse)]
        shard: Option<Shard>,
        /// Keep the verified chunks of an interrupted run of the same study version and solve
        /// only the rest (damaged, truncated or missing parts are solved again).
        #[arg(long)]
        resume: bool,
        /// When the study is complete, also write OUT/<study>/report.html (see `stride report`).
        #[arg(long)]
        report: bool,
    },
    /// Parse and check a study, print its scenarios and run counts; nothing is run.
    Validate {
        /// The study file.
        study: PathBuf,
    },
    /// Print the run table (run id, scenario, case, sample, varying inputs) without solving.
    Expand {
        /// The study file.
        study: PathBuf,
        /// Print at most this many runs.
        #[arg(long, default_value_t = 50)]
        limit: u64,
    },
    /// Run studies and compare with their `expect:` values; exit 1 on any miss.
    Check {
        /// Study files (default: every studies/*.yaml).
        studies: Vec<PathBuf>,
        #[command(flatten)]
        exec: Exec,
    },
    /// After sharded runs: check that every run is there once, write summary and manifest.
    Merge {
        /// The study's output folder, e.g. results/<study>.
        dir: PathBuf,
        /// The study file, if it is no longer where the shards read it.
        #[arg(long)]
        study: Option<PathBuf>,
    },
    /// Walking-test records (C3D or CSV force plates and markers, one crossing each) to the
    /// experimental gait and model parameters: OUT/crossings.parquet (f_s, v, DLF1–4, L_p,
    /// k_leg, E0, θ0 per crossing) and OUT/steps.parquet. See docs/records.md.
    Gait {
        /// Record files, one crossing each (.c3d or .csv), after the configuration's `files:`.
        records: Vec<PathBuf>,
        /// The layout YAML (plates per foot, marker names, subject, scenario, vibrating
        /// platform, record files), or a study whose `records:` key holds it.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output folder.
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Print the JSON Schema of study files (also in schemas/study.schema.json).
    ///
    /// Editors with yaml-language-server validate and complete a study that starts with
    /// `# yaml-language-server: $schema=../schemas/study.schema.json`.
    Schema,
    /// Write one self-contained HTML page of a finished dataset's figures and tables.
    ///
    /// The page (default DIR/report.html) holds the manifest, the `stride check` table and
    /// inline SVG figures: metrics against grid axes, Monte Carlo distributions against the
    /// comfort limits, gait figures, recorded time histories. No script, no external resource.
    Report {
        /// The study's output folder, e.g. results/<study>.
        dir: PathBuf,
        /// The HTML file to write.
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Also write each figure as its own SVG file into this folder.
        #[arg(long)]
        svg: Option<PathBuf>,
    },
}

fn options(exec: Exec, shard: Option<Shard>, resume: bool) -> Result<RunOptions, String> {
    let shard = match shard {
        Some(s) => s,
        None => Shard::from_env(|k| std::env::var(k).ok())?.unwrap_or_default(),
    };
    Ok(RunOptions {
        out: exec.out,
        threads: exec.threads,
        series: exec.series,
        shard,
        resume,
        overwrite: exec.overwrite,
        verbose: exec.verbose,
    })
}

fn main() -> ExitCode {
    stride::run::init_logging();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            study,
            exec,
            shard,
            resume,
            report,
        } => options(exec, shard, resume).and_then(|o| {
            stride::run::cli_run(&study, &o, |dir| match report {
                true => stride::report::cli_report(dir, None, None).map(|_| ()),
                false => Ok(()),
            })
        }),
        Command::Validate { study } => stride::run::cli_validate(&study),
        Command::Expand { study, limit } => stride::run::cli_expand(&study, limit),
        Command::Check { studies, exec } => options(exec, Some(Shard::default()), false)
            .and_then(|o| stride::run::cli_check(&studies, &o)),
        Command::Merge { dir, study } => stride::run::cli_merge(&dir, study.as_deref()),
        Command::Gait {
            records,
            config,
            out,
        } => stride::records::cli_gait(&records, config.as_deref(), &out),
        Command::Report { dir, out, svg } => {
            stride::report::cli_report(&dir, out.as_deref(), svg.as_deref())
        }
        Command::Schema => {
            stride::out!("{}", stride::study::json_schema());
            Ok(0)
        }
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprint!("{e}");
            if !e.ends_with('\n') {
                eprintln!();
            }
            ExitCode::from(2)
        }
    }
}
