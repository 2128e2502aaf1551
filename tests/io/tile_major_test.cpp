// The tile-major file (format_version 2, io/ecm_tiles.h) and the streaming
// build that writes it (build_tile_major): joined through its portals, the
// file holds exactly the single-tile ECM, on every family and the hard cases
// of the tiler; its bytes do not depend on the threads; one tile is read
// alone; a damaged link is bad input, not a crash.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "tiled_ecm/io/ecm_tiles.h"
#include "tiled_ecm/src/check/checker.h"
#include "tiled_ecm/src/check/diff.h"
#include "tiled_ecm/src/pipeline/ecm_file.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tiled_ecm/src/text.h"
#include "tests/io/h5_poke.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

using gen::Family;

/// Builds `scene` tile-major into `path` (tile 0: one tile) and reads it back.
EcmFile build_and_read(const Scene& scene, double tile, int threads, const std::string& path, BuildResult* result,
                       const std::string& what) {
  BuildOptions o;
  o.tile = tile;
  o.threads = threads;
  BuildResult r;
  const Status s = build_tile_major(scene, o, {path, {}, "scene.pri", "boost", tile}, r);
  EXPECT_TRUE(s.ok()) << what << ": " << s.to_string();
  EXPECT_TRUE(r.tile_major) << what;
  EXPECT_TRUE(r.ecm.vertices.empty()) << what << ": the streaming build holds no ECM";
  EcmFile file;
  const Status read = read_ecm_h5(path, file);
  EXPECT_TRUE(read.ok()) << what << ": " << read.to_string();
  if (result) *result = std::move(r);
  return file;
}

void expect_passes_check(const Scene& scene, const EcmFile& file, const std::string& what) {
  CheckReport report;
  const Status s = check_ecm(scene, file, {}, report);
  ASSERT_TRUE(s.ok()) << what << ": " << s.to_string();
  EXPECT_TRUE(report.ok()) << what << ": " << report.failure_count
                           << " failure(s); first: " << (report.failures.empty() ? "" : report.failures[0]);
}

/// Expects the tile-major file at each tile size to join to the single-tile
/// ECM bitwise; returns the results' largest tile count.
std::uint64_t expect_joins_to_single_tile(const Scene& scene, const std::vector<double>& tiles, const std::string& what,
                                          bool check_one = true) {
  BuildOptions single;
  BuildResult ref;
  EXPECT_TRUE(build_single_tile(scene, single, ref).ok()) << what;
  test::TempDir dir;
  std::uint64_t most = 0;
  for (double tile : tiles) {
    const std::string name = what + ", tile " + format_double(tile);
    BuildResult r;
    const EcmFile file = build_and_read(scene, tile, 2, dir.file("t.ecm.h5"), &r, name);
    most = std::max<std::uint64_t>(most, r.tiles.size());
    EXPECT_EQ(first_bitwise_difference(ref.ecm, file.ecm), "") << name;
    EXPECT_EQ(file.ecm.event_points, ref.ecm.event_points) << name;
    if (check_one && tile == tiles.back()) expect_passes_check(scene, file, name);
  }
  return most;
}

class TileMajorFamily : public ::testing::TestWithParam<gen::GenConfig> {};

TEST_P(TileMajorFamily, JoinsToTheSingleTileEcmAtEveryTileSize) {
  const gen::GenConfig c = GetParam();
  const Scene scene = test::generated(c);
  BuildOptions single;
  BuildResult ref;
  ASSERT_TRUE(build_single_tile(scene, single, ref).ok());
  const double extent = test::extent_of(ref.sites);
  const std::uint64_t most =
      expect_joins_to_single_tile(scene, {0.0, extent / 2, extent / 3.7, extent / 16}, gen::describe(c));
  EXPECT_GE(most, 16u) << "the finest tiling must really cut the scene";
}

INSTANTIATE_TEST_SUITE_P(Families, TileMajorFamily, ::testing::ValuesIn(test::tiling_families()),
                         [](const auto& p) { return test::family_test_name(p.param, p.index); });

// The hard cases of tiler/ (tests/tiler/tile_cases_test.cpp), tile-major.
TEST(TileMajorCases, CorridorAcross39SeamsIsOneEdge) {
  const Scene scene = test::parsed("boundary 0 0 4000 0 4000 10 0 10\n");
  expect_joins_to_single_tile(scene, {100.0}, "corridor");
  test::TempDir dir;
  BuildResult r;
  const EcmFile file = build_and_read(scene, 100, 2, dir.file("c.ecm.h5"), &r, "corridor");
  EXPECT_GE(r.seam_points, 39u);
  EXPECT_GE(r.streamed.portals, 78u) << "each seam point is a portal on both sides";
  double longest = 0;
  for (const EcmEdge& e : file.ecm.edges) longest = std::max(longest, e.length);
  EXPECT_GT(longest, 3980);
}

