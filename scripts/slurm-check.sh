#!/usr/bin/env bash
# A real Slurm on this one machine: munged, slurmctld and slurmd started
# from a configuration in a temporary folder (linuxproc process tracking,
# no cgroups, no accounting); contrib/slurm-sweep.sh submitted as a job
# array of 4 with the merge as a dependent job; the merged summary.csv
# compared byte for byte with the one-machine sweep's; then again with one
# array task requeued mid-run (its --resume keeps what it finished). Every
# daemon started here is stopped by its pid, whatever the outcome.
#
#   scripts/slurm-check.sh [SPEC.toml] [REACH]      (as root; `make slurm-check`)
#
# Without SPEC, a sweep of 8 runs of 300 s (about a second each, 2 per
# shard), so that a task can be killed between its runs.
#
# Installs Debian's slurm-wlm and munge when missing. Exit status 3: not
# root, Slurm could not be installed, or its daemons did not come up here
# (the check did not run); 1: a job failed or a summary differs.
set -euo pipefail
spec=${1:-}
reach=$(realpath "${2:-./target/release/reach}")
root=$(pwd)
[ "$(id -u)" = 0 ] || { echo "slurm-check: needs root (it starts daemons)" >&2; exit 3; }
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "slurm-check: installing slurm-wlm and munge" >&2
  (timeout 300 apt-get update -qq && DEBIAN_FRONTEND=noninteractive timeout 600 \
     apt-get install -y -qq --no-install-recommends slurm-wlm munge) >/dev/null 2>&1 \
    || { echo "slurm-check: cannot install slurm-wlm and munge" >&2; exit 3; }
fi

work=$(mktemp -d /tmp/slurm-check.XXXXXXXX)
chmod 755 "$work"
if [ -z "$spec" ]; then
  spec=$work/small.toml
  printf '%s\n' 'controllers = "both"' '[base]' 'set = ["sim.duration=300"]' \
    '[[axis]]' 'key = "controller.k"' 'values = [80.0, 90.0, 100.0, 110.0]' > "$spec"
