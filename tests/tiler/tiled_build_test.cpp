// The contract of DESIGN.md §2 for the tiled build: for every family, tile
// size (the scene's extent over 1, 2, 3.7, 8 and 16, so that cores align with
// nothing) and thread count, the ECM equals the single-tile ECM exactly, and
// passes the independent checker.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tiled_ecm/src/check/checker.h"
#include "tiled_ecm/src/check/diff.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tests/test_check.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

using gen::Family;

class TiledFamily : public ::testing::TestWithParam<gen::GenConfig> {};

TEST_P(TiledFamily, EqualsTheSingleTileBuildForEveryTileSizeAndThreadCount) {
  const gen::GenConfig c = GetParam();
  const Scene scene = test::generated(c);
  BuildOptions single;
  BuildResult ref;
  ASSERT_TRUE(build_single_tile(scene, single, ref).ok());
  test::expect_passes_check(scene, ref, gen::describe(c));
  const double extent = test::extent_of(ref.sites);
  std::uint64_t most_tiles = 0;
  for (double k : {1.0, 2.0, 3.7, 8.0, 16.0})
    for (int threads : {1, 2}) {
      BuildOptions o;
      o.tile = extent / k;
      o.threads = threads;
      BuildResult r;
      const std::string what = gen::describe(c) + ", tile extent/" + std::to_string(k) + ", " + std::to_string(threads) + " threads";
      const Status s = build(scene, o, r);
      ASSERT_TRUE(s.ok()) << what << ": " << s.to_string();
      most_tiles = std::max<std::uint64_t>(most_tiles, r.tiles.size());
      EXPECT_EQ(first_bitwise_difference(ref.ecm, r.ecm), "") << what;
      if (k == 3.7 && threads == 2) test::expect_passes_check(scene, r, what);
    }
  EXPECT_GE(most_tiles, 16u) << "the finest tiling must really cut the scene";
}

INSTANTIATE_TEST_SUITE_P(Families, TiledFamily, ::testing::ValuesIn(test::tiling_families()),
                         [](const auto& p) { return test::family_test_name(p.param, p.index); });

// 300 triangular rooms of walls meeting at one point: 300 faces there, more
// than the 255 that FreeSides names in a byte (the rest in its wide labels),
// each room with its own corner node at the centre.
TEST(TiledBuild, ThreeHundredRoomsMeetingAtOnePoint) {
  const int n = 300;
  std::string text = "boundary -12000 -12000 12000 -12000 12000 12000 -12000 12000\npolyline";
  std::string spokes;
  for (int k = 0; k <= n; ++k) {
    const double a = 2 * M_PI * (k % n) / n;
    const long x = std::lround(10000 * std::cos(a)), y = std::lround(10000 * std::sin(a));
    text += " " + std::to_string(x) + " " + std::to_string(y);
    if (k < n) spokes += "segment 0 0 " + std::to_string(x) + " " + std::to_string(y) + "\n";
  }
  const Scene scene = test::parsed(text + "\n" + spokes);
  BuildOptions single;
  BuildResult ref;
  ASSERT_TRUE(build_single_tile(scene, single, ref).ok());
  test::expect_passes_check(scene, ref, "300 rooms");
  std::size_t corners = 0;  // ECM vertices at the centre: one per room
  for (const EcmVertex& v : ref.ecm.vertices) corners += v.x == 0 && v.y == 0;
  EXPECT_EQ(corners, static_cast<std::size_t>(n));
  BuildOptions o;
  o.tile = test::extent_of(ref.sites) / 3.7;
  BuildResult r;
  ASSERT_TRUE(build(scene, o, r).ok());
  EXPECT_EQ(first_bitwise_difference(ref.ecm, r.ecm), "");
}

// Issue 5: tiles computed by CGAL merge into the ECM of one Boost tile.
TEST(TiledBackends, TiledCgalEqualsSingleTileBoost) {
  for (const auto& [f, n] : std::vector<std::pair<Family, std::uint64_t>>{
           {Family::city, 400}, {Family::aa, 12}, {Family::mccmp, 3}, {Family::random, 300}, {Family::degsegments, 64}}) {
    const gen::GenConfig c = test::config(f, n, 4);
    const Scene scene = test::generated(c);
    BuildOptions boost_single, cgal_tiled;
    BuildResult ref, r;
    ASSERT_TRUE(build_single_tile(scene, boost_single, ref).ok());
    cgal_tiled.backend = "cgal";
    cgal_tiled.tile = test::extent_of(ref.sites) / 3.7;
    cgal_tiled.threads = 2;
    const Status s = build(scene, cgal_tiled, r);
    ASSERT_TRUE(s.ok()) << gen::describe(c) << ": " << s.to_string();
    EXPECT_GE(r.tiles.size(), 9u);
    EXPECT_EQ(first_bitwise_difference(ref.ecm, r.ecm), "") << gen::describe(c) << " tiled with cgal";
  }
}

}  // namespace
}  // namespace tecm
