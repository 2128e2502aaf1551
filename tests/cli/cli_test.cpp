// The tiled_ecm binary as a user meets it: help, exit codes (0 ok, 1 run
// failed, 2 bad usage or input), messages that name file:line:column, and no
// output file after an error.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <fmt/format.h>

#include <cstdlib>
#include <random>
#include <sstream>
#include <sys/wait.h>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/io/pri_reader.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

struct Outcome {
  int code = -1;
  std::string out, err;
};

/// The binary with `args`, standard input read from `input`.
Outcome run(const std::string& args, const test::TempDir& dir, const std::string& input = "/dev/null") {
  const std::string out = dir.file(".stdout"), err = dir.file(".stderr");
  const std::string cmd = std::string(TECM_BINARY) + " " + args + " >" + out + " 2>" + err + " <" + input;
  const int status = std::system(cmd.c_str());
  Outcome r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = test::slurp(out);
  r.err = test::slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(CliHelp, ExplainsCommandsAndOptionsWithUnitsAndDefaults) {
  test::TempDir dir;
  Outcome r = run("--help", dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "build")) << r.out;
  EXPECT_TRUE(contains(r.out, "gen")) << r.out;
  EXPECT_TRUE(contains(r.out, "Exit codes")) << r.out;

  r = run("build --help", dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "--grid")) << r.out;
  EXPECT_TRUE(contains(r.out, "World units per integer grid step")) << r.out;

  r = run("gen --help", dir);
  EXPECT_EQ(r.code, 0);
  for (const char* family : {"aa", "degpoints", "degsegments", "mccmp", "random", "city", "plaza", "overlap", "huge"})
    EXPECT_TRUE(contains(r.out, std::string("  ") + family + " ")) << family << "\n" << r.out;
  EXPECT_TRUE(contains(r.out, "default 10000000")) << r.out;
  EXPECT_TRUE(contains(r.out, "--seed")) << r.out;

  r = run("--version", dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "tiled_ecm 0.1.0")) << r.out;
}

TEST(CliUsage, BadUsageExitsTwo) {
  test::TempDir dir;
  EXPECT_EQ(run("", dir).code, 2);
  EXPECT_EQ(run("build", dir).code, 2);
  Outcome r = run("gen nosuch -o " + dir.file("x.pri"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "nosuch")) << r.err;
  r = run("gen aa 4", dir);
  EXPECT_EQ(r.code, 2) << "no -o";
  r = run("gen aa 4 -o " + dir.file("x.pri") + " --frobnicate", dir);
  EXPECT_EQ(r.code, 2);
  r = run("gen aa 99999 -o " + dir.file("x.pri"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "aa N must be from 1 to 4096; found 99999")) << r.err;
  r = run("gen city 10 --scale -2 -o " + dir.file("x.pri"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(dir.entries().empty()) << "nothing written after bad usage";
}

/// Each bad-input class through the binary: exit code 2, "file:line:col:
/// error: ..." on stderr, nothing written.
void expect_bad_input(const std::string& text, const std::string& location, const std::string& words) {
  test::TempDir dir;
  const std::string path = dir.write("bad.pri", text);
  const Outcome r = run(path, dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(r.err.rfind(path + ":" + location + ": error: ", 0), 0u) << r.err;
  EXPECT_TRUE(contains(r.err, words)) << r.err;
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"bad.pri"}) << "no output file";
}

TEST(CliBadInput, UnknownKeyword) { expect_bad_input("pri 1\nwall 0 0 1 1\n", "2:1", "found 'wall' where a keyword"); }
TEST(CliBadInput, OddNumberOfCoordinates) { expect_bad_input("polyline 0 0 5\n", "1:14", "an odd count"); }
TEST(CliBadInput, TooFewVertices) { expect_bad_input("hole 0 0 1 1\n", "1:1", "at least 3 vertices"); }
TEST(CliBadInput, NanOrInf) { expect_bad_input("point NaN 1\n", "1:7", "NaN and infinity are not allowed"); }
TEST(CliBadInput, UnparsableNumber) { expect_bad_input("point 1 2x\n", "1:9", "where a number was expected"); }
TEST(CliBadInput, HoleWithoutPolygon) { expect_bad_input("rect 0 0 1 1\nhole 0 0 1 0 1 1\n", "2:1", "hole without a polygon"); }
TEST(CliBadInput, SecondBoundary) {
  expect_bad_input("boundary 0 0 9 0 9 9\nboundary 0 0 9 0 9 9\n", "2:1", "a second boundary");
}
TEST(CliBadInput, BeyondTheGrid) {
  test::TempDir dir;
  const std::string path = dir.write("far.pri", "rect 0 0 10 10\nsegment 0 0 5000 1\n");
  const Outcome r = run(path + " --grid 1e-6", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind(path + ":2:13: error: value 5000 is beyond the representable grid", 0), 0u) << r.err;
  EXPECT_EQ(run(path + " --grid 1e-5 -q", dir).code, 0);
}

TEST(CliBadInput, MissingFileEmptySceneAndNoArea) {
  test::TempDir dir;
  Outcome r = run(dir.file("none.pri"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "none.pri: error: cannot open the scene")) << r.err;
  r = run(dir.write("empty.pri", "# nothing\npri 1\n"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "the scene is empty")) << r.err;
  r = run(dir.write("flat.pri", "segment 0 0 10 0\n"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "no area")) << r.err;
}

TEST(CliGen, WritesDeterministicReadableScenes) {
  test::TempDir dir;
  const std::string a = dir.file("a.pri"), b = dir.file("b.pri"), c = dir.file("c.pri");
  Outcome r = run("gen city 50 --seed 4 -o " + a, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "50 polygons")) << r.out;
  ASSERT_EQ(run("gen city 50 --seed 4 -o " + b, dir).code, 0);
  ASSERT_EQ(run("gen city 50 --seed 5 -o " + c, dir).code, 0);
  EXPECT_EQ(test::slurp(a), test::slurp(b));
  EXPECT_NE(test::slurp(a), test::slurp(c));
  EXPECT_TRUE(contains(test::slurp(a), "# generated by: tiled_ecm gen city 50 --seed 4\n"));

  Scene scene;
  ASSERT_TRUE(read_pri_file(a, scene).ok());
  EXPECT_EQ(scene.counts().of(Kind::polygon), 50u);

  // --scale and --offset move every coordinate.
  const std::string moved = dir.file("moved.pri");
  ASSERT_EQ(run("gen aa 2 --scale 4 --offset 1000 -8 -o " + moved, dir).code, 0);
  Scene m;
  ASSERT_TRUE(read_pri_file(moved, m).ok());
  EXPECT_DOUBLE_EQ(m.bbox().xmin, 1000);
  EXPECT_DOUBLE_EQ(m.bbox().xmax, 1000 + 4 * 32);
  EXPECT_DOUBLE_EQ(m.bbox().ymin, -8);

  // "-o -" writes the scene to standard output and the summary to stderr.
  r = run("gen degpoints 5 -o -", dir);
  ASSERT_EQ(r.code, 0);
  Scene piped;
  ASSERT_TRUE(read_pri_text(r.out, "stdout", piped).ok());
  EXPECT_EQ(piped.counts().of(Kind::point), 5u);
  EXPECT_TRUE(contains(r.err, "5 points")) << r.err;
}

