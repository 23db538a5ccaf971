//! The `stride` command line: parses arguments and calls the library. Exit codes: 0 ok,
//! 1 an expectation missed or runs failed, 2 bad input.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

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
#[command(name = "stride", version, about, long_about, arg_required_else_help = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run every run of a study and write Parquet tables to DIR/<study>/.
    ///
    /// Output: runs/part-*.parquet (one row per run: inputs that vary, status, structure
    /// metrics per response point), pedestrians/part-*.parquet (one row per run and
    /// pedestrian), summary.parquet, manifest.json. See README "Output columns".
    Run {
        /// The study file.
        study: PathBuf,
        /// Output folder; the study writes into <DIR>/<study name>/.
        #[arg(short, long, default_value = "results")]
        out: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Also write time histories to series/ (as `record: true` on every scenario).
        #[arg(long)]
        series: bool,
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
    /// Print the JSON Schema of study files (also in schemas/study.schema.json).
    ///
    /// Editors with yaml-language-server validate and complete a study that starts with
    /// `# yaml-language-server: $schema=../schemas/study.schema.json`.
    Schema,
    /// Run studies and compare with their `expect:` values; exit 1 on any miss.
    Check {
        /// Study files (default: every studies/*.yaml).
        studies: Vec<PathBuf>,
        /// Output folder for the runs.
        #[arg(short, long, default_value = "results")]
        out: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
}

fn main() -> ExitCode {
    stride::run::init_logging();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            study,
            out,
            threads,
            series,
        } => stride::run::cli_run(&study, &out, threads, series),
        Command::Validate { study } => stride::run::cli_validate(&study),
        Command::Expand { study, limit } => stride::run::cli_expand(&study, limit),
        Command::Schema => {
            print!("{}", stride::study::json_schema());
            Ok(0)
        }
        Command::Check { studies, out, threads } => stride::run::cli_check(&studies, &out, threads),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprint!("{e}");
            ExitCode::from(2)
        }
    }
}
