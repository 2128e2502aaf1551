#!/usr/bin/env bash
# tools/ecm_plot.py on a city (issue 21: a zoomed view of a 100k-segment city
# in under 5 s): seconds and peak memory of ecm_plot.py for the full view and a
# 500 x 500 zoom, plain and --clearance, on a format 1 and a tile-major
# (format 2, --tile 1024) file, with `tiled_ecm render` of the same views as
# the reference.
#
#   benchmarks/ecm_plot.sh [BUILD_DIR] [CITY_SIZE]     (default 20000: ~113k segments)
set -euo pipefail
build=${1:-build}
size=${2:-20000}
bin="$build/tiled_ecm"
plot="$(dirname "$0")/../tools/ecm_plot.py"
[[ -x $bin ]] || { echo "ecm_plot.sh: build $bin first" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "ecm_plot.sh: needs /usr/bin/time (Debian package time)" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/tecm_plot.XXXXXX")
trap 'rm -rf "$work"' EXIT
export MPLCONFIGDIR="$work/mpl"

"$bin" gen city "$size" -o "$work/city.pri" -q
"$bin" "$work/city.pri" -q -o "$work/f1.ecm.h5"
"$bin" "$work/city.pri" -q --tile 1024 --format 2 -o "$work/f2.ecm.h5"
segments=$(/usr/bin/python3 -c "import h5py,sys; print(h5py.File(sys.argv[1])['/obstacles/segments'].shape[0])" \
           "$work/f1.ecm.h5")
echo "gen city $size: $segments segments; image 1200 px wide"
printf '%-10s %-22s %-11s %9s %9s\n' file view tool seconds "peak MiB"
zoom=(--view 1000 1000 1500 1500)
for f in f1 f2; do
  for v in full zoom; do
    for mode in plain clearance; do
      args=()
      [[ $v == zoom ]] && args+=("${zoom[@]}")
      [[ $mode == clearance ]] && args+=(--clearance)
      /usr/bin/time -f '%e %M' -o "$work/t" /usr/bin/python3 "$plot" "$work/$f.ecm.h5" -o "$work/p.png" \
        "${args[@]}" > /dev/null
      read -r s kib < "$work/t"
      printf '%-10s %-22s %-11s %9s %9d\n' "$f" "$v $mode" ecm_plot.py "$s" $((kib / 1024))
      /usr/bin/time -f '%e %M' -o "$work/t" "$bin" render "$work/$f.ecm.h5" -o "$work/r.png" --width 1200 -q \
        "${args[@]}"
      read -r s kib < "$work/t"
      printf '%-10s %-22s %-11s %9s %9d\n' "$f" "$v $mode" render "$s" $((kib / 1024))
    done
  done
done
