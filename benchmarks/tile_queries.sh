#!/usr/bin/env bash
# Route queries on a tile-major file read tile by tile (issue 19): `tiled_ecm
# path --tile-cache MB` against the same file joined whole at open (with and
# without landmarks), on a city built with --format 2.  Two sets of pairs:
# random over the whole city (a search spans most tiles) and local (the goal
# within one tile side of the start: what a game's agents mostly ask).  For
# each: the seconds to open the file, queries per second, the process's peak
# memory, the tiles read, and the largest relative difference of a route's
# length from the joined file's (0 but for rounding: the same routes).
#
#   benchmarks/tile_queries.sh [BUILD_DIR] [CITY_SIZE] [TILE] [RANDOM_PAIRS] [LOCAL_PAIRS] [THREADS]
#   (defaults: build, 180000 = 1,017,320 segments, 1024, 300, 2000, 2)
set -euo pipefail
build=${1:-build}
size=${2:-180000}
tile=${3:-1024}
random_pairs=${4:-300}
local_pairs=${5:-2000}
threads=${6:-2}
bin="$build/tiled_ecm"
[[ -x $bin ]] || { echo "tile_queries.sh: build $bin first" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/tecm_tileq.XXXXXX")
trap 'rm -rf "$work"' EXIT

"$bin" gen city "$size" -o "$work/city.pri" -q
"$bin" "$work/city.pri" -q --threads "$threads" --tile "$tile" --format 2 -o "$work/city.ecm.h5"
/usr/bin/python3 - "$work" "$random_pairs" "$local_pairs" "$tile" "$size" <<'PY'
import os, random, sys, h5py
w, nr, nl, tile = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
f = h5py.File(w + "/city.ecm.h5", "r")
b = f.attrs["bbox"]
rng = random.Random(1)
u = lambda lo, hi: rng.uniform(lo, hi)
with open(w + "/random.txt", "w") as out:
    for _ in range(nr):
        out.write("%r %r %r %r\n" % (u(b[0], b[2]), u(b[1], b[3]), u(b[0], b[2]), u(b[1], b[3])))
with open(w + "/local.txt", "w") as out:
    for _ in range(nl):
        x, y = u(b[0], b[2]), u(b[1], b[3])
        out.write("%r %r %r %r\n" % (x, y, min(max(x + u(-tile, tile), b[0]), b[2]),
                                     min(max(y + u(-tile, tile), b[1]), b[3])))
t = f["/tiles"]
print("gen city %s: %d segments; %d tiles of %g; %d nodes, %d fragments, %d portals; file %.0f MiB" % (
    sys.argv[5], f["/obstacles/segments"].shape[0], t.shape[0], tile, t["node_count"].sum(),
    t["fragment_count"].sum(), t["portal_count"].sum(), os.path.getsize(w + "/city.ecm.h5") / 2**20))
PY
printf '%-7s %-22s %8s %10s %9s %14s %10s\n' pairs mode "open s" "queries/s" "peak MiB" "tiles read" "max diff"
for set in random local; do
  for mode in "joined" "joined, 8 landmarks" "cache 16 MiB" "cache 64 MiB" "cache 256 MiB" "cache 1024 MiB"; do
    case $mode in
      joined) args=(--landmarks 0) ;;
      "joined, 8 landmarks") args=(--landmarks 8) ;;
      *) mb=${mode#cache }; args=(--tile-cache "${mb% MiB}") ;;
    esac
    /usr/bin/time -f "%M" -o "$work/rss" "$bin" path "$work/city.ecm.h5" --queries "$work/$set.txt" \
      --threads "$threads" "${args[@]}" > "$work/out.txt" 2> "$work/err"
    [[ $mode == joined ]] && cp "$work/out.txt" "$work/ref.txt"
    /usr/bin/python3 - "$work" "$set" "$mode" <<'PY'
import re, sys
w, set_, mode = sys.argv[1:4]
err = open(w + "/err").read()
qps = re.search(r"\((\d+) queries/s; the file opened in ([0-9.]+) s", err)
tiles = re.search(r"tile by tile: (\d+) tiles? of (\d+) read \((\d+) reads", err)
def lengths(path):
    return [float(l.split("length ")[1].split()[0]) if l.startswith("found") else None for l in open(path)]
ref, got = lengths(w + "/ref.txt"), lengths(w + "/out.txt")
diff = max([abs(a - b) / max(1.0, a) for a, b in zip(ref, got) if a is not None and b is not None] or [0])
same = all((a is None) == (b is None) for a, b in zip(ref, got)) and len(ref) == len(got)
rss = int(open(w + "/rss").read().split()[-1]) / 1024
print("%-7s %-22s %8s %10s %9.0f %14s %10s" % (
    set_, mode, qps.group(2), qps.group(1), rss,
    "%s/%s (%s)" % (tiles.group(1), tiles.group(2), tiles.group(3)) if tiles else "all",
    ("%.1e" % diff) if same else "OUTCOMES DIFFER"))
sys.exit(0 if same and diff <= 1e-9 else 1)  # the same routes, or the smoke test fails
PY
  done
done
