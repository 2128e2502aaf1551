#!/usr/bin/python3
"""Reading a .ecm.h5 file from Python with h5py (docs/USER_GUIDE.md, "Reading
the ECM from Python").  Run by CTest (tests/tools/tools_test.py).

    /usr/bin/python3 docs/examples/read_ecm.py level.ecm.h5 [RADIUS]
"""
import sys

import h5py
import numpy as np

path = sys.argv[1]
radius = float(sys.argv[2]) if len(sys.argv) > 2 else 0.0
with h5py.File(path, "r") as f:
    vertices = f["/ecm/vertices"][...]    # compound rows: x, y, clearance, degree, ...
    edges = f["/ecm/edges"][...]          # v0, v1, node_offset, node_count, length, min_clearance
    nodes = f["/ecm/edge_nodes"][...]     # x, y, clearance, left_x, left_y, right_x, right_y, ...
    print(f"{len(vertices)} vertices, {len(edges)} edges, {len(nodes)} nodes")
    ok = edges["min_clearance"] >= radius
    print(f"radius {radius:g}: {np.count_nonzero(ok)} edges, {edges['length'][ok].sum():g} world units of corridor")
    # The first edge's nodes, v0 to v1.
    if len(edges):
        e = edges[0]
        for n in nodes[e["node_offset"]:e["node_offset"] + e["node_count"]]:
            print(f"  node ({n['x']:g}, {n['y']:g}) clearance {n['clearance']:g}")
    print(f"{np.count_nonzero(vertices['degree'] == 1)} dead ends (vertices of degree 1)")
