#!/usr/bin/env bash
# Cross-builds kernel checks for aarch64 and runs them under qemu-user:
#  1. fixed_point_hash: every fixed-point output must hash the same as on x86-64;
#  2. simd_parity: every optimised geometry kernel must match its scalar reference bit for
#     bit on both platforms (on aarch64 xsimd runs NEON code);
#  3. neural_parity: the neural-op and diffusion kernels against their references on both
#     platforms (bit for bit where the order of operations is the same, else bounded).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${BUILD_DIR:-$root/build}/aarch64-check
mkdir -p "$out/include"
# The cross compiler must not see the host's /usr/include; give it xsimd alone.
ln -sfn /usr/include/xsimd "$out/include/xsimd"
kernels=("$root/kernels/backproject.cpp" "$root/kernels/ball_query.cpp")
geometry=("$root/kernels/project_points.cpp" "$root/kernels/bilinear_sample.cpp"
          "$root/kernels/voxel_grid.cpp" "$root/kernels/farthest_point_sampling.cpp")
flags=(-std=c++20 -O2 -ffp-contract=off -Wall -Wextra -Wpedantic -I "$root" -isystem "$out/include")

build() {  # name, sources...
  local name=$1
  shift
  g++ "${flags[@]}" -march=native "$@" -o "$out/$name.native"
  aarch64-linux-gnu-g++ "${flags[@]}" -static "$@" -o "$out/$name.aarch64"
  file "$out/$name.aarch64" | grep -q "ARM aarch64" || { echo "$name: not an aarch64 binary"; exit 1; }
}
build fixed_point_hash "$root/tests/aarch64/fixed_point_hash.cpp" "${kernels[@]}"
build simd_parity "$root/tests/aarch64/simd_parity.cpp" "${kernels[@]}" "${geometry[@]}"
neural=()
for k in gemm conv1d conv_transpose1d norm activations linear group_max sinusoidal_embedding \
         attention half_float diffusion_schedule ddpm_step ddim_step philox; do
  neural+=("$root/kernels/$k.cpp")
done
build neural_parity "$root/tests/aarch64/neural_parity.cpp" "${neural[@]}"

"$out/fixed_point_hash.native" > "$out/native.txt"
qemu-aarch64 "$out/fixed_point_hash.aarch64" > "$out/aarch64.txt"
if diff -u "$out/native.txt" "$out/aarch64.txt"; then
  echo "check-aarch64: $(wc -l < "$out/native.txt") fixed-point outputs bit-identical on x86-64 and aarch64 (qemu)"
  cat "$out/native.txt"
else
  echo "check-aarch64: fixed-point outputs differ between x86-64 and aarch64"
  exit 1
fi

echo "optimised vs reference, x86-64 ($(uname -m), native flags):"
"$out/simd_parity.native" | tee "$out/parity_native.txt" || { echo "check-aarch64: SIMD parity failed on x86-64"; exit 1; }
echo "optimised vs reference, aarch64 (qemu):"
qemu-aarch64 "$out/simd_parity.aarch64" | tee "$out/parity_aarch64.txt" || { echo "check-aarch64: SIMD parity failed on aarch64"; exit 1; }
if cmp -s "$out/parity_native.txt" "$out/parity_aarch64.txt"; then
  echo "check-aarch64: float reference outputs are also bit-identical across the two platforms"
else
  echo "check-aarch64: note: float reference outputs differ across platforms (allowed: only the fixed-point kernels promise that)"
fi

echo "neural ops, x86-64:"
"$out/neural_parity.native" || { echo "check-aarch64: neural-op parity failed on x86-64"; exit 1; }
echo "neural ops, aarch64 (qemu):"
qemu-aarch64 "$out/neural_parity.aarch64" || { echo "check-aarch64: neural-op parity failed on aarch64"; exit 1; }
echo "check-aarch64: passed"
