#!/bin/bash
# Joins the shard files OUT-1.csv .. OUT-N.csv of a job array of scripts/slurm/shard.sh.
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge.sh N OUT EXPECT MERGED [OPTION...]
#
# runs `roboplace merge OUT-*.csv --expect EXPECT -o MERGED OPTION...` (OPTION e.g. --report
# sweep.html --metric min_clearance). EXPECT is the number of points or samples (66 for
# --k-step 0.1, 231 for 0.05; --samples of a study). When rows are missing, roboplace names the
# missing ids, this script names the shards that are short of rows (id i belongs to shard
# i % N + 1), and the job fails (exit 1): re-submit those indices (sbatch --array=I,J ...).
#SBATCH --job-name=roboplace-merge
#SBATCH --time=00:05:00
#SBATCH --output=logs/%x-%j.log
set -euo pipefail

if (($# < 4)) || ! [[ $1 =~ ^[1-9][0-9]*$ && $3 =~ ^[0-9]+$ ]]; then
  echo "usage: sbatch scripts/slurm/merge.sh N OUT EXPECT MERGED [OPTION...]" >&2
  exit 2
fi
N=$1
OUT=$2
EXPECT=$3
MERGED=$4
shift 4
shopt -s nullglob
shards=("$OUT"-*.csv)
echo "roboplace merge of ${#shards[@]} file(s) $OUT-*.csv on $(hostname -s), $(date -u +%FT%TZ)"
rc=0
if ((${#shards[@]} == 0)); then
  echo "merge.sh: no shard file $OUT-*.csv" >&2
  rc=1
else
  "${ROBOPLACE:-roboplace}" merge "${shards[@]}" --expect "$EXPECT" -o "$MERGED" "$@" || rc=$?
fi
if ((rc != 0)); then
  short=()
  for ((i = 1; i <= N; ++i)); do
    want=$((EXPECT >= i ? (EXPECT - i) / N + 1 : 0))
    have=0
    if [[ -f $OUT-$i.csv ]]; then have=$(grep -c '^[0-9][0-9]*,' "$OUT-$i.csv" || true); fi
    if ((have < want)); then short+=("$i"); fi
  done
  if ((${#short[@]} > 0)); then
    list=$(IFS=,; echo "${short[*]}")
    echo "merge.sh: incomplete shard(s): ${short[*]}; re-submit them with" \
      "sbatch --array=$list scripts/slurm/shard.sh $N $OUT ... (the same command)" >&2
  fi
fi
exit "$rc"
