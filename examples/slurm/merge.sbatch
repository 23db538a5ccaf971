#!/bin/bash
# Runs after every array task succeeded (see submit.sh): checks that each run is there
# exactly once and writes summary.parquet and manifest.json.
#SBATCH --job-name=stride-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=logs/stride-merge-%j.out
set -euo pipefail
OUT=${OUT:-results}
STUDY_NAME=${STUDY_NAME:-crowd-stream-montecarlo}
stride merge "$OUT/$STUDY_NAME"
