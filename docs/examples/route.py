#!/usr/bin/python3
"""Routes for an agent from Python with the tiled_ecm module (build/python/):

    PYTHONPATH=build/python /usr/bin/python3 docs/examples/route.py level.ecm.h5 X0 Y0 X1 Y1 [RADIUS]

Prints where the start is, the route for a disk of the radius along the ECM,
and the shortest path for that disk in the route's corridor (radius 0: a
polyline bending at obstacle corners; a disk: with arcs around them).
"""
import sys

import tiled_ecm


def main(argv):
    if len(argv) not in (5, 6):
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    x0, y0, x1, y1 = (float(v) for v in argv[1:5])
    radius = float(argv[5]) if len(argv) == 6 else 0.0
    ecm = tiled_ecm.open(argv[0])
    start = ecm.nearest((x0, y0))
    print(f"start: {start['where']}, {start['clearance']:.6g} from the nearest obstacle")
    route = ecm.route((x0, y0), (x1, y1), radius)
    if not route.found:
        print(f"no route: {route.outcome}")
        return 0
    print(f"route: {route.length:.6g} long, {len(route.points)} points, {len(route.edges)} ECM edges")
    points, length = tiled_ecm.shortest_path(route)
    if radius == 0:
        print(f"shortest path: {length:.6g} long, bending at {len(points) - 2} obstacle corners")
    else:
        arcs = [p for p in tiled_ecm.shortest_path_pieces(route) if p["kind"] == "arc"]
        print(f"shortest path for the disk: {length:.6g} long, {len(arcs)} arcs around obstacle corners")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
