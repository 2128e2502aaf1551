#!/usr/bin/python3
"""The Python module tiled_ecm (python/module.cpp) against hand-worked
answers and against the CLI (`tiled_ecm path --format json`) on the same
queries; Python threads sharing one open file; its errors; the guide's
example docs/examples/route.py.

Environment: TECM_BINARY, TECM_SOURCE_DIR, PYTHONPATH holding build/python.
"""
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import threading
import unittest

import numpy as np

import tiled_ecm

BINARY = os.environ["TECM_BINARY"]
SOURCE = os.environ["TECM_SOURCE_DIR"]
ROOM = "pri 1\nboundary 0 0 100 0 100 60 0 60\nrect 40 20 60 40\n"


def run(*args):
    r = subprocess.run([*args], capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"{args} exited {r.returncode}\n{r.stdout}\n{r.stderr}")
    return r.stdout


class Module(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        cls.room = os.path.join(d, "room.ecm.h5")
        with open(os.path.join(d, "room.pri"), "w") as f:
            f.write(ROOM)
        run(BINARY, os.path.join(d, "room.pri"), "-q", "-o", cls.room)
        cls.city = os.path.join(d, "city.ecm.h5")
        run(BINARY, "gen", "city", "30", "-q", "-o", os.path.join(d, "city.pri"))
        run(BINARY, os.path.join(d, "city.pri"), "-q", "--tile", "64", "--format", "2", "-o", cls.city)

    def bbox(self):
        import h5py
        with h5py.File(self.city, "r") as f:
            return [float(v) for v in f.attrs["bbox"]]

    def test_answers_in_a_room_are_those_worked_by_hand(self):
        ecm = tiled_ecm.open(self.room)
        n = ecm.nearest((10, 30))
        self.assertEqual(n["where"], "free")
        self.assertAlmostEqual(n["clearance"], 10, places=9)
        np.testing.assert_allclose(n["obstacle_point"], [0, 30], atol=1e-9)
        np.testing.assert_allclose(n["retracted"], [20, 30], atol=1e-9)
        self.assertEqual(ecm.nearest((50, 30))["where"], "obstacle")
        r = ecm.route((10, 30), (90, 30), 0.0)
        self.assertTrue(r.found)
        self.assertEqual(r.points.shape[1], 2)
        np.testing.assert_array_equal(r.points[0], [10, 30])
        np.testing.assert_array_equal(r.points[-1], [90, 30])
        points, length = tiled_ecm.shortest_path(r)
        self.assertAlmostEqual(length, 2 * math.sqrt(1000) + 20, places=9)
        self.assertEqual(points.shape, (4, 2))
        self.assertEqual(ecm.route((10, 30), (90, 30), 11).outcome, "start_too_close")
        # A disk of radius 1 around the square: tangents and arcs, by hand.
        d = math.sqrt(1000)
        disk = ecm.route((10, 30), (90, 30), 1.0)
        points, length = tiled_ecm.shortest_path(disk)
        self.assertAlmostEqual(length, 2 * (math.sqrt(d * d - 1) + math.atan2(10, 30) + math.asin(1 / d)) + 20,
                               places=9)
        pieces = tiled_ecm.shortest_path_pieces(disk)
        self.assertEqual([p["kind"] for p in pieces], ["segment", "arc", "segment", "arc", "segment"])
        self.assertAlmostEqual(sum(p["length"] for p in pieces), length, places=9)
        self.assertAlmostEqual(abs(pieces[1]["center"][1] - 30), 10, places=9)
        np.testing.assert_array_equal(points[0], [10, 30])
        np.testing.assert_array_equal(points[-1], [90, 30])

    def test_routes_equal_the_clis_on_the_same_queries(self):
        ecm = tiled_ecm.open(self.city)
        rng = random.Random(5)
        x0, y0, x1, y1 = self.bbox()
        lines, pairs = [], []
        for _ in range(60):
            a, b = (rng.uniform(x0, x1), rng.uniform(y0, y1)), (rng.uniform(x0, x1), rng.uniform(y0, y1))
            pairs.append((a, b))
            lines.append(f"{a[0]!r} {a[1]!r} {b[0]!r} {b[1]!r} 0.5\n")
        qfile = os.path.join(self.tmp.name, "q.txt")
        with open(qfile, "w") as f:
            f.writelines(lines)
        cli = [json.loads(l) for l in run(BINARY, "path", self.city, "--queries", qfile, "--format", "json",
                                          "-q").splitlines()]
        self.assertEqual(len(cli), len(pairs))
        found = 0
        for (a, b), want in zip(pairs, cli):
            r = ecm.route(a, b, 0.5)
            self.assertEqual(r.outcome, want["outcome"])
            if r.found:
                found += 1
                self.assertEqual(r.length, want["length"])
                np.testing.assert_array_equal(r.points, np.array(want["points"], dtype=float))
        self.assertGreater(found, 10)

    def test_threads_share_one_open_file(self):
        ecm = tiled_ecm.open(self.city)
        rng = random.Random(9)
        x0, y0, x1, y1 = self.bbox()
        pairs = [((rng.uniform(x0, x1), rng.uniform(y0, y1)), (rng.uniform(x0, x1), rng.uniform(y0, y1)))
                 for _ in range(80)]
        alone = [ecm.route(a, b, 0.25).length for a, b in pairs]
        shared = [None] * len(pairs)

        def work(t):
            for i in range(t, len(pairs), 4):
                shared[i] = ecm.route(pairs[i][0], pairs[i][1], 0.25).length

        threads = [threading.Thread(target=work, args=(t,)) for t in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.assertEqual(shared, alone)
        self.assertGreater(sum(1 for l in alone if l > 0), 10)

    def test_tile_by_tile_finds_the_same_routes(self):
        whole, tiled = tiled_ecm.open(self.city), tiled_ecm.open(self.city, tile_cache_mb=0.5)
        self.assertFalse(whole.tile_by_tile)
        self.assertTrue(tiled.tile_by_tile)
        b = self.bbox()
        rng = random.Random(7)
        found = 0
        for _ in range(40):
            a = (rng.uniform(b[0], b[2]), rng.uniform(b[1], b[3]))
            g = (rng.uniform(b[0], b[2]), rng.uniform(b[1], b[3]))
            rw, rt = whole.route(a, g, 0.5), tiled.route(a, g, 0.5)
            self.assertEqual(rw.outcome, rt.outcome)
            if rw.outcome == "found":
                found += 1
                self.assertAlmostEqual(rw.length, rt.length, delta=1e-9 * rw.length)
        self.assertGreater(found, 10)
        c = tiled.tile_cache()
        self.assertGreater(c["tiles_read"], 0)
        self.assertLessEqual(c["tiles_read"], c["tiles"])
        with self.assertRaisesRegex(ValueError, "landmarks need the whole ECM"):
            tiled_ecm.open(self.city, landmarks=8, tile_cache_mb=1)
        with self.assertRaisesRegex(ValueError, "tile_cache_mb"):
            tiled_ecm.open(self.city, tile_cache_mb=-1)

    def test_landmarks_find_the_same_routes_searching_less(self):
        plain, steered = tiled_ecm.open(self.city), tiled_ecm.open(self.city, landmarks=8)
        rng = random.Random(13)
        x0, y0, x1, y1 = self.bbox()
        before = after = found = 0
        for _ in range(60):
            a, b = (rng.uniform(x0, x1), rng.uniform(y0, y1)), (rng.uniform(x0, x1), rng.uniform(y0, y1))
            want, got = plain.route(a, b, 0.25), steered.route(a, b, 0.25)
            self.assertEqual(got.outcome, want.outcome)
            self.assertAlmostEqual(got.length, want.length, delta=1e-9 * max(1.0, want.length))
            before, after, found = before + want.searched, after + got.searched, found + got.found
        self.assertGreater(found, 10)
        self.assertLess(after, before)
        with self.assertRaisesRegex(ValueError, "landmarks 33: expected 0 to 32"):
            tiled_ecm.open(self.city, landmarks=33)

    def test_ecm_plot_draws_a_route_through_the_module(self):
        sys.path.insert(0, os.path.join(SOURCE, "tools"))
        import ecm_plot
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.image

        def colours(png):  # magenta (the route), orange (the shortest path, the disks; event points too)
            img = matplotlib.image.imread(png)[..., :3]
            magenta = (img[..., 0] > 0.7) & (img[..., 1] < 0.3) & (img[..., 2] > 0.6)
            orange = (img[..., 0] > 0.9) & (img[..., 1] > 0.35) & (img[..., 1] < 0.6) & (img[..., 2] < 0.15)
            return np.count_nonzero(magenta), np.count_nonzero(orange)

        d = self.tmp.name
        plain, routed = os.path.join(d, "plain.png"), os.path.join(d, "routed.png")
        plot = os.path.join(SOURCE, "tools", "ecm_plot.py")
        run(sys.executable, plot, self.room, "-o", plain, "--width", "300")
        out = run(sys.executable, plot, self.room, "-o", routed, "--width", "300", "--route", "10", "30", "90", "30",
                  "--radius", "1")
        want = tiled_ecm.open(self.room).route((10, 30), (90, 30), 1.0)
        self.assertIn(f"route: found, length {want.length:.6g}", out)
        (m0, o0), (m1, o1) = colours(plain), colours(routed)
        self.assertEqual(m0, 0)
        self.assertGreater(m1, 50, "the route is drawn")
        self.assertGreater(o1, o0 + 100, "the shortest path and the disks are drawn")
        out = run(sys.executable, plot, self.room, "-o", routed, "--route", "50", "30", "90", "30")
        self.assertIn("route: start_not_free", out)
        # Without the module: one line that says what is missing, exit 2.
        saved = sys.modules.get("tiled_ecm")
        sys.modules["tiled_ecm"] = None
        try:
            self.assertEqual(ecm_plot.main([self.room, "-o", routed, "--route", "10", "30", "90", "30"]), 2)
        finally:
            sys.modules["tiled_ecm"] = saved
        r = subprocess.run([sys.executable, plot, self.room, "--counts", "--route", "10", "30", "90", "30"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("give -o", r.stderr)

    def test_errors_are_python_exceptions_with_the_reason(self):
        with self.assertRaisesRegex(RuntimeError, "no such file"):
            tiled_ecm.open(os.path.join(self.tmp.name, "missing.ecm.h5"))
        ecm = tiled_ecm.open(self.room)
        with self.assertRaises(ValueError):
            ecm.nearest((1,))
        with self.assertRaises(ValueError):
            ecm.route((10, 30), (90, 30), -1)
        with self.assertRaisesRegex(ValueError, "no shortest path"):
            tiled_ecm.shortest_path(ecm.route((50, 30), (90, 30)))

    def test_the_guides_example(self):
        out = run(sys.executable, os.path.join(SOURCE, "docs", "examples", "route.py"), self.room, "10", "30", "90",
                  "30").splitlines()
        self.assertEqual(out[0], "start: free, 10 from the nearest obstacle")
        self.assertTrue(out[1].startswith("route: 105.912 long"), out[1])
        self.assertEqual(out[2], "shortest path: 83.2456 long, bending at 2 obstacle corners")


if __name__ == "__main__":
    unittest.main(verbosity=2)
