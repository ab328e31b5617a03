#!/bin/bash
# Merges the 100 shard folders of campaign.sbatch into the report of the
# unsharded campaign (refused, with the reason, if a shard is missing, given
# twice, or from another campaign).
#SBATCH --job-name=fsmc-campaign-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:20:00
#SBATCH --output=campaign-out/slurm-merge-%j.log

set -euo pipefail
./target/release/fsmc campaign merge campaign-out/shard-* --out campaign-out/merged --json \
    > campaign-out/merged.json
./target/release/fsmc campaign merge campaign-out/shard-* > campaign-out/merged.txt
