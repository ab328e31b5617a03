#!/bin/bash
# Merges the shard folders of campaign.sbatch into the report of the
# unsharded campaign, in campaign-out/merged: report.json (the JSON of
# `fsmc campaign --json`), flights.csv, shard-1-of-1.json and the plots, the
# worst flight flown again for worst_path (from the spec and environment
# files the shards recorded). The table goes to this job's log. fsmc writes
# each file under a temporary name and renames it when complete, so a failed
# merge leaves no partial or empty file.
#
# Submit with `--dependency=afterany:<array job id>` (see campaign.sbatch):
# if a shard is missing (its task failed), given twice, or from another
# campaign, the merge says which and exits 1, writing nothing.
#SBATCH --job-name=fsmc-campaign-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:20:00
#SBATCH --output=campaign-out/slurm-merge-%j.log

set -euo pipefail
FSMC="${FSMC:-./target/release/fsmc}"
"${FSMC}" campaign merge campaign-out/shard-* --out campaign-out/merged
