#!/usr/bin/env bash
# Every whole edge of a tile-major file: joined at open against walked tile
# by tile (io/ecm_edges.h) with caches of CACHES MiB.  Each row is its own
# process (its peak RSS is its own); the edges, nodes and total length must
# agree on every row.
#   benchmarks/edge_stream.sh FILE.ecm.h5 [BUILD_DIR] [CACHES...]
set -eu
file=$1; build=${2:-build}; shift $(( $# > 1 ? 2 : 1 ))
caches=${*:-1 16 256}
bin="$build/benchmarks/edge_stream"
[ -x "$bin" ] || { echo "edge_stream.sh: $bin not built" >&2; exit 2; }
printf '%-7s %9s %10s %11s %16s %8s %7s %6s %9s\n' mode cache edges nodes length seconds loads held peak_MiB
for c in $caches; do "$bin" "$file" tiles "$c"; done
"$bin" "$file" joined