TEST(CliGen, UnwritableOutputExitsOne) {
  test::TempDir dir;
  const Outcome r = run("gen aa 2 -o /nonexistent-dir/x.pri", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.err, "cannot write /nonexistent-dir/x.pri: its directory /nonexistent-dir does not exist"))
      << r.err;
}

TEST(CliBuild, DefaultSceneBuildsAndWritesTheEcm) {
  test::TempDir dir;
  const std::string scene = std::string(TECM_SOURCE_DIR) + "/data/default.pri";
  const std::string out = dir.file("d.ecm.h5");
  const Outcome r = run(scene + " -o " + out, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  Scene parsed;
  ASSERT_TRUE(read_pri_file(scene, parsed).ok());
  EXPECT_TRUE(contains(r.out, describe_counts(parsed.counts()))) << r.out;
  EXPECT_TRUE(contains(r.out, "grid 2^")) << r.out;
  EcmFile file;
  ASSERT_TRUE(read_ecm_h5(out, file).ok());
  // The summary line reports what the file holds.
  auto n = [](std::uint64_t k, const char* one, const char* many) { return std::to_string(k) + (k == 1 ? one : many); };
  const std::string summary = n(file.ecm.vertices.size(), " ECM vertex, ", " ECM vertices, ") +
                              n(file.ecm.edges.size(), " edge, ", " edges, ") +
                              n(file.ecm.event_points, " event point, ", " event points, ") +
                              n(file.ecm.components.size(), " component", " components");
  EXPECT_TRUE(contains(r.out, summary)) << summary << "\n" << r.out;
  EXPECT_TRUE(contains(r.out, "peak memory")) << r.out;

  // `build` named explicitly is the same command, and the output defaults to SCENE.ecm.h5.
  const std::string copy = dir.write("level.pri", test::slurp(scene));
  EXPECT_EQ(run("build " + copy + " -q", dir).code, 0);
  EcmFile again;
  ASSERT_TRUE(read_ecm_h5(dir.file("level.ecm.h5"), again).ok());
  EXPECT_TRUE(again.ecm == file.ecm);
}

TEST(CliBuild, BadGeometryIsRefusedAndWritesNothing) {
  test::TempDir dir;
  const std::string bow = dir.write("bow.pri", "boundary 0 0 30 0 30 30 0 30\npolygon 5 5 20 20 20 5 5 20\n");
  // --strict refuses a ring that needs repair; without it the ring is
  // repaired and the summary names its line.
  Outcome r = run(bow + " --strict --stats " + dir.file("bow.json"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.file("bow.json"))) << "no statistics of a failed build";
  EXPECT_TRUE(contains(r.err, bow + ":2: error: polygon at line 2 intersects itself")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("bow.ecm.h5")));
  r = run(bow + " --stats " + dir.file("bow.json"), dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "1 self-crossing ring repaired (its nonzero-winding region) (line 2)")) << r.out;
  EXPECT_TRUE(contains(test::slurp(dir.file("bow.json")), "\"rings_repaired\": 1")) << test::slurp(dir.file("bow.json"));
  EXPECT_TRUE(std::filesystem::exists(dir.file("bow.ecm.h5")));

  const std::string flat = dir.write("flat.pri", "boundary 0 0 30 0 30 30 0 30\npolygon 5 5 20 5 10 5\n");
  r = run(flat, dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "warning: polygon at line 2 has zero area after snapping: kept as thin walls")) << r.out;

  const std::string away = dir.write("away.pri", "boundary 0 0 30 0 30 30 0 30\nrect 50 50 60 60\n");
  r = run(away, dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "every obstacle lies outside the boundary")) << r.out;

  r = run(dir.write("full.pri", "boundary 0 0 30 0 30 30 0 30\nrect -1 -1 31 31\n"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "no free space")) << r.err;
}

/// h5dump of the ECM datasets, without the line that names the file.
std::string dump_ecm(const std::string& file, const test::TempDir& dir) {
  const std::string out = dir.file(".dump");
  const std::string cmd = "h5dump -d /ecm/vertices -d /ecm/vertex_sites -d /ecm/edges -d /ecm/edge_nodes -d "
                          "/ecm/components " + file + " >" + out + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << test::slurp(out);
  std::string text = test::slurp(out);
  std::filesystem::remove(out);
  return text.substr(text.find('\n') + 1);
}

TEST(CliBuild, TiledOutputIsBitwiseTheSameForAnyThreadCountAndEqualsOneTile) {
  test::TempDir dir;
  const std::string scene = dir.file("city.pri");
  ASSERT_EQ(run("gen city 3000 --seed 8 -o " + scene, dir).code, 0);
  ASSERT_EQ(run(scene + " -q --tile 173.5 --threads 1 -o " + dir.file("one.h5"), dir).code, 0);
  ASSERT_EQ(run(scene + " -q --tile 173.5 --threads 2 -o " + dir.file("two.h5"), dir).code, 0);
  ASSERT_EQ(run(scene + " -q --tile 0 -o " + dir.file("single.h5"), dir).code, 0);
  const std::string one = dump_ecm(dir.file("one.h5"), dir);
  EXPECT_GT(one.size(), 100000u) << one.substr(0, 400);
  EXPECT_TRUE(one == dump_ecm(dir.file("two.h5"), dir)) << "the datasets differ between --threads 1 and 2";
  EXPECT_TRUE(one == dump_ecm(dir.file("single.h5"), dir)) << "the tiled datasets differ from the single tile's";
  EcmFile tiled;
  ASSERT_TRUE(read_ecm_h5(dir.file("two.h5"), tiled).ok());
  EXPECT_GE(tiled.tiles.size(), 64u);
  EXPECT_EQ(tiled.info.tile, 173.5);
  const Outcome d = run("diff " + dir.file("one.h5") + " " + dir.file("single.h5"), dir);
  EXPECT_EQ(d.code, 0) << d.out << d.err;
}

