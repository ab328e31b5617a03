#!/bin/bash
# Tests campaign.sbatch and merge.sbatch on a real single-node Slurm on this
# machine, exactly as their instructions submit them (submit.sh), with a tiny
# campaign (FLIGHTS=4, SHARDS=2):
#
#   1. the array's tasks launch and fly their shards, the afterany merge runs
#      after them and writes campaign-out/merged, byte for byte the output
#      folder of the same campaign flown unsharded (plots included: the merge
#      flies the worst flight again);
#   2. with one task's shard missing, the merge still runs (afterany), names
#      the missing shard, fails, and leaves no campaign-out/merged behind.
#
# Needs root on a Debian/Ubuntu machine: installs slurm-wlm (and munge) with
# apt-get when slurmctld is missing, starts munged, slurmctld and slurmd on
# localhost with a throw-away slurm.conf in a temporary folder, and stops
# them (by pid) at the end. The fsmc binary is FSMC if set, else the test
# profile's (`cargo build -p fsmc --profile test`, optimised like the test
# suite, no release build). Usage, from anywhere:
#
#   examples/cluster/test-local-slurm.sh
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
start=$(date +%s)
step() { printf '==> %s (%ss)\n' "$*" "$(($(date +%s) - start))"; }
fail() { echo "FAIL: $*" >&2; exit 1; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    step "installing slurm-wlm"
    [ "$(id -u)" = 0 ] || fail "slurm-wlm is not installed and this is not root"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

if [ -z "${FSMC:-}" ]; then
    step "building fsmc (test profile)"
    (cd "$repo" && cargo build -q -p fsmc --profile test)
    FSMC="${CARGO_TARGET_DIR:-$repo/target}/debug/fsmc"
fi
FSMC=$(realpath "$FSMC")
[ -x "$FSMC" ] || fail "no fsmc binary at $FSMC"

work=$(mktemp -d /tmp/fsmc-slurm.XXXXXX)
conf="$work/slurm/slurm.conf"
pids=()
cleanup() {
    local status=$? stopping=()
    for f in "${pids[@]}"; do
        if [ -f "$f" ]; then
            stopping+=("$(cat "$f")")
            kill "${stopping[-1]}" 2>/dev/null || true
        fi
    done
    # The daemons write their state as they stop: wait (5 s at most) before
    # removing the folder they write into.
    for _ in $(seq 50); do
        local alive=0
        for p in "${stopping[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
        [ "$alive" = 0 ] && break
        sleep 0.1
    done
    if [ -n "${KEEP:-}" ]; then echo "kept $work"; else rm -rf "$work" || rm -rf "$work" || true; fi
    exit "$status"
}
trap cleanup EXIT

step "starting munged, slurmctld and slurmd (config in $work/slurm)"
mkdir -p "$work/slurm/state" "$work/slurm/spool"
if ! munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    [ -f /etc/munge/munge.key ] || { mungekey --create 2>/dev/null || create-munge-key -f; }
    su -s /bin/sh munge -c munged
    pids+=(/run/munge/munged.pid)
    munge -n </dev/null | unmunge >/dev/null || fail "munge does not work"
fi
node=$(hostname -s)
cpus=$(nproc)
cat >"$conf" <<CONF
ClusterName=fsmc-test
SlurmctldHost=${node}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$work/slurm/state
SlurmdSpoolDir=$work/slurm/spool
SlurmctldPidFile=$work/slurm/slurmctld.pid
SlurmdPidFile=$work/slurm/slurmd.pid
SlurmctldLogFile=$work/slurm/slurmctld.log
SlurmdLogFile=$work/slurm/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
ProctrackType=proctrack/pgid
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=600
NodeName=${node} NodeAddr=127.0.0.1 CPUs=${cpus} RealMemory=2048 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$conf"
slurmctld -f "$conf"
pids+=("$work/slurm/slurmctld.pid")
slurmd -f "$conf"
pids+=("$work/slurm/slurmd.pid")
for _ in $(seq 60); do
    sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
    sleep 0.5
done
sinfo -h -o '%T' | grep -qE '^(idle|mixed|allocated)' || {
    sinfo || true
    tail -20 "$work/slurm/slurmctld.log" "$work/slurm/slurmd.log" >&2 || true
    fail "the Slurm node did not come up"
}

# A checkout as the job files expect it: specs/ here, the binary in FSMC.
checkout() {
    mkdir -p "$1/examples"
    ln -s "$repo/specs" "$1/specs"
    cp -r "$repo/examples/cluster" "$1/examples/cluster"
}

# Waits until job $1 has left the queue; prints its final state.
wait_job() {
    local state
    for _ in $(seq 1200); do
        state=$(scontrol show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1)
        case "$state" in
            *PENDING* | *RUNNING* | *CONFIGURING* | *COMPLETING* | "") sleep 0.5 ;;
            *) echo "${state#JobState=}"; return ;;
        esac
        # A dependency that can never be satisfied would wait forever.
        scontrol show job "$1" | grep -q 'DependencyNeverSatisfied' && { echo NEVER; return; }
    done
    echo TIMEOUT
}

