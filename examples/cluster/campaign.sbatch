#!/bin/bash
# A 100 000-flight campaign as a Slurm array job: 100 tasks, each flies shard
# K/100 (1000 draws × 2 specs × 2 scenarios); fsmc shards count from 1 and
# SLURM_ARRAY_TASK_ID from 0, hence the + 1. Submit from the repository root
# (after `cargo build --release -p fsmc`), then merge when all tasks are done:
#
#   jobid=$(sbatch --parsable examples/cluster/campaign.sbatch)
#   sbatch --dependency=afterok:$jobid examples/cluster/merge.sbatch
#
# Every task writes its own folder; nothing is shared between tasks but the
# read-only specs, the environment file and the binary.
#SBATCH --job-name=fsmc-campaign
#SBATCH --array=0-99
#SBATCH --cpus-per-task=4
#SBATCH --mem=1G
#SBATCH --time=02:00:00
#SBATCH --output=campaign-out/slurm-%A_%a.log

set -euo pipefail
K=$((SLURM_ARRAY_TASK_ID + 1))
OUT="campaign-out/shard-${K}"
mkdir -p "${OUT}"
./target/release/fsmc campaign \
    specs/aerosonde_fsmc.fsmc specs/aerosonde_smc.fsmc \
    --env specs/env/realistic.fsmc \
    --flights 100000 --seed 2026 --scenario tnl,helix-wide \
    --threads "${SLURM_CPUS_PER_TASK}" \
    --shard "${K}/100" \
    --out "${OUT}" > "${OUT}/table.txt"
