#!/usr/bin/env bash
# Spread a sweep over a Slurm job array: each array task runs one shard into
# its own folder; a last job merges the shards into one summary.csv, identical
# to the summary a single machine would write.
#
#   sbatch --array=0-7 contrib/slurm-sweep.sh sweeps/example.toml results/sweeps/example
#   # when all tasks are done (or chain it: sbatch --dependency=afterok:<jobid> ...):
#   contrib/slurm-sweep.sh --merge results/sweeps/example
#
# The array must be 0-based (--array=0-(N-1)): shard I of N holds the runs
# whose index % N == I. A task that was killed (time limit, preemption) can
# simply be requeued, or resubmitted alone with the shard count given
# (SHARDS=8 sbatch --array=3 ...): --resume keeps its completed runs. Set REACH to the path
# of the reach binary (default: ./target/release/reach) and JOBS to the worker
# threads per task (default: the CPUs Slurm gave the task).
#
#SBATCH --job-name=reach-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

REACH=${REACH:-./target/release/reach}

if [ "${1:-}" = "--merge" ]; then
  out=${2:?usage: slurm-sweep.sh --merge OUT}
  exec "$REACH" merge "$out"/shard-* --out "$out"
fi

spec=${1:?usage: slurm-sweep.sh SPEC.toml OUT}
out=${2:?usage: slurm-sweep.sh SPEC.toml OUT}
: "${SLURM_ARRAY_TASK_ID:?run this script with sbatch --array=0-(N-1)}"
count=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:-$(( ${SLURM_ARRAY_TASK_MAX:?} - ${SLURM_ARRAY_TASK_MIN:-0} + 1 ))}}
jobs=${JOBS:-${SLURM_CPUS_PER_TASK:-1}}

exec "$REACH" sweep "$spec" \
  --out "$out/shard-$SLURM_ARRAY_TASK_ID" \
  --shard "$SLURM_ARRAY_TASK_ID/$count" \
  --jobs "$jobs" \
  --resume
