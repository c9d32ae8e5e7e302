#!/bin/bash
# The release build for this machine's CPU level (TARGET_CPU, x86-64-v3 with
# AVX2) against a portable build (the default x86-64): the same outputs, byte
# for byte, from a rigid and an ODE run of each controller, a calibration, a
# sweep and a small fidelity study. Rust fuses no multiply and add unless
# asked and the code asks nowhere, so a wider instruction set moves no bit;
# this checks it. Usage: scripts/simd-check.sh TARGET_CPU [OUT]
set -euo pipefail
cpu=${1:-}
out=${2:-target/simd-check}
if [ -z "$cpu" ]; then
  echo "simd-check: this machine builds for the default x86-64 only: nothing to compare"
  exit 0
fi
rm -rf "$out"
mkdir -p "$out"
echo "simd-check: building for $cpu (target/release) and for x86-64 (target/portable)"
RUSTFLAGS="${RUSTFLAGS:-} -C target-cpu=$cpu" cargo build --release --quiet --bin reach
CARGO_TARGET_DIR=target/portable cargo build --release --quiet --bin reach
for build in release portable; do
  case $build in
    release) reach=target/release/reach ;;
    portable) reach=target/portable/release/reach ;;
  esac
  d=$out/$build
  mkdir -p "$d"
  for engine in rigid ode; do
    for controller in pd tacit; do
      "$reach" run --controller $controller --set "sim.engine=\"$engine\"" \
        --out "$d/$engine-$controller.csv" > /dev/null
    done
  done
  "$reach" calibrate --budget 300 --seed 1 --engine rigid --no-assess --quiet \
    --out "$d/calibrate" > /dev/null
  "$reach" sweep sweeps/example.toml --engine rigid --quiet --out "$d/sweep" > /dev/null
  "$reach" fidelity --seed 1 --points 20 --local-evals 4 --local-evals-per-joint 4 \
    --global-evals 10 --global-evals-per-joint 10 --power-plants 1 --quiet \
    --out "$d/fidelity" > /dev/null
done
# A sweep's records hold their wall time and a checksum over it: compared
# without the two.
strip() {
  sed -E -e 's/"wall_s": ?[0-9.e+-]+/"wall_s":_/g' \
    -e 's/"checksum": ?"[0-9a-f]+"/"checksum":_/g' "$1"
}
status=0
while IFS= read -r f; do
  rel=${f#"$out/release/"}
  other=$out/portable/$rel
  if ! cmp -s <(strip "$f") <(strip "$other"); then
    echo "simd-check: $rel differs"
    status=1
  fi
done < <(find "$out/release" -type f | sort)
n=$(find "$out/release" -type f | wc -l)
[ "$status" = 0 ] && echo "simd-check: $n files, the same bytes from both builds"
exit $status
