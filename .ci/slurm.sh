#!/usr/bin/env bash
# The Slurm recipe of docs/sweeps.md, for real, on this one machine: a throwaway Slurm cluster
# (munged, slurmctld, slurmd; one node, this host) in a scratch folder, then
#   1. the job array of scripts/slurm/sweep.sbatch over 4 shards, merged, equals the
#      single-machine sweep bit for bit;
#   2. an element cancelled mid-run (scancel JOB_2): the merge refuses the missing shard;
#      resubmitting that element alone (sbatch --array=2) completes it; merged, equal again;
#   3. a merge of 3 of 4 shard files is refused in one line naming the missing shard.
# Every daemon it starts is stopped on exit, and the scratch folder removed. Debian: installs
# slurm-wlm and munge from apt when missing (as root). Needs no systemd, cgroups or accounting.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD

say() { echo "slurm.sh: $*"; }
die() {
    echo "slurm.sh: FAILED: $*" >&2
    exit 1
}

# The tools, from Debian's packages (slurmctld, slurmd, slurm-client; munge).
missing=""
for tool in munged mungekey munge unmunge slurmctld slurmd sbatch squeue scancel sinfo; do
    command -v "$tool" >/dev/null 2>&1 || missing="$missing $tool"
done
if [ -n "$missing" ]; then
    say "installing slurm-wlm and munge from apt (missing:$missing)"
    [ "$(id -u)" = 0 ] || die "not root: install slurm-wlm and munge (apt-get install slurm-wlm munge)"
    command -v apt-get >/dev/null 2>&1 || die "no apt-get: install Slurm and MUNGE by hand"
    export DEBIAN_FRONTEND=noninteractive
    if ! apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null 2>&1; then
        apt-get update >/dev/null
        apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null
    fi
fi
[ "$(id -u)" = 0 ] || die "slurmd must run as root (it starts jobs as their users)"

scratch=$(mktemp -d /tmp/edhdp-slurm.XXXXXX)
chmod 700 "$scratch"
pids=()
jobs_submitted=()
ok=0

