#!/usr/bin/python3
"""Plot a .ecm.h5 file written by tiled_ecm, with h5py and matplotlib.

    /usr/bin/python3 tools/ecm_plot.py level.ecm.h5 -o level.png
    /usr/bin/python3 tools/ecm_plot.py level.ecm.h5 --counts      # the counts it read, as JSON

Uses Debian's python3-h5py and python3-matplotlib (no PyPI).  It is also an
example of reading the file from Python: docs/FORMAT.md describes every
dataset, docs/USER_GUIDE.md walks through them.

Obstacles are filled grey with their holes left white (their boundary
loops chained from the segments' free sides, as render does), thin walls
drawn thicker, point obstacles as dots; ECM edges blue (or coloured by clearance with --clearance), each piece
between two nodes drawn as what it is: the bisector of its two sites, a
parabola when one is a point and the other a segment (sampled from the
segment's closest points), else a straight line.  Vertices are red, event
points orange.
"""

import argparse
import json
import math
import sys

import h5py
import numpy as np


OBSTACLE = (0.36, 0.36, 0.40)  # render's colours
FREE = (1.0, 1.0, 1.0)
EDGE = (0.2, 0.2, 0.22)


def read(path, view=None):
    """Every dataset the plot needs, as numpy arrays, and the counts.  A
    tile-major file (format_version 2) is read as its tiles' nodes and
    fragments: each fragment is drawn as the piece it is, between its two
    ends (nodes, or portals where it leaves its tile).  With a view (X0 Y0
    X1 Y1), only the rows of the tiles whose cores meet it are read (h5py
    hyperslabs of the tile index's row ranges)."""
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
            d.update(read_tiles(f, d["tiles"], view))
    validate(d)
    return d


def read_tiles(f, tiles, view):
    """The nodes, fragments and portals of the tiles that meet `view` (all
    without one), and those tiles' rows with their row ranges renumbered to
    the rows read."""
    names = (("tile_nodes", "/ecm/nodes", "node"), ("fragments", "/ecm/fragments", "fragment"),
             ("portals", "/ecm/portals", "portal"))
    for _, dataset, field in names:  # the index covers each dataset once, in tile order
        c = tiles[field + "_count"].astype(np.int64)
        first = tiles[field + "_first"].astype(np.int64)
        expect = np.concatenate([[0], np.cumsum(c)[:-1]]) if len(c) else c
        total = f[dataset].shape[0]
        check_rows("/tiles", (first != expect) | (first + c > total), f"its rows of {dataset} are not the next ones")
        if len(c) and int(c.sum()) != total:
            bad(f"{dataset} has {total} rows; the tiles name {int(c.sum())}")
    if view is None:
        return {key: f[dataset][...] for key, dataset, _ in names}
    core = tiles["core"]
    check_rows("/tiles", ~np.all(np.isfinite(core), axis=1), "its core is not finite")
    x0, y0, x1, y1 = view
    keep = np.flatnonzero((core[:, 0] <= x1) & (core[:, 2] >= x0) & (core[:, 1] <= y1) & (core[:, 3] >= y0))
    out = {}
    sub = tiles[keep].copy()
    for key, dataset, field in names:
        first, count = sub[field + "_first"].astype(np.int64), sub[field + "_count"].astype(np.int64)
        # Neighbouring tiles' rows are one run: one hyperslab per run of tiles.
        parts, start = [], 0
        while start < len(sub):
            end = start + 1
            while end < len(sub) and first[end] == first[end - 1] + count[end - 1]:
                end += 1
            parts.append(f[dataset][first[start]:first[end - 1] + count[end - 1]])
            start = end
        out[key] = np.concatenate(parts) if parts else f[dataset][0:0]
        sub[field + "_first"] = np.concatenate([[0], np.cumsum(count)[:-1]]) if len(count) else count
    out["tiles"] = sub
    return out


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