TEST(TileMajorCases, SitesAndVerticesExactlyOnSeams) {
  const Scene scene = test::parsed(test::kSeamsThroughVerticesScene);
  expect_joins_to_single_tile(scene, {16.0, 8.0, 32.0, 5.0}, "seams through vertices");
}

TEST(TileMajorCases, SeamsThroughCoCircularJunctions) {
  const Scene scene = test::generated(test::config(gen::Family::aa, 7));
  expect_joins_to_single_tile(scene, {16.0, 32.0, 48.0, 12.0, 20.0, 4.0}, "aa 7");
}

TEST(TileMajorCases, PlazaWiderThanEveryHalo) {
  const Scene scene = test::generated(test::config(gen::Family::plaza, 1536, 2));
  expect_joins_to_single_tile(scene, {48.0, 100.0}, "plaza 1536", /*check_one=*/false);
}

TEST(TileMajorCases, CgalTilesJoinToTheBoostSingleTile) {
  const Scene scene = test::generated(test::config(gen::Family::city, 300, 4));
  BuildOptions single;
  BuildResult ref;
  ASSERT_TRUE(build_single_tile(scene, single, ref).ok());
  test::TempDir dir;
  BuildOptions o;
  o.backend = "cgal";
  o.tile = test::extent_of(ref.sites) / 3.7;
  o.threads = 2;
  BuildResult r;
  ASSERT_TRUE(build_tile_major(scene, o, {dir.file("g.ecm.h5"), {}, "s", "cgal", o.tile}, r).ok());
  EcmFile file;
  ASSERT_TRUE(read_ecm_h5(dir.file("g.ecm.h5"), file).ok());
  EXPECT_EQ(first_bitwise_difference(ref.ecm, file.ecm), "");
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(TileMajorFile, BitwiseIdenticalForAnyThreadCount) {
  const Scene scene = test::generated(test::config(gen::Family::city, 600, 3));
  test::TempDir dir;
  for (int deflate : {0, 4}) {
    std::string first;
    for (int threads : {1, 2, 3}) {
      BuildOptions o;
      o.tile = 60;
      o.threads = threads;
      H5WriteOptions h5;
      h5.deflate = deflate;
      BuildResult r;
      const std::string path = dir.file("t" + std::to_string(threads) + ".ecm.h5");
      ASSERT_TRUE(build_tile_major(scene, o, {path, h5, "scene.pri", "boost", o.tile}, r).ok());
      EXPECT_GE(r.tiles.size(), 16u);
      const std::string bytes = bytes_of(path);
      ASSERT_FALSE(bytes.empty());
      if (first.empty())
        first = bytes;
      else
        EXPECT_TRUE(bytes == first) << threads << " threads, deflate " << deflate << ": the file differs";
    }
  }
}

TEST(TileMajorFile, OneTileIsReadAlone) {
  const Scene scene = test::generated(test::config(gen::Family::city, 900, 8));
  test::TempDir dir;
  BuildOptions single;
  BuildResult ref;
  ASSERT_TRUE(build_single_tile(scene, single, ref).ok());
  const double extent = test::extent_of(ref.sites);
  BuildOptions o;
  o.tile = std::nextafter(extent / 8, 1e300);  // 8 tiles across the longer side
  o.threads = 2;
  BuildResult r;
  const std::string path = dir.file("city.ecm.h5");
  ASSERT_TRUE(build_tile_major(scene, o, {path, {}, "scene.pri", "boost", o.tile}, r).ok());
  TileMajorReader reader;
  ASSERT_TRUE(reader.open(path).ok());
  const std::uint32_t count = reader.tile_count(), nx = reader.layout().nx, ny = reader.layout().ny;
  ASSERT_EQ(count, nx * ny);
  ASSERT_GE(count, 48u);
  EXPECT_EQ(reader.rows_read(), 0u) << "opening reads the index only";
  std::uint64_t all_rows = 0;
  for (std::uint32_t t = 0; t < count; ++t) {
    const TileIndexRow& i = reader.index(t);
    all_rows += i.node_count + i.site_count + i.fragment_count + i.portal_count;
  }
  const std::uint32_t id = ny / 2 * nx + nx / 2;
  TileMajorReader::Tile tile;
  ASSERT_TRUE(reader.read_tile(id, tile).ok());
  const TileIndexRow& i = reader.index(id);
  EXPECT_GT(i.node_count, 0u);
  EXPECT_EQ(reader.rows_read(), i.node_count + i.site_count + i.fragment_count + i.portal_count);
  EXPECT_LT(reader.rows_read() * 16, all_rows) << "one tile of " << count << " reads a small part of the file";
  EXPECT_EQ(tile.nodes.size(), i.node_count);
  EXPECT_EQ(tile.portals.size(), i.portal_count);
  // Its nodes lie in its half-open core; its vertices are the ECM's there.
  std::uint64_t vertices = 0;
  for (const TileNodeRow& n : tile.nodes) {
    EXPECT_TRUE(n.x >= i.core[0] && n.x < i.core[2] && n.y >= i.core[1] && n.y < i.core[3]);
    vertices += n.degree != 2;
  }
  EXPECT_EQ(vertices, i.vertices);
  std::uint64_t expected = 0;
  for (const EcmVertex& v : ref.ecm.vertices)
    expected += v.x >= i.core[0] && v.x < i.core[2] && v.y >= i.core[1] && v.y < i.core[3];
  EXPECT_EQ(vertices, expected);
  // The closest point on every node's sites is as far as its clearance.
  for (const TileNodeRow& n : tile.nodes)
    for (std::uint32_t k = 0; k < n.site_count; ++k) {
      const TileNodeSiteRow& s = tile.node_sites[n.site_offset + k];
      EXPECT_NEAR(std::hypot(s.x - n.x, s.y - n.y), n.clearance, 1e-9 * extent);
    }
  // A view inside that core names that tile only.
  const double cx = (i.core[0] + i.core[2]) / 2, cy = (i.core[1] + i.core[3]) / 2;
  EXPECT_EQ(reader.tiles_in(cx, cy, cx + 1e-6, cy + 1e-6), std::vector<std::uint32_t>{id});
  EXPECT_EQ(reader.tiles_in(-1e300, -1e300, 1e300, 1e300).size(), count);
}

using test::poke_u32;

TEST(TileMajorFile, DamagedLinksAndIndicesAreBadInput) {
  const Scene scene = test::generated(test::config(gen::Family::city, 200, 2));
  test::TempDir dir;
  BuildOptions o;
  o.tile = 40;
  o.threads = 2;
  BuildResult r;
  const std::string good = dir.file("good.ecm.h5");
  ASSERT_TRUE(build_tile_major(scene, o, {good, {}, "scene.pri", "boost", o.tile}, r).ok());
  ASSERT_GT(r.streamed.portals, 4u);
  struct Damage {
    const char* dataset;
    const char* field;
    std::uint32_t value;
    const char* expected;  ///< in the message
  };
  for (const Damage& d : {Damage{"/ecm/portals", "link_index", 0xfffffff0u, "linked to"},
                          Damage{"/ecm/portals", "link_tile", 0xfffffff0u, "linked to tile"},
                          Damage{"/ecm/portals", "fragment", 0xfffffff0u, "fragment"},
                          Damage{"/ecm/fragments", "end0", 0xfffffff0u, "/ecm/fragments row"},
                          Damage{"/ecm/fragments", "a", 0xfffffff0u, "sites"},
                          Damage{"/ecm/nodes", "site_count", 0xfffffff0u, "/ecm/nodes row"},
                          Damage{"/ecm/node_sites", "site", 0xfffffff0u, "sites"}}) {
    const std::string bad = dir.file("bad.ecm.h5");
    std::filesystem::copy_file(good, bad, std::filesystem::copy_options::overwrite_existing);
    poke_u32(bad, d.dataset, d.field, 0, d.value);
    EcmFile file;
    const Status s = read_ecm_h5(bad, file);
    EXPECT_EQ(s.code(), StatusCode::bad_input) << d.dataset << " " << d.field << ": " << s.to_string();
    EXPECT_NE(s.message().find(d.expected), std::string::npos) << d.dataset << " " << d.field << ": " << s.message();
  }
  // A seam portal linked to another real portal (not its partner).
  const std::string bad = dir.file("swapped.ecm.h5");
  std::filesystem::copy_file(good, bad, std::filesystem::copy_options::overwrite_existing);
  TileMajorReader reader;
  ASSERT_TRUE(reader.open(good).ok());
  std::uint64_t row = 0;
  for (std::uint32_t t = 0; t < reader.tile_count() && row == 0; ++t) {
    TileMajorReader::Tile tile;
    ASSERT_TRUE(reader.read_tile(t, tile).ok());
    for (std::size_t k = 0; k < tile.portals.size(); ++k)
      if (tile.portals[k].kind == Portal::seam) {
        row = reader.index(t).portal_first + k;
        const std::uint32_t other = tile.portals[k].link_index == 0 ? 1 : 0;
        poke_u32(bad, "/ecm/portals", "link_index", row, other);
        break;
      }
  }
  EcmFile file;
  const Status s = read_ecm_h5(bad, file);
  EXPECT_EQ(s.code(), StatusCode::bad_input) << s.to_string();
}

}  // namespace
}  // namespace tecm
