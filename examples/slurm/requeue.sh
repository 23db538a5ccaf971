#!/bin/bash
# Run one array task again: requeue.sh ARRAY_JOB TASK MERGE_JOB (submit.sh prints the line).
# A running task is stopped and requeued, a failed one (killed, out of memory, node lost)
# requeued; either way it resumes (--resume keeps its complete parts), and the merge job still
# runs once every task succeeded. STRIDE_TASKS must be the value given to submit.sh.
set -euo pipefail
if [ $# -ne 3 ]; then
  echo "usage: requeue.sh ARRAY_JOB TASK MERGE_JOB" >&2
  exit 2
fi
array=$1 task=$2 merge=$3
tasks=${STRIDE_TASKS:-16}
scontrol requeue "${array}_${task}"
# Slurm holds a requeued job for about two minutes; release it once it is pending again.
for _ in $(seq 120); do
  [ "$(squeue -h -j "${array}_${task}" -o %T 2>/dev/null)" = PENDING ] && break
  sleep 0.5
done
scontrol update JobId="${array}_${task}" StartTime=now
# Slurm remembers a failed task in the array's exit code, so the merge's `afterok:ARRAY`
# would never be satisfied: make it wait for each task by its own final state instead.
deps=afterok
for ((t = 0; t < tasks; t++)); do deps+=":${array}_${t}"; done
scontrol update JobId="$merge" Dependency="$deps"