TEST(CliBuild, TiledBuildReportsProgressAndTiles) {
  test::TempDir dir;
  const std::string scene = std::string(TECM_SOURCE_DIR) + "/data/default.pri";
  const Outcome r = run(scene + " --tile 64 --overlap 4 -o " + dir.file("x.h5"), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  // stderr is not a terminal here: plain lines, the last at 100%.
  EXPECT_TRUE(contains(r.err, "tiles/s, ETA")) << r.err;
  EXPECT_TRUE(contains(r.err, "(100.0%)")) << r.err;
  EXPECT_FALSE(contains(r.err, "\r")) << "no carriage returns off a terminal";
  EXPECT_TRUE(contains(r.out, "tiles of 64 world units, halo 4")) << r.out;
  EcmFile f;
  ASSERT_TRUE(read_ecm_h5(dir.file("x.h5"), f).ok());
  ASSERT_GT(f.tiles.size(), 1u);
  for (const TileStats& t : f.tiles) {
    EXPECT_NEAR(t.core[2] - t.core[0], 64, 1e-9);
    EXPECT_LE(t.window[0], t.core[0] - 4 + 1e-9);
    EXPECT_GE(t.iterations, 1u);
  }
  const Outcome quiet = run(scene + " -q --tile 64 -o " + dir.file("y.h5"), dir);
  EXPECT_EQ(quiet.code, 0);
  EXPECT_EQ(quiet.out + quiet.err, "");
  const Outcome bad = run(scene + " --tile 1e-12 -o " + dir.file("z.h5"), dir);
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(contains(bad.err, "--tile 1e-12 is less than one grid step")) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("z.h5")));
}

// An internal error (a bug, planted here) says that it is one, how to read
// its grid coordinates in world units, and to try --tile 0; exit 1, no file.
TEST(CliBuild, AnInternalErrorSaysItIsABugWithTheWorldUnitsOfItsSteps) {
  test::TempDir dir;
  ASSERT_EQ(run("gen city 200 -o " + dir.file("c.pri"), dir).code, 0);
  ::setenv("TECM_TEST_BUG_TILE", "2", 1);
  const Outcome r = run("build " + dir.file("c.pri") + " --tile 100 --format 2 -o " + dir.file("c.h5"), dir);
  ::unsetenv("TECM_TEST_BUG_TILE");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err,
                       "an internal failure planted by TECM_TEST_BUG_TILE at (4194304, 0) (an internal error: a bug in "
                       "tiled_ecm, not in the scene; please report it with the scene " +
                           dir.file("c.pri") + "; coordinates in grid steps are world (x, y) = ("))
      << r.err;
  EXPECT_TRUE(contains(r.err, ") + steps * 4.76837158203125e-07;")) << r.err;  // 2^-21, the automatic step here
  EXPECT_TRUE(contains(r.err, "; --tile 0 builds it without tiles)")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.h5")));
}

// --backend gpu: the summary says how many tiles fell back and why, /tiles
// marks them; without any EGL display (libglvnd finds no vendor here) the
// build stops with exit code 1, a message, and no output file.
TEST(CliBuildGpu, FallbacksAreCountedAndNoDisplayIsAClearError) {
  test::TempDir dir;
  ASSERT_EQ(run("gen overlap -o " + dir.file("deg.pri"), dir).code, 0);  // a near tie: undecidable in long double
  ASSERT_EQ(run("gen aa 8 -o " + dir.file("aa.pri"), dir).code, 0);
  Outcome r = run("build " + dir.file("deg.pri") + " --tile 0 --backend gpu --gpu-resolution 1024 -o " + dir.file("deg.h5"), dir);
  if (r.code == 1 && contains(r.err, "no EGL display")) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  // Why: the first thing the GPU's diagram could not prove (a near tie at a
  // vertex, or since poorly conditioned nodes are placed in __float128,
  // edges that do not pair up along their bisectors), named.
  const std::string said = "1024 px): 1 of 1 tiles fell back to boost; first: ";
  ASSERT_TRUE(contains(r.out, said)) << r.out;
  const std::string why = r.out.substr(r.out.find(said) + said.size(), 20);
  EXPECT_TRUE(why.rfind("a near tie at a Vor", 0) == 0 || why.rfind("edges that do not pa", 0) == 0) << r.out;
  EcmFile f;
  ASSERT_TRUE(read_ecm_h5(dir.file("deg.h5"), f).ok());
  ASSERT_EQ(f.tiles.size(), 1u);
  EXPECT_EQ(f.tiles[0].fallback, 1);
  EXPECT_EQ(f.info.backend, "gpu");

  r = run("build " + dir.file("aa.pri") + " --tile 40 --backend gpu --gpu-resolution 512 -o " + dir.file("aa.h5"), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "512 px): 0 of 16 tiles fell back to boost\n")) << r.out;
  ASSERT_TRUE(read_ecm_h5(dir.file("aa.h5"), f).ok());
  ASSERT_EQ(f.tiles.size(), 16u);
  for (const TileStats& t : f.tiles) EXPECT_EQ(t.fallback, 0);

  r = run("build " + dir.file("aa.pri") + " --backend gpu --gpu-resolution 8 -o " + dir.file("bad.h5"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--gpu-resolution 8 is outside 16 .. ")) << r.err;

  const std::string cmd = "env __EGL_VENDOR_LIBRARY_FILENAMES=" + dir.file("none.json") + " " + std::string(TECM_BINARY) +
                          " build " + dir.file("aa.pri") + " --backend gpu -o " + dir.file("none.h5") + " >" +
                          dir.file(".o") + " 2>" + dir.file(".e");
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = test::slurp(dir.file(".e"));
  EXPECT_TRUE(contains(err, "no EGL display with OpenGL 4.5 core for --backend gpu")) << err;
  EXPECT_TRUE(contains(err, "or use --backend boost")) << err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("none.h5")));
}

