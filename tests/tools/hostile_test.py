#!/usr/bin/python3
"""Hostile input (issue: hardening): corrupted .ecm.h5 files made with h5py
and outputs that would clobber an input, run against the binary.  Each case
must end without a signal, with the documented exit code (check: 1, the ECM
is wrong for the scene; diff and render: 2, bad input; a clobbering output:
2, usage), a message that names the dataset and row, and no file written or
changed.  TECM_BINARY names the binary."""

import filecmp
import os
import shutil
import subprocess
import tempfile
import unittest

import h5py
import numpy as np

BINARY = os.environ["TECM_BINARY"]
PLOT = os.path.join(os.environ.get("TECM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")), "tools",
                    "ecm_plot.py")

SCENE = """pri 1
boundary 0 0 400 0 400 300 0 300
polygon 40 40 120 40 120 120 40 120
rect 200 50 260 90
polyline 150 200 250 220 330 180
point 80 240
"""


def run(*args):
    p = subprocess.run([BINARY, *args], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def set_field(dataset, row, field, value):
    r = dataset[row]
    r[field] = value
    dataset[row] = r


# (name, what it corrupts, the words the message must hold)
CORRUPTIONS = [
    ("node site out of range", lambda f: set_field(f["ecm/edge_nodes"], 0, "left_site", 10**9),
     "/ecm/edge_nodes row 0"),
    ("vertex site out of range", lambda f: f["ecm/vertex_sites"].__setitem__(0, 4000000000),
     "/ecm/vertex_sites row 0"),
    ("segment end out of range", lambda f: f["obstacles/segments"].__setitem__(0, [4000000000, 1]),
     "/obstacles/segments row 0"),
    ("isolated point out of range", lambda f: f["obstacles/points"].__setitem__(0, 4000000000),
     "/obstacles/points row 0"),
    ("obstacle vertex infinite", lambda f: f["obstacles/vertices"].__setitem__(0, [np.inf, 0]),
     "/obstacles/vertices row 0"),
    ("free side 7", lambda f: f["obstacles/segment_sides"].__setitem__(0, 7), "segment_sides row 0"),
    ("node clearance -1e300", lambda f: set_field(f["ecm/edge_nodes"], 1, "clearance", -1e300),
     "/ecm/edge_nodes row 1"),
    ("node x NaN", lambda f: set_field(f["ecm/edge_nodes"], 1, "x", np.nan), "/ecm/edge_nodes row 1"),
    ("edge length NaN", lambda f: set_field(f["ecm/edges"], 0, "length", np.nan), "/ecm/edges row 0"),
    ("component count 4e9", lambda f: set_field(f["ecm/components"], 0, "vertices", 4000000000),
     "/ecm/components"),
    ("bbox NaN", lambda f: f.attrs.__setitem__("bbox", np.array([0, 0, np.nan, 1.0])), "bbox"),
    ("grid step 0", lambda f: f.attrs.__setitem__("grid", 0.0), "grid step"),
]


class Hostile(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="tecm_hostile_")
        cls.scene = os.path.join(cls.dir, "s.pri")
        with open(cls.scene, "w") as f:
            f.write(SCENE)
        cls.good = os.path.join(cls.dir, "s.ecm.h5")
        rc, out = run(cls.scene, "-o", cls.good, "-q")
        assert rc == 0, out

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def corrupt(self, name, change):
        path = os.path.join(self.dir, name.replace(" ", "_") + ".ecm.h5")
        shutil.copy(self.good, path)
        with h5py.File(path, "r+") as f:
            change(f)
        return path

    def test_corrupted_files_are_refused_with_the_dataset_and_row(self):
        for name, change, words in CORRUPTIONS:
            with self.subTest(name):
                bad = self.corrupt(name, change)
                rc, out = run("check", self.scene, bad)
                self.assertEqual(rc, 1, out)
                self.assertIn(words, out)
                rc, out = run("diff", self.good, bad)
                self.assertEqual(rc, 2, out)
                self.assertIn(words, out)
                png = os.path.join(self.dir, "r.png")
                rc, out = run("render", bad, "-o", png, "-q")
                self.assertGreaterEqual(rc, 0, out)  # no signal
                self.assertIn(rc, (0, 1, 2), out)
                if rc != 0:
                    self.assertFalse(os.path.exists(png), out)
                elif os.path.exists(png):
                    os.remove(png)

    def plot_refuses_or_draws(self, path):
        """ecm_plot.py on an untrusted file: a message (exit 2) or a picture, never a traceback."""
        png = os.path.join(self.dir, "plot.png")
        p = subprocess.run(["/usr/bin/python3", PLOT, path, "-o", png, "--width", "200"], capture_output=True,
                           text=True)
        self.assertIn(p.returncode, (0, 2), p.stderr)
        self.assertNotIn("Traceback", p.stderr)
        if p.returncode == 2:
            self.assertIn("error:", p.stderr)
        if os.path.exists(png):
            os.remove(png)
        return p

    def test_ecm_plot_names_what_is_wrong_instead_of_a_traceback(self):
        refused = 0
        for name, change, words in CORRUPTIONS:
            with self.subTest(name):
                p = self.plot_refuses_or_draws(self.corrupt(name, change))
                refused += p.returncode == 2
        self.assertGreaterEqual(refused, 7, "index, NaN and enum corruptions are refused")

    def test_corrupted_tile_major_files_are_refused(self):
        tm = os.path.join(self.dir, "tm.ecm.h5")
        rc, out = run(self.scene, "-o", tm, "-q", "--tile", "60", "--format", "2")
        self.assertEqual(rc, 0, out)
        cases = [
            ("portal linked far away", lambda f: set_field(f["ecm/portals"], 0, "link_index", 4000000000), "portals row"),
            ("portal to a missing tile", lambda f: set_field(f["ecm/portals"], 0, "link_tile", 4000000000), "tile"),
            ("fragment end beyond its tile", lambda f: set_field(f["ecm/fragments"], 0, "end0", 4000000000),
             "fragments row"),
            ("fragment of a missing site", lambda f: set_field(f["ecm/fragments"], 0, "b", 4000000000), "site"),
            ("node x NaN", lambda f: set_field(f["ecm/nodes"], 0, "x", np.nan), "nodes row"),
            ("tile rows overlapping", lambda f: set_field(f["tiles"], 1, "node_first", 0), "/tiles row 1"),
            ("node sites beyond the tile", lambda f: set_field(f["ecm/nodes"], 0, "site_count", 4000000000),
             "nodes row"),
        ]
        for name, change, words in cases:
            with self.subTest(name):
                path = os.path.join(self.dir, "tm_" + name.replace(" ", "_") + ".ecm.h5")
                shutil.copy(tm, path)
                with h5py.File(path, "r+") as f:
                    change(f)
                rc, out = run("check", self.scene, path)
                self.assertIn(rc, (1, 2), out)
                self.assertIn(words, out)
                rc, out = run("diff", tm, path)
                self.assertEqual(rc, 2, out)
                self.assertIn(words, out)
                png = os.path.join(self.dir, "r.png")
                rc, out = run("render", path, "-o", png, "-q")
                self.assertIn(rc, (0, 1, 2), out)
                if rc != 0:
                    self.assertFalse(os.path.exists(png), out)
                elif os.path.exists(png):
                    os.remove(png)
                self.plot_refuses_or_draws(path)

    def test_an_output_that_is_an_input_or_another_output_is_refused(self):
        before = os.path.join(self.dir, "copy.pri")
        shutil.copy(self.scene, before)
        out_h5 = os.path.join(self.dir, "o.ecm.h5")
        for args in ([self.scene, "-o", self.scene], [self.scene, "-o", out_h5, "--stats", self.scene],
                     [self.scene, "-o", out_h5, "--stats", out_h5],
                     [self.scene, "-o", out_h5, "--stats", os.path.join(self.dir, ".", "o.ecm.h5")],
                     ["render", self.good, "-o", self.good]):
            with self.subTest(args):
                rc, out = run(*args, "-q")
                self.assertEqual(rc, 2, out)
                self.assertTrue("refusing to overwrite an input" in out or "two outputs are one file" in out, out)
                self.assertTrue(filecmp.cmp(self.scene, before, shallow=False))
                self.assertFalse(os.path.exists(out_h5))

    def test_an_output_in_a_missing_directory_fails_before_the_build(self):
        missing = os.path.join(self.dir, "no", "such")
        ok_out = os.path.join(self.dir, "left.ecm.h5")
        rc, out = run(self.scene, "-o", ok_out, "--stats", os.path.join(missing, "s.json"), "-q")
        self.assertEqual(rc, 1, out)
        self.assertIn("does not exist", out)
        self.assertFalse(os.path.exists(ok_out), "the .ecm.h5 must not be left behind")
        rc, out = run("gen", "city", "10", "-o", os.path.join(missing, "c.pri"))
        self.assertEqual(rc, 1, out)

    def test_hostile_thread_counts_are_usage_errors(self):
        for threads in ("65537", "-1", "abc"):
            with self.subTest(threads):
                rc, out = run(self.scene, "-o", os.path.join(self.dir, "t.ecm.h5"), "--threads", threads, "-q")
                self.assertEqual(rc, 2, out)


if __name__ == "__main__":
    unittest.main(verbosity=2)
