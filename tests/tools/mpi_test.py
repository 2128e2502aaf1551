#!/usr/bin/python3
"""tiled_ecm_mpi (docs/MPI.md) over loopback: on every generator family at
test sizes, the file that 2 and 3 ranks write is bitwise the one-process
format 2 file with the same tile size, and diffs equal to --tile 0; a rank
that hits a bad tile (TECM_TEST_FAIL_TILE) makes every rank exit non-zero
with that tile's message on rank 0's stderr, leaves no output, no temporary
and no spool, keeps an older output untouched, and does not hang (every
mpirun has a timeout).  Skipped (exit 77) where mpirun or the binary is
missing.  TECM_BINARY and TECM_MPI_BINARY name the binaries."""

import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

BINARY = os.environ["TECM_BINARY"]
MPI_BINARY = os.environ.get("TECM_MPI_BINARY", "")
MPIRUN = shutil.which("mpirun")
TIMEOUT = 180  # seconds for one mpirun: a hang fails the test, never the suite

# tests/test_util.h tiling_families(): (gen arguments), at the tiling tests' sizes.
FAMILIES = [
    ["aa", "16", "--seed", "5"],
    ["degpoints", "100", "--seed", "5"],
    ["degsegments", "64", "--seed", "5"],
    ["mccmp", "3", "--seed", "5"],
    ["city", "400", "--seed", "5"],
    ["overlap", "120", "--seed", "5"],
    ["plaza", "1536", "--seed", "5"],
    ["huge", "3000", "--seed", "5"],
    ["random", "400", "--seed", "9", "--kind", "star"],
    ["random", "400", "--seed", "9", "--kind", "2opt"],
    ["random", "400", "--seed", "11", "--smooth"],
]


