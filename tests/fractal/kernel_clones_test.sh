#!/usr/bin/env bash
# The batched kernel's AVX-512 clone computes bitwise what its AVX2 clone does
# (julia_batch.cpp): both builds hash their results over 1.28 million points for
# every SIMD formula (quaternion and hypercomplex z², z³), surface mode and orbit trap, in float and double, and the hashes
# must be equal. Skipped (77) where the CPU has no AVX-512.
#   bash kernel_clones_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
build=$3
v3=$("$build/tests/kernel_clone_v3") || { echo "kernel_clone_v3 failed" >&2; exit 1; }
[ "$(echo "$v3" | wc -l)" -eq 24 ] || { echo "kernel_clone_v3 printed $(echo "$v3" | wc -l) cases, not 24" >&2; exit 1; }
for flag in avx512f avx512bw avx512cd avx512dq avx512vl; do
  grep -qw "$flag" /proc/cpuinfo || { echo "kernel_clones_test: no $flag on this CPU: skipped"; exit 77; }
done
v4=$("$build/tests/kernel_clone_v4") || { echo "kernel_clone_v4 failed" >&2; exit 1; }
if [ "$v3" != "$v4" ]; then
  echo "the AVX-512 and AVX2 kernels differ:" >&2
  diff <(echo "$v3") <(echo "$v4") >&2
  exit 1
fi
echo "kernel_clones_test: 24 cases bitwise equal"