TEST(CliCheckDiff, CheckPassesABuildAndFailsAPlantedFault) {
  test::TempDir dir;
  const std::string scene = std::string(TECM_SOURCE_DIR) + "/data/default.pri";
  const std::string good = dir.file("good.ecm.h5"), bad = dir.file("bad.ecm.h5");
  ASSERT_EQ(run(scene + " -q -o " + good, dir).code, 0);
  Outcome r = run("check " + scene + " " + good, dir);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "OK")) << r.out;
  EXPECT_TRUE(contains(r.out, "Held imprecision")) << r.out;

  EcmFile f;
  ASSERT_TRUE(read_ecm_h5(good, f).ok());
  EcmNode& n = f.ecm.nodes[f.ecm.edges[0].node_offset + 1];
  n.right_x += 0.5;
  ASSERT_TRUE(write_ecm_h5(bad, f).ok());
  r = run("check " + scene + " " + bad, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.out, "FAIL edge 0 node 1")) << r.out;

  r = run("diff " + good + " " + good, dir);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "same ECM")) << r.out;

  const std::string exact = dir.file("cgal.ecm.h5");
  ASSERT_EQ(run(scene + " -q --backend cgal -o " + exact, dir).code, 0);
  r = run("diff " + good + " " + exact, dir);
  EXPECT_EQ(r.code, 0) << "boost and cgal agree: " << r.out;

  ASSERT_TRUE(read_ecm_h5(good, f).ok());
  f.ecm.vertices[3].x += 1;  // a vertex moved by one world unit
  for (EcmEdge& e : f.ecm.edges) {
    if (e.v0 == 3) f.ecm.nodes[e.node_offset].x += 1;
    if (e.v1 == 3) f.ecm.nodes[e.node_offset + e.node_count - 1].x += 1;
  }
  ASSERT_TRUE(write_ecm_h5(bad, f).ok());
  r = run("diff " + good + " " + bad, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.out, "moved by 1")) << r.out;

  r = run("check " + scene + " " + dir.write("junk.h5", "not hdf5"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "not an HDF5 file")) << r.err;
}

TEST(CliCheckDiff, TouchingSquaresAndTheirUnionDiffEqual) {
  test::TempDir dir;
  const std::string grid = dir.write("grid.pri",
                                     "boundary -5 -5 25 -5 25 25 -5 25\nrect 0 0 10 10\nrect 10 0 20 10\n"
                                     "rect 0 10 10 20\nrect 10 10 20 20\n");
  const std::string whole = dir.write("whole.pri", "boundary -5 -5 25 -5 25 25 -5 25\npolygon 0 0 20 0 20 20 0 20\n");
  ASSERT_EQ(run(grid + " -q", dir).code, 0);
  ASSERT_EQ(run(whole + " -q", dir).code, 0);
  const Outcome r = run("diff " + dir.file("grid.ecm.h5") + " " + dir.file("whole.ecm.h5"), dir);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(run("check " + grid + " " + dir.file("grid.ecm.h5"), dir).code, 0);
}

}  // namespace
}  // namespace tecm

namespace tecm {
namespace {

TEST(CliBuild, FarMoreTilesThanSitesIsWarnedAbout) {
  test::TempDir dir;
  // Four small rooms 300000 units apart: about 5000 tiles of 4096 for 40 sites.
  const std::string sparse = dir.write("sparse.pri", "rect 0 0 10 10\nrect 300000 0 300010 10\n"
                                                     "rect 0 300000 10 300010\nrect 300000 300000 300010 300010\n");
  Outcome r = run(sparse + " --tile 4096 --stats " + dir.file("s.json"), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "warning: ")) << r.out;
  const std::string said = "empty tiles dominate the work; --tile auto (the default) would choose one tile";
  EXPECT_TRUE(contains(r.out, said)) << r.out;
  // On stderr before the build, not only in the summary after it.
  const std::size_t warned = r.err.find(said), built = r.err.find("tiles done in");
  EXPECT_NE(warned, std::string::npos) << r.err;
  EXPECT_LT(warned, built) << r.err;
  EXPECT_TRUE(contains(test::slurp(dir.file("s.json")), "empty tiles dominate")) << "in the statistics too";
  for (const std::string& tile : {std::string(" --tile 0"), std::string()}) {
    r = run(sparse + tile + " --stats " + dir.file("t.json"), dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(contains(r.out, "empty tiles")) << r.out;
  }
  // The default is auto: one tile for 40 sites, said in the summary and the statistics.
  EXPECT_TRUE(contains(r.out, "--tile auto: one tile: 40 sites")) << r.out;
  const std::string stats = test::slurp(dir.file("t.json"));
  EXPECT_TRUE(contains(stats, "\"tile_auto\": true")) << stats;
  EXPECT_TRUE(contains(stats, "\"tile\": 0")) << stats;
}

TEST(CliBuild, TileIsAutoZeroOrAPositiveSize) {
  test::TempDir dir;
  const std::string scene = dir.write("room.pri", "rect 0 0 10 10\n");
  for (const char* bad : {"-5", "abc", "nan", "4096x", "inf"}) {
    const Outcome r = run(scene + " --tile " + bad, dir);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_TRUE(contains(r.err, std::string("--tile ") + bad + ": expected auto, 0 (one tile) or a size")) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("room.ecm.h5")));
  }
  for (const char* good : {"auto", "0", "2.5"}) EXPECT_EQ(run(scene + " --tile " + good, dir).code, 0) << good;
}