def run(args, env=None, timeout=TIMEOUT):
    full = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", **(env or {}))
    p = subprocess.run(args, capture_output=True, text=True, env=full, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def ok(args, env=None):
    rc, out, err = run(args, env)
    if rc != 0:
        raise AssertionError(f"{args} exited {rc}\n{out}\n{err}")
    return out


def mpirun(ranks, *args, env=None):
    forwarded = []
    for k in env or {}:
        forwarded += ["-x", k]
    return run([MPIRUN, "-np", str(ranks), "--oversubscribe", *forwarded, MPI_BINARY, *args], env)


def extent(out):
    """The scene's side in world units, from the build summary's grid line."""
    m = re.search(r"= ([0-9.e+-]+) world units per step.*the scene spans ([0-9.e+]+) steps", out)
    if not m:
        m = re.search(r"grid ([0-9.e+-]+) world units per step.*the scene spans ([0-9.e+]+) steps", out)
    return float(m.group(1)) * float(m.group(2))


def same_bytes(a, b):
    with open(a, "rb") as f, open(b, "rb") as g:
        return f.read() == g.read()


class Mpi(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.d, name)

    def leftovers(self):
        return sorted(os.path.basename(p) for p in glob.glob(self.path("*.tmp.*")) + glob.glob(self.path("*.rank*")))

    def test_every_family_is_bitwise_the_one_process_file(self):
        for k, family in enumerate(FAMILIES):
            with self.subTest(family=" ".join(family)):
                scene = self.path(f"s{k}.pri")
                ok([BINARY, "gen", *family, "-q", "-o", scene])
                whole = ok([BINARY, scene, "--tile", "0", "-o", self.path(f"s{k}.v1.ecm.h5")])
                tile = f"{extent(whole) / 3.7:.6g}"
                one = self.path(f"s{k}.one.ecm.h5")
                ok([BINARY, scene, "--format", "2", "--tile", tile, "--threads", "2", "-q", "-o", one])
                for ranks, threads in ((2, "1"), (3, "1"), (2, "2")):
                    out = self.path(f"s{k}.np{ranks}.t{threads}.ecm.h5")
                    rc, stdout, err = mpirun(ranks, scene, "--tile", tile, "--threads", threads, "-o", out)
                    self.assertEqual(rc, 0, f"{family} {ranks} ranks:\n{stdout}\n{err}")
                    self.assertTrue(same_bytes(one, out), f"{family}: {ranks} ranks x {threads} threads differ")
                    self.assertIn(f"{ranks} ranks", stdout)
                    os.remove(out)
                rc, out, err = run([BINARY, "diff", self.path(f"s{k}.v1.ecm.h5"), one])
                self.assertEqual(rc, 0, f"{family}: diff against --tile 0:\n{out}\n{err}")
                self.assertEqual(self.leftovers(), [])

    def test_ranks_share_the_tiles_unevenly_but_all_of_them(self):
        scene = self.path("city.pri")
        ok([BINARY, "gen", "city", "600", "-q", "-o", scene])
        rc, out, err = mpirun(3, scene, "--tile", "64", "--threads", "1", "-o", self.path("c.ecm.h5"), "--stats",
                              self.path("c.json"))
        self.assertEqual(rc, 0, err)
        with open(self.path("c.json")) as f:
            stats = json.load(f)
        ranks = stats["ranks"]
        self.assertEqual([r["rank"] for r in ranks], [0, 1, 2])
        self.assertEqual(sum(r["tiles"] for r in ranks), stats["tiles"]["count"])
        self.assertTrue(all(r["tiles"] > 0 for r in ranks), ranks)
        # Balanced by sites: no rank has twice another's.
        sites = [r["sites"] for r in ranks]
        self.assertLess(max(sites), 2 * min(sites), ranks)
        # Only portals and control messages travel: far below the file's size.
        self.assertLess(stats["build"]["exchanged_bytes"], 0.05 * os.path.getsize(self.path("c.ecm.h5")))
        self.assertGreater(stats["build"]["exchanged_bytes"], 0)
        # Progress on rank 0 counts every rank's tiles.
        self.assertIn(f"tiles {stats['tiles']['count']}/{stats['tiles']['count']}", err)
        # Rank 0 reading alone and broadcasting the sites: the same file, and
        # the sites among what was exchanged (about 16 bytes a segment to each:
        # an 8-byte point and an 8-byte segment).
        rc, out, err = mpirun(3, scene, "--tile", "64", "--threads", "1", "--rank-input", "broadcast", "-o",
                              self.path("b.ecm.h5"), "--stats", self.path("b.json"))
        self.assertEqual(rc, 0, err)
        self.assertTrue(same_bytes(self.path("c.ecm.h5"), self.path("b.ecm.h5")))
        with open(self.path("b.json")) as f:
            broadcast = json.load(f)
        segments = stats["sites"]["segments"]
        self.assertGreater(broadcast["build"]["exchanged_bytes"], stats["build"]["exchanged_bytes"] + 2 * 14 * segments)
        self.assertEqual(self.leftovers(), [])

    def test_a_bad_tile_on_any_rank_stops_every_rank(self):
        scene = self.path("city.pri")
        ok([BINARY, "gen", "city", "600", "-q", "-o", scene])
        out = self.path("c.ecm.h5")
        with open(out, "wb") as f:
            f.write(b"an older output")
        # Tile 0 is rank 0's (the first of the Morton order); the last tile
        # id's (the upper right) is the last rank's.
        rc, stdout, err = mpirun(2, scene, "--tile", "64", "-o", self.path("probe.ecm.h5"))
        self.assertEqual(rc, 0, err)
        m = re.search(r"(\d+) x (\d+) tiles", stdout)
        last = int(m.group(1)) * int(m.group(2)) - 1
        os.remove(self.path("probe.ecm.h5"))
        for ranks, tile in ((2, 0), (2, last), (3, last)):
            with self.subTest(ranks=ranks, tile=tile):
                rc, stdout, err = mpirun(ranks, scene, "--tile", "64", "--threads", "1", "-o", out,
                                         env={"TECM_TEST_FAIL_TILE": str(tile)})
                self.assertEqual(rc, 2, f"{stdout}\n{err}")  # bad input, on every rank
                self.assertIn(f"(id {tile}): a failure planted by TECM_TEST_FAIL_TILE", err)
                self.assertEqual(err.count("error:"), 1, err)  # said once, by rank 0
                with open(out, "rb") as f:
                    self.assertEqual(f.read(), b"an older output")
                self.assertEqual(self.leftovers(), [])

    def test_errors_every_rank_meets_are_said_once(self):
        scene = self.path("bad.pri")
        with open(scene, "w") as f:
            f.write("boundary 0 0 10 0 10 10 0 10\npolygon 1 2 3\n")
        rc, out, err = mpirun(2, scene, "-o", self.path("x.ecm.h5"))
        self.assertEqual(rc, 2, err)
        self.assertEqual(err.count("error:"), 1, err)
        self.assertIn("bad.pri:2", err)
        rc, out, err = mpirun(2, self.path("city.pri"), "--format", "1", "-o", self.path("x.ecm.h5"))
        self.assertEqual(rc, 2, err)
        ok([BINARY, "gen", "city", "100", "-q", "-o", self.path("city.pri")])
        rc, out, err = mpirun(2, self.path("city.pri"), "--format", "1", "-o", self.path("x.ecm.h5"))
        self.assertEqual(rc, 2, err)
        self.assertIn("--format 2", err)
        rc, out, err = mpirun(2, "check", self.path("city.pri"), self.path("x.ecm.h5"))
        self.assertEqual(rc, 2, err)
        self.assertIn("run 'tiled_ecm check'", err)
        self.assertFalse(os.path.exists(self.path("x.ecm.h5")))
        self.assertEqual(self.leftovers(), [])

    def test_a_rank_bound_to_fewer_cpus_than_its_threads_says_so(self):
        if os.cpu_count() < 2:
            self.skipTest("needs 2 CPUs to bind each rank to one")
        scene = self.path("city.pri")
        ok([BINARY, "gen", "city", "100", "-q", "-o", scene])
        forwarded = [MPIRUN, "-np", "2", "--bind-to", "core", MPI_BINARY, scene, "--tile", "64"]
        rc, out, err = run(forwarded + ["--threads", "2", "-o", self.path("b.ecm.h5")])
        self.assertEqual(rc, 0, err)
        self.assertIn("is bound to 1 of this machine's", err)
        self.assertIn("--bind-to none", err)
        rc, out, err = run([MPIRUN, "-np", "2", "--bind-to", "none", MPI_BINARY, scene, "--tile", "64", "--threads",
                            "2", "-o", self.path("n.ecm.h5")])
        self.assertEqual(rc, 0, err)
        self.assertNotIn("is bound to", err)

    def test_one_rank_is_the_one_process_build(self):
        scene = self.path("city.pri")
        ok([BINARY, "gen", "city", "300", "-q", "-o", scene])
        one = self.path("one.ecm.h5")
        ok([BINARY, scene, "--format", "2", "--tile", "auto", "-q", "-o", one])
        rc, out, err = mpirun(1, scene, "--threads", "0", "-o", self.path("mpi.ecm.h5"))
        self.assertEqual(rc, 0, err)
        self.assertTrue(same_bytes(one, self.path("mpi.ecm.h5")))


if __name__ == "__main__":
    if not MPIRUN or not MPI_BINARY or not os.path.exists(MPI_BINARY):
        print("mpi_test: SKIPPED: " + ("mpirun is not installed (Debian: openmpi-bin; scripts/test.sh installs it)"
                                      if not MPIRUN else "tiled_ecm_mpi was not built (MPI not found at configure)"))
        sys.exit(77)
    unittest.main()
