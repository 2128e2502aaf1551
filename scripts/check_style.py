#!/usr/bin/env python3
"""Checks the layout rules a formatter does not enforce by itself on the
product's sources (src/, tiler/, merge/, backends/, io/): lines within 120
columns (.clang-format's limit).  Prints each line over and exits 1 if any.
Also lists, without failing, the files over 800 lines (issue 15 asks for
none; backends/gpu/gpu_backend.cpp is the one left).
Usage: check_style.py [REPOSITORY_ROOT]
"""
import pathlib
import sys

LIMIT = 120
FILE_LIMIT = 800


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    long_lines, long_files, checked = [], [], 0
    for top in ("src", "tiler", "merge", "backends", "io"):
        for f in sorted((root / top).rglob("*")):
            if f.suffix not in (".h", ".cpp"):
                continue
            checked += 1
            lines = f.read_text(errors="replace").splitlines()
            rel = f.relative_to(root).as_posix()
            for n, line in enumerate(lines, 1):
                if len(line) > LIMIT:
                    long_lines.append(f"{rel}:{n}: {len(line)} columns (at most {LIMIT})")
            if len(lines) > FILE_LIMIT:
                long_files.append(f"{rel}: {len(lines)} lines")
    for m in long_lines:
        print(m)
    for m in long_files:
        print(f"note: {m} (over {FILE_LIMIT})")
    if checked == 0:
        print(f"check_style: no sources under {root}", file=sys.stderr)
        return 2
    print(f"check_style: {checked} files, {len(long_lines)} line(s) over {LIMIT} columns")
    return 1 if long_lines else 0


if __name__ == "__main__":
    sys.exit(main())
