#!/bin/bash
# Runs after every array task succeeded (see submit.sh): checks that each run is there
# exactly once and writes summary.parquet and manifest.json.
#SBATCH --job-name=stride-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=logs/stride-merge-%j.out
set -euo pipefail
STUDY=${STUDY:-studies/crowd-stream-montecarlo.yaml}
OUT=${OUT:-results}
# The dataset folder is named by the study's `study:` key; the shipped studies' file names
# repeat it. Set STUDY_NAME if yours differs.
STUDY_NAME=${STUDY_NAME:-$(basename "$STUDY" .yaml)}
stride merge "$OUT/$STUDY_NAME"
