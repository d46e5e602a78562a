#!/usr/bin/env bash
# floc runs on older x86-64 CPUs and gives the same numbers there: `floc run` on a short
# scene under qemu-x86_64 (Debian's qemu-user) emulating a Haswell (AVX2, no AVX-512: the
# avx2 kernels) and a Nehalem (x86-64-v2, no AVX: the scalar kernels) must write the
# efficiency.tsv of the run on this machine, byte for byte.
#   tests/portability/qemu_test.sh FLOC_EXE SOURCE_DIR SCRATCH_DIR
set -euo pipefail
floc="$1"; src="$2"; scratch="$3"
command -v qemu-x86_64 >/dev/null || { echo "qemu-x86_64 missing: apt-get install qemu-user (scripts/setup.sh does)"; exit 1; }
rm -rf "$scratch"; mkdir -p "$scratch"
scene="$src/scenes/paper-n200.toml"
args=(--set run.duration=3 -q)
"$floc" run "$scene" "${args[@]}" -o "$scratch/here"
for cpu_target in Haswell:avx2 Nehalem:scalar; do
  cpu="${cpu_target%%:*}"; want="${cpu_target##*:}"
  # qemu warns about CPU features its emulator leaves out (TSX and the like): not ours.
  qemu-x86_64 -cpu "$cpu" "$floc" run "$scene" "${args[@]}" -o "$scratch/$cpu" 2>"$scratch/$cpu.stderr" \
    || { echo "FAIL: floc under qemu -cpu $cpu exited $?"; grep -v "TCG doesn't support" "$scratch/$cpu.stderr"; exit 1; }
  grep -q "\"simd\": \"$want\"" "$scratch/$cpu/run.json" \
    || { echo "FAIL: -cpu $cpu ran $(grep '"simd"' "$scratch/$cpu/run.json"), expected $want"; exit 1; }
  cmp "$scratch/here/efficiency.tsv" "$scratch/$cpu/efficiency.tsv" \
    || { echo "FAIL: -cpu $cpu ($want) gave other numbers than this machine"; exit 1; }
  echo "ok: -cpu $cpu runs the $want kernels, efficiency.tsv identical"
done
