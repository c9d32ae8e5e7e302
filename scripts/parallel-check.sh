#!/usr/bin/env bash
# The sweep of SPEC sharded four ways with GNU parallel, merged, and the
# summary compared byte for byte with the one-machine sweep's; then one
# shard killed mid-run and rerun with --resume, and the comparison again.
# Run by tests/cluster.rs (in `make test`) and by `make parallel-check`.
#
#   scripts/parallel-check.sh [SPEC.toml] [REACH]
#
# Without SPEC, a sweep of 8 runs of 300 s (2 per shard).
#
# The recipe for a few machines over ssh is the same line with
# `--sshlogin host1,host2 --workdir .` (docs/sweeps.md).
set -euo pipefail
spec=${1:-}
reach=${2:-./target/release/reach}
command -v parallel >/dev/null || { echo "parallel-check: GNU parallel is not installed (the check did not run)" >&2; exit 3; }
work=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -9 "$pid" 2>/dev/null; rm -rf "$work"' EXIT
if [ -z "$spec" ]; then
  # 8 runs of 300 s (about a second each, 2 per shard): a shard can be
  # killed between its runs.
  spec=$work/small.toml
  printf '%s\n' 'controllers = "both"' '[base]' 'set = ["sim.duration=300"]' \
    '[[axis]]' 'key = "controller.k"' 'values = [80.0, 90.0, 100.0, 110.0]' > "$spec"
fi

"$reach" sweep "$spec" --out "$work/one" --quiet
parallel --will-cite --halt now,fail=1 \
  "$reach" sweep "$spec" --out "$work/par/shard-{}" --shard {}/4 --jobs 1 --quiet ::: 0 1 2 3
"$reach" merge "$work"/par/shard-* --out "$work/par/merged" >/dev/null
cmp "$work/one/summary.csv" "$work/par/merged/summary.csv"
echo "parallel-check: 4 shards merged to the one-machine summary.csv, byte for byte"

# Kill shard 1 while it runs, then resume it.
"$reach" sweep "$spec" --out "$work/kill/shard-1" --shard 1/4 --jobs 1 --quiet &
pid=$!
for _ in $(seq 1 200); do
  [ -n "$(ls "$work/kill/shard-1/runs" 2>/dev/null)" ] && break
  sleep 0.05
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
pid=
done_runs=$(find "$work/kill/shard-1/runs" -name '*.json' 2>/dev/null | wc -l)
parallel --will-cite --halt now,fail=1 \
  "$reach" sweep "$spec" --out "$work/kill/shard-{}" --shard {}/4 --jobs 1 --resume --quiet ::: 0 1 2 3
"$reach" merge "$work"/kill/shard-* --out "$work/kill/merged" >/dev/null
cmp "$work/one/summary.csv" "$work/kill/merged/summary.csv"
shard_runs=$(( $(wc -l < "$work/kill/shard-1/summary.csv") - 1 ))
if [ "$done_runs" -ge "$shard_runs" ]; then
  echo "parallel-check: shard 1 had finished all $shard_runs runs before the kill; use a sweep of longer runs" >&2
  exit 1
fi
echo "parallel-check: a shard killed mid-run ($done_runs of $shard_runs runs recorded) and resumed gives the same bytes"
