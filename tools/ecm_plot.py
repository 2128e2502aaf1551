#!/usr/bin/python3
"""Plot a .ecm.h5 file written by tiled_ecm, with h5py and matplotlib.

    /usr/bin/python3 tools/ecm_plot.py level.ecm.h5 -o level.png
    /usr/bin/python3 tools/ecm_plot.py level.ecm.h5 --counts      # the counts it read, as JSON

Uses Debian's python3-h5py and python3-matplotlib (no PyPI).  It is also an
example of reading the file from Python: docs/FORMAT.md describes every
dataset, docs/USER_GUIDE.md walks through them.

Obstacle edges are drawn dark grey, thin walls thicker, point obstacles as
dots; ECM edges blue (or coloured by clearance with --clearance), each piece
between two nodes drawn as what it is: the bisector of its two sites, a
parabola when one is a point and the other a segment (sampled from the
segment's closest points), else a straight line.  Vertices are red, event
points orange.
"""

import argparse
import json
import sys

import h5py
import numpy as np


def read(path):
    """Every dataset the plot needs, as numpy arrays, and the counts.  A
    tile-major file (format_version 2) is read as its tiles' nodes and
    fragments: each fragment is drawn as the piece it is, between its two
    ends (nodes, or portals where it leaves its tile)."""
    with h5py.File(path, "r") as f:
        fmt = f.attrs.get("format")
        if isinstance(fmt, bytes):
            fmt = fmt.decode()
        if fmt != "tiled_ecm":
            raise ValueError(f"{path}: not a tiled_ecm file (format attribute {fmt!r})")
        version = int(f.attrs.get("format_version", 0))
        if version not in (1, 2):
            raise ValueError(f"{path}: format_version {version}; expected 1 or 2")
        d = {
            "version": version,
            "vertices_xy": f["/obstacles/vertices"][...].reshape(-1, 2),
            "segments": f["/obstacles/segments"][...].reshape(-1, 2),
            "sides": f["/obstacles/segment_sides"][...],
            "points": f["/obstacles/points"][...],
            "tiles": f["/tiles"][...],
            "bbox": np.array(f.attrs["bbox"], dtype=float),
        }
        if version == 1:
            d.update({
                "ecm_vertices": f["/ecm/vertices"][...],
                "edges": f["/ecm/edges"][...],
                "nodes": f["/ecm/edge_nodes"][...],
                "components": f["/ecm/components"][...],
                "event_points": int(f["/ecm"].attrs["event_points"]),
            })
        else:
            d.update({
                "tile_nodes": f["/ecm/nodes"][...],
                "fragments": f["/ecm/fragments"][...],
                "portals": f["/ecm/portals"][...],
            })
    validate(d)
    return d


def bad(what):
    raise ValueError(what)


def first_bad(mask):
    """The first row where mask is true, or None."""
    rows = np.flatnonzero(mask)
    return int(rows[0]) if len(rows) else None


def check_rows(name, mask, what):
    row = first_bad(mask)
    if row is not None:
        bad(f"{name} row {row}: {what}")


