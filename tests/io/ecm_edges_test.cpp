// EcmEdgeStream (io/ecm_edges.h): a tile-major file walked tile by tile,
// never joined, gives exactly the single-tile ECM's edges (each with the
// same nodes, closest points, length and least clearance, bitwise; the same
// vertices), on every family and the tiler's hard cases; with the least cache
// (9 tiles) it reads tiles again and still does; a format_version 1 file streams
// its rows in order; a damaged file is bad input, never a crash.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "tiled_ecm/io/ecm_edges.h"
#include "tiled_ecm/io/ecm_tiles.h"
#include "tiled_ecm/src/pipeline/ecm_file.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tiled_ecm/src/text.h"
#include "tests/io/h5_poke.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

/// An edge as bytes: its nodes, length and least clearance.
std::string edge_bytes(const EcmNode* nodes, std::size_t count, double length, double min_clearance) {
  static_assert(sizeof(EcmNode) == 7 * sizeof(double) + 2 * sizeof(SiteId), "no padding to compare");
  std::string b(count * sizeof(EcmNode) + 2 * sizeof(double), '\0');
  std::memcpy(b.data(), nodes, count * sizeof(EcmNode));
  std::memcpy(b.data() + count * sizeof(EcmNode), &length, sizeof length);
  std::memcpy(b.data() + count * sizeof(EcmNode) + sizeof length, &min_clearance, sizeof min_clearance);
  return b;
}

std::vector<std::string> sorted_edges(const Ecm& ecm) {
  std::vector<std::string> out;
  for (const EcmEdge& e : ecm.edges)
    out.push_back(edge_bytes(ecm.nodes.data() + e.node_offset, e.node_count, e.length, e.min_clearance));
  std::sort(out.begin(), out.end());
  return out;
}

struct Streamed {
  std::vector<std::string> edges;  ///< sorted
  std::uint64_t vertices = 0;      ///< distinct ids
  EdgeStreamStats stats;
  Status status;
};

Streamed stream(const std::string& path, bool join, std::uint64_t cache_bytes) {
  Streamed s;
  EcmReader reader;
  s.status = reader.open(path, join);
  if (!s.status.ok()) return s;
  EcmEdgeStream edges;
  s.status = edges.open(reader, cache_bytes);
  if (!s.status.ok()) return s;
  std::map<std::uint64_t, std::pair<double, double>> at;  // vertex id: its position
  WholeEdge e;
  bool got = false;
  while ((s.status = edges.next(e, got)).ok() && got) {
    s.edges.push_back(edge_bytes(e.nodes.data(), e.nodes.size(), e.length, e.min_clearance));
    for (auto [id, n] : {std::pair{e.v0, e.nodes.front()}, std::pair{e.v1, e.nodes.back()}}) {
      const auto [it, fresh] = at.emplace(id, std::pair{n.x, n.y});
      const bool same = fresh || it->second == std::pair{n.x, n.y};
      EXPECT_TRUE(same) << "vertex " << id << " at two positions";
    }
  }
  std::sort(s.edges.begin(), s.edges.end());
  s.vertices = at.size();
  s.stats = edges.stats();
  return s;
}

/// Each tile size: the tile-major file's streamed edges are the single-tile
/// ECM's; the last size also with the least cache (9 tiles).  Returns the most tiles.
std::uint64_t expect_streams_single_tile(const Scene& scene, const std::vector<double>& tiles,
                                         const std::string& what) {
  BuildResult ref;
  EXPECT_TRUE(build_single_tile(scene, {}, ref).ok()) << what;
  const std::vector<std::string> expected = sorted_edges(ref.ecm);
  test::TempDir dir;
  std::uint64_t most = 0;
  for (double tile : tiles) {
    const std::string name = what + ", tile " + format_double(tile);
    BuildOptions o;
    o.tile = tile;
    o.threads = 2;
    BuildResult r;
    const std::string path = dir.file("t.ecm.h5");
    const Status built = build_tile_major(scene, o, {path, {}, "scene.pri", "boost", tile}, r);
    EXPECT_TRUE(built.ok()) << name << ": " << built.to_string();
    most = std::max<std::uint64_t>(most, r.tiles.size());
    for (std::uint64_t cache : {std::uint64_t{64} << 20, std::uint64_t{1}}) {
      if (cache == 1 && tile != tiles.back()) continue;
      const Streamed s = stream(path, /*join=*/false, cache);
      EXPECT_TRUE(s.status.ok()) << name << ": " << s.status.to_string();
      EXPECT_EQ(s.edges.size(), expected.size()) << name;
      EXPECT_TRUE(s.edges == expected) << name << ", cache " << cache << ": the streamed edges differ";
      EXPECT_EQ(s.vertices, ref.ecm.vertices.size()) << name;
      EXPECT_EQ(s.stats.tiles, r.tiles.size()) << name;
      if (cache == 1) {
        EXPECT_EQ(s.stats.most_resident, std::min<std::uint64_t>(9, r.tiles.size())) << name;
        if (r.tiles.size() > 16) {
          EXPECT_GT(s.stats.loads, s.stats.tiles) << name << ": evicted tiles are read again";
        }
      } else {
        EXPECT_EQ(s.stats.loads, s.stats.tiles) << name << ": each tile read once";
      }
    }
  }
  return most;
}

