#!/usr/bin/env python3
"""Checks two rules of the product's sources that the compiler does not:

1. Includes run one way (docs/DESIGN.md §7):

       cli -> pipeline -> {tiler, merge} -> backends -> core
       check, render -> {tiler, io} -> core;  io -> core;  query -> io -> core
       import -> io -> core
       mpi -> cli (tiled_ecm_mpi: the build over MPI ranks)

   Each source file belongs to a layer by its path; a file may include its
   own layer's headers and those of the layers listed for it below, nothing
   else of the project.
2. Lines fit in 120 columns (.clang-format's limit).

Prints every break of either rule and exits 1 if there is any; also lists,
without failing, files over 800 lines.  Usage: check_sources.py [ROOT]
"""
import pathlib
import re
import sys

LINE_LIMIT = 120
FILE_LIMIT = 800

ALLOWED = {
    "core": set(),
    "io": {"core"},
    "backends": {"core"},
    "tiler": {"core", "backends"},
    "merge": {"core", "tiler"},
    "pipeline": {"core", "io", "backends", "tiler", "merge"},
    "query": {"core", "io"},
    "import": {"core", "io"},
    "tools": {"core", "io", "tiler"},
    "cli": {"core", "io", "backends", "tiler", "merge", "pipeline", "tools", "query", "import"},
    "mpi": {"core", "pipeline", "cli"},
}


def layer(path: str) -> str | None:
    """The layer of a repository-relative path, None outside the product."""
    parts = path.split("/")
    top = parts[0]
    if top in ("io", "backends", "tiler", "merge", "query", "import", "mpi"):
        return top
    if top != "src":
        return None
    if len(parts) == 2:
        return "core"
    sub = parts[1]
    if sub in ("kernel", "gen"):
        return "core"
    if sub in ("check", "render"):
        return "tools"
    if sub in ("pipeline", "cli"):
        return sub
    return None


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    include = re.compile(r'^\s*#\s*include\s+[<"](?:tiled_ecm/)?([^">]+)[">]')
    bad, notes = [], []
    checked = 0
    for f in sorted(root.rglob("*")):
        if f.suffix not in (".h", ".cpp") or "build" in f.relative_to(root).parts[:1]:
            continue
        rel = f.relative_to(root).as_posix()
        own = layer(rel)
        if own is None:
            continue
        checked += 1
        lines = f.read_text(errors="replace").splitlines()
        if len(lines) > FILE_LIMIT:
            notes.append(f"note: {rel}: {len(lines)} lines (over {FILE_LIMIT})")
        for n, line in enumerate(lines, 1):
            if len(line) > LINE_LIMIT:
                bad.append(f"{rel}:{n}: {len(line)} columns (at most {LINE_LIMIT})")
            m = include.match(line)
            if not m:
                continue
            target = layer(m.group(1))
            if target is None or target == own or target in ALLOWED[own]:
                continue
            bad.append(f'{rel}:{n}: {own} includes "{m.group(1)}" ({target}); '
                       f'{own} may include only {", ".join(sorted(ALLOWED[own] | {own}))}')
    for line in bad + notes:
        print(line)
    if checked == 0:
        print(f"check_sources: no source files under {root}", file=sys.stderr)
        return 2
    print(f"check_sources: {checked} files, {len(bad)} problem(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