logs() {
    for f in "$scratch"/log/*.log "$scratch"/jobs/*.out; do
        [ -f "$f" ] || continue
        echo "----- $f (last 40 lines)" >&2
        tail -n 40 "$f" >&2
    done
}

cleanup() {
    local status=$?
    set +e
    if [ "$ok" != 1 ]; then
        echo "slurm.sh: failed (status $status); the daemons' and jobs' logs:" >&2
        logs
    fi
    # Our jobs first, while slurmd still runs to end their steps; then the daemons, by pid.
    if [ ${#jobs_submitted[@]} -gt 0 ] && [ -n "${SLURM_CONF:-}" ]; then
        scancel "${jobs_submitted[@]}" 2>/dev/null
        for _ in $(seq 50); do
            [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
            sleep 0.2
        done
    fi
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        kill "${pids[i]}" 2>/dev/null
    done
    for pid in "${pids[@]}"; do
        for _ in $(seq 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -9 "$pid" 2>/dev/null
        wait "$pid" 2>/dev/null
    done
    # The job steps' slurmstepd processes end with their jobs; wait until they are reaped.
    for _ in $(seq 50); do
        pgrep -x slurmstepd >/dev/null || break
        sleep 0.2
    done
    rm -rf "$scratch"
    exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

mkdir -p "$scratch"/{munge,log,state,spool,jobs,run1,run2,run}
host=$(hostname -s)
# Ports of our own, away from a Slurm that may run on the machine already.
base=$((20000 + ($$ % 20000)))
ctld_port=$base
slurmd_port=$((base + 1))

# MUNGE: a key of our own and munged on a socket in the scratch folder, in the foreground.
mungekey --create --keyfile="$scratch/munge/munge.key" 2>/dev/null ||
    dd if=/dev/urandom of="$scratch/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$scratch/munge/munge.key"
munge_socket=$scratch/munge/munge.socket
munged --foreground --force --key-file="$scratch/munge/munge.key" --socket="$munge_socket" \
    --pid-file="$scratch/munge/munged.pid" --seed-file="$scratch/munge/munge.seed" \
    --log-file="$scratch/log/munged.log" >"$scratch/log/munged.out.log" 2>&1 &
pids+=($!)
for _ in $(seq 50); do
    [ -S "$munge_socket" ] && break
    sleep 0.1
done
munge -n -S "$munge_socket" | unmunge -S "$munge_socket" >/dev/null ||
    die "munged does not answer on $munge_socket"

# A minimal slurm.conf: one node (this host, 2 CPUs), no cgroups, no accounting.
export SLURM_CONF=$scratch/slurm.conf
cat >"$SLURM_CONF" <<CONF
ClusterName=edhdp-ci
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$munge_socket
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool/%n
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$scratch/log/slurmctld.log
SlurmdLogFile=$scratch/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
KillWait=2
MinJobAge=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -D -c -f "$SLURM_CONF" >"$scratch/log/slurmctld.out.log" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$scratch/log/slurmd.out.log" 2>&1 &
pids+=($!)
start=$SECONDS
until [ "$(sinfo -h -n "$host" -o %t 2>/dev/null)" = idle ]; do
    for pid in "${pids[@]}"; do
        kill -0 "$pid" 2>/dev/null || die "a daemon exited (pid $pid)"
    done
    [ $((SECONDS - start)) -lt 60 ] || die "node $host not idle after 60 s: $(sinfo 2>&1)"
    sleep 0.5
done
say "cluster up: node $host idle ($((SECONDS - start)) s)"

cargo build --release --quiet
export EDHDP=$repo/target/release/edhdp
script=$repo/scripts/slurm/sweep.sbatch

# Submits the job array; its id in $job.
submit() {
    job=$(sbatch --parsable --output="$scratch/jobs/%A_%a.out" "$@") || die "sbatch $*"
    job=${job%%;*}
    jobs_submitted+=("$job")
}

# Waits until every element of job `$1` has left the queue (at most `$2` seconds).
wait_job() {
    local start=$SECONDS
    while [ -n "$(squeue -h -j "$1" -o %i 2>/dev/null)" ]; do
        [ $((SECONDS - start)) -lt "$2" ] || die "job $1 still queued after $2 s: $(squeue)"
        sleep 0.2
    done
}

# Merges the shard files of folder `$1` into `$2`; the merge's output is kept in `$2.log`.
merge() {
    "$EDHDP" merge "$1"/shard-*.json --out "$2" >"$2.log" 2>&1
}

# 1. The job array, merged, equals the single-machine sweep (docs/sweeps.md's timed sweep:
# 100 seeds of the linear plant's 5 cells, 0.1 s on one core; the rest is Slurm's overhead).
args=(--plant linear --seeds 100)
t=$SECONDS
t0=$(date +%s.%N)
submit --array=1-4 "$script" "$scratch/run1" "${args[@]}"
say "submitted job array $job (4 shards of sweep ${args[*]})"
wait_job "$job" 120
say "job array $job: from sbatch to an empty queue in $(awk "BEGIN { printf \"%.1f\", $(date +%s.%N) - $t0 }") s"
for i in 1 2 3 4; do
    [ -s "$scratch/run1/shard-$i.json" ] || die "shard $i of job $job wrote no file"
done
merge "$scratch/run1" "$scratch/run1.json" || die "merge: $(cat "$scratch/run1.json.log")"
"$EDHDP" sweep "${args[@]}" --out "$scratch/whole1.json" >/dev/null
"$EDHDP" compare "$scratch/whole1.json" "$scratch/run1.json" --time-threshold inf >/dev/null ||
    die "the merged shards differ from the single-machine sweep"
say "1. job array $job: 4 shards merged = the single-machine sweep ($((SECONDS - t)) s)"

# 3. Three of four shard files: refused, in one line naming the missing shard.
mkdir -p "$scratch/three"
cp "$scratch/run1"/shard-{1,3,4}.json "$scratch/three/"
if merge "$scratch/three" "$scratch/three.json"; then
    die "merge accepted 3 of 4 shards"
fi
grep -q "shard 2/4 is missing" "$scratch/three.json.log" ||
    die "merge of 3 of 4 shards did not name shard 2/4: $(cat "$scratch/three.json.log")"
[ "$(wc -l <"$scratch/three.json.log")" = 1 ] || die "not one line: $(cat "$scratch/three.json.log")"
[ ! -e "$scratch/three.json" ] || die "merge wrote a file from 3 of 4 shards"
say "3. merge of 3 of 4 shards refused: $(cat "$scratch/three.json.log")"

# 2. An element cancelled mid-run, then resubmitted alone. Each shard runs a few seconds
# (5 cells of 24 seeds, 3e6 steps: about 4 s a shard on this 2-core machine, 0.8 s a cell);
# element 2 is cancelled 1.5 s after it starts, usually with a checkpoint of its first cells.
args=(--plant linear --seeds 24 --steps 3000000)
t=$SECONDS
submit --array=1-4 "$script" "$scratch/run2" "${args[@]}"
start=$SECONDS
until [ "$(squeue -h -j "${job}_2" -o %T 2>/dev/null)" = RUNNING ]; do
    [ $((SECONDS - start)) -lt 60 ] || die "element ${job}_2 never ran: $(squeue)"
    sleep 0.1
done
sleep 1.5
scancel "${job}_2"
say "cancelled ${job}_2 while running"
wait_job "$job" 300
if [ -s "$scratch/run2/shard-2.json" ]; then
    say "shard 2 left a checkpoint (the cells it had finished)"
else
    say "shard 2 left no file"
fi
if merge "$scratch/run2" "$scratch/run2.json"; then
    die "merge accepted the shards of a cancelled element (did ${job}_2 finish before scancel?)"
fi
grep -Eq "shard 2/4 is (missing|incomplete)" "$scratch/run2.json.log" ||
    die "merge did not name shard 2/4: $(cat "$scratch/run2.json.log")"
say "merge refused: $(cat "$scratch/run2.json.log")"
first=$job
EDHDP_SHARDS=4 submit --array=2 "$script" "$scratch/run2" "${args[@]}"
say "resubmitted element 2 of job $first alone: job $job"
wait_job "$job" 300
merge "$scratch/run2" "$scratch/run2.json" || die "merge: $(cat "$scratch/run2.json.log")"
"$EDHDP" sweep "${args[@]}" --threads 2 --out "$scratch/whole2.json" >/dev/null
"$EDHDP" compare "$scratch/whole2.json" "$scratch/run2.json" --time-threshold inf >/dev/null ||
    die "the merged shards (element 2 rerun) differ from the single-machine sweep"
say "2. cancelled element 2, resubmitted, merged = the single-machine sweep ($((SECONDS - t)) s)"

ok=1
say "passed in $SECONDS s"
