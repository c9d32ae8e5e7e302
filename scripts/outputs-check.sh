#!/bin/bash
# The outputs of a fixed set of commands, from two builds of `reach`, compared
# byte for byte: how a change that should move no number is checked (a
# refactoring, a new build flag). Each build's outputs go to OUT/a and OUT/b;
# what legitimately differs between two builds is left out of the
# comparison: the commit and version a report states, a sweep record's wall
# time, code version and the checksum over them, the seconds a command
# says it took, and the output folder's own path.
#
# Usage: scripts/outputs-check.sh REACH_A REACH_B [OUT]
#        scripts/outputs-check.sh --run REACH DIR   (one build's outputs only)
#
# The set (about 3 minutes a build on 2 cores): `reach run` of both
# controllers on both engines, `reach replicate` of the paper preset on both
# engines and of paper-calibrated (each with its assessment), `reach assess`,
# `reach xval`, a sweep, a calibration, a small fidelity study, `reach
# extended`, `reach plot`, `reach animate`, the model exports and import,
# and `reach config`; each command's standard output and error too.
set -euo pipefail

run_set() {
  local reach=$1 d=$2
  rm -rf "$d"
  mkdir -p "$d"
  # Every command's output streams, named after its step.
  step() {
    local name=$1
    shift
    "$reach" "$@" > "$d/$name.stdout" 2> "$d/$name.stderr" || echo "exit $?" >> "$d/$name.stderr"
  }
  for engine in ode rigid; do
    for controller in pd tacit; do
      step "run-$engine-$controller" run --controller $controller --set "sim.engine=\"$engine\"" \
        --duration 20 --out "$d/run-$engine-$controller.csv"
    done
  done
  step replicate replicate --engine both --out "$d/replicate"
  step replicate-calibrated replicate --preset paper-calibrated --out "$d/replicate-calibrated"
  step replicate-short replicate --no-assess --set sim.duration=10 --out "$d/replicate-short"
  step assess assess --preset paper-calibrated --out "$d/assess"
  step xval xval --controller both --duration 10
  step sweep sweep sweeps/example.toml --engine rigid --quiet --out "$d/sweep"
  step calibrate calibrate --budget 60 --seed 1 --engine rigid --no-assess --quiet \
    --out "$d/calibrate"
  step fidelity fidelity --seed 1 --points 12 --local-evals 4 --local-evals-per-joint 4 \
    --global-evals 10 --global-evals-per-joint 10 --power-plants 1 --shortlist 2 --quiet \
    --out "$d/fidelity"
  step extended extended --out "$d/extended"
  mkdir -p "$d/plot"
  step plot plot "$d/run-ode-pd.csv" --compare "$d/run-ode-tacit.csv" --out "$d/plot"
  step animate animate "$d/run-ode-pd.csv" --compare "$d/run-ode-tacit.csv" \
    --from 17.999 --to 19.999 --fps 4 --out "$d/animation.gif"
  for format in matode mjcf osim; do
    step "export-$format" model export --format $format --out "$d/model.$format"
  done
  step export-mot model export --format mot --series "$d/run-ode-tacit.csv" --out "$d/run.mot"
  step import model import "$d/model.matode" --out "$d/imported.toml"
  step config config
  step config-annotate config --annotate
}

# A file as compared: the build's commit and version lines, a sweep
# record's wall time, code version and checksum, the seconds a command took
# and the build's own output folder masked.
masked() {
  sed -E -e 's/"wall_s": ?[0-9.e+-]+/"wall_s":_/g' \
    -e 's/"checksum": ?"[0-9a-f]+"/"checksum":_/g' \
    -e 's/"code_version": ?"[^"]*"/"code_version":_/g' \
    -e 's/ in [0-9.]+ s/ in _ s/g' \
    -e "s#$out/[ab]/#OUT/#g" \
    -e 's/"commit": ?"[^"]*"/"commit":_/g' \
    -e 's/\(commit [0-9a-f]+(-dirty)?\)/(commit _)/g' \
    -e 's/commit [0-9a-f]{12}(-dirty)?/commit _/g' "$1"
}

if [ "${1:-}" = "--run" ]; then
  run_set "$2" "$3"
  exit 0
fi
a=${1:?usage: outputs-check.sh REACH_A REACH_B [OUT]}
b=${2:?usage: outputs-check.sh REACH_A REACH_B [OUT]}
out=${3:-target/outputs-check}
run_set "$a" "$out/a"
run_set "$b" "$out/b"
status=0
while IFS= read -r f; do
  rel=${f#"$out/a/"}
  other=$out/b/$rel
  if [ ! -e "$other" ]; then
    echo "outputs-check: $rel only from $a"
    status=1
  elif ! cmp -s <(masked "$f") <(masked "$other"); then
    echo "outputs-check: $rel differs"
    status=1
  fi
done < <(find "$out/a" -type f | sort)
while IFS= read -r f; do
  rel=${f#"$out/b/"}
  [ -e "$out/a/$rel" ] || { echo "outputs-check: $rel only from $b"; status=1; }
done < <(find "$out/b" -type f | sort)
n=$(find "$out/a" -type f | wc -l)
[ "$status" = 0 ] && echo "outputs-check: $n files, the same bytes from both builds"
exit $status