def validate(d):
    """The file is untrusted: every index the plot follows is in range and
    every value it draws finite, else ValueError naming the dataset and row."""
    xy, seg, sides, pts = d["vertices_xy"], d["segments"], d["sides"], d["points"]
    nv, ns = len(xy), len(seg)
    if not np.all(np.isfinite(d["bbox"])) or len(d["bbox"]) != 4:
        bad("the bbox attribute is not four finite numbers")
    check_rows("/obstacles/vertices", ~np.all(np.isfinite(xy), axis=1), "not finite")
    check_rows("/obstacles/segments", np.any(seg >= nv, axis=1), f"names a vertex beyond the {nv} there are")
    if len(sides) != ns:
        bad(f"/obstacles/segment_sides has {len(sides)} rows; expected one per segment ({ns})")
    check_rows("/obstacles/segment_sides", (sides != 1) & (sides != 2), "expected 1 or 2")
    check_rows("/obstacles/points", pts >= nv, f"names a vertex beyond the {nv} there are")

    def site_bad(ids):
        ids = ids.astype(np.int64)
        return np.where((ids & 1) == 1, (ids >> 1) >= ns, (ids >> 1) >= nv)

    if d["version"] == 1:
        nodes, edges = d["nodes"], d["edges"]
        off, cnt = edges["node_offset"].astype(np.int64), edges["node_count"].astype(np.int64)
        check_rows("/ecm/edges", (cnt < 2) | (off + cnt > len(nodes)),
                   f"its nodes are not at least 2 of the {len(nodes)} rows of /ecm/edge_nodes")
        fields = ("x", "y", "clearance", "left_x", "left_y", "right_x", "right_y")
        check_rows("/ecm/edge_nodes", ~np.all([np.isfinite(nodes[f]) for f in fields], axis=0), "not finite")
        check_rows("/ecm/edge_nodes", site_bad(nodes["left_site"]) | site_bad(nodes["right_site"]),
                   "names a site /obstacles does not have")
        v = d["ecm_vertices"]
        check_rows("/ecm/vertices", ~(np.isfinite(v["x"]) & np.isfinite(v["y"])), "not finite")
        return
    tiles, nodes, frags, portals = d["tiles"], d["tile_nodes"], d["fragments"], d["portals"]
    for name, first, count, total in (("/ecm/nodes", "node_first", "node_count", len(nodes)),
                                      ("/ecm/fragments", "fragment_first", "fragment_count", len(frags)),
                                      ("/ecm/portals", "portal_first", "portal_count", len(portals))):
        f, c = tiles[first].astype(np.int64), tiles[count].astype(np.int64)
        expect = np.concatenate([[0], np.cumsum(c)[:-1]]) if len(c) else c
        check_rows("/tiles", (f != expect) | (f + c > total), f"its rows of {name} are not the next ones")
        if len(c) and int(c.sum()) != total:
            bad(f"{name} has {total} rows; the tiles name {int(c.sum())}")
    check_rows("/ecm/nodes", ~(np.isfinite(nodes["x"]) & np.isfinite(nodes["y"]) & np.isfinite(nodes["clearance"])),
               "not finite")
    check_rows("/ecm/portals", ~(np.isfinite(portals["x"]) & np.isfinite(portals["y"])), "not finite")
    tile = np.repeat(np.arange(len(tiles)), tiles["fragment_count"].astype(np.int64))
    for end, kind in (("end0", "kind0"), ("end1", "kind1")):
        k, e = frags[kind], frags[end].astype(np.int64)
        limit = np.where(k == 0, tiles["node_count"].astype(np.int64)[tile], tiles["portal_count"].astype(np.int64)[tile])
        check_rows("/ecm/fragments", (k > 1) | (e >= limit), f"{end} is not a node or portal of its tile")
    check_rows("/ecm/fragments", site_bad(frags["a"]) | site_bad(frags["b"]), "names a site /obstacles does not have")


def counts(d):
    c = {
        "obstacle_vertices": len(d["vertices_xy"]),
        "segments": len(d["segments"]),
        "thin_wall_segments": int(np.count_nonzero(d["sides"] == 2)),
        "point_obstacles": len(d["points"]),
        "tiles": len(d["tiles"]),
    }
    if d["version"] == 1:
        c.update({
            "vertices": len(d["ecm_vertices"]),
            "edges": len(d["edges"]),
            "nodes": len(d["nodes"]),
            "event_points": d["event_points"],
            "components": len(d["components"]),
        })
    else:
        n = d["tile_nodes"]
        c.update({
            "nodes": len(n),
            "vertices": int(np.count_nonzero(n["degree"] != 2)),
            "event_points": int(np.count_nonzero(n["degree"] == 2)),
            "fragments": len(d["fragments"]),
            "portals": len(d["portals"]),
        })
    return c


