#!/usr/bin/env bash
# Installs the Debian packages floc needs (only those missing), then configures and builds
# with the CMake preset given as $1 (default: release). Sourced by scripts/demo and
# scripts/test; safe to run again: with everything present it installs nothing.
set -euo pipefail

FLOC_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PRESET="${1:-release}"

PACKAGES=(
  build-essential cmake pkg-config git
  libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri   # EGL + OpenGL (Mesa llvmpipe when no GPU)
  libglm-dev libstb-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev   # MP4 (libx264 inside); swscale: tests decode with it
  libhdf5-dev zlib1g-dev                        # H5MD trajectories; PNG frames
  libboost-dev libturbojpeg0-dev                # floc serve: HTTP + WebSocket (Beast), JPEG frames
  libcairo2-dev libeigen3-dev                   # experiment figures (PNG, SVG, PDF); structure observables
  libgtest-dev libbenchmark-dev
  help2man                                      # the man page, made from floc --help
  python3-dev pybind11-dev python3-numpy        # import floc (the Python module)
)

# The clang preset (CI builds with both compilers; presets asan and fuzz are its build) needs
# Debian's clang, its OpenMP and its sanitizer and libFuzzer runtimes.
# Its tests: pytest, and the quickstart notebook run headless with matplotlib.
case "$PRESET" in
  release) ;;
  *) PACKAGES+=(python3-pytest python3-nbclient python3-nbformat python3-ipykernel python3-matplotlib) ;;
esac
case "$PRESET" in
  clang|asan|fuzz) PACKAGES+=(clang libomp-dev libclang-rt-14-dev) ;;
esac
# The test suite runs floc on emulated older CPUs and the simulation cross-built for aarch64.
if [ "$PRESET" != release ]; then PACKAGES+=(qemu-user g++-aarch64-linux-gnu); fi
# The browser test of floc serve: Debian's Chromium driven by playwright-core (npm, from
# tests/serve/browser/package-lock.json; scripts/test installs it), ffprobe for its movie.
# The MPI path of the experiments (mpirun -np 2 in the suite): Open MPI.
if [ "$PRESET" = ci ]; then
  PACKAGES+=(chromium ffmpeg libopenmpi-dev openmpi-bin)
  command -v npm >/dev/null || PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "floc setup: installing ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "floc setup: need root or sudo to install ${missing[*]}" >&2; exit 1; }
    SUDO="sudo"
  fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

cd "$FLOC_ROOT"
cmake --preset "$PRESET" >/dev/null
cmake --build --preset "$PRESET" -j "$(nproc)"
