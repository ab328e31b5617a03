#!/bin/bash
# A 100 000-flight campaign as a Slurm array job: 100 tasks, each flies shard
# K/100 (1000 draws × 2 specs × 2 scenarios); fsmc shards count from 1 and
# SLURM_ARRAY_TASK_ID from 0, hence the + 1. From the repository root, after
# `cargo build --release -p fsmc`, submit both jobs with
#
#   examples/cluster/submit.sh
#
# or by hand (the log folder must exist before sbatch: Slurm opens --output
# before the script runs, and a task whose log it cannot open fails at launch):
#
#   mkdir -p campaign-out
#   jobid=$(sbatch --parsable examples/cluster/campaign.sbatch)
#   sbatch --dependency=afterany:$jobid examples/cluster/merge.sbatch
#
# `afterany`: the merge runs once every task has ended, failed or not. If a
# task failed, the merge names the shard that is missing and exits 1 without
# writing campaign-out/merged; fly the missing shards again with
# `sbatch --array=<their task ids> examples/cluster/campaign.sbatch` (SHARDS
# stays 100, so the shard numbers are the same) and submit merge.sbatch again.
# (With `afterok` a failed task leaves the merge pending forever, reason
# DependencyNeverSatisfied, until `scancel`.)
#
# Every task writes its own folder; nothing is shared between tasks but the
# read-only specs, the environment file and the binary. Environment
# variables (sbatch passes the submitter's environment on): FSMC, the binary
# (default ./target/release/fsmc); FLIGHTS (default 100000) and SHARDS
# (default 100, must match the --array size) for a smaller campaign, e.g.
# `FLIGHTS=8 SHARDS=2 sbatch --array=0-1 examples/cluster/campaign.sbatch`.
#SBATCH --job-name=fsmc-campaign
#SBATCH --array=0-99
#SBATCH --cpus-per-task=4
#SBATCH --mem=1G
#SBATCH --time=02:00:00
#SBATCH --output=campaign-out/slurm-%A_%a.log

set -euo pipefail
FSMC="${FSMC:-./target/release/fsmc}"
FLIGHTS="${FLIGHTS:-100000}"
SHARDS="${SHARDS:-100}"
K=$((SLURM_ARRAY_TASK_ID + 1))
if [ "${K}" -gt "${SHARDS}" ]; then
    echo "task ${SLURM_ARRAY_TASK_ID} is beyond SHARDS=${SHARDS}" >&2
    exit 1
fi
OUT="campaign-out/shard-${K}"
mkdir -p "${OUT}"
"${FSMC}" campaign \
    specs/aerosonde_fsmc.fsmc specs/aerosonde_smc.fsmc \
    --env specs/env/realistic.fsmc \
    --flights "${FLIGHTS}" --seed 2026 --scenario tnl,helix-wide \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "${K}/${SHARDS}" \
    --out "${OUT}" > "${OUT}/table.txt"
