#!/usr/bin/env bash
# The int8 kernels on aarch64: cross-compiles the int8 unit test (NEON and NEON dot-product
# kernels, the naive-network comparison, the allocation check) with Debian's
# aarch64-linux-gnu-g++ and runs it under qemu-user, once on a CPU without the dot-product
# extension (cortex-a53) and once with it (max), so both NEON paths are proved bit-exact
# against the scalar reference.
# usage: run_aarch64_int8.sh REPO_DIR BUILD_DIR
set -euo pipefail
repo="$1"
out="$2/aarch64"
cxx=aarch64-linux-gnu-g++
for tool in "$cxx" qemu-aarch64; do
  command -v "$tool" >/dev/null || { echo "missing $tool: run toolchain/install-deps.sh (g++-aarch64-linux-gnu, qemu-user)"; exit 1; }
done
mkdir -p "$out"
sources=(
  tests/unit/test_int8.cpp tests/support/catch_main.cpp tests/support/alloc_counter.cpp
  algorithms/int8/int8_model.cpp algorithms/int8/int8_vae.cpp algorithms/int8/epilogue.cpp
  algorithms/int8/gemm_reference.cpp algorithms/int8/gemm_dispatch.cpp algorithms/int8/gemm_neon.cpp
  algorithms/int8/quantizer.cpp algorithms/vae/vae_network.cpp algorithms/vae/layers.cpp
  algorithms/vae/parameters.cpp algorithms/vae/float_vae.cpp
  algorithms/detection/reconstruction_error.cpp
)
# Objects are rebuilt only when a source is newer (a full build takes ~2 min on one core).
objects=()
for s in "${sources[@]}"; do
  o="$out/$(echo "$s" | tr / _).o"
  if [ ! -f "$o" ] || [ "$repo/$s" -nt "$o" ] || [ -n "$(find "$repo/algorithms" "$repo/hal" -name '*.hpp' -newer "$o" | head -1)" ]; then
    "$cxx" -std=c++20 -O2 -march=armv8-a -Wall -Wextra -Wconversion -Werror -Wno-maybe-uninitialized \
      -I"$repo" -I/usr/include/eigen3 -isystem /usr/include -c "$repo/$s" -o "$o"
  fi
  objects+=("$o")
done
"$cxx" -o "$out/erm_test_int8" "${objects[@]}" -pthread
for cpu in cortex-a53 max; do
  echo "== qemu-aarch64 -cpu $cpu"
  qemu-aarch64 -L /usr/aarch64-linux-gnu -cpu "$cpu" "$out/erm_test_int8"
done
