#!/usr/bin/env bash
# The distributed build (issue 17, docs/MPI.md) against the threaded one on
# one machine: gen huge SEGMENTS (default 10M) at --tile TILE (default 4096),
# one process x 2 threads (tiled_ecm --format 2) against 2 ranks x 1 thread
# (mpirun -np 2 tiled_ecm_mpi; every rank reads the scene, and again with
# --rank-input broadcast), each in a fresh run, ROUNDS times (default 1)
# alternating.  Prints wall seconds, peak RSS (one process; each rank from
# --stats), the bytes the ranks exchanged against the file's size, rank 0's
# write of the parts, and whether the two files are bitwise equal.
#   benchmarks/mpi.sh [BUILD_DIR] [SEGMENTS] [TILE] [ROUNDS]
# MPIRUN_ARGS: mpirun's options (default --bind-to none: OpenMPI's default
# binding to cores cost 15-30% here, docs/MPI.md); BROADCAST=0 leaves out the
# --rank-input broadcast row.
set -euo pipefail
build=${1:-build}; segments=${2:-10000000}; tile=${3:-4096}; rounds=${4:-1}
bin="$build/tiled_ecm"; mpi="$build/tiled_ecm_mpi"
[[ -x $bin && -x $mpi ]] || { echo "mpi.sh: build $bin and $mpi first (MPI: libopenmpi-dev)" >&2; exit 2; }
command -v mpirun >/dev/null || { echo "mpi.sh: needs mpirun (Debian package openmpi-bin)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "mpi.sh: needs /usr/bin/time (Debian package time)" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpirun_args=${MPIRUN_ARGS---bind-to none}
broadcast=${BROADCAST:-1}
work=$(mktemp -d "${TMPDIR:-/tmp}/tecm_mpi.XXXXXX")
trap 'rm -rf "$work"' EXIT
scene="$work/huge.pri"
"$bin" gen huge "$segments" -q -o "$scene"

json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }


printf '| run | wall s | peak MiB | read + normalize s | tiles s | exchanged bytes | file bytes | exchanged / file | rank 0 write s |\n'
printf '|---|---|---|---|---|---|---|---|---|\n'
for round in $(seq "$rounds"); do
  /usr/bin/time -f '%e %M' -o "$work/t1" "$bin" "$scene" --format 2 --tile "$tile" --threads 2 -q \
    -o "$work/one.ecm.h5" --stats "$work/one.json"
  read -r wall rss < "$work/t1"
  printf '| 1 process x 2 threads | %s | %.0f | %s | %s | - | %s | - | - |\n' "$wall" "$(echo "$rss / 1024" | bc -l)" \
    "$(json "$work/one.json" '"%.1f" % (d["seconds"]["read"] + d["seconds"]["normalize"])')" \
    "$(json "$work/one.json" '"%.1f" % d["seconds"]["tiles"]')" "$(stat -c %s "$work/one.ecm.h5")"
  /usr/bin/time -f '%e %M' -o "$work/t2" mpirun -np 2 $mpirun_args "$mpi" "$scene" --tile "$tile" --threads 1 -q \
    -o "$work/two.ecm.h5" --stats "$work/two.json"
  read -r wall rss < "$work/t2"
  bytes=$(stat -c %s "$work/two.ecm.h5")
  ex=$(json "$work/two.json" 'd["build"]["exchanged_bytes"]')
  ranks=$(json "$work/two.json" '" / ".join("%.0f" % r["peak_rss_mib"] for r in d["ranks"])')
  printf '| 2 ranks x 1 thread | %s | %s (per rank) | %s | %s | %s | %s | %.4f%% | %s |\n' "$wall" "$ranks" \
    "$(json "$work/two.json" '"%.1f" % (d["seconds"]["read"] + d["seconds"]["normalize"])')" \
    "$(json "$work/two.json" '"%.1f" % d["seconds"]["tiles"]')" "$ex" "$bytes" \
    "$(echo "100 * $ex / $bytes" | bc -l)" "$(json "$work/two.json" '"%.1f" % d["seconds"]["write_parts"]')"
  if [[ $broadcast == 1 ]]; then
  /usr/bin/time -f '%e %M' -o "$work/t3" mpirun -np 2 $mpirun_args "$mpi" "$scene" --tile "$tile" --threads 1 -q \
    --rank-input broadcast -o "$work/three.ecm.h5" --stats "$work/three.json"
  read -r wall rss < "$work/t3"
  ex=$(json "$work/three.json" 'd["build"]["exchanged_bytes"]')
  ranks=$(json "$work/three.json" '" / ".join("%.0f" % r["peak_rss_mib"] for r in d["ranks"])')
  printf '| 2 ranks x 1 thread, --rank-input broadcast | %s | %s (per rank) | %s | %s | %s | %s | %.4f%% | %s |\n' \
    "$wall" "$ranks" "$(json "$work/three.json" '"%.1f" % (d["seconds"]["read"] + d["seconds"]["normalize"])')" \
    "$(json "$work/three.json" '"%.1f" % d["seconds"]["tiles"]')" "$ex" "$bytes" \
    "$(echo "100 * $ex / $bytes" | bc -l)" "$(json "$work/three.json" '"%.1f" % d["seconds"]["write_parts"]')"
  fi
  for f in two three; do
    [[ -f $work/$f.json ]] || continue
    json "$work/$f.json" '"  %s: rank tile seconds (busy) " % sys.argv[3] + " / ".join("%.1f" % r["tile_seconds"] for r in d["ranks"])' "$f"
  done
  if cmp -s "$work/one.ecm.h5" "$work/two.ecm.h5" && { [[ $broadcast == 0 ]] || cmp -s "$work/one.ecm.h5" "$work/three.ecm.h5"; }; then
    echo "round $round: files bitwise equal"; else echo "round $round: FILES DIFFER"; fi
  rm -f "$work/one.ecm.h5" "$work/two.ecm.h5" "$work/three.ecm.h5"
done