export FSMC FLIGHTS=4 SHARDS=2
# The node's cores and 2 GB fit a task's 1 CPU and 200 MB, not the
# 100-task campaign's 4 CPUs and 1 GB: sbatch options override #SBATCH.
small=(--cpus-per-task=1 --mem=200M)

step "1. submit.sh: array of 2 shards, one afterany merge"
ok="$work/ok"
checkout "$ok"
submitted=$(cd "$ok" && examples/cluster/submit.sh "${small[@]}")
echo "$submitted"
merge=$(echo "$submitted" | sed -n 's/.*merge: job \([0-9]*\).*/\1/p')
array=$(echo "$submitted" | sed -n 's/.*array job \([0-9]*\).*/\1/p')
state=$(wait_job "$merge")
if [ "$state" != COMPLETED ]; then
    for log in "$ok"/campaign-out/slurm-*.log; do
        echo "--- ${log#"$ok"/}"
        cat "$log"
    done
    fail "merge job $merge ended $state"
fi
for t in 0 1; do
    s=$(scontrol show job "${array}_${t}" | grep -o 'JobState=[A-Z_]*' | head -1)
    [ "$s" = JobState=COMPLETED ] || fail "array task $t: $s"
done
(cd "$ok" && "$FSMC" campaign specs/aerosonde_fsmc.fsmc specs/aerosonde_smc.fsmc \
    --env specs/env/realistic.fsmc --flights "$FLIGHTS" --seed 2026 \
    --scenario tnl,helix-wide --threads 1 --out unsharded >/dev/null)
merges=$(ls "$ok"/campaign-out/slurm-merge-*.log | wc -l)
[ "$merges" = 1 ] || fail "$merges merge jobs ran, not one"
if (cd "$ok" && examples/cluster/submit.sh --array=0-3 2>/dev/null); then
    fail "submit.sh accepted an --array of its own"
fi
diff -r "$ok/unsharded" "$ok/campaign-out/merged" || fail "merged output differs from the unsharded run"
[ -f "$ok/campaign-out/merged/worst_path.svg" ] || fail "no worst_path plot"
echo "merged = unsharded: $(ls "$ok/campaign-out/merged" | tr '\n' ' ')"

step "2. a task fails: its shard is missing, the afterany merge reports it"
bad="$work/bad"
checkout "$bad"
mkdir -p "$bad/campaign-out"
# Task 1 (shard 2) runs with a binary that does not exist, so it fails.
jobid=$(cd "$bad" && sbatch --parsable --array=0 "${small[@]}" examples/cluster/campaign.sbatch)
failing=$(cd "$bad" && FSMC=/nonexistent/fsmc sbatch --parsable --array=1 "${small[@]}" \
    examples/cluster/campaign.sbatch)
merge=$(cd "$bad" && sbatch --parsable "${small[@]}" \
    --dependency="afterany:${jobid%%;*}:${failing%%;*}" examples/cluster/merge.sbatch)
state=$(wait_job "$merge")
cat "$bad"/campaign-out/slurm-merge-*.log
[ "$state" = FAILED ] || fail "the merge of an incomplete campaign ended $state, not FAILED"
grep -q 'shard-2' "$bad"/campaign-out/slurm-merge-*.log || fail "the merge log does not name shard 2"
[ ! -e "$bad/campaign-out/merged" ] || fail "a failed merge left campaign-out/merged behind"

step "Slurm test passed"
