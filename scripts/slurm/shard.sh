#!/bin/bash
# One task of a Slurm job array: shard I of N of a roboplace sweep or Monte Carlo study.
#
#   sbatch --array=1-N [--cpus-per-task=C] scripts/slurm/shard.sh N OUT COMMAND...
#
# Task I (SLURM_ARRAY_TASK_ID) runs
#
#   roboplace COMMAND... --shard I/N --jobs C -o OUT-I.csv
#
# e.g. COMMAND = `sweep scene.yaml --k-step 0.05` or `study montecarlo scene.yaml --samples 2000`.
# N is an argument, not the size of the array, so that `sbatch --array=3 ... shard.sh N ...`
# re-runs shard 3 of N alone; it resumes: the rows OUT-3.csv already holds are kept, not re-run.
# A cancelled, pre-empted or timed-out task (SIGTERM) writes every finished row before it exits.
# Slurm does not create the folder of --output: `mkdir -p logs` before sbatch. ROBOPLACE names
# the executable (default: roboplace on PATH); sbatch passes the environment to the task.
#SBATCH --job-name=roboplace
#SBATCH --cpus-per-task=4
#SBATCH --time=00:30:00
#SBATCH --output=logs/%x-%A_%a.log
set -euo pipefail

if (($# < 3)) || ! [[ $1 =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: sbatch --array=1-N scripts/slurm/shard.sh N OUT COMMAND..." >&2
  exit 2
fi
N=$1
OUT=$2
shift 2
I=${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-$N}
if ((I < 1 || I > N)); then
  echo "shard.sh: array index $I is outside 1..$N (use --array=1-$N)" >&2
  exit 2
fi
mkdir -p "$(dirname "$OUT")"
echo "roboplace $* --shard $I/$N on $(hostname -s), ${SLURM_CPUS_PER_TASK:-1} CPU(s):" \
  "job ${SLURM_ARRAY_JOB_ID:-?}_$I, $(date -u +%FT%TZ)"
# exec: the SIGTERM of scancel or of the time limit reaches roboplace itself.
exec "${ROBOPLACE:-roboplace}" "$@" --shard "$I/$N" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  -o "$OUT-$I.csv"
