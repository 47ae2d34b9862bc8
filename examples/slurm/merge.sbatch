#!/bin/bash
# The merge of a campaign's shards, once every array task is done (submitted with
# --dependency=afterok:<array job id>, as examples/slurm/submit does):
#   sbatch merge.sbatch SHARDS_DIR OUT [SPEC]
# With SPEC, merge holds the shards to the campaign file and re-simulates 2 missions of each.
#SBATCH --job-name=cfbs-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
shards="$1"
out="$2"
audit=()
if [ $# -ge 3 ]; then
  audit=(--spec "$3" --audit 2)
fi
"${CFBS:-cfbs}" campaign merge "$shards"/* --out "$out" "${audit[@]}"
