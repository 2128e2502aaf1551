#!/usr/bin/env bash
# Installs what is needed, builds, and runs the whole test suite through CTest.
#   ./scripts/test.sh              release build, every test
#   ./scripts/test.sh --sanitize   also the debug build with ASan + UBSan
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/deps.sh
tecm_install_packages
tecm_build release
status=0
ctest --preset release -j "$(nproc)" || status=$?
if [ "${1:-}" = "--sanitize" ] && [ $status -eq 0 ]; then
  tecm_build debug
  ctest --preset debug -j "$(nproc)" --label-exclude bench || status=$?
fi
exit $status
