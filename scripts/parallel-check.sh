#!/usr/bin/env bash
# The sweep of SPEC sharded four ways with GNU parallel, merged, and the
# summary compared byte for byte with the one-machine sweep's; then one
# shard killed mid-run and rerun with --resume, and the comparison again.
# Run by tests/cluster.rs (in `make test`) and by `make parallel-check`.
#
#   scripts/parallel-check.sh [SPEC.toml] [REACH]
#
# The recipe for a few machines over ssh is the same line with
# `--sshlogin host1,host2 --workdir .` (docs/sweeps.md).
set -euo pipefail
spec=${1:-sweeps/example.toml}
reach=${2:-./target/release/reach}
command -v parallel >/dev/null || { echo "parallel-check: GNU parallel is not installed (the check did not run)" >&2; exit 3; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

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
parallel --will-cite --halt now,fail=1 \
  "$reach" sweep "$spec" --out "$work/kill/shard-{}" --shard {}/4 --jobs 1 --resume --quiet ::: 0 1 2 3
"$reach" merge "$work"/kill/shard-* --out "$work/kill/merged" >/dev/null
cmp "$work/one/summary.csv" "$work/kill/merged/summary.csv"
echo "parallel-check: a shard killed mid-run and resumed gives the same bytes"
