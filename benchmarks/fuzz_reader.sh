#!/usr/bin/env bash
# libFuzzer on the .pri reader and normalization (tests/fuzz/pri_normalize_fuzz.cpp):
# builds the `fuzz` preset with clang (ASan + UBSan) and fuzzes for SECONDS,
# starting from the seed corpus; new inputs go to build-fuzz/corpus, crashes to
# build-fuzz/crash-*.  Replay one in the ordinary build with
#   build/tests/pri_normalize_fuzz build-fuzz/crash-...
#   benchmarks/fuzz_reader.sh [SECONDS] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}; jobs=${2:-1}
command -v clang++ >/dev/null || { echo "fuzz_reader.sh: needs clang (apt-get install clang)" >&2; exit 2; }
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target pri_normalize_fuzz
mkdir -p build-fuzz/corpus
cp -n tests/fuzz/corpus/* tests/data/exactness/*.pri data/*.pri build-fuzz/corpus/ 2>/dev/null || true
cd build-fuzz  # libFuzzer writes its fuzz-N.log files here
parallel=()
[ "$jobs" -gt 1 ] && parallel=(-jobs="$jobs" -workers="$jobs")
exec tests/pri_normalize_fuzz -max_total_time="$seconds" "${parallel[@]}" -max_len=4096 -print_final_stats=1 \
  -artifact_prefix=./ corpus