def piece_ends(d):
    """The two end nodes of every piece between consecutive nodes (format 2:
    of every fragment), as rows with the fields of edge_nodes, or None."""
    if d["version"] == 2:
        return fragment_ends(d) if len(d["fragments"]) else None
    edges, nodes = d["edges"], d["nodes"]
    if len(edges) == 0:
        return None
    # Index of the first node of every piece: all nodes but each edge's last.
    off, steps = edges["node_offset"].astype(np.int64), edges["node_count"].astype(np.int64) - 1
    before = np.cumsum(steps) - steps
    i = np.repeat(off - before, steps) + np.arange(int(steps.sum()))
    return nodes[i], nodes[i + 1]


def pieces(d, samples=24, view=None, pixel=0.0):
    """Polylines of the pieces, as a list of ((P, k+1, 2) points, (P, k+1)
    clearances) groups.  With a view, only pieces that can reach it, each
    with as many samples as its size in pixels needs (at most `samples`)."""
    ends = piece_ends(d)
    if ends is None:
        return []
    a, b = ends
    if view is None:
        return [curves(a, b, samples)]
    # A piece lies within twice its ends' larger clearance of its first end
    # (a parabola's points are no farther from its focus than its ends are).
    reach = 2 * np.maximum(a["clearance"], b["clearance"])
    x0, y0, x1, y1 = view
    lox, hix = np.minimum(a["x"], b["x"]) - reach, np.maximum(a["x"], b["x"]) + reach
    loy, hiy = np.minimum(a["y"], b["y"]) - reach, np.maximum(a["y"], b["y"]) + reach
    near = (lox <= x1) & (hix >= x0) & (loy <= y1) & (hiy >= y0)
    size = np.maximum(np.abs(a["x"] - b["x"]), np.abs(a["y"] - b["y"]))  # the chord, for the samples
    out = []
    for k, lo, hi in ((1, 0.0, 2.0), (4, 2.0, 16.0), (samples, 16.0, math.inf)):
        sel = near & (size >= lo * pixel) & (size < hi * pixel) if pixel > 0 else near & (hi == math.inf)
        if np.any(sel):
            lines, clear = curves(a[sel], b[sel], k)
            keep = in_view(lines, view)
            if np.any(keep):
                out.append((lines[keep], clear[keep]))
    return out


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


def chain_loops(d):
    """The obstacles' boundary loops, each a vertex index array, walked with
    the obstacle on the left (segments with one free side, from their second
    end to their first); where several loops touch at a vertex the walk takes
    the first segment clockwise from where it came (as render does), so each
    loop bounds one face."""
    xy, seg, sides = d["vertices_xy"], d["segments"], d["sides"]
    one = np.flatnonzero(sides == 1)
    frm, to = seg[one, 1].astype(np.int64), seg[one, 0].astype(np.int64)
    order = np.argsort(frm, kind="stable")
    begin = np.searchsorted(frm[order], np.arange(len(xy) + 1))
    used = np.zeros(len(one), dtype=bool)
    frm_l, to_l, order_l, begin_l = frm.tolist(), to.tolist(), order.tolist(), begin.tolist()
    px, py = xy[:, 0].tolist(), xy[:, 1].tolist()
    loops = []
    for s0 in range(len(one)):
        if used[s0]:
            continue
        used[s0] = True
        ring = [frm_l[s0]]
        prev, cur = frm_l[s0], to_l[s0]
        while cur != ring[0]:
            ring.append(cur)
            b, e = begin_l[cur], begin_l[cur + 1]
            best, best_turn = -1, math.inf
            if e - b == 1:
                best = order_l[b] if not used[order_l[b]] else -1
            else:
                back = math.atan2(py[prev] - py[cur], px[prev] - px[cur])
                for k in range(b, e):
                    c = order_l[k]
                    if used[c]:
                        continue
                    turn = (back - math.atan2(py[to_l[c]] - py[cur], px[to_l[c]] - px[cur])) % (2 * math.pi)
                    turn = turn if turn > 0 else 2 * math.pi
                    if turn < best_turn:
                        best, best_turn = c, turn
            if best < 0:
                break  # an open chain (a damaged file): drawn as far as it goes
            used[best] = True
            prev, cur = cur, to_l[best]
        loops.append(np.array(ring, dtype=np.int64))
    return loops


