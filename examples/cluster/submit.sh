#!/bin/bash
# Submits campaign.sbatch and, after it, merge.sbatch, from the repository
# root: creates the log folder first (Slurm opens each job's --output before
# the job runs) and chains the merge with afterany (see campaign.sbatch for
# what happens when a task fails). The array is one task per shard,
# --array=0-(SHARDS-1), for the campaign only: the merge is one job (an
# --array given here would make it an array too, its tasks writing the same
# files at once, so it is refused). Other extra arguments go to both sbatch
# calls (e.g. --partition=long); FSMC, FLIGHTS and SHARDS pass through the
# environment.
set -euo pipefail
cd "$(dirname "$0")/../.."
shards="${SHARDS:-100}"
for arg in "$@"; do
    case "$arg" in
    --array* | -a*)
        echo "submit.sh: the array is set from SHARDS (--array=0-$((shards - 1))); do not pass $arg" >&2
        exit 2
        ;;
    esac
done
mkdir -p campaign-out
jobid=$(sbatch --parsable --array="0-$((shards - 1))" "$@" examples/cluster/campaign.sbatch)
jobid=${jobid%%;*}
merge=$(sbatch --parsable "$@" --dependency="afterany:${jobid}" examples/cluster/merge.sbatch)
echo "campaign: array job ${jobid}; merge: job ${merge%%;*} (after every task has ended)"
echo "logs in campaign-out/, the merged report in campaign-out/merged/"