class EdgeStreamFamily : public ::testing::TestWithParam<gen::GenConfig> {};

TEST_P(EdgeStreamFamily, TileByTileEdgesAreTheSingleTileEcms) {
  const gen::GenConfig c = GetParam();
  const Scene scene = test::generated(c);
  BuildResult ref;
  ASSERT_TRUE(build_single_tile(scene, {}, ref).ok());
  const double extent = test::extent_of(ref.sites);
  EXPECT_GE(expect_streams_single_tile(scene, {0.0, extent / 3.7, extent / 16}, gen::describe(c)), 16u);
}

INSTANTIATE_TEST_SUITE_P(Families, EdgeStreamFamily, ::testing::ValuesIn(test::tiling_families()),
                         [](const auto& p) { return test::family_test_name(p.param, p.index); });

TEST(EdgeStreamCases, CorridorAcross39SeamsIsOneEdgeThroughEveryTile) {
  const Scene scene = test::parsed("boundary 0 0 4000 0 4000 10 0 10\n");
  expect_streams_single_tile(scene, {100.0}, "corridor");
}

TEST(EdgeStreamCases, SeamsThroughVerticesAndCoCircularJunctions) {
  expect_streams_single_tile(test::parsed(test::kSeamsThroughVerticesScene), {16.0, 8.0, 5.0},
                             "seams through vertices");
  expect_streams_single_tile(test::generated(test::config(gen::Family::aa, 7)), {16.0, 12.0, 4.0}, "aa 7");
}

TEST(EdgeStreamCases, PlazaWiderThanEveryHalo) {
  expect_streams_single_tile(test::generated(test::config(gen::Family::plaza, 1536, 2)), {48.0}, "plaza 1536");
}

TEST(EdgeStream, FormatOneAndJoinedFilesStreamTheirRowsInOrder) {
  const Scene scene = test::generated(test::config(gen::Family::city, 300, 3));
  BuildResult ref;
  ASSERT_TRUE(build_single_tile(scene, {}, ref).ok());
  test::TempDir dir;
  EcmFile file;
  set_obstacles(ref.sites, file);
  file.ecm = ref.ecm;
  const std::string v1 = dir.file("v1.ecm.h5");
  ASSERT_TRUE(write_ecm_h5(v1, file).ok());
  EcmReader reader;
  ASSERT_TRUE(reader.open(v1).ok());
  EXPECT_TRUE(reader.joined());
  EcmEdgeStream edges;
  ASSERT_TRUE(edges.open(reader).ok());
  WholeEdge e;
  bool got = false;
  std::size_t i = 0;
  while (edges.next(e, got).ok() && got) {
    ASSERT_LT(i, ref.ecm.edges.size());
    const EcmEdge& x = ref.ecm.edges[i];
    EXPECT_EQ(e.v0, x.v0);
    EXPECT_EQ(e.v1, x.v1);
    EXPECT_EQ(edge_bytes(e.nodes.data(), e.nodes.size(), e.length, e.min_clearance),
              edge_bytes(ref.ecm.nodes.data() + x.node_offset, x.node_count, x.length, x.min_clearance))
        << "edge " << i;
    ++i;
  }
  EXPECT_EQ(i, ref.ecm.edges.size());
  EXPECT_EQ(edges.stats().loads, 0u) << "read by rows";
  // A tile-major file joined at open streams the joined rows.
  BuildOptions o;
  o.tile = test::extent_of(ref.sites) / 5;
  BuildResult r;
  const std::string v2 = dir.file("v2.ecm.h5");
  ASSERT_TRUE(build_tile_major(scene, o, {v2, {}, "scene.pri", "boost", o.tile}, r).ok());
  const Streamed joined = stream(v2, /*join=*/true, 1 << 20);
  ASSERT_TRUE(joined.status.ok()) << joined.status.to_string();
  EXPECT_TRUE(joined.edges == sorted_edges(ref.ecm));
  EXPECT_EQ(joined.stats.loads, 0u);
}

