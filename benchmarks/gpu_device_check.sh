#!/usr/bin/env bash
# The GPU backend on a machine with a real GPU, in under 5 minutes: which EGL
# device it picks, the gpu-labelled tests, and the resolution benchmark on the
# GPU and (for the same run's ratio) on Mesa's llvmpipe.
#
#   benchmarks/gpu_device_check.sh [BUILD_DIR]
#
# Needs the build dependencies (scripts/deps.sh installs them on Debian 12)
# and the GPU vendor's EGL library (NVIDIA: libnvidia-egl, which registers
# itself with libglvnd in /usr/share/glvnd/egl_vendor.d).  Without a GPU it
# still runs, on llvmpipe, and says so.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
start=$(date +%s)
step() { echo; echo "== $* ($(( $(date +%s) - start )) s)"; }

step "EGL vendors and devices"
ls /usr/share/glvnd/egl_vendor.d/ 2>/dev/null || echo "(no libglvnd vendor directory)"
command -v nvidia-smi > /dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader || true

step "configure and build ($build)"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release > "$build.configure.log" 2>&1 || { tail -20 "$build.configure.log"; exit 1; }
fi
cmake --build "$build" -j "$(nproc)" --target tiled_ecm gpu_test backends_test cli_test > "$build.build.log" 2>&1 || { tail -30 "$build.build.log"; exit 1; }

step "the device the backend picks"
"$build/tiled_ecm" gen aa 8 -o "$build/device_check.pri" > /dev/null
"$build/tiled_ecm" "$build/device_check.pri" --tile 0 --backend gpu --gpu-resolution 1024 -o "$build/device_check.h5" | grep "gpu ("

step "gpu-labelled tests"
(cd "$build" && timeout 150 ctest -L gpu --output-on-failure -j 2) | tail -15

step "resolution table on the device"
THREADS=0 timeout 60 benchmarks/gpu/resolution.sh "$build/tiled_ecm" "city 3000" 0 "1024 4096 16384" || echo "(timed out)"

step "the same on Mesa's llvmpipe (TECM_EGL_DEVICE=software)"
TECM_EGL_DEVICE=software THREADS=0 timeout 60 benchmarks/gpu/resolution.sh "$build/tiled_ecm" "city 3000" 0 "1024 4096" || echo "(timed out)"

step "done"
