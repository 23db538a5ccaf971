#!/bin/bash
# Submit the shard array and the dependent merge job. Run it from the folder that holds the
# study (logs/ and results/ go there); sbatch passes the environment on to both jobs.
#   STRIDE_TASKS  array tasks = shards (default 16)
#   STRIDE_CPUS   CPUs per task, stride's --threads (default 8)
#   STUDY, OUT    study file and output root (defaults in stride-array.sbatch)
#   STUDY_NAME    the study's `study:` key, if it is not the file name (see merge.sbatch)
# Sized down, e.g. for a 4-core machine: STRIDE_TASKS=4 STRIDE_CPUS=1 examples/slurm/submit.sh
# Results do not depend on the sizes: any STRIDE_TASKS gives the rows of an unsharded run.
set -euo pipefail
here=$(dirname "$0")
tasks=${STRIDE_TASKS:-16}
cpus=${STRIDE_CPUS:-8}
mkdir -p logs
array=$(sbatch --parsable --array=0-$((tasks - 1)) --cpus-per-task="$cpus" \
  "$here/stride-array.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$array" "$here/merge.sbatch")
merge=${merge%%;*}
echo "submitted array job $array ($tasks tasks × $cpus CPUs) and merge job $merge after it"
echo "to run task T again: STRIDE_TASKS=$tasks $here/requeue.sh $array T $merge"