TEST(CliConsistency, HelpVersionQuietAndUnknownCommands) {
  test::TempDir dir;
  // `help` and `help COMMAND` are --help; an unknown word lists the commands.
  Outcome r = run("help", dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "tiled_ecm gen FAMILY")) << r.out;
  r = run("help build", dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "--tile")) << r.out;
  r = run("frob", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "'frob' is not a command")) << r.err;
  EXPECT_TRUE(contains(r.err, "build, gen, check, diff, render, path, import and batch")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("frob.ecm.h5")));
  // -V and --version, at the top and after any command.
  for (const char* v : {"-V", "--version", "build --version", "gen -V", "check -V", "render --version"}) {
    r = run(v, dir);
    EXPECT_EQ(r.code, 0) << v << ": " << r.err;
    EXPECT_TRUE(contains(r.out, "tiled_ecm 0.1.0")) << v << ": " << r.out << r.err;
  }
  // -q everywhere: nothing on stdout or stderr, the exit code says.
  const std::string pri = dir.file("c.pri"), h5 = dir.file("c.ecm.h5"), h5b = dir.file("d.ecm.h5");
  for (const std::string& cmd : {"gen city 3 -q -o " + pri, pri + " -q -o " + h5, pri + " -q --tile 0 -o " + h5b,
                                 "check -q " + pri + " " + h5, "diff -q " + h5 + " " + h5b}) {
    r = run(cmd, dir);
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.err;
    EXPECT_EQ(r.out + r.err, "") << cmd;
  }
  // One spelling for the tolerance (diff keeps the old --tol).
  EXPECT_EQ(run("diff --tolerance 1e-6 " + h5 + " " + h5b, dir).code, 0);
  EXPECT_EQ(run("diff --tol 1e-6 " + h5 + " " + h5b, dir).code, 0);
  EXPECT_EQ(run("check --tolerance 1e-6 " + pri + " " + h5, dir).code, 0);
}

TEST(CliConsistency, HelpIsWrappedToTheTerminal) {
  test::TempDir dir;
  ::setenv("COLUMNS", "80", 1);
  for (const char* cmd : {"build --help", "gen --help", "check --help", "render --help", "diff --help", "--help"}) {
    const Outcome r = run(cmd, dir);
    EXPECT_EQ(r.code, 0) << cmd;
    std::istringstream lines(r.out);
    std::string line;
    int long_lines = 0, continued = 0;
    while (std::getline(lines, line)) {
      long_lines += line.size() > 80;  // descriptions, tables and options alike
      continued += line.rfind(std::string(24, ' '), 0) == 0;
    }
    EXPECT_EQ(long_lines, 0) << cmd << "\n" << r.out;
    if (std::string(cmd) != "--help") {
      EXPECT_GT(continued, 2) << cmd << ": descriptions continue under their column\n" << r.out;
    }
  }
  // The top-level table keeps its columns: a row too long continues under its second column.
  ::setenv("COLUMNS", "72", 1);
  const Outcome r = run("--help", dir);
  EXPECT_TRUE(contains(r.out,
                       "\n  tiled_ecm SCENE.pri [options]            build (the default command;\n"
                       "                                           see 'tiled_ecm build --help')\n"))
      << r.out;
  ::unsetenv("COLUMNS");
}

TEST(CliConsistency, SummariesCountInWordsAndPrintTheDigitsThatMatter) {
  test::TempDir dir;
  // One room with a pillar: one component, one window per tile at most.
  const std::string scene = dir.write("room.pri", "boundary 0 0 100 0 100 100 0 100\nrect 40 40 60 60\n");
  Outcome r = run(scene + " --tile 50 --threads 1", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, " 1 component, ")) << r.out;
  EXPECT_FALSE(contains(r.out, "1 components")) << r.out;
  EXPECT_TRUE(contains(r.out, "(at most 1 window)")) << r.out;
  // The halo, 50 / 8 on a grid of 2^-23, prints as 6.25, not as its steps' long tail.
  EXPECT_TRUE(contains(r.out, "tiles of 50 world units, halo 6.25;")) << r.out;
}

TEST(CliConsistency, MistakesAreNamedForWhatTheyAre) {
  test::TempDir dir;
  const std::string pri = dir.file("c.pri"), h5 = dir.file("c.ecm.h5");
  ASSERT_EQ(run("gen city 3 -q -o " + pri, dir).code, 0);
  ASSERT_EQ(run(pri + " -q -o " + h5, dir).code, 0);
  // A misspelt option: CLI11's message, then the near spelling.
  Outcome r = run(pri + " --tiles 64", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--tiles: did you mean --tile?")) << r.err;
  // A missing .ecm.h5 is missing, not "not an HDF5 file".
  r = run("diff " + h5 + " " + dir.file("none.ecm.h5"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "none.ecm.h5: error: cannot open: no such file")) << r.err;
  // A directory as the output.
  r = run(pri + " -o " + dir.file(""), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "is a directory: expected a file name")) << r.err;
  EXPECT_EQ(run(pri + " -o -", dir).code, 2);
  // check's arguments swapped.
  r = run("check " + h5 + " " + pri, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "the arguments are swapped?")) << r.err;
  // check against another scene: one failure that says so, not hundreds.
  const std::string other = dir.file("o.pri");
  ASSERT_EQ(run("gen city 3 --seed 2 -q -o " + other, dir).code, 0);
  r = run("check " + other + " " + h5, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.out, "the scene does not match the file (built from '" + pri + "')")) << r.out;
  EXPECT_TRUE(contains(r.err, "1 check failed")) << r.err;
  // gen's size: a whole number in the family's range, 0 and negatives refused.
  for (const char* size : {"0", "-5", "3x", "20000001"}) {
    r = run(std::string("gen city ") + size + " -o " + dir.file("g.pri"), dir);
    EXPECT_EQ(r.code, 2) << size;
    EXPECT_TRUE(contains(r.err, std::string("city M must be from 1 to 20000000; found ") + size)) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("g.pri")));
  }
  // --stats - is standard output (JSON only); the summary goes to stderr.
  r = run(pri + " -o " + dir.file("s.ecm.h5") + " --stats -", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{", 0), 0u) << r.out;
  EXPECT_TRUE(contains(r.out, "\"tiled_ecm build stats\"")) << r.out;
  EXPECT_TRUE(contains(r.err, "ECM vert")) << r.err;
  EXPECT_FALSE(std::filesystem::exists("-")) << "no file named -";
}

TEST(CliBuild, ARunsOutputsAreCommittedTogether) {
  // The statistics fail after the ECM is written (TECM_TEST_FAIL_STATS, as a
  // full disk would): neither output appears, and no temporary is left.
  test::TempDir dir;
  const std::string pri = dir.file("c.pri"), h5 = dir.file("c.ecm.h5"), stats = dir.file("c.json");
  ASSERT_EQ(run("gen city 3 -q -o " + pri, dir).code, 0);
  for (const char* format : {"1", "2"}) {
    const std::string err = dir.file(".err");
    const std::string cmd = std::string("TECM_TEST_FAIL_STATS=1 ") + TECM_BINARY + " " + pri + " -q --format " +
                            format + " -o " + h5 + " --stats " + stats + " 2>" + err;
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 1) << format;
    EXPECT_TRUE(contains(test::slurp(err), "c.json: error: cannot write the statistics")) << test::slurp(err);
    std::filesystem::remove(err);
    EXPECT_FALSE(std::filesystem::exists(h5)) << "format " << format << ": the ECM was committed alone";
    EXPECT_FALSE(std::filesystem::exists(stats));
    for (const auto& entry : std::filesystem::directory_iterator(dir.file("")))
      EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
    Outcome r = run(pri + " -q --format " + format + " -o " + h5 + " --stats " + stats, dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(h5));
    EXPECT_TRUE(std::filesystem::exists(stats));
    std::filesystem::remove(h5);
    std::filesystem::remove(stats);
  }
}

