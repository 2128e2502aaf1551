#!/usr/bin/python3
"""Reading one tile of a tile-major .ecm.h5 file (--format 2) with h5py,
without the rest of the file (docs/USER_GUIDE.md, "The HDF5 file";
docs/FORMAT.md, "format_version 2").  Run by CTest (tests/tools/tools_test.py).

    /usr/bin/python3 docs/examples/read_tile.py world.ecm.h5 X Y

prints the tile holding the world point (X, Y): its nodes, ECM vertices,
fragments and portals, and where its portals lead.
"""
import sys

import h5py
import numpy as np

path, x, y = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
with h5py.File(path, "r") as f:
    if int(f.attrs["format_version"]) != 2:
        sys.exit(f"{path}: not a tile-major file (build it with --format 2)")
    nx, ny = (int(v) for v in f.attrs["tiles"])
    tiles = f["/tiles"][...]                 # the index: one small row per tile
    core = tiles["core"]                     # xmin ymin xmax ymax
    # The tile whose core holds (x, y); the outer tiles own what lies beyond.
    ix = int(np.clip(np.searchsorted(core[:nx, 2], x, side="right"), 0, nx - 1))
    iy = int(np.clip(np.searchsorted(core[::nx, 3], y, side="right"), 0, ny - 1))
    t = tiles[iy * nx + ix]

    def rows(name, first, count):           # a hyperslab: only this tile's rows are read
        return f[name][int(t[first]):int(t[first]) + int(t[count])]

    nodes = rows("/ecm/nodes", "node_first", "node_count")
    sites = rows("/ecm/node_sites", "site_first", "site_count")
    fragments = rows("/ecm/fragments", "fragment_first", "fragment_count")
    portals = rows("/ecm/portals", "portal_first", "portal_count")
    vertex = nodes["degree"] != 2
    print(f"tile ({ix}, {iy}) of {nx} x {ny}: {len(nodes)} nodes, {np.count_nonzero(vertex)} ECM vertices, "
          f"{len(fragments)} fragments, {len(portals)} portals")
    if len(nodes):
        n = nodes[np.argmax(nodes["clearance"])]
        near = sites[n["site_offset"]:n["site_offset"] + n["site_count"]]
        print(f"widest node ({n['x']:g}, {n['y']:g}) clearance {n['clearance']:g}, nearest obstacle points "
              + ", ".join(f"({s['x']:g}, {s['y']:g})" for s in near))
    seams = portals[portals["kind"] == 1]
    print(f"{len(seams)} seam points lead to tiles {sorted(set(int(v) for v in seams['link_tile']))}")
