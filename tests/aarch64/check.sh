#!/usr/bin/env bash
# Cross-builds the fixed-point kernels for aarch64, runs them under qemu-user, and
# requires the same output hashes as the native build (see fixed_point_hash.cpp).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${BUILD_DIR:-$root/build}/aarch64-check
mkdir -p "$out/include"
# The cross compiler must not see the host's /usr/include; give it xsimd alone.
ln -sfn /usr/include/xsimd "$out/include/xsimd"
srcs=("$root/tests/aarch64/fixed_point_hash.cpp" "$root/kernels/backproject.cpp" "$root/kernels/ball_query.cpp")
flags=(-std=c++20 -O2 -ffp-contract=off -Wall -Wextra -I "$root" -I "$out/include")

g++ "${flags[@]}" -march=native "${srcs[@]}" -o "$out/native"
aarch64-linux-gnu-g++ "${flags[@]}" -static "${srcs[@]}" -o "$out/aarch64"

"$out/native" > "$out/native.txt"
qemu-aarch64 "$out/aarch64" > "$out/aarch64.txt"
file "$out/aarch64" | grep -q "ARM aarch64" || { echo "not an aarch64 binary"; exit 1; }
if diff -u "$out/native.txt" "$out/aarch64.txt"; then
  echo "check-aarch64: $(wc -l < "$out/native.txt") fixed-point outputs bit-identical on x86-64 and aarch64 (qemu)"
  cat "$out/native.txt"
else
  echo "check-aarch64: fixed-point outputs differ between x86-64 and aarch64"
  exit 1
fi