fi
spec=$(realpath "$spec")
pids=()
# The job step daemons of this check's jobs: those with a file open in the
# check's folder (slurmd starts them detached).
stepds() {
  for p in $(pgrep -x slurmstepd 2>/dev/null || true); do
    if [[ "$(ls -l "/proc/$p/fd" 2>/dev/null || true)" == *"$work"* ]]; then echo "$p"; fi
  done
}
cleanup() {
  if [ -n "${SLURM_CONF:-}" ]; then timeout 10 scancel --partition=check 2>/dev/null || true; fi
  for _ in $(seq 1 50); do [ -z "$(stepds)" ] && break; sleep 0.1; done
  # The daemons' own children (slurmctld's slurmscriptd) go with them.
  for p in "${pids[@]}"; do
    for c in $(pgrep -P "$p" 2>/dev/null || true); do pids+=("$c"); done
  done
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
  for p in $(stepds); do kill -9 "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 143' TERM INT HUP

# munge, on a socket of its own; each daemon in the foreground of a
# background job, so that its pid is known at once.
mkdir -m 755 "$work/munge"
munged -F --socket="$work/munge/munge.socket" --pid-file="$work/munge/munged.pid" \
  --log-file="$work/munge/munged.log" --seed-file="$work/munge/seed" --force \
  >"$work/munge/stdout" 2>&1 &
pids+=("$!")
for _ in $(seq 1 50); do [ -S "$work/munge/munge.socket" ] && break; sleep 0.1; done
sleep 0.2
if ! kill -0 "${pids[0]}" 2>/dev/null || [ ! -S "$work/munge/munge.socket" ]; then
  echo "slurm-check: munged did not start here (the check did not run)" >&2
  cat "$work/munge/stdout" >&2 || true
  exit 3
fi

host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
port=$(( 20000 + RANDOM % 20000 ))
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" <<CONF
ClusterName=reachcheck
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
SlurmctldPort=$port
SlurmdPort=$(( port + 1 ))
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
JobRequeue=1
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
CONF
export SLURM_CONF=$work/slurm.conf
slurmctld -D -i -f "$SLURM_CONF" >"$work/slurmctld.stdout" 2>&1 &
pids+=("$!")
slurmd -D -f "$SLURM_CONF" >"$work/slurmd.stdout" 2>&1 &
pids+=("$!")
up=0
for _ in $(seq 1 60); do
  if [[ "$(timeout 5 sinfo -h -o %T 2>/dev/null || true)" =~ (idle|mixed|allocated) ]]; then up=1; break; fi
  sleep 0.5
done
if [ "$up" != 1 ]; then
  echo "slurm-check: Slurm did not come up on this machine (the check did not run)" >&2
  tail -n 20 "$work"/*.stdout "$work/slurmctld.log" "$work/slurmd.log" >&2 2>/dev/null || true
  exit 3
fi
sinfo -h -o "%P %T %D" | sed 's/^/slurm-check: partition /'

# Waits (at most $1 s) until job $2 and its array have left the queue.
wait_job() {
  local limit=$1 id=$2
  for _ in $(seq 1 $(( limit * 5 ))); do
    [ -z "$(timeout 10 squeue -h -j "$id" 2>/dev/null || echo busy)" ] && return 0
    sleep 0.2
  done
  echo "slurm-check: job $id did not finish in $limit s" >&2
  squeue >&2 || true
  tail -n 20 "$work/slurmctld.log" "$work/slurmd.log" >&2 || true
  return 1
}

# One array of 4 and the merge after it; returns the merge job's id.
submit() {
  local out=$1 array merge
  array=$(cd "$root" && REACH=$reach JOBS=1 sbatch --parsable --array=0-3 --cpus-per-task=1 \
    --output="$work/slurm-%A_%a.out" contrib/slurm-sweep.sh "$spec" "$out")
  merge=$(cd "$root" && REACH=$reach sbatch --parsable --cpus-per-task=1 --dependency=afterok:"$array" \
    --output="$work/slurm-merge-%j.out" contrib/slurm-sweep.sh --merge "$out")
  echo "$array $merge"
}

"$reach" sweep "$spec" --out "$work/one" --quiet >/dev/null
ids=$(submit "$work/array")
read -r array merge <<<"$ids"
[ -n "$array" ] && [ -n "$merge" ] || { echo "slurm-check: sbatch gave no job ids" >&2; exit 1; }
wait_job 300 "$array"
wait_job 120 "$merge"
echo "slurm-check: array and merge done after ${SECONDS} s"
cmp "$work/one/summary.csv" "$work/array/summary.csv"
echo "slurm-check: a job array of 4 and its merge gave the one-machine summary.csv, byte for byte"

# Again, with task 1 cancelled once it has finished a run, then resubmitted
# alone (SHARDS=4 keeps its shard 1 of 4) with the merge after it.
array=$(cd "$root" && REACH=$reach JOBS=1 sbatch --parsable --array=0-3 --cpus-per-task=1 \
  --output="$work/slurm-%A_%a.out" contrib/slurm-sweep.sh "$spec" "$work/again")
for _ in $(seq 1 1500); do
  [ -n "$(ls "$work/again/shard-1/runs" 2>/dev/null)" ] && break
  sleep 0.02
done
scancel --signal=KILL "${array}_1"
wait_job 300 "$array"
done_runs=$(find "$work/again/shard-1/runs" -name '*.json' 2>/dev/null | wc -l)
echo "slurm-check: task ${array}_1 killed with $done_runs of its runs recorded"
again=$(cd "$root" && REACH=$reach JOBS=1 SHARDS=4 sbatch --parsable --array=1 --cpus-per-task=1 \
  --output="$work/slurm-again-%A_%a.out" contrib/slurm-sweep.sh "$spec" "$work/again")
merge=$(cd "$root" && REACH=$reach sbatch --parsable --cpus-per-task=1 --dependency=afterok:"$again" \
  --output="$work/slurm-merge-%j.out" contrib/slurm-sweep.sh --merge "$work/again")
wait_job 300 "$again"
wait_job 120 "$merge"
echo "slurm-check: resubmitted task and merge done after ${SECONDS} s"
grep -h "kept" "$work"/slurm-again-*.out | sed 's/^/slurm-check: /' || true
cmp "$work/one/summary.csv" "$work/again/summary.csv"
shard_runs=$(( $(wc -l < "$work/again/shard-1/summary.csv") - 1 ))
if [ "$done_runs" -ge "$shard_runs" ]; then
  echo "slurm-check: task 1 had finished all $shard_runs runs before the kill; use a sweep of longer runs" >&2
  exit 1
fi
echo "slurm-check: with a task killed mid-run and resubmitted, --resume gave the same bytes"
