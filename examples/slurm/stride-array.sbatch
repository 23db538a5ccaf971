#!/bin/bash
# A Slurm job array: each task runs one deterministic shard of the study.
# stride reads SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT (and SLURM_ARRAY_TASK_MIN), so no
# --shard flag is needed. Submit both jobs with examples/slurm/submit.sh: it sizes the array
# from STRIDE_TASKS and STRIDE_CPUS, whose defaults are the 16 tasks × 8 CPUs below.
#SBATCH --job-name=stride
#SBATCH --array=0-15
#SBATCH --cpus-per-task=8
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=logs/stride-%A_%a.out
set -euo pipefail
STUDY=${STUDY:-studies/crowd-stream-montecarlo.yaml}
OUT=${OUT:-results}
# --resume makes a requeued or preempted task continue where it stopped.
RUST_LOG=info stride run "$STUDY" -o "$OUT" --threads "${SLURM_CPUS_PER_TASK:-1}" --resume
