#!/bin/bash
# A sweep as a Slurm job array (docs/sweeps.md): task K of N runs shard K/N into
# $OUT/shard_K, resuming whatever a requeued or preempted run of it left.
#   jid=$(sbatch --parsable scripts/sweep.sbatch)
#   sbatch --dependency=afterok:${jid} --wrap "fmpc sweep merge --out out/merged out/shard_*"
# SPEC, OUT and FMPC (the binary) may be set in the environment; --array and --cpus-per-task
# given to sbatch override the lines below.
#SBATCH --job-name=fmpc-sweep
#SBATCH --array=1-16
#SBATCH --cpus-per-task=4
#SBATCH --requeue
set -euo pipefail
SPEC=${SPEC:-data/sweeps/capturability_atlas.yaml}
OUT=${OUT:-out}
FMPC=${FMPC:-fmpc}
"$FMPC" sweep "$SPEC" --out "$OUT/shard_${SLURM_ARRAY_TASK_ID}" --shard slurm \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --progress lines
