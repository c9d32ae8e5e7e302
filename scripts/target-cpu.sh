#!/bin/sh
# Prints the CPU level the release builds target on this machine: x86-64-v3
# where the CPU has every feature of that level (AVX2 among them, so that
# the batched engine's f64x4 is one instruction rather than two SSE2
# halves), nothing otherwise (the default x86-64, which runs anywhere).
# The Makefile reads it into TARGET_CPU; `make release TARGET_CPU=` skips it.
[ "$(uname -m)" = x86_64 ] || exit 0
[ -r /proc/cpuinfo ] || exit 0
flags=$(grep -m1 '^flags' /proc/cpuinfo)
for f in avx avx2 bmi1 bmi2 f16c fma abm movbe xsave; do
  case " $flags " in
    *" $f "*) ;;
    *) exit 0 ;;
  esac
done
echo x86-64-v3
