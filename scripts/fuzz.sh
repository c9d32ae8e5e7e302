#!/usr/bin/env bash
# Coverage-guided fuzzing with cargo fuzz (libFuzzer, with
# AddressSanitizer on the Rust code) of the configuration parser, the arm
# builder and the safe ODE wrapper: each target runs FUZZ_SECONDS (default
# 60) seconds. A crash (an ODE abort, a panic, a memory error) stops the run
# with the input saved under fuzz/artifacts/<target>/ and cargo fuzz's
# command to reproduce it. Usage: scripts/fuzz.sh [target ...] (or: make fuzz)
set -euo pipefail
cd "$(dirname "$0")/.."

CARGO=${CARGO:-cargo}
SECONDS_PER_TARGET=${FUZZ_SECONDS:-60}
if [ $# -gt 0 ]; then
    targets=("$@")
else
    targets=(config arm wrapper)
fi

if ! $CARGO fuzz --version >/dev/null 2>&1; then
    echo "fuzz: installing cargo-fuzz from crates.io"
    $CARGO install cargo-fuzz --locked
fi
# cargo fuzz passes nightly-only flags (-Zsanitizer=address and friends) to
# rustc. This machine has the stable toolchain only; RUSTC_BOOTSTRAP=1 lets it
# accept them. It applies to the fuzz build alone (its own crate, fuzz/, and
# target folder, fuzz/target); the project's build never sets it.
export RUSTC_BOOTSTRAP=1

for t in "${targets[@]}"; do
    # New inputs go to fuzz/corpus/<target> (ignored by git); the committed
    # seeds in fuzz/seeds/<target> are read as well.
    mkdir -p "fuzz/corpus/$t"
    dirs=("fuzz/corpus/$t")
    if [ -d "fuzz/seeds/$t" ]; then
        dirs+=("fuzz/seeds/$t")
    fi
    echo "== fuzz: $t for ${SECONDS_PER_TARGET} s"
    $CARGO fuzz run --fuzz-dir fuzz "$t" "${dirs[@]}" -- \
        -max_total_time="$SECONDS_PER_TARGET" -rss_limit_mb=2048 -print_final_stats=1
done
echo "fuzz: no crash in ${#targets[@]} target(s), ${SECONDS_PER_TARGET} s each"