TEST(CliPath, RoutesADiskAndSaysWhyNotWhenItCannot) {
  test::TempDir dir;
  const std::string pri = dir.write("room.pri", "pri 1\nboundary 0 0 100 0 100 60 0 60\nrect 40 20 60 40\n");
  const std::string h5 = dir.file("room.ecm.h5");
  ASSERT_EQ(run(pri + " -q -o " + h5, dir).code, 0);
  Outcome r = run("path " + h5 + " --from 10 30 --to 90 30 --format json", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{\"outcome\": \"found\"", 0), 0u) << r.out;
  EXPECT_TRUE(contains(r.out, "\"retracted\": [20, 30]")) << r.out;
  EXPECT_TRUE(contains(r.out, "\"points\": [[10, 30], [20, 30], ")) << r.out;
  r = run("path " + h5 + " --from 10 30 --to 90 30 --shortest", dir);
  EXPECT_EQ(r.out.rfind("found: shortest length 83.24555320336759 (3 segments, 0 arcs)", 0), 0u)
      << r.out;  // 20 + 2 sqrt 1000
  // A disk of radius 1: two tangents from the ends to circles around the
  // near corners, two arcs, 20 along the side (d = sqrt 1000 from an end to
  // a corner: a tangent sqrt(d^2 - 1), an arc of atan(1/3) + asin(1/d)).
  r = run("path " + h5 + " --from 10 30 --to 90 30 --shortest --radius 1 --format json", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const double to_corner = std::sqrt(1000.0);
  const double disk =
      2 * (std::sqrt(to_corner * to_corner - 1) + std::atan2(10.0, 30.0) + std::asin(1 / to_corner)) + 20;
  const std::string key = "\"shortest_length\": ";
  const std::size_t at = r.out.find(key);
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_NEAR(std::stod(r.out.substr(at + key.size())), disk, 1e-9) << r.out;
  EXPECT_TRUE(contains(r.out, "\"kind\": \"arc\"")) << r.out;
  EXPECT_TRUE(contains(r.out, "\"center\": [40, 40]") || contains(r.out, "\"center\": [40, 20]"))
      << "around a near corner of the square: " << r.out;
  r = run("path " + h5 + " --from 10 30 --to 90 30 --shortest --radius 1", dir);
  EXPECT_TRUE(contains(r.out, "(3 segments, 2 arcs)")) << r.out;
  r = run("path " + h5 + " --from 10 30 --to 90 30 --radius 11", dir);
  EXPECT_EQ(r.code, 0) << "an answer, not an error";
  EXPECT_EQ(r.out, "start_too_close: the disk does not fit at the start\n");
  r = run("path " + h5 + " --from 50 30 --to 90 30", dir);
  EXPECT_EQ(r.out.rfind("start_not_free:", 0), 0u) << r.out;
  // Many queries: one result per line, in order; queries per second on stderr.
  const std::string qs = dir.write("q.txt", "# x0 y0 x1 y1 [radius]\n10 30 90 30\n\n10 30 90 30 11\n50 10 50 50 9\n");
  r = run("path " + h5 + " --queries " + qs, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string a, b, c, d;
  std::getline(lines, a), std::getline(lines, b), std::getline(lines, c);
  EXPECT_EQ(a.rfind("found: length", 0), 0u) << a;
  EXPECT_EQ(b.rfind("start_too_close", 0), 0u) << b;
  EXPECT_EQ(c.rfind("found", 0), 0u) << c;
  EXPECT_FALSE(std::getline(lines, d)) << d;
  EXPECT_TRUE(contains(r.err, "3 queries in")) << r.err;
  for (const char* threads : {"1", "2"}) {
    const Outcome t = run("path " + h5 + " --queries " + qs + " --threads " + threads, dir);
    EXPECT_EQ(t.out, r.out) << "--threads " << threads << ": the same results in the same order";
  }
  EXPECT_TRUE(contains(r.err, "queries/s")) << r.err;
  EXPECT_TRUE(contains(r.err, "with 8 landmarks")) << "the default with --queries: " << r.err;
  for (const char* landmarks : {"0", "3"}) {
    const Outcome t = run("path " + h5 + " --queries " + qs + " --landmarks " + landmarks, dir);
    EXPECT_EQ(t.out, r.out) << "--landmarks " << landmarks << ": the same results";
    EXPECT_EQ(contains(t.err, "landmark"), landmarks[0] != '0') << t.err;
  }
  EXPECT_EQ(run("path " + h5 + " --queries " + qs + " --landmarks 33", dir).code, 2);
  // Bad usage and bad queries.
  const std::string bad = dir.write("bad.txt", "10 30 90 30\n10 30 nan 1\n");
  r = run("path " + h5 + " --queries " + bad, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "bad.txt:2: error: found 'nan' where a finite number was expected")) << r.err;
  EXPECT_EQ(run("path " + h5 + " --from 10 30", dir).code, 2);
  EXPECT_EQ(run("path " + h5 + " --from 10 30 --to 1 1 --radius -1", dir).code, 2);
  EXPECT_EQ(run("path " + pri + " --from 10 30 --to 1 1", dir).code, 2) << "a scene is not an ECM file";
}

TEST(CliPath, ReadsATileMajorFileTileByTileWithTheSameAnswers) {
  test::TempDir dir;
  const std::string pri = dir.file("c.pri"), h5 = dir.file("c.ecm.h5");
  ASSERT_EQ(run("gen city 60 -q -o " + pri, dir).code, 0);
  ASSERT_EQ(run(pri + " -q --tile 30 --format 2 -o " + h5, dir).code, 0);
  std::string queries;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 240);
  for (int i = 0; i < 40; ++i) queries += fmt::format("{} {} {} {}\n", u(rng), u(rng), u(rng), u(rng));
  const std::string qs = dir.write("q.txt", queries);
  const Outcome joined = run("path " + h5 + " --queries " + qs, dir);
  ASSERT_EQ(joined.code, 0) << joined.err;
  const Outcome tiled = run("path " + h5 + " --queries " + qs + " --tile-cache 0.25", dir);
  ASSERT_EQ(tiled.code, 0) << tiled.err;
  EXPECT_TRUE(contains(tiled.err, "tile by tile: ")) << tiled.err;
  EXPECT_FALSE(contains(tiled.err, "landmark")) << "none tile by tile: " << tiled.err;
  // Line by line: the same outcome, and route lengths equal but for the last
  // digits (the corridor may be another of the same length: a grid of streets).
  std::istringstream a(joined.out), b(tiled.out);
  std::string la, lb;
  int found = 0;
  auto length = [](const std::string& line) { return std::stod(line.substr(line.find("length ") + 7)); };
  while (std::getline(a, la)) {
    ASSERT_TRUE(std::getline(b, lb));
    EXPECT_EQ(la.substr(0, la.find(':')), lb.substr(0, lb.find(':')));
    if (la.rfind("found", 0) != 0) continue;
    ++found;
    EXPECT_NEAR(length(la), length(lb), 1e-9 * length(la)) << la << "\n" << lb;
  }
  EXPECT_FALSE(std::getline(b, lb));
  EXPECT_GT(found, 10);
  // Landmarks need the whole ECM; bad sizes are usage errors.
  EXPECT_EQ(run("path " + h5 + " --queries " + qs + " --tile-cache 1 --landmarks 3", dir).code, 2);
  EXPECT_EQ(run("path " + h5 + " --queries " + qs + " --tile-cache -1", dir).code, 2);
  // A format 1 file is read whole whatever the cache.
  const std::string v1 = dir.file("v1.ecm.h5");
  ASSERT_EQ(run(pri + " -q --tile 30 -o " + v1, dir).code, 0);
  const Outcome whole = run("path " + v1 + " --queries " + qs + " --tile-cache 1", dir);
  EXPECT_EQ(whole.out, joined.out);
  EXPECT_FALSE(contains(whole.err, "tile by tile")) << whole.err;
}

