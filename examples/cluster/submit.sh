#!/bin/bash
# Submits campaign.sbatch and, after it, merge.sbatch, from the repository
# root: creates the log folder first (Slurm opens each job's --output before
# the job runs) and chains the merge with afterany (see campaign.sbatch for
# what happens when a task fails). Extra arguments go to both sbatch calls
# (e.g. --partition=long); FSMC, FLIGHTS and SHARDS pass through the
# environment.
set -euo pipefail
cd "$(dirname "$0")/../.."
mkdir -p campaign-out
jobid=$(sbatch --parsable "$@" examples/cluster/campaign.sbatch)
jobid=${jobid%%;*}
merge=$(sbatch --parsable "$@" --dependency="afterany:${jobid}" examples/cluster/merge.sbatch)
echo "campaign: array job ${jobid}; merge: job ${merge%%;*} (after every task has ended)"
echo "logs in campaign-out/, the merged report in campaign-out/merged/"