def fill_obstacles(ax, d, view, pixel):
    """Obstacle areas filled, holes and all: the loops from the largest
    (area) down, each filled with the obstacle colour if it runs
    anticlockwise and the free colour if clockwise (a hole, or the walkable
    area inside a boundary); an outermost clockwise loop is a boundary, so
    everything outside it is obstacle.  Loops under a pixel are drawn as a
    pixel-sized mark, so that small obstacles stay visible."""
    from matplotlib.collections import PolyCollection

    xy = d["vertices_xy"]
    loops = chain_loops(d)
    if not loops:
        return 0
    sizes = np.array([len(r) for r in loops])
    ring = np.concatenate(loops)
    nxt = np.concatenate([np.roll(r, -1) for r in loops])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    o = xy[ring[starts]]
    rep = np.repeat(np.arange(len(loops)), sizes)
    p, q = xy[ring] - o[rep], xy[nxt] - o[rep]
    area = np.add.reduceat(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1], starts) / 2
    lo = np.minimum.reduceat(xy[ring], starts)
    hi = np.maximum.reduceat(xy[ring], starts)
    x0, y0, x1, y1 = view
    rank = np.lexsort((np.arange(len(loops)), -np.abs(area)))
    shown = (lo[:, 0] <= x1) & (hi[:, 0] >= x0) & (lo[:, 1] <= y1) & (hi[:, 1] >= y0)
    if area[rank[0]] < 0:
        ax.set_facecolor(OBSTACLE)
    polys, colours = [], []
    for k in rank:
        if not shown[k]:
            continue
        if hi[k, 0] - lo[k, 0] < pixel and hi[k, 1] - lo[k, 1] < pixel:
            if area[k] < 0:
                continue
            cx, cy, h = (lo[k, 0] + hi[k, 0]) / 2, (lo[k, 1] + hi[k, 1]) / 2, pixel / 2
            polys.append(np.array([[cx - h, cy - h], [cx + h, cy - h], [cx + h, cy + h], [cx - h, cy + h]]))
        else:
            polys.append(xy[loops[k]])
        colours.append(OBSTACLE if area[k] > 0 else FREE)
    ax.add_collection(PolyCollection(polys, facecolors=colours, edgecolors="none", antialiased=False))
    return len(polys)


def in_view(lines, view):
    """The pieces (polylines) with a sample inside `view`."""
    x0, y0, x1, y1 = view
    lo, hi = lines.min(axis=1), lines.max(axis=1)
    return (lo[:, 0] <= x1) & (hi[:, 0] >= x0) & (lo[:, 1] <= y1) & (hi[:, 1] >= y0)


def clearance_scale(pts, c, view):
    """The colour scale of render: the least clearance of the nodes in view
    to its 98th percentile; True where clearances in view go past that."""
    x0, y0, x1, y1 = view
    inside = (pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)
    c = c[inside & np.isfinite(c)]
    if len(c) == 0:
        return 0.0, 1.0, False
    lo = float(c.min())
    k = min(len(c) - 1, int(0.98 * len(c)))
    hi = max(float(np.partition(c, k)[k]), lo + 1e-9 * max(1.0, abs(lo)))
    return lo, hi, bool(c.max() > hi)