TEST(CliStdio, DashIsStandardInputOrOutputWhereTheFormatAllowsIt) {
  test::TempDir dir;
  const std::string pri = dir.file("c.pri"), h5 = dir.file("c.ecm.h5"), from_stdin = dir.file("stdin.ecm.h5");
  ASSERT_EQ(run("gen city 3 -q -o " + pri, dir).code, 0);
  ASSERT_EQ(run(pri + " -q -o " + h5, dir).code, 0);
  // The scene from standard input: the same ECM as from the file.
  Outcome r = run("- -q -o " + from_stdin, dir, pri);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run("diff " + h5 + " " + from_stdin, dir);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  r = run("check - " + h5 + " -q", dir, pri);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  // render -o -: a PNG on standard output, the summary on stderr.
  r = run("render " + h5 + " -o - --width 64", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("\x89PNG\r\n\x1a\n", 0), 0u);
  EXPECT_TRUE(contains(r.err, "-: 64 x ")) << r.err;
  EXPECT_FALSE(std::filesystem::exists("-")) << "no file named -";
  // A .ecm.h5 file cannot be standard input or output (HDF5 needs a file): said so.
  for (const std::string& args : {"diff - " + h5, "check " + pri + " -", "render - -o " + dir.file("x.png")}) {
    r = run(args, dir, h5);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_TRUE(contains(r.err, "-: a .ecm.h5 file cannot be read from standard input (HDF5 needs a file)"))
        << args << ": " << r.err;
  }
  r = run(pri + " -o -", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "cannot go to standard output")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
}

TEST(CliBuild, MostTilesGrowingIsWarnedAboutWithWhatWouldAvoidIt) {
  test::TempDir dir;
  // A city whose first halo (0.01) is far below its streets' clearance.
  const std::string pri = dir.file("c.pri");
  ASSERT_EQ(run("gen city 60 -q -o " + pri, dir).code, 0);
  Outcome r = run(pri + " --tile 64 --overlap 0.01", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "tiles grew their first window (halo 0.01")) << r.out;
  EXPECT_TRUE(contains(r.out, "--tile 128 would let most first windows hold")) << r.out;
  // Half or fewer grown: no warning (aa's streets are narrow against its tiles).
  const std::string aa = dir.file("aa.pri");
  ASSERT_EQ(run("gen aa 16 -q -o " + aa, dir).code, 0);
  r = run(aa + " --tile 64", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "; 0 grew their window")) << r.out;
  EXPECT_FALSE(contains(r.out, "grew their first window")) << r.out;
}

TEST(CliRender, DrawsABuildAndRefusesBadArguments) {
  test::TempDir dir;
  ASSERT_EQ(run("gen city 30 -o " + dir.file("c.pri"), dir).code, 0);
  ASSERT_EQ(run(dir.file("c.pri") + " -q --stats " + dir.file("c.json"), dir).code, 0);
  EXPECT_TRUE(contains(test::slurp(dir.file("c.json")), "\"format\": \"tiled_ecm build stats\""));
  Outcome r = run("render " + dir.file("c.ecm.h5") + " -o " + dir.file("c.png") + " --width 400 --tiles --clearance", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "c.png: 400 x ")) << r.out;
  EXPECT_TRUE(contains(r.out, "clearance colours from")) << r.out;
  EXPECT_TRUE(contains(r.err, "tiled_ecm: render: edges done in")) << r.err;
  EXPECT_EQ(test::slurp(dir.file("c.png")).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));

  r = run("render --help", dir);
  EXPECT_EQ(r.code, 0);
  for (const char* option : {"--width", "--view", "--tiles", "--clearance", "--markers"})
    EXPECT_TRUE(contains(r.out, option)) << option << "\n" << r.out;

  r = run("render " + dir.file("c.ecm.h5") + " -o " + dir.file("d.png") + " --view 0 0 10", dir);
  EXPECT_EQ(r.code, 2) << "--view takes four numbers";
  r = run("render " + dir.file("c.ecm.h5") + " -o " + dir.file("d.png") + " --view 5 0 1 10", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "expected x0 < x1 and y0 < y1")) << r.err;
  r = run("render " + dir.file("c.ecm.h5") + " -o " + dir.file("d.gif"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "d.gif': expected a name ending in .png or .svg")) << r.err;
  r = run("render " + dir.file("c.pri") + " -o " + dir.file("d.png"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, dir.file("c.pri") + ": error: not an HDF5 file")) << r.err;
  r = run("render " + dir.file("c.ecm.h5") + " -o /nonexistent-dir/d.png", dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("d.png")));
}

