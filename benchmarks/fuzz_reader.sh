#!/usr/bin/env bash
# libFuzzer on a reader: the .pri reader and normalization
# (tests/fuzz/pri_normalize_fuzz.cpp, the default) or the OBJ importer
# (tests/fuzz/obj_import_fuzz.cpp, TARGET obj).  Builds the `fuzz` preset with
# clang (ASan + UBSan) and fuzzes for SECONDS, starting from the seed corpus;
# new inputs go to build-fuzz/corpus (or corpus_obj), crashes to
# build-fuzz/crash-*.  Replay one in the ordinary build with
#   build/tests/pri_normalize_fuzz build-fuzz/crash-...   (or obj_import_fuzz)
#   benchmarks/fuzz_reader.sh [SECONDS] [JOBS] [pri|obj]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}; jobs=${2:-1}; target=${3:-pri}
command -v clang++ >/dev/null || { echo "fuzz_reader.sh: needs clang (apt-get install clang)" >&2; exit 2; }
case $target in
  pri) binary=pri_normalize_fuzz; corpus=corpus; seeds=(tests/fuzz/corpus/* tests/data/exactness/*.pri data/*.pri) ;;
  obj) binary=obj_import_fuzz; corpus=corpus_obj; seeds=(tests/fuzz/obj_corpus/*) ;;
  *) echo "fuzz_reader.sh: TARGET is pri or obj, not $target" >&2; exit 2 ;;
esac
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target "$binary"
mkdir -p "build-fuzz/$corpus"
cp -n "${seeds[@]}" "build-fuzz/$corpus/" 2>/dev/null || true
cd build-fuzz  # libFuzzer writes its fuzz-N.log files here
parallel=()
[ "$jobs" -gt 1 ] && parallel=(-jobs="$jobs" -workers="$jobs")
exec "tests/$binary" -max_total_time="$seconds" "${parallel[@]}" -max_len=4096 -print_final_stats=1 \
  -artifact_prefix=./ "$corpus"
