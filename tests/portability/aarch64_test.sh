#!/usr/bin/env bash
# The simulation library builds for aarch64 and gives the same bits there: floc_sim's sources
# cross-compiled with Debian's aarch64-linux-gnu-g++ (the scalar kernels: the x86 ones are
# left out, as CMakeLists.txt does on other processors), warnings as errors, linked with the
# determinism hash (hash_main.cpp) and run under qemu-aarch64 (qemu-user).
#   tests/portability/aarch64_test.sh SOURCE_DIR SCRATCH_DIR
set -euo pipefail
src="$1"; out="$2"
for tool in aarch64-linux-gnu-g++ qemu-aarch64; do
  command -v "$tool" >/dev/null || { echo "$tool missing: apt-get install g++-aarch64-linux-gnu qemu-user (scripts/setup.sh does)"; exit 1; }
done
rm -rf "$out"; mkdir -p "$out"
# The flags of floc_flags (CMakeLists.txt) with the compiler's default -march.
flags=(-std=c++20 -O2 -fopenmp -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror
       -ffp-contract=off -fno-math-errno -fno-trapping-math -I"$src/src" -I"$src/tests")
sources=()
for f in "$src"/src/sim/*.cpp; do
  case "$f" in */kernels_avx2.cpp|*/kernels_avx512.cpp) continue ;; esac
  sources+=("$f")
done
objects=()
for f in "${sources[@]}" "$src/tests/portability/hash_main.cpp"; do
  o="$out/$(basename "$f" .cpp).o"
  aarch64-linux-gnu-g++ "${flags[@]}" -c "$f" -o "$o" &
  objects+=("$o")
  while (( $(jobs -r | wc -l) >= $(nproc) )); do wait -n; done
done
wait
aarch64-linux-gnu-g++ -fopenmp "${objects[@]}" -o "$out/state_hash"
# ELF e_machine (bytes 18-19) is 0xb7 for aarch64.
[ "$(od -An -tx1 -j18 -N2 "$out/state_hash" | tr -d ' ')" = b700 ] || { echo "FAIL: not an aarch64 binary"; exit 1; }
qemu-aarch64 -L /usr/aarch64-linux-gnu "$out/state_hash"