TEST(CliTileMajor, BuildCheckDiffAndRenderReadIt) {
  test::TempDir dir;
  ASSERT_EQ(run("gen city 120 -o " + dir.file("c.pri"), dir).code, 0);
  Outcome r = run(dir.file("c.pri") + " --tile 40 --format 2 -o " + dir.file("t.ecm.h5"), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "tile-major (format 2): ")) << r.out;
  EXPECT_TRUE(contains(r.out, " portals")) << r.out;
  ASSERT_EQ(run(dir.file("c.pri") + " -q --tile 0 -o " + dir.file("one.ecm.h5"), dir).code, 0);
  r = run("check " + dir.file("c.pri") + " " + dir.file("t.ecm.h5"), dir);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  r = run("diff " + dir.file("one.ecm.h5") + " " + dir.file("t.ecm.h5"), dir);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "same ECM")) << r.out;
  r = run("render " + dir.file("t.ecm.h5") + " -o " + dir.file("t.png") + " --width 300 --tiles", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, " fragments from ")) << r.out;
  EXPECT_EQ(test::slurp(dir.file("t.png")).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  r = run(dir.file("c.pri") + " --format 3 -o " + dir.file("x.ecm.h5"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.ecm.h5")));
}

/// Starts a tile-major build of `scene` into `out`, sends `signal` once its
/// temporary file exists (the file is being written), and returns the exit
/// status the shell saw.
int interrupted_build(const std::string& scene, const std::string& out, const char* signal, const test::TempDir& dir) {
  const std::string cmd = "sh -c '" + std::string(TECM_BINARY) + " " + scene +
                          " -q --threads 2 --tile 4096 --format 2 -o " + out +
                          " & pid=$!; n=0; while [ $n -lt 1200 ] && kill -0 $pid 2>/dev/null && ! ls " + out +
                          ".tmp.* >/dev/null 2>&1; do sleep 0.05; n=$((n+1)); done; sleep 0.2; kill -" + signal +
                          " $pid; wait $pid; echo $? > " + dir.file("status") + "' >/dev/null 2>&1";
  (void)std::system(cmd.c_str());
  return std::stoi(test::slurp(dir.file("status")));
}

TEST(CliTileMajor, AnInterruptedBuildLeavesNoFileAndKeepsTheOldOne) {
  test::TempDir dir;
  // About 10 s of work on two threads: the signals come once the file is being
  // written, long before the end.
  ASSERT_EQ(run("gen huge 600000 -o " + dir.file("w.pri"), dir).code, 0);
  const std::string out = dir.file("w.ecm.h5");
  auto temporaries = [&] {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.file("")))
      n += e.path().filename().string().find(".tmp.") != std::string::npos;
    return n;
  };
  // (SIGINT too, but a shell's background job ignores it, and so does the build.)
  for (const char* signal : {"TERM", "HUP"}) {
    EXPECT_NE(interrupted_build(dir.file("w.pri"), out, signal, dir), 0) << signal;
    EXPECT_FALSE(std::filesystem::exists(out)) << signal << ": no file at the output path";
    EXPECT_EQ(temporaries(), 0) << signal << ": the temporary is removed";
  }
  // SIGKILL cannot be caught: the temporary stays, under its .tmp name; a
  // file already at the output path is not touched.
  const std::string old = "an older file at the output path";
  dir.write("w.ecm.h5", old);
  EXPECT_NE(interrupted_build(dir.file("w.pri"), out, "KILL", dir), 0);
  EXPECT_EQ(test::slurp(out), old);
  EXPECT_EQ(temporaries(), 1) << "SIGKILL leaves the temporary";
  // The next output to that path removes what the killed process left.
  const std::string other = dir.write("w.ecm.h5.tmp.notapid.0", "not ours: kept");
  ASSERT_EQ(run("gen city 20 -o " + dir.file("c.pri"), dir).code, 0);
  ASSERT_EQ(run(dir.file("c.pri") + " -q --format 2 -o " + out, dir).code, 0);
  EXPECT_EQ(temporaries(), 1) << "only the stale temporary goes";
  EXPECT_TRUE(std::filesystem::exists(other));
}

TEST(CliHardening, SpecialFilesAreNeverReplacedAndSymlinksAreFollowed) {
  test::TempDir dir;
  ASSERT_EQ(run("gen city 8 -o " + dir.file("c.pri"), dir).code, 0);
  ASSERT_EQ(::mkfifo(dir.file("fifo.h5").c_str(), 0644), 0);
  Outcome r = run(dir.file("c.pri") + " -o " + dir.file("fifo.h5"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "is a FIFO: expected a regular file or a new name")) << r.err;
  EXPECT_TRUE(std::filesystem::is_fifo(dir.file("fifo.h5")));
  r = run(dir.file("c.pri") + " -q --stats /dev/null", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "/dev/null is a character device")) << r.err;
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/null"));
  // A symlink is followed: its target is written, the link stays.
  std::filesystem::create_directory(dir.file("sub"));
  std::filesystem::create_symlink("sub/target.ecm.h5", dir.file("link.ecm.h5"));
  r = run(dir.file("c.pri") + " -q -o " + dir.file("link.ecm.h5"), dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::is_symlink(dir.file("link.ecm.h5")));
  EXPECT_TRUE(std::filesystem::is_regular_file(dir.file("sub/target.ecm.h5")));
  EXPECT_EQ(run("check " + dir.file("c.pri") + " " + dir.file("link.ecm.h5") + " -q", dir).code, 0);
  // Hostile option values are usage errors naming the value.
  r = run(dir.file("c.pri") + " -q --overlap nan", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--overlap")) << r.err;
  r = run(dir.file("c.pri") + " -q --threads abc", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--threads abc: expected a whole number from 0 (all cores) to 4096")) << r.err;
  EXPECT_FALSE(contains(r.err, "--threads: --threads")) << r.err;
}

}  // namespace
}  // namespace tecm