def closest(d, site, x, y):
    """The closest points on sites `site` (ids) to the points (x, y)."""
    xy = d["vertices_xy"]
    seg = (site & 1) == 1
    k = site >> 1
    cx, cy = xy[np.where(seg, 0, k), 0], xy[np.where(seg, 0, k), 1]
    if len(d["segments"]):
        ends = d["segments"][np.where(seg, k, 0)]
        p0, p1 = xy[ends[:, 0]], xy[ends[:, 1]]
        dx, dy = p1[:, 0] - p0[:, 0], p1[:, 1] - p0[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.clip(((x - p0[:, 0]) * dx + (y - p0[:, 1]) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
        cx = np.where(seg, p0[:, 0] + t * dx, cx)
        cy = np.where(seg, p0[:, 1] + t * dy, cy)
    return cx, cy


def fragment_ends(d):
    """Both ends of every fragment of a tile-major file, as node-like rows:
    position, clearance, and the closest points on its two sites (a as left,
    b as right)."""
    fr, nodes, portals, tiles = d["fragments"], d["tile_nodes"], d["portals"], d["tiles"]
    # Each fragment's tile, for its tile-relative indices.
    tile = np.repeat(np.arange(len(tiles)), tiles["fragment_count"].astype(np.int64))
    node0, portal0 = tiles["node_first"].astype(np.int64)[tile], tiles["portal_first"].astype(np.int64)[tile]
    dtype = [("x", "f8"), ("y", "f8"), ("clearance", "f8"), ("left_x", "f8"), ("left_y", "f8"), ("right_x", "f8"),
             ("right_y", "f8"), ("left_site", "u4"), ("right_site", "u4")]
    out = []
    for end, kind in (("end0", "kind0"), ("end1", "kind1")):
        at_node = fr[kind] == 0
        idx = fr[end].astype(np.int64)
        x = np.where(at_node, nodes["x"][np.where(at_node, node0 + idx, 0)] if len(nodes) else 0.0,
                     portals["x"][np.where(at_node, 0, portal0 + idx)] if len(portals) else 0.0)
        y = np.where(at_node, nodes["y"][np.where(at_node, node0 + idx, 0)] if len(nodes) else 0.0,
                     portals["y"][np.where(at_node, 0, portal0 + idx)] if len(portals) else 0.0)
        e = np.zeros(len(fr), dtype=dtype)
        e["x"], e["y"] = x, y
        e["left_site"], e["right_site"] = fr["a"], fr["b"]
        e["left_x"], e["left_y"] = closest(d, fr["a"].astype(np.int64), x, y)
        e["right_x"], e["right_y"] = closest(d, fr["b"].astype(np.int64), x, y)
        e["clearance"] = np.hypot(e["left_x"] - x, e["left_y"] - y)
        out.append(e)
    return out[0], out[1]


def pieces(d, samples=24):
    """Polylines of every piece between consecutive nodes (format 2: every
    fragment): (P, samples+1, 2) points and (P, samples+1) clearances."""
    if d["version"] == 2:
        if len(d["fragments"]) == 0:
            return np.zeros((0, samples + 1, 2)), np.zeros((0, samples + 1))
        a, b = fragment_ends(d)
        return curves(a, b, samples)
    edges, nodes = d["edges"], d["nodes"]
    if len(edges) == 0:
        return np.zeros((0, samples + 1, 2)), np.zeros((0, samples + 1))
    # Index of the first node of every piece: all nodes but each edge's last.
    starts = []
    for off, cnt in zip(edges["node_offset"].astype(np.int64), edges["node_count"].astype(np.int64)):
        starts.append(np.arange(off, off + cnt - 1))
    i = np.concatenate(starts)
    return curves(nodes[i], nodes[i + 1], samples)


def curves(a, b, samples):
    """The bisector piece from a to b (rows with the fields of edge_nodes)."""
    s = np.linspace(0.0, 1.0, samples + 1)[None, :]
    ax, ay, bx, by = a["x"][:, None], a["y"][:, None], b["x"][:, None], b["y"][:, None]
    xy = np.stack([ax + s * (bx - ax), ay + s * (by - ay)], axis=-1)
    clear = a["clearance"][:, None] + s * (b["clearance"][:, None] - a["clearance"][:, None])

    left_seg = (a["left_site"] & 1) == 1
    right_seg = (a["right_site"] & 1) == 1
    para = left_seg != right_seg
    # The segment's feet (moving) and the point (fixed) of point/segment pieces.
    fax = np.where(left_seg, a["left_x"], a["right_x"])
    fay = np.where(left_seg, a["left_y"], a["right_y"])
    fbx = np.where(left_seg, b["left_x"], b["right_x"])
    fby = np.where(left_seg, b["left_y"], b["right_y"])
    px = np.where(left_seg, a["right_x"], a["left_x"])
    py = np.where(left_seg, a["right_y"], a["left_y"])
    dx, dy = fbx - fax, fby - fay
    length = np.hypot(dx, dy)
    para &= length > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        nx, ny = -dy / length, dx / length
        flip = (a["x"] - fax) * nx + (a["y"] - fay) * ny < 0
        nx, ny = np.where(flip, -nx, nx), np.where(flip, -ny, ny)
        fx = fax[:, None] + s * dx[:, None]
        fy = fay[:, None] + s * dy[:, None]
        qx, qy = px[:, None] - fx, py[:, None] - fy
        den = 2 * (qx * nx[:, None] + qy * ny[:, None])
        t = (qx * qx + qy * qy) / den
        ok = para[:, None] & np.isfinite(t) & (den > 0)
        xy[..., 0] = np.where(ok, fx + t * nx[:, None], xy[..., 0])
        xy[..., 1] = np.where(ok, fy + t * ny[:, None], xy[..., 1])
        clear = np.where(ok, t, clear)
    # The ends are the nodes themselves.
    xy[:, 0, 0], xy[:, 0, 1], xy[:, -1, 0], xy[:, -1, 1] = a["x"], a["y"], b["x"], b["y"]
    return xy, clear


def plot(d, out, width, view, clearance, dpi=100):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    if view is None:
        b = d["bbox"]
        m = 0.02 * max(b[2] - b[0], b[3] - b[1], 1e-9)
        view = (b[0] - m, b[1] - m, b[2] + m, b[3] + m)
    x0, y0, x1, y1 = view
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"--view {x0} {y0} {x1} {y1}: expected x0 < x1 and y0 < y1")
    height = max(1, round(width * (y1 - y0) / (x1 - x0)))
    # A hair over the exact size: matplotlib truncates inches * dpi to pixels.
    fig = plt.figure(figsize=((width + 1e-3) / dpi, (height + 1e-3) / dpi), dpi=dpi)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("auto")
    ax.axis("off")

    xy = d["vertices_xy"]
    seg = d["segments"]
    walls = d["sides"] == 2
    ax.add_collection(LineCollection(xy[seg[~walls]], colors="0.3", linewidths=1.0))
    ax.add_collection(LineCollection(xy[seg[walls]], colors="0.3", linewidths=2.0))
    if len(d["points"]):
        p = xy[d["points"]]
        ax.plot(p[:, 0], p[:, 1], "o", color="0.3", markersize=2)

    lines, clear = pieces(d)
    if clearance and len(lines):
        # Each sample-to-sample step coloured by its mean clearance.
        steps = np.stack([lines[:, :-1], lines[:, 1:]], axis=2).reshape(-1, 2, 2)
        c = ((clear[:, :-1] + clear[:, 1:]) / 2).reshape(-1)
        lc = LineCollection(steps, array=c, cmap="viridis", linewidths=1.2)
        ax.add_collection(lc)
        cax = fig.add_axes([0.03, 0.08, 0.3, 0.025])
        fig.colorbar(lc, cax=cax, orientation="horizontal", label="clearance")
    else:
        ax.add_collection(LineCollection(lines, colors="#0054db", linewidths=1.2))
    if d["version"] == 2:
        n = d["tile_nodes"]
        vertex = n["degree"] != 2
        ax.plot(n["x"][vertex], n["y"][vertex], "o", color="#db1414", markersize=3)
        ax.plot(n["x"][~vertex], n["y"][~vertex], "o", color="#ff9400", markersize=2)
        fig.savefig(out, dpi=dpi)
        plt.close(fig)
        return width, height
    v = d["ecm_vertices"]
    ax.plot(v["x"], v["y"], "o", color="#db1414", markersize=3)
    nodes, edges = d["nodes"], d["edges"]
    if len(edges):
        interior = np.concatenate([np.arange(o + 1, o + c - 1) for o, c in zip(edges["node_offset"].astype(np.int64),
                                                                               edges["node_count"].astype(np.int64))])
        ev = nodes[interior]
        ax.plot(ev["x"], ev["y"], "o", color="#ff9400", markersize=2)
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
    return width, height


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="a .ecm.h5 file written by tiled_ecm")
    ap.add_argument("-o", "--output", help="the image to write (.png, .svg, .pdf: any matplotlib format)")
    ap.add_argument("--width", type=int, default=1200, help="image width in pixels (default 1200)")
    ap.add_argument("--view", type=float, nargs=4, metavar=("X0", "Y0", "X1", "Y1"),
                    help="the part of the world to draw, world units (default: the obstacles' box)")
    ap.add_argument("--clearance", action="store_true", help="colour edges by clearance")
    ap.add_argument("--counts", action="store_true", help="print the counts read from the file as JSON")
    a = ap.parse_args(argv)
    if not a.output and not a.counts:
        ap.error("nothing to do: give -o OUT.png and/or --counts")
    if a.width < 16 or a.width > 32767:
        ap.error(f"--width {a.width}: expected 16 to 32767 pixels")
    try:
        d = read(a.file)
    except (OSError, KeyError, ValueError, IndexError, TypeError) as e:
        print(f"ecm_plot: {a.file}: error: {e}", file=sys.stderr)
        return 2
    if a.counts:
        print(json.dumps(counts(d), indent=2, sort_keys=True))
    if a.output:
        try:
            w, h = plot(d, a.output, a.width, a.view, a.clearance)
        except (OSError, ValueError) as e:
            print(f"ecm_plot: {a.output}: error: {e}", file=sys.stderr)
            return 2 if isinstance(e, ValueError) else 1
        if not a.counts:
            print(f"{a.output}: {w} x {h} pixels")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
