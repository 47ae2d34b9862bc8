#!/bin/bash
# One shard of a cfbs campaign per array task (docs/CAMPAIGNS.md). Submit with
#   sbatch --array=1-N campaign.sbatch SPEC SHARDS_DIR
# (examples/slurm/submit does it, and queues the merge after it). CFBS names the binary
# (default: cfbs on PATH); every task runs the same binary on the same kind of node.
# The task succeeds when its shard ran, whatever the missions' verdicts (cfbs exits 1 for
# a failed mission and 3 for one not verified; the merge gives the campaign's verdict), and
# fails on bad input (2) or anything else, which holds the merge back.
#SBATCH --job-name=cfbs-campaign
#SBATCH --cpus-per-task=1
set -euo pipefail
spec="$1"
shards="$2"
rc=0
"${CFBS:-cfbs}" campaign "$spec" --out "$shards/$SLURM_ARRAY_TASK_ID" \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume || rc=$?
case "$rc" in
  0 | 1 | 3) exit 0 ;;
  *) exit "$rc" ;;
esac