def plot(d, out, width, view, clearance, dpi=100, clearance_range=None, route=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    if view is None:
        view = default_view(d)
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
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    ax.set_facecolor(FREE)

    pixel = (x1 - x0) / width
    fill_obstacles(ax, d, view, pixel)
    xy = d["vertices_xy"]
    seg = d["segments"]
    ends = xy[seg] if len(seg) else np.zeros((0, 2, 2))
    seen = in_view(ends, view) if len(seg) else np.zeros(0, dtype=bool)
    walls = d["sides"] == 2
    ax.add_collection(LineCollection(ends[seen & ~walls], colors=EDGE, linewidths=0.6))
    ax.add_collection(LineCollection(ends[seen & walls], colors=EDGE, linewidths=2.0))
    if len(d["points"]):
        p = xy[d["points"]]
        ax.plot(p[:, 0], p[:, 1], "o", color=EDGE, markersize=2)

    groups = pieces(d, view=view, pixel=pixel)
    if clearance and groups:
        ends = np.concatenate([g[0][:, [0, -1]].reshape(-1, 2) for g in groups])
        ends_clear = np.concatenate([g[1][:, [0, -1]].reshape(-1) for g in groups])
        lo, hi, clamped = clearance_scale(ends, ends_clear, view)
        if clearance_range is not None:
            lo, hi = clearance_range
            clamped = bool(np.nanmax(ends_clear) > hi)
        # Each sample-to-sample step coloured by its mean clearance.
        steps = np.concatenate([np.stack([g[0][:, :-1], g[0][:, 1:]], axis=2).reshape(-1, 2, 2) for g in groups])
        c = np.concatenate([((g[1][:, :-1] + g[1][:, 1:]) / 2).reshape(-1) for g in groups])
        lc = LineCollection(steps, array=c, cmap="viridis", linewidths=1.2)
        lc.set_clim(lo, hi)
        ax.add_collection(lc)
        cax = fig.add_axes([0.03, 0.08, 0.3, 0.025])
        bar = fig.colorbar(lc, cax=cax, orientation="horizontal", label="clearance")
        if clamped:
            bar.set_ticks([lo, hi], labels=[f"{lo:.4g}", f">= {hi:.4g}"])
    else:
        for lines, _ in groups:
            ax.add_collection(LineCollection(lines, colors="#0054db", linewidths=1.2))
    # Vertices and event points, as render marks them: only when the
    # vertices in view are at most one per 256 pixels.
    if d["version"] == 2:
        n = d["tile_nodes"]
        vertex = n["degree"] != 2
        vx, vy, ex, ey = n["x"][vertex], n["y"][vertex], n["x"][~vertex], n["y"][~vertex]
    else:
        v, nodes, edges = d["ecm_vertices"], d["nodes"], d["edges"]
        vx, vy = v["x"], v["y"]
        interior = np.ones(len(nodes), dtype=bool)
        if len(edges):
            off, cnt = edges["node_offset"].astype(np.int64), edges["node_count"].astype(np.int64)
            interior[off] = False
            interior[off + cnt - 1] = False
        ex, ey = nodes["x"][interior], nodes["y"][interior]
    shown_v = (vx >= x0) & (vx <= x1) & (vy >= y0) & (vy <= y1)
    if np.count_nonzero(shown_v) <= width * height / 256:
        shown_e = (ex >= x0) & (ex <= x1) & (ey >= y0) & (ey <= y1)
        ax.plot(ex[shown_e], ey[shown_e], "o", color="#ff9400", markersize=2)
        ax.plot(vx[shown_v], vy[shown_v], "o", color="#db1414", markersize=3)
    if route is not None:
        draw_route(ax, *route)
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
    return width, height


def load_module():
    """The tiled_ecm Python module (python/module.cpp): from the folder
    TILED_ECM_PYTHON names, else build/python beside this tool, else the
    interpreter's path."""
    import importlib
    import os

    here = os.path.dirname(os.path.abspath(__file__))
    for folder in (os.environ.get("TILED_ECM_PYTHON"), os.path.join(here, "..", "build", "python")):
        if folder and os.path.isdir(folder) and folder not in sys.path:
            sys.path.insert(0, folder)
    return importlib.import_module("tiled_ecm")


def route_of(path, start, goal, radius):
    """A route and its shortest path for the disk, through the module: (the
    route, the shortest path's (N, 2) points or None)."""
    tiled_ecm = load_module()
    r = tiled_ecm.open(path).route(tuple(start), tuple(goal), radius)
    return r, (tiled_ecm.shortest_path(r)[0] if r.found else None)


def draw_route(ax, route, shortest, start, goal, radius):
    """The route along the ECM (magenta), the shortest path (orange) and the
    disk at both ends, as render --path draws them."""
    from matplotlib.patches import Circle

    if route.found:
        ax.plot(route.points[:, 0], route.points[:, 1], "-", color="#d400d4", linewidth=1.5)
        ax.plot(shortest[:, 0], shortest[:, 1], "-", color="#ff7f00", linewidth=2.0)
    for p in (start, goal):
        if radius > 0:
            ax.add_patch(Circle(p, radius, facecolor="none", edgecolor="#ff7f00", linewidth=1.2))
        ax.plot([p[0]], [p[1]], "o", color="#ff7f00", markersize=4)


def default_view(d):
    b = d["bbox"]
    m = 0.02 * max(b[2] - b[0], b[3] - b[1], 1e-9)
    return (b[0] - m, b[1] - m, b[2] + m, b[3] + m)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="a .ecm.h5 file written by tiled_ecm")
    ap.add_argument("-o", "--output", help="the image to write (.png, .svg, .pdf: any matplotlib format)")
    ap.add_argument("--width", type=int, default=1200, help="image width in pixels (default 1200)")
    ap.add_argument("--view", type=float, nargs=4, metavar=("X0", "Y0", "X1", "Y1"),
                    help="the part of the world to draw, world units (default: the obstacles' box)")
    ap.add_argument("--clearance", action="store_true",
                    help="colour edges by clearance (the scale: the least clearance in view to its 98th percentile)")
    ap.add_argument("--clearance-range", type=float, nargs=2, metavar=("LO", "HI"),
                    help="with --clearance: the colour scale's ends, world units")
    ap.add_argument("--counts", action="store_true", help="print the counts read from the file as JSON")
    ap.add_argument("--route", type=float, nargs=4, metavar=("X0", "Y0", "X1", "Y1"),
                    help="also route a disk from (X0, Y0) to (X1, Y1) and draw the route and its shortest path "
                         "(needs the tiled_ecm Python module: build/python, or the folder TILED_ECM_PYTHON names)")
    ap.add_argument("--radius", type=float, default=0.0, help="with --route: the disk's radius (default 0)")
    a = ap.parse_args(argv)
    if not a.output and not a.counts:
        ap.error("nothing to do: give -o OUT.png and/or --counts")
    if a.width < 16 or a.width > 32767:
        ap.error(f"--width {a.width}: expected 16 to 32767 pixels")
    if a.clearance_range is not None and not (math.isfinite(a.clearance_range[0]) and
                                              math.isfinite(a.clearance_range[1]) and
                                              a.clearance_range[0] < a.clearance_range[1]):
        ap.error(f"--clearance-range {a.clearance_range[0]} {a.clearance_range[1]}: expected finite LO < HI")
    if a.view is not None and not all(math.isfinite(v) for v in a.view):
        ap.error("--view: expected four finite numbers")
    if a.route is not None and not all(math.isfinite(v) for v in a.route):
        ap.error("--route: expected four finite numbers")
    if not (math.isfinite(a.radius) and a.radius >= 0):
        ap.error(f"--radius {a.radius}: expected a finite number >= 0")
    if a.route is not None and not a.output:
        ap.error("--route draws into the image: give -o OUT.png")
    route = None
    if a.route is not None:
        try:
            start, goal = a.route[:2], a.route[2:]
            r, shortest = route_of(a.file, start, goal, a.radius)
        except ImportError as e:
            print(f"ecm_plot: --route needs the tiled_ecm Python module (build it, or set TILED_ECM_PYTHON to "
                  f"its folder): {e}", file=sys.stderr)
            return 2
        except (RuntimeError, ValueError) as e:
            print(f"ecm_plot: {a.file}: error: {e}", file=sys.stderr)
            return 2
        route = (r, shortest, start, goal, a.radius)
        print(f"route: {r.outcome}" + (f", length {r.length:.6g}, shortest path {len(shortest)} points"
                                       if r.found else ""))
    try:
        # --counts counts the whole file; a plot reads what its view needs.
        d = read(a.file, None if a.counts else a.view)
    except (OSError, KeyError, ValueError, IndexError, TypeError) as e:
        print(f"ecm_plot: {a.file}: error: {e}", file=sys.stderr)
        return 2
    if a.counts:
        print(json.dumps(counts(d), indent=2, sort_keys=True))
    if a.output:
        try:
            w, h = plot(d, a.output, a.width, a.view, a.clearance, clearance_range=a.clearance_range,
                        route=route)
        except (OSError, ValueError) as e:
            print(f"ecm_plot: {a.output}: error: {e}", file=sys.stderr)
            return 2 if isinstance(e, ValueError) else 1
        if not a.counts:
            print(f"{a.output}: {w} x {h} pixels")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
