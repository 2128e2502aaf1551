#!/usr/bin/env bash
# Builds every generated family with two tiled_ecm binaries (say, before and
# after a refactor) and compares the files' ECM and obstacle datasets bit for
# bit (HDF5 attributes and /tiles hold timings, so whole files never match).
# One row per family and tile size: equal, or the first dataset that differs.
#   benchmarks/compare_builds.sh OLD_BINARY NEW_BINARY [TILE...]
# (tiles default to 0 and 256; sizes are small enough for a minute or two)
set -u
old=${1:?usage: compare_builds.sh OLD_BINARY NEW_BINARY [TILE...]}
new=${2:?usage: compare_builds.sh OLD_BINARY NEW_BINARY [TILE...]}
shift 2
tiles=("$@")
[ ${#tiles[@]} -eq 0 ] && tiles=(0 256)
py=/usr/bin/python3
dir=$(mktemp -d /tmp/tecm_compare_XXXXXX)
trap 'rm -rf "$dir"' EXIT
status=0
printf '%-22s %-6s %-8s %-8s %s\n' scene tile old_s new_s result
for spec in "city 20000" "aa 256" "plaza" "degsegments" "degpoints" "mccmp" "huge 100000" "overlap 2000" "random 2000"; do
  set -- $spec
  name="$1${2:+_$2}"
  "$new" gen "$@" -o "$dir/$name.pri" >/dev/null || { echo "$name: gen failed" >&2; status=1; continue; }
  for tile in "${tiles[@]}"; do
    t0=$(date +%s.%N)
    "$old" "$dir/$name.pri" --tile "$tile" -o "$dir/old.h5" -q 2>"$dir/old.err"; ro=$?
    t1=$(date +%s.%N)
    "$new" "$dir/$name.pri" --tile "$tile" -o "$dir/new.h5" -q 2>"$dir/new.err"; rn=$?
    t2=$(date +%s.%N)
    if [ $ro -ne 0 ] || [ $rn -ne 0 ]; then
      result="exit $ro vs $rn: $(tail -c 200 "$dir/old.err" "$dir/new.err" | tr '\n' ' ')"
      [ $ro -ne $rn ] && status=1
    else
      result=$("$py" - "$dir/old.h5" "$dir/new.h5" <<'PY'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
names = []
for group in ("ecm", "obstacles"):
    for k in sorted(set(a[group].keys()) | set(b[group].keys())):
        names.append(f"{group}/{k}")
for n in names:
    if n not in a or n not in b:
        print(f"{n} missing"); sys.exit(1)
    x, y = a[n][()], b[n][()]
    if x.shape != y.shape or x.tobytes() != y.tobytes():
        print(f"{n} differs"); sys.exit(1)
print(f"equal ({len(names)} datasets)")
PY
) || status=1
    fi
    printf '%-22s %-6s %-8.2f %-8.2f %s\n' "$name" "$tile" "$(awk "BEGIN{print $t1 - $t0}")" "$(awk "BEGIN{print $t2 - $t1}")" "$result"
  done
done
exit $status
