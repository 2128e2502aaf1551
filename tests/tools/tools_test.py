#!/usr/bin/python3
"""The Python side of the file: --stats JSON against the HDF5 file (read with
h5py, independently of the C++ reader), tools/ecm_plot.py's counts and image,
and render's SVG parsed as XML.  Run by CTest with Debian's /usr/bin/python3;
TECM_BINARY and TECM_SOURCE_DIR name the binary and the source tree."""

import json
import os
import struct
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import h5py
import numpy as np

BINARY = os.environ["TECM_BINARY"]
SOURCE = os.environ["TECM_SOURCE_DIR"]
PLOT = os.path.join(SOURCE, "tools", "ecm_plot.py")

# A scene with every kind of site: polygons, a hole, thin walls, point obstacles.
SCENE = """pri 1
boundary 0 0 400 0 400 300 0 300
polygon 40 40 120 40 120 120 40 120
hole 60 60 100 60 100 100 60 100
rect 200 50 260 90
polyline 150 200 250 220 330 180
segment 300 40 360 100
point 80 240
point 350 250
circle 300 150 20 12
"""

STATS_KEYS = {
    "format", "version", "scene", "normalization", "grid", "sites", "build", "tiles", "seconds", "memory", "ecm"}


def run(*args, check=True):
    r = subprocess.run([*args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"{args} exited {r.returncode}\n{r.stdout}\n{r.stderr}")
    return r


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    return struct.unpack(">II", head[16:24])


class Tools(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        cls.scene = os.path.join(d, "level.pri")
        with open(cls.scene, "w") as f:
            f.write(SCENE)
        cls.ecm = os.path.join(d, "level.ecm.h5")
        cls.stats_path = os.path.join(d, "level.json")
        run(BINARY, cls.scene, "-q", "--tile", "64", "--threads", "2", "--stats", cls.stats_path)
        with open(cls.stats_path) as f:
            cls.stats = json.load(f)
        cls.h5 = h5py.File(cls.ecm, "r")

    @classmethod
    def tearDownClass(cls):
        cls.h5.close()
        cls.tmp.cleanup()

    def test_stats_has_the_documented_keys(self):
        s = self.stats
        self.assertEqual(set(s), STATS_KEYS)
        self.assertEqual(s["format"], "tiled_ecm build stats")
        self.assertEqual(s["version"], 1)
        self.assertEqual(s["build"]["backend"], "boost")
        self.assertEqual(s["build"]["threads"], 2)
        self.assertEqual(s["build"]["tile"], 64)
        self.assertEqual(s["scene"]["file"], self.scene)
        prim = s["scene"]["primitives"]
        self.assertEqual((prim["boundary"], prim["polygon"], prim["hole"], prim["rect"], prim["polyline"],
                          prim["segment"], prim["point"], prim["circle"]), (1, 1, 1, 1, 1, 1, 2, 1))
        for k in ("read", "normalize", "tiles", "merge", "ecm", "write", "total"):
            self.assertGreaterEqual(s["seconds"][k], 0, k)
        self.assertGreater(s["memory"]["peak_rss_mib"], 1)

    def test_stats_counts_equal_the_hdf5_file(self):
        s, f = self.stats, self.h5
        self.assertEqual(s["ecm"]["vertices"], len(f["/ecm/vertices"]))
        self.assertEqual(s["ecm"]["edges"], len(f["/ecm/edges"]))
        self.assertEqual(s["ecm"]["nodes"], len(f["/ecm/edge_nodes"]))
        self.assertEqual(s["ecm"]["vertex_sites"], len(f["/ecm/vertex_sites"]))
        self.assertEqual(s["ecm"]["components"], len(f["/ecm/components"]))
        self.assertEqual(s["ecm"]["event_points"], int(f["/ecm"].attrs["event_points"]))
        self.assertEqual(s["sites"]["points"], len(f["/obstacles/vertices"]))
        self.assertEqual(s["sites"]["segments"], len(f["/obstacles/segments"]))
        self.assertEqual(s["sites"]["point_obstacles"], len(f["/obstacles/points"]))
        self.assertEqual(s["sites"]["point_obstacles"], 2)
        self.assertEqual(s["sites"]["thin_wall_segments"], int(np.count_nonzero(f["/obstacles/segment_sides"][...] == 2)))
        self.assertGreater(s["sites"]["thin_wall_segments"], 0)
        tiles = f["/tiles"][...]
        t = s["tiles"]
        self.assertEqual(t["count"], len(tiles))
        self.assertEqual(t["count"], s["build"]["tiles_x"] * s["build"]["tiles_y"])
        self.assertGreater(t["count"], 4)
        for key in ("sites", "nodes", "iterations"):
            col = np.sort(tiles[key])
            self.assertEqual((t[key]["min"], t[key]["median"], t[key]["max"]),
                             (int(col[0]), int(col[len(col) // 2]), int(col[-1])), key)
        self.assertEqual(t["grown"], int(np.count_nonzero(tiles["iterations"] > 1)))
        self.assertEqual(s["grid"]["step"], float(f.attrs["grid"]))
        self.assertEqual(s["build"]["halo"], float(f.attrs["overlap"]))
        # Interior nodes are the event points.
        edges = f["/ecm/edges"][...]
        self.assertEqual(int(np.sum(edges["node_count"].astype(np.int64) - 2)), s["ecm"]["event_points"])

    def test_stats_of_a_scene_whose_name_is_not_utf8_still_parse(self):
        d = os.fsencode(self.tmp.name)
        scene = os.path.join(d, b"caf\xe9 \xc3\xa9.pri")  # Latin-1 e-acute, then a real UTF-8 one
        with open(scene, "w") as f:
            f.write("rect 0 0 10 10\nrect 20 0 30 10\n")
        stats = os.path.join(d, b"latin1.json")
        r = subprocess.run([os.fsencode(BINARY), scene, b"-q", b"--stats", stats], capture_output=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(stats, encoding="utf-8") as f:
            s = json.load(f)
        self.assertTrue(s["scene"]["file"].endswith("caf\ufffd \u00e9.pri"), s["scene"]["file"])

    def test_ecm_plot_reads_the_counts_and_writes_the_image(self):
        out = os.path.join(self.tmp.name, "plot.png")
        r = run(PLOT, self.ecm, "-o", out, "--width", "640", "--counts")
        c = json.loads(r.stdout)
        f = self.h5
        self.assertEqual(c["vertices"], len(f["/ecm/vertices"]))
        self.assertEqual(c["edges"], self.stats["ecm"]["edges"])
        self.assertEqual(c["nodes"], self.stats["ecm"]["nodes"])
        self.assertEqual(c["event_points"], self.stats["ecm"]["event_points"])
        self.assertEqual(c["components"], self.stats["ecm"]["components"])
        self.assertEqual(c["segments"], self.stats["sites"]["segments"])
        self.assertEqual(c["point_obstacles"], 2)
        self.assertEqual(c["tiles"], self.stats["tiles"]["count"])
        bbox = f.attrs["bbox"]
        w, h = png_size(out)
        self.assertEqual(w, 640)
        m = 0.02 * max(bbox[2] - bbox[0], bbox[3] - bbox[1])  # the default view's margin
        self.assertEqual(h, round(640 * (bbox[3] - bbox[1] + 2 * m) / (bbox[2] - bbox[0] + 2 * m)))
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.image
        img = matplotlib.image.imread(out)[..., :3]
        blue = (img[..., 2] > 0.6) & (img[..., 0] < 0.3)
        red = (img[..., 0] > 0.6) & (img[..., 1] < 0.3) & (img[..., 2] < 0.3)
        self.assertGreater(np.count_nonzero(blue), 500, "ECM edges drawn")
        self.assertGreater(np.count_nonzero(red), 20, "vertices marked")

    def test_ecm_plot_fills_obstacles_and_leaves_holes_free(self):
        # One pixel per world unit; the image's row r is y = 320 - r.
        out = os.path.join(self.tmp.name, "filled.png")
        run(PLOT, self.ecm, "-o", out, "--view", "-20", "-20", "420", "320", "--width", "440")
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.image
        img = matplotlib.image.imread(out)[..., :3]
        self.assertEqual(img.shape[:2], (340, 440))

        def at(x, y):
            return img[320 - y, x + 20]

        obstacle, free = np.array([0.36, 0.36, 0.40]), np.array([1.0, 1.0, 1.0])
        for x, y, want, what in ((50, 50, obstacle, "the polygon around its hole"),
                                 (78, 64, free, "the hole inside the polygon"),
                                 (230, 70, obstacle, "the rect"),
                                 (300, 150, obstacle, "the circle"),
                                 (-10, -10, obstacle, "outside the boundary"),
                                 (410, 310, obstacle, "outside the boundary's far corner")):
            self.assertLess(np.abs(at(x, y) - want).max(), 0.03, f"({x}, {y}), {what}: {at(x, y)}")
        self.assertGreater(np.abs(at(10, 150) - obstacle).max(), 0.3, "free space is not filled")

    def test_render_draws_a_route_from_path_json(self):
        d = self.tmp.name
        route = os.path.join(d, "route.json")
        r = run(BINARY, "path", self.ecm, "--from", "20", "20", "--to", "380", "280", "--format", "json", "--shortest")
        with open(route, "w") as f:
            f.write(r.stdout)
        j = json.loads(r.stdout)
        self.assertEqual(j["outcome"], "found")
        self.assertGreater(len(j["corridor"]), 3)
        self.assertLessEqual(j["shortest_length"], j["length"])
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.image

        def magenta_orange(png):
            img = matplotlib.image.imread(png)[..., :3]
            magenta = (img[..., 0] > 0.7) & (img[..., 1] < 0.3) & (img[..., 2] > 0.6)
            orange = (img[..., 0] > 0.9) & (img[..., 1] > 0.35) & (img[..., 1] < 0.6) & (img[..., 2] < 0.15)
            return np.count_nonzero(magenta), np.count_nonzero(orange)

        # GeoJSON: the same route as a LineString, the shortest path, the ends as Points.
        g = json.loads(run(BINARY, "path", self.ecm, "--from", "20", "20", "--to", "380", "280", "--format", "geojson",
                           "--shortest").stdout)
        self.assertEqual(g["type"], "FeatureCollection")
        kinds = {f["properties"]["kind"]: f for f in g["features"]}
        self.assertEqual(kinds["route"]["geometry"]["coordinates"], j["points"])
        self.assertEqual(kinds["route"]["properties"]["length"], j["length"])
        self.assertEqual(kinds["shortest"]["geometry"]["coordinates"], j["shortest_points"])
        self.assertEqual(kinds["start"]["geometry"], {"type": "Point", "coordinates": [20, 20]})
        self.assertEqual(kinds["goal"]["geometry"]["coordinates"], [380, 280])
        g = json.loads(run(BINARY, "path", self.ecm, "--from", "50", "50", "--to", "380", "280", "--format",
                           "geojson").stdout)
        self.assertEqual([f["properties"]["outcome"] for f in g["features"]], ["start_not_free"])
        self.assertIsNone(g["features"][0]["geometry"])
        with_path, without = os.path.join(d, "with.png"), os.path.join(d, "without.png")
        run(BINARY, "render", self.ecm, "-o", with_path, "--width", "400", "--path", route, "-q")
        run(BINARY, "render", self.ecm, "-o", without, "--width", "400", "-q")
        m, o = magenta_orange(with_path)
        self.assertGreater(m, 100, "the route is drawn")
        self.assertGreater(o, 100, "the shortest path is drawn")
        self.assertEqual(magenta_orange(without)[0], 0)
        # A route that was not found, and what is not a route: exit 2 naming the file, no image.
        bad = os.path.join(d, "bad.json")
        for text, what in (('{"outcome": "no_path"}\n', "nothing to draw"), ("not json\n", "expected a JSON object"),
                           ('{"outcome": "found", "points": [[1, "x"]]}\n', "finite numbers")):
            with open(bad, "w") as f:
                f.write(text)
            out = os.path.join(d, "bad.png")
            r = run(BINARY, "render", self.ecm, "-o", out, "--path", bad, check=False)
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn("bad.json:1: error:", r.stderr)
            self.assertIn(what, r.stderr)
            self.assertFalse(os.path.exists(out))

    def test_ecm_plot_clearance_scale_is_renders(self):
        sys.path.insert(0, os.path.join(SOURCE, "tools"))
        import ecm_plot
        pts = np.array([[x, 0.5] for x in range(100)] + [[500.0, 0.5]], dtype=float)
        c = np.array(list(range(100)) + [1000], dtype=float)
        # The point at x = 500 is out of view: the scale is the least to the 98th percentile of the rest.
        self.assertEqual(ecm_plot.clearance_scale(pts, c, (0, 0, 100, 1)), (0.0, 98.0, True))
        self.assertEqual(ecm_plot.clearance_scale(pts[:50], c[:50], (0, 0, 100, 1)), (0.0, 49.0, False))
        out = os.path.join(self.tmp.name, "clear.png")
        for bad_range in (["5", "1"], ["0", "nan"]):
            r = run(PLOT, self.ecm, "-o", out, "--clearance", "--clearance-range", *bad_range, check=False)
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn("--clearance-range", r.stderr)
        run(PLOT, self.ecm, "-o", out, "--clearance", "--clearance-range", "0", "10", "--width", "200")
        self.assertEqual(png_size(out)[0], 200)

    def test_ecm_plot_reads_the_tiles_of_its_view_alone(self):
        sys.path.insert(0, os.path.join(SOURCE, "tools"))
        import ecm_plot
        tm = os.path.join(self.tmp.name, "view2.ecm.h5")
        run(BINARY, self.scene, "-q", "--tile", "60", "--format", "2", "-o", tm)
        full = ecm_plot.read(tm)
        view = (0, 0, 200, 150)
        part = ecm_plot.read(tm, view)
        self.assertLess(len(part["tiles"]), len(full["tiles"]) / 2)
        self.assertLess(len(part["fragments"]), len(full["fragments"]))

        def ends(d):
            a, b = ecm_plot.fragment_ends(d)
            return a, b, {(float(p["x"]), float(p["y"]), float(q["x"]), float(q["y"])) for p, q in zip(a, b)}

        fa, fb, every = ends(full)
        _, _, read = ends(part)
        inside = [(float(p["x"]), float(p["y"]), float(q["x"]), float(q["y"])) for p, q in zip(fa, fb)
                  if view[0] <= p["x"] <= view[2] and view[1] <= p["y"] <= view[3]]
        self.assertGreater(len(inside), 10)
        self.assertTrue(read <= every, "the view's fragments are the file's, their ends found the same")
        self.assertEqual([f for f in inside if f not in read], [], "every fragment starting in view is read")

    def test_a_tile_major_file_read_with_h5py_has_the_same_ecm(self):
        # The tile-major file's rows, read here with h5py alone: the nodes of
        # degree 2 are the format 1 file's event points, the others its
        # vertices; every index is in its tile's range; every seam portal's
        # partner links back at the same position.
        d = self.tmp.name
        tm = os.path.join(d, "level2.ecm.h5")
        stats = os.path.join(d, "level2.json")
        run(BINARY, self.scene, "-q", "--tile", "60", "--format", "2", "-o", tm, "--stats", stats)
        with open(stats) as f:
            s = json.load(f)
        self.assertEqual(s["build"]["format"], 2)
        self.assertNotIn("ecm", s)
        with h5py.File(tm, "r") as f:
            self.assertEqual(int(f.attrs["format_version"]), 2)
            nodes, frags, portals, tiles = (f["/ecm/nodes"][...], f["/ecm/fragments"][...], f["/ecm/portals"][...],
                                            f["/tiles"][...])
        self.assertEqual(len(tiles), s["tiles"]["count"])
        self.assertGreater(len(tiles), 4)
        self.assertEqual(np.count_nonzero(nodes["degree"] != 2), len(self.h5["/ecm/vertices"]))
        self.assertEqual(np.count_nonzero(nodes["degree"] == 2), self.h5["/ecm"].attrs["event_points"])
        self.assertEqual(s["tile_major"]["nodes"], len(nodes))
        self.assertEqual(s["tile_major"]["portals"], len(portals))
        self.assertEqual(int(tiles["node_count"].sum()), len(nodes))
        self.assertEqual(int(tiles["fragment_count"].sum()), len(frags))
        first = tiles["portal_first"].astype(np.int64)
        seams = 0
        for t, row in enumerate(tiles):
            for k in range(int(row["portal_count"])):
                p = portals[first[t] + k]
                self.assertLess(p["fragment"], row["fragment_count"])
                if p["kind"] == 1:
                    seams += 1
                    q = portals[first[p["link_tile"]] + p["link_index"]]
                    self.assertEqual((q["link_tile"], q["link_index"]), (t, k))
                    self.assertEqual((q["x"], q["y"]), (p["x"], p["y"]))
        self.assertEqual(seams, 2 * s["tiles"]["seam_points"])
        out = os.path.join(d, "plot2.png")
        c = json.loads(run(PLOT, tm, "-o", out, "--width", "300", "--counts").stdout)
        self.assertEqual(c["vertices"], len(self.h5["/ecm/vertices"]))
        self.assertEqual(c["fragments"], len(frags))
        self.assertEqual(png_size(out)[0], 300)
        # The guide's example reads one tile alone: the one holding (210, 70).
        out = run(os.path.join(SOURCE, "docs", "examples", "read_tile.py"), tm, "210", "70").stdout.splitlines()
        nx = int(tiles.shape[0] and h5py.File(tm, "r").attrs["tiles"][0])
        holder = [i for i, row in enumerate(tiles) if row["core"][0] <= 210 < row["core"][2] and
                  row["core"][1] <= 70 < row["core"][3]]
        self.assertEqual(len(holder), 1)
        row = tiles[holder[0]]
        lo, hi = int(row["node_first"]), int(row["node_first"] + row["node_count"])
        self.assertEqual(out[0], f"tile ({holder[0] % nx}, {holder[0] // nx}) of {nx} x {len(tiles) // nx}: "
                                 f"{hi - lo} nodes, {np.count_nonzero(nodes['degree'][lo:hi] != 2)} ECM vertices, "
                                 f"{int(row['fragment_count'])} fragments, {int(row['portal_count'])} portals")
        # The C++ reader joins it into the format 1 ECM: diff says so.
        r = run(BINARY, "diff", self.ecm, tm)
        self.assertIn("same ECM", r.stdout)
        # The C++ example walks its whole edges tile by tile (io/ecm_edges.h): the format 1 file's edges.
        cpp = run(os.environ["TECM_READ_EXAMPLE"], tm, "3").stdout.splitlines()
        edges = self.h5["/ecm/edges"][...]
        self.assertEqual(cpp[-2], f"radius 3: {np.count_nonzero(edges['min_clearance'] >= 3)} edges, streamed edge by edge")

    def test_another_programs_hdf5_file_is_one_clear_error(self):
        # h5py writes str attributes as variable-length strings.
        d = self.tmp.name
        for name, attrs in (("vlen", {"format": "tiled_ecm", "format_version": 1}),
                            ("other", {"format": "netcdf"}), ("bare", {"x": 1})):
            path = os.path.join(d, name + ".h5")
            with h5py.File(path, "w") as f:
                for k, v in attrs.items():
                    f.attrs[k] = v
            for cmd in (["check", self.scene, path], ["diff", path, self.ecm], ["render", path, "-o",
                                                                               os.path.join(d, "x.png")]):
                r = run(BINARY, *cmd, check=False)
                self.assertEqual(r.returncode, 2, (name, cmd, r.stderr))
                self.assertNotIn("cannot read attribute", r.stderr)
                if name != "vlen":
                    self.assertIn("not a tiled_ecm file", r.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "x.png")))

    def test_ecm_plot_refuses_what_is_not_an_ecm(self):
        r = run(PLOT, self.scene, "--counts", check=False)
        self.assertEqual(r.returncode, 2)
        self.assertIn(self.scene + ": error:", r.stderr)
        r = run(PLOT, self.ecm, check=False)
        self.assertEqual(r.returncode, 2)
        self.assertIn("nothing to do", r.stderr)

    def test_the_guides_cpp_and_python_examples_agree(self):
        cpp = run(os.environ["TECM_READ_EXAMPLE"], self.ecm, "3").stdout.splitlines()
        py = run(os.path.join(SOURCE, "docs", "examples", "read_ecm.py"), self.ecm, "3").stdout.splitlines()
        self.assertEqual(cpp[0], py[0])
        self.assertEqual(cpp[0], f"{self.stats['ecm']['vertices']} vertices, {self.stats['ecm']['edges']} edges, "
                                 f"{self.stats['ecm']['nodes']} nodes")
        self.assertEqual(cpp[1], py[1])
        self.assertEqual(cpp[-1], py[-1] + ", streamed")
        edges = self.h5["/ecm/edges"][...]
        self.assertIn(f"radius 3: {np.count_nonzero(edges['min_clearance'] >= 3)} edges", cpp[1])
        self.assertEqual(cpp[-2], f"radius 3: {np.count_nonzero(edges['min_clearance'] >= 3)} edges, streamed edge by edge")

    def test_render_svg_is_valid_xml_of_the_requested_size(self):
        out = os.path.join(self.tmp.name, "level.svg")
        run(BINARY, "render", self.ecm, "-o", out, "--width", "500", "--view", "0", "0", "400", "300", "-q")
        root = ET.parse(out).getroot()
        self.assertTrue(root.tag.endswith("svg"), root.tag)
        self.assertEqual(root.get("width"), "500px")
        self.assertEqual(root.get("height"), "375px")
        paths = [e for e in root.iter() if e.tag.endswith("path")]
        self.assertGreater(len(paths), 3)
        self.assertTrue(any("stroke:rgb(0%,33%,86%)" in (p.get("style") or "") for p in paths), "ECM edges stroked")
        self.assertGreater(sum(len(p.get("d") or "") for p in paths), 5000)


if __name__ == "__main__":
    unittest.main(verbosity=2)
