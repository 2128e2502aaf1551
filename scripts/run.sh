#!/usr/bin/env bash
# Installs what is needed, builds, and runs the main job on the bundled default
# scene: ./scripts/run.sh [SCENE.pri] [tiled_ecm options].  Without options it
# also renders the result next to the scene (SCENE.png).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/deps.sh
tecm_install_packages
tecm_build release
scene=${1:-data/default.pri}
shift || true
echo "+ build/tiled_ecm $scene $*"
build/tiled_ecm "$scene" "$@"
if [ $# -eq 0 ] && [ "${scene%.pri}" != "$scene" ]; then
  echo "+ build/tiled_ecm render ${scene%.pri}.ecm.h5 -o ${scene%.pri}.png"
  build/tiled_ecm render "${scene%.pri}.ecm.h5" -o "${scene%.pri}.png"
fi
