#!/usr/bin/env bash
# Memory safety check: runs the safe ODE wrapper's tests (the `ode` crate's
# unit and integration tests, and the root crate's tests/ode_arm.rs, which
# checks the wrapper against the C reference) and a short `reach run` under
# valgrind memcheck, all debug builds. Of ode/tests/no_abort.rs only the
# regression tests run under memcheck: its property tests run their cases in
# forked children, which valgrind does not follow. Fails on any memcheck error
# (invalid read or write, use of uninitialised memory, invalid free) and on
# any definite leak. Usage: scripts/valgrind.sh   (or: make valgrind)
set -euo pipefail
cd "$(dirname "$0")/.."

CARGO=${CARGO:-cargo}
VALGRIND=${VALGRIND:-valgrind}
SUPP=scripts/valgrind.supp
LOG_DIR=${VALGRIND_LOG_DIR:-target/valgrind}

if ! command -v "$VALGRIND" >/dev/null; then
    echo "valgrind not found: install it (Debian: apt-get install valgrind)" >&2
    exit 2
fi

# Build the test executables and the debug binary; take the executables'
# paths from cargo's JSON messages (those built with the test profile).
tests=()
while IFS= read -r line; do
    case $line in
        *'"executable":"'*'"profile":{'*) ;;
        *'"profile":{'*'"executable":"'*) ;;
        *) continue ;;
    esac
    printf '%s\n' "$line" | grep -q '"profile":{[^}]*"test":true' || continue
    exe=$(printf '%s\n' "$line" | sed 's/.*"executable":"\([^"]*\)".*/\1/')
    tests+=("$exe")
done < <($CARGO test --no-run -p ode --lib --tests --message-format=json;
         $CARGO test --no-run -p tacit-reach --test ode_arm --message-format=json)
$CARGO build --bin reach
if [ ${#tests[@]} -lt 5 ]; then
    echo "expected at least 5 test executables (ode lib, ode physics, ode handlers, ode no_abort, ode_arm), found: ${tests[*]:-none}" >&2
    exit 2
fi

mkdir -p "$LOG_DIR"
vg=("$VALGRIND" --tool=memcheck --leak-check=full --errors-for-leak-kinds=definite
    --show-leak-kinds=definite --error-exitcode=1 --track-origins=yes
    --suppressions="$SUPP")
status=0
run() {
    local name=$1
    shift
    echo "== valgrind: $name"
    if "${vg[@]}" --log-file="$LOG_DIR/$name.log" "$@" >"$LOG_DIR/$name.out" 2>&1; then
        grep -E "ERROR SUMMARY|definitely lost" "$LOG_DIR/$name.log" | sed 's/^==[0-9]*== /   /'
    else
        echo "   FAILED: see $LOG_DIR/$name.log (program output in $LOG_DIR/$name.out)"
        grep -E "ERROR SUMMARY|definitely lost" "$LOG_DIR/$name.log" | sed 's/^==[0-9]*== /   /' || true
        status=1
    fi
}
for exe in "${tests[@]}"; do
    # One test thread: valgrind serialises threads anyway, and the log reads
    # in order.
    run "$(basename "$exe")" "$exe" --test-threads=1
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run reach-run target/debug/reach run --duration 2 --out "$out/run.csv"
if [ $status -eq 0 ]; then
    echo "valgrind: clean (no memcheck errors, no definite leaks)"
fi
exit $status
