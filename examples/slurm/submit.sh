#!/bin/bash
# Submit the shard array and the dependent merge job.
set -euo pipefail
mkdir -p logs
array=$(sbatch --parsable examples/slurm/stride-array.sbatch)
sbatch --dependency=afterok:"$array" examples/slurm/merge.sbatch