TEST(EdgeStream, DamagedFilesAreBadInputNamingTheRow) {
  const Scene scene = test::generated(test::config(gen::Family::city, 200, 2));
  test::TempDir dir;
  BuildOptions o;
  o.tile = 40;
  o.threads = 2;
  BuildResult r;
  const std::string good = dir.file("good.ecm.h5");
  ASSERT_TRUE(build_tile_major(scene, o, {good, {}, "scene.pri", "boost", o.tile}, r).ok());
  ASSERT_TRUE(stream(good, false, 1 << 20).status.ok());
  TileMajorReader reader;
  ASSERT_TRUE(reader.open(good).ok());
  // The first seam portal, the first node portal, an event point.
  std::uint64_t seam = ~0ull, node_portal = ~0ull, event = ~0ull;
  std::uint32_t seam_link = 0, node_link = 0;
  for (std::uint32_t t = 0; t < reader.tile_count(); ++t) {
    TileMajorReader::Tile tile;
    ASSERT_TRUE(reader.read_tile(t, tile).ok());
    for (std::size_t k = 0; k < tile.portals.size(); ++k) {
      const std::uint64_t row = reader.index(t).portal_first + k;
      if (tile.portals[k].kind == Portal::seam && seam == ~0ull) {
        seam = row;
        seam_link = tile.portals[k].link_index;
      }
      if (tile.portals[k].kind == Portal::node && node_portal == ~0ull) {
        node_portal = row;
        node_link = tile.portals[k].link_index;
      }
    }
    for (std::size_t k = 0; k < tile.nodes.size() && event == ~0ull; ++k)
      if (tile.nodes[k].degree == 2) event = reader.index(t).node_first + k;
  }
  ASSERT_NE(seam, ~0ull);
  ASSERT_NE(node_portal, ~0ull);
  ASSERT_NE(event, ~0ull);
  struct Damage {
    const char* dataset;
    const char* field;
    std::uint64_t row;
    std::uint32_t value;
    const char* expected;  ///< in the message
  };
  for (const Damage& d :
       {Damage{"/ecm/portals", "link_index", seam, seam_link == 0 ? 1u : 0u, "not linked back"},
        Damage{"/ecm/portals", "link_index", node_portal, node_link == 0 ? 1u : 0u, "/ecm/portals row"},
        Damage{"/ecm/nodes", "degree", event, 3, "fragment end(s) meet it"},
        Damage{"/ecm/nodes", "degree", event, 0xfffffff0u, "fragment end(s) meet it"},
        Damage{"/ecm/fragments", "a", 0, 0xfffffff0u, "expected two sites"},
        Damage{"/ecm/node_sites", "site", 0, 0xfffffff0u, "sites"}}) {
    const std::string bad = dir.file("bad.ecm.h5");
    std::filesystem::copy_file(good, bad, std::filesystem::copy_options::overwrite_existing);
    test::poke_u32(bad, d.dataset, d.field, d.row, d.value);
    const Streamed s = stream(bad, false, 1 << 20);
    EXPECT_EQ(s.status.code(), StatusCode::bad_input) << d.dataset << " " << d.field << ": " << s.status.to_string();
    EXPECT_NE(s.status.message().find(d.expected), std::string::npos)
        << d.dataset << " " << d.field << ": " << s.status.message();
  }
}

// Random damage, one field of one row at a time: the stream ends with bad
// input or, where the damage happens to keep the file consistent, with edges;
// never a crash, a hang or an internal error.
TEST(EdgeStream, RandomlyDamagedFilesNeverCrash) {
  const Scene scene = test::generated(test::config(gen::Family::city, 120, 4));
  test::TempDir dir;
  BuildOptions o;
  o.tile = 30;
  BuildResult r;
  const std::string good = dir.file("good.ecm.h5");
  ASSERT_TRUE(build_tile_major(scene, o, {good, {}, "scene.pri", "boost", o.tile}, r).ok());
  ASSERT_GT(r.streamed.portals, 8u);
  struct Field {
    const char* dataset;
    const char* field;
    std::uint64_t rows;
  };
  const std::vector<Field> fields = {
      {"/ecm/nodes", "degree", r.streamed.nodes},        {"/ecm/nodes", "site_offset", r.streamed.nodes},
      {"/ecm/nodes", "site_count", r.streamed.nodes},    {"/ecm/node_sites", "site", r.streamed.nodes},
      {"/ecm/fragments", "a", r.streamed.fragments},     {"/ecm/fragments", "b", r.streamed.fragments},
      {"/ecm/fragments", "end0", r.streamed.fragments},  {"/ecm/fragments", "end1", r.streamed.fragments},
      {"/ecm/fragments", "kind1", r.streamed.fragments}, {"/ecm/portals", "fragment", r.streamed.portals},
      {"/ecm/portals", "side", r.streamed.portals},      {"/ecm/portals", "kind", r.streamed.portals},
      {"/ecm/portals", "link_tile", r.streamed.portals}, {"/ecm/portals", "link_index", r.streamed.portals}};
  std::mt19937_64 rng(17);
  int refused = 0;
  for (int i = 0; i < 120; ++i) {
    const Field& f = fields[rng() % fields.size()];
    const std::uint64_t row = rng() % f.rows;
    const std::uint32_t value =
        rng() % 3 == 0 ? static_cast<std::uint32_t>(rng()) : static_cast<std::uint32_t>(rng() % 8);
    const std::string bad = dir.file("bad.ecm.h5");
    std::filesystem::copy_file(good, bad, std::filesystem::copy_options::overwrite_existing);
    test::poke_u32(bad, f.dataset, f.field, row, value);
    const Streamed s = stream(bad, false, 1 << 16);
    EXPECT_TRUE(s.status.ok() || s.status.code() == StatusCode::bad_input)
        << f.dataset << " " << f.field << " row " << row << " = " << value << ": " << s.status.to_string();
    refused += !s.status.ok();
  }
  EXPECT_GT(refused, 60) << "most damage is caught";
}

}  // namespace
}  // namespace tecm
