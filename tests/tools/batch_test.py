#!/usr/bin/python3
"""The batch command (docs/BATCH.md) on a folder of generated levels with one
corrupt and one unreadable: the good ones build and the bad ones are
reported (exit 1, no output, no temporary left); a second run skips every
good level, and rebuilds one whose scene changed by a byte; --force rebuilds
all; the JSON and CSV reports' rows match the files as h5py reads them; a
manifest gives a level options of its own; --fail-fast stops; --check
checks.  Also the import command and OBJ / GeoJSON inputs given to build
directly.  TECM_BINARY names the binary."""

import csv
import glob
import json
import os
import resource
import subprocess
import tempfile
import unittest

import h5py

BINARY = os.environ["TECM_BINARY"]


def run(*args, cwd=None):
    p = subprocess.run([BINARY, *args], capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


def ok(*args, cwd=None):
    rc, out, err = run(*args, cwd=cwd)
    if rc != 0:
        raise AssertionError(f"{args} exited {rc}\n{out}\n{err}")
    return out


def text(attr):
    return attr.decode() if isinstance(attr, bytes) else str(attr)


def rows(report):
    with open(report) as f:
        return {r["level"]: r for r in json.load(f)["levels"]}


class Batch(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name
        self.levels = os.path.join(self.d, "levels")
        os.makedirs(os.path.join(self.levels, "act2"))
        self.good = ["a.pri", "b.pri", "act2/c.pri", "act2/d.pri"]
        for i, name in enumerate(self.good):
            family, size = [("city", "300"), ("random", "300"), ("plaza", "1536"), ("overlap", "300")][i]
            ok("gen", family, size, "--seed", str(i + 1), "-q", "-o", os.path.join(self.levels, name))
        with open(os.path.join(self.levels, "corrupt.pri"), "w") as f:
            f.write("pri 1\nrect 0 0 10 10\npolygon 1 2 3\n")  # an odd number of coordinates
        os.symlink("nowhere.pri", os.path.join(self.levels, "unreadable.pri"))  # unreadable, even for root
        with open(os.path.join(self.levels, "notes.txt"), "w") as f:
            f.write("not a level\n")
        self.out = os.path.join(self.d, "out")

    def tearDown(self):
        self.tmp.cleanup()

    def batch(self, *extra):
        return run("batch", self.levels, "-o", self.out, "--threads", "2", *extra)

    def test_good_levels_build_bad_ones_are_reported_and_leave_nothing(self):
        report = os.path.join(self.d, "r.json")
        rc, out, err = self.batch("--report", report)
        self.assertEqual(rc, 1, out + err)
        self.assertIn("corrupt.pri:3", out)  # the file and line of what is wrong
        self.assertIn("unreadable.pri", out)
        self.assertIn("6 levels: 4 built, 0 skipped (unchanged), 2 failed", out)
        self.assertIn("2 of 6 levels failed", err)
        made = sorted(os.path.relpath(p, self.out) for p in glob.glob(os.path.join(self.out, "**", "*"),
                                                                       recursive=True) if os.path.isfile(p))
        self.assertEqual(made, sorted(n[:-4] + ".ecm.h5" for n in self.good))  # no partial file, no temporary
        r = rows(report)
        self.assertEqual(len(r), 6)
        self.assertEqual(r["corrupt.pri"]["status"], "failed")
        self.assertEqual(r["unreadable.pri"]["status"], "failed")
        self.assertIsNone(r["corrupt.pri"]["vertices"])
        for name in self.good:
            row = r[name]
            self.assertEqual(row["status"], "built")
            with h5py.File(row["output"], "r") as f:
                self.assertEqual(row["vertices"], f["ecm/vertices"].shape[0])
                self.assertEqual(row["sites"], f["obstacles/segments"].shape[0] + f["obstacles/vertices"].shape[0])
                self.assertEqual(text(f.attrs["scene_hash"]), row["scene_hash"])
                self.assertIn("format=1 tile=auto", text(f.attrs["build_options"]))
            self.assertEqual(os.path.realpath(row["output"]),
                             os.path.realpath(os.path.join(self.out, name[:-4] + ".ecm.h5")))

    def test_a_second_run_skips_what_is_unchanged_and_force_rebuilds(self):
        self.batch()
        outputs = {n: os.path.join(self.out, n[:-4] + ".ecm.h5") for n in self.good}
        mtimes = {n: os.stat(p).st_mtime_ns for n, p in outputs.items()}
        report = os.path.join(self.d, "r2.json")
        rc, out, _ = self.batch("--report", report)
        self.assertEqual(rc, 1)
        r = rows(report)
        for n in self.good:
            self.assertEqual(r[n]["status"], "skipped")
            self.assertEqual(os.stat(outputs[n]).st_mtime_ns, mtimes[n])
        # One byte more in one scene: that level alone is rebuilt.
        with open(os.path.join(self.levels, "b.pri"), "a") as f:
            f.write("#")
        self.batch("--report", report)
        r = rows(report)
        self.assertEqual(r["b.pri"]["status"], "built")
        self.assertEqual([n for n in self.good if r[n]["status"] == "built"], ["b.pri"])
        # Other options that change the file: rebuilt; --force: all rebuilt.
        self.batch("--report", report, "--tile", "0")
        self.assertTrue(all(rows(report)[n]["status"] == "built" for n in self.good))
        self.batch("--report", report, "--tile", "0")
        self.assertTrue(all(rows(report)[n]["status"] == "skipped" for n in self.good))
        self.batch("--report", report, "--tile", "0", "--force")
        self.assertTrue(all(rows(report)[n]["status"] == "built" for n in self.good))

    def test_dry_run_says_what_would_be_built_and_writes_nothing(self):
        report = os.path.join(self.d, "r.json")
        rc, out, _ = self.batch("--dry-run", "--report", report)
        self.assertEqual(rc, 1)  # the unreadable level fails here too
        self.assertFalse(os.path.exists(self.out) and os.listdir(self.out))
        r = rows(report)
        self.assertEqual({r[n]["status"] for n in self.good}, {"to build"})
        self.assertIn("6 levels: 5 to build, 0 up to date, 1 failed", out)  # the corrupt one is not read
        self.batch()
        with open(os.path.join(self.levels, "b.pri"), "a") as f:
            f.write("#")
        self.batch("--dry-run", "--report", report)
        r = rows(report)
        self.assertEqual([n for n in self.good if r[n]["status"] == "to build"], ["b.pri"])
        self.assertEqual(r["a.pri"]["status"], "skipped")

    def test_a_damaged_output_is_rebuilt_not_trusted(self):
        self.batch()
        target = os.path.join(self.out, "a.ecm.h5")
        with open(target, "r+b") as f:
            f.truncate(100)
        report = os.path.join(self.d, "r.json")
        self.batch("--report", report)
        self.assertEqual(rows(report)["a.pri"]["status"], "built")
        ok("check", os.path.join(self.levels, "a.pri"), target, "-q")

    def test_the_csv_report_has_the_same_rows(self):
        report = os.path.join(self.d, "r.csv")
        self.batch("--report", report)
        with open(report) as f:
            r = {row["level"]: row for row in csv.DictReader(f)}
        self.assertEqual(set(r), set(self.good) | {"corrupt.pri", "unreadable.pri"})
        for n in self.good:
            with h5py.File(r[n]["output"], "r") as f:
                self.assertEqual(int(r[n]["vertices"]), f["ecm/vertices"].shape[0])
        self.assertIn("corrupt.pri:3", r["corrupt.pri"]["message"])
        rc, out, err = self.batch("--report", os.path.join(self.d, "r.txt"))
        self.assertEqual(rc, 2)
        self.assertIn(".json or .csv", err)

    def test_fail_fast_stops_and_check_checks(self):
        # The largest level runs first, and fails at its last line.
        with open(os.path.join(self.levels, "big.pri"), "w") as f:
            f.write("".join(f"rect {i} 0 {i + 0.5} 1\n" for i in range(20000)) + "rect 1 2 3\n")
        rc, out, _ = run("batch", self.levels, "-o", self.out, "--threads", "1", "--fail-fast")
        self.assertEqual(rc, 1)
        self.assertIn("big.pri:20001", out)
        self.assertIn("7 levels: 0 built, 0 skipped (unchanged), 1 failed, 6 not run (--fail-fast)", out)
        os.remove(os.path.join(self.levels, "big.pri"))
        os.remove(os.path.join(self.levels, "corrupt.pri"))
        os.remove(os.path.join(self.levels, "unreadable.pri"))
        report = os.path.join(self.d, "r.json")
        rc, out, err = self.batch("--check", "--force", "--format", "2", "--report", report)
        self.assertEqual(rc, 0, out + err)
        for n in self.good:
            self.assertTrue(rows(report)[n]["checked"])
            with h5py.File(os.path.join(self.out, n[:-4] + ".ecm.h5"), "r") as f:
                self.assertEqual(int(f.attrs["format_version"]), 2)

    @unittest.skipIf(os.environ.get("TECM_SANITIZED"), "the sanitizers reserve more address space than the limit")
    def test_a_level_out_of_memory_fails_alone(self):
        # Eight circles of 2^20 corners each: a few lines that need gigabytes.
        with open(os.path.join(self.levels, "huge.pri"), "w") as f:
            f.write("pri 1\n" + "".join(f"circle {30 * i} 0 10 1048576\n" for i in range(8)))
        limit = 400 << 20

        def cap():
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        p = subprocess.run([BINARY, "batch", self.levels, "-o", self.out, "--threads", "2",
                            "--report", os.path.join(self.d, "r.json")], capture_output=True, text=True,
                           preexec_fn=cap)
        self.assertEqual(p.returncode, 1, p.stdout + p.stderr)
        r = rows(os.path.join(self.d, "r.json"))
        self.assertEqual(r["huge.pri"]["status"], "failed")
        self.assertIn("out of memory", r["huge.pri"]["message"])
        self.assertFalse(os.path.exists(os.path.join(self.out, "huge.ecm.h5")))
        for n in self.good:
            self.assertEqual(r[n]["status"], "built")
        self.assertEqual([f for f in os.listdir(self.out) if ".tmp." in f], [])

    def test_a_manifest_gives_levels_options_of_their_own(self):
        manifest = os.path.join(self.levels, "levels.txt")
        with open(manifest, "w") as f:
            f.write("# the studio's list\n a.pri --tile 64\nact2/c.pri   # defaults\n\n")
        report = os.path.join(self.d, "r.json")
        ok("batch", "--manifest", manifest, "-o", self.out, "--report", report)
        r = rows(report)
        self.assertEqual(sorted(r), ["a.pri", "act2/c.pri"])
        with h5py.File(os.path.join(self.out, "a.ecm.h5"), "r") as f:
            self.assertEqual(float(f.attrs["tile"]), 64)
            self.assertIn("tile=64", text(f.attrs["build_options"]))
        with open(manifest, "w") as f:
            f.write("a.pri --tile -3\n")
        rc, out, err = run("batch", "--manifest", manifest, "-o", self.out)
        self.assertEqual(rc, 2)
        self.assertIn("levels.txt:1", err)
        with open(manifest, "w") as f:
            f.write("a.pri\n./a.pri\n")
        rc, out, err = run("batch", "--manifest", manifest, "-o", self.out)
        self.assertEqual(rc, 2)
        self.assertIn("would both be written to", err)

    def test_usage_errors(self):
        rc, _, err = run("batch", "-o", self.out)
        self.assertEqual(rc, 2)
        self.assertIn("no levels", err)
        empty = os.path.join(self.d, "empty")
        os.makedirs(empty)
        rc, _, err = run("batch", empty, "-o", self.out)
        self.assertEqual(rc, 2)
        self.assertIn("no levels found", err)
        afile = os.path.join(self.d, "afile")
        open(afile, "w").close()
        rc, _, err = run("batch", self.levels, "-o", afile)
        self.assertEqual(rc, 2)
        self.assertIn("not a folder", err)
        # build given a folder or several scenes points to batch.
        rc, _, err = run(self.levels)
        self.assertEqual(rc, 2)
        self.assertIn("is a folder; 'tiled_ecm batch", err)
        rc, _, err = run(os.path.join(self.levels, "a.pri"), os.path.join(self.levels, "b.pri"))
        self.assertEqual(rc, 2)
        self.assertIn("build takes one scene and was given 2", err)
        self.assertFalse(os.path.exists(os.path.join(self.levels, "a.ecm.h5")))


FLOOR_WITH_PILLAR = """# a 10 x 10 floor and a 2 x 2 pillar, y up
v 0 0 0
v 10 0 0
v 10 0 -10
v 0 0 -10
f 1 2 3 4
v 4 0 -4
v 6 0 -4
v 6 0 -6
v 4 0 -6
v 4 3 -4
v 6 3 -4
v 6 3 -6
v 4 3 -6
f 5 6 10 9
f 6 7 11 10
f 7 8 12 11
f 8 5 9 12
f 9 10 11 12
"""


class Import(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name
        self.obj = os.path.join(self.d, "hall.obj")
        with open(self.obj, "w") as f:
            f.write(FLOOR_WITH_PILLAR)

    def tearDown(self):
        self.tmp.cleanup()

    def test_import_writes_a_scene_that_builds_to_the_same_ecm(self):
        pri = os.path.join(self.d, "hall.pri")
        _, _, err = run("import", self.obj)
        self.assertIn("2 walkable, 4 too steep", err)
        self.assertTrue(os.path.exists(pri))
        ok(self.obj, "-q", "-o", os.path.join(self.d, "a.ecm.h5"))
        ok(pri, "-q", "-o", os.path.join(self.d, "b.ecm.h5"))
        ok("diff", os.path.join(self.d, "a.ecm.h5"), os.path.join(self.d, "b.ecm.h5"))
        ok("check", self.obj, os.path.join(self.d, "a.ecm.h5"), "-q")
        # The route from the floor to the pillar's top: none (walls between).
        out = ok("path", os.path.join(self.d, "a.ecm.h5"), "--from", "1", "1", "--to", "5", "5", "--format", "json")
        self.assertEqual(json.loads(out)["outcome"], "no_path")

    def test_bad_obj_names_its_line_and_writes_nothing(self):
        bad = os.path.join(self.d, "bad.obj")
        with open(bad, "w") as f:
            f.write("v 0 0 0\nv 1 0 0\nv 1 0 -1\nf 1 2 7\n")
        for args in (["import", bad], [bad], ["batch", bad, "-o", os.path.join(self.d, "o")]):
            rc, out, err = run(*args)
            self.assertEqual(rc, 2 if args[0] != "batch" else 1, out + err)
            self.assertIn("bad.obj:4", out + err)
            self.assertIn("out of range", out + err)
        self.assertFalse(os.path.exists(os.path.join(self.d, "bad.pri")))
        self.assertFalse(os.path.exists(os.path.join(self.d, "bad.ecm.h5")))
        self.assertEqual(os.listdir(os.path.join(self.d, "o")), [])

    def test_bad_gis_input_names_its_feature_and_writes_nothing(self):
        bad = os.path.join(self.d, "bad.geojson")
        with open(bad, "w") as f:
            json.dump({"type": "FeatureCollection", "features": [
                {"type": "Feature", "id": 41, "properties": {},
                 "geometry": {"type": "Point", "coordinates": [1e300, 0]}}]}, f)
        rc, out, err = run("import", bad, "--scale", "1e10")
        self.assertEqual(rc, 2, out + err)
        self.assertIn("feature 41", err)
        self.assertFalse(os.path.exists(os.path.join(self.d, "bad.pri")))
        with open(bad, "w") as f:
            f.write("{ not json")
        rc, out, err = run(bad, "-o", os.path.join(self.d, "bad.ecm.h5"))
        self.assertEqual(rc, 2, out + err)
        self.assertIn("bad.geojson", err)
        self.assertFalse(os.path.exists(os.path.join(self.d, "bad.ecm.h5")))

    def test_batch_reads_meshes_and_maps_and_hashes_their_options(self):
        levels = os.path.join(self.d, "levels")
        os.makedirs(levels)
        os.rename(self.obj, os.path.join(levels, "hall.obj"))
        with open(os.path.join(levels, "yard.geojson"), "w") as f:
            json.dump({"type": "FeatureCollection", "features": [
                {"type": "Feature", "id": 1, "properties": {},
                 "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]]]}},
                {"type": "Feature", "id": 2, "properties": {},
                 "geometry": {"type": "Point", "coordinates": [8, 8]}}]}, f)
        out = os.path.join(self.d, "out")
        report = os.path.join(self.d, "r.json")
        ok("batch", levels, "-o", out, "--report", report)
        r = rows(report)
        self.assertEqual(r["hall.obj"]["status"], "built")
        self.assertEqual(r["yard.geojson"]["status"], "built")
        with h5py.File(os.path.join(out, "hall.ecm.h5"), "r") as f:
            self.assertIn("import=obj up=y max_slope=45", text(f.attrs["build_options"]))
        ok("batch", levels, "-o", out, "--report", report)
        self.assertEqual({v["status"] for v in rows(report).values()}, {"skipped"})
        ok("batch", levels, "-o", out, "--report", report, "--max-slope", "30")  # changes the OBJ scene
        self.assertEqual(rows(report)["hall.obj"]["status"], "built")


if __name__ == "__main__":
    unittest.main(verbosity=2)
