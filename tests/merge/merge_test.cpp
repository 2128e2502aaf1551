// The merge on hand-made tile outputs: matched seam points join fragments into
// pieces and disappear; a seam point whose two tiles disagree on its position,
// or that has no partner, fails the run naming the tiles and the key; a tile
// whose backend fails is reported with its name and the backend's message.
#include <gtest/gtest.h>

#include "tiled_ecm/merge/merge.h"
#include "tiled_ecm/backends/backend.h"
#include "tiled_ecm/src/kernel/free_sides.h"
#include "tiled_ecm/src/normalize.h"
#include "tiled_ecm/tiler/site_index.h"
#include "tiled_ecm/tiler/tile_build.h"

namespace tecm {
namespace {

/// Two tiles side by side (cores [0,10) and [10,20) x [0,10)); each owns one
/// node, and a piece of sites 2 and 5 runs from one to the other across the
/// seam x = 10.
struct TwoTiles {
  TileGrid grid;
  std::vector<TileOutput> tiles;
  TwoTiles(long double left_q = 4, long double right_q = 4) {
    grid.ox = 0;
    grid.oy = 0;
    grid.size = 10;
    grid.nx = 2;
    grid.ny = 1;
    tiles.resize(2);
    const SiteId key_a[3] = {2, 5, 8}, key_b[3] = {2, 5, 9};
    const SeamKey seam{2, 5, 0, 0, 0, 10};
    for (std::uint32_t t = 0; t < 2; ++t) {
      TileOutput& o = tiles[t];
      o.id = t;
      o.core = grid.core(t, 0);
      o.owned.add_node(t == 0 ? std::span<const SiteId>(key_a) : std::span<const SiteId>(key_b),
                       LPoint{t == 0 ? 3.0L : 17.0L, 5.0L});
      o.seams.push_back({seam, LPoint{10.0L, t == 0 ? left_q : right_q}});
      o.fragments.push_back({{FragmentEnd{FragmentEnd::owned, 0}, FragmentEnd{FragmentEnd::seam, 0}}, 2, 5});
    }
  }
};

TEST(Merge, MatchedSeamPointsJoinFragmentsIntoOnePiece) {
  TwoTiles two;
  MaGraph g;
  MergeStats st;
  const Status s = merge_tiles(two.grid, two.tiles, g, &st);
  ASSERT_TRUE(s.ok()) << s.to_string();
  EXPECT_EQ(g.nodes.size(), 2u);
  ASSERT_EQ(g.pieces.size(), 1u) << "the seam point is gone: one piece from node to node";
  EXPECT_NE(g.pieces[0].n0, g.pieces[0].n1);
  EXPECT_EQ(g.pieces[0].a, 2u);
  EXPECT_EQ(g.pieces[0].b, 5u);
  EXPECT_EQ(st.seam_points, 1u);
  EXPECT_EQ(st.fragments, 2u);
}

TEST(Merge, TilesThatDisagreeOnASeamPointFailNamingBothAndTheKey) {
  TwoTiles two(4, 4.000001L);
  MaGraph g;
  const Status s = merge_tiles(two.grid, two.tiles, g);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::internal);
  EXPECT_NE(s.message().find("sites 2 and 5 on x = 10"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("tile (0, 0)"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("tile (1, 0)"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("disagree"), std::string::npos) << s.message();
}

TEST(Merge, ASeamPointWithoutPartnerFails) {
  TwoTiles two;
  two.tiles[1].fragments.clear();
  MaGraph g;
  const Status s = merge_tiles(two.grid, two.tiles, g);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("has no partner"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("from tile (0, 0)"), std::string::npos) << s.message();
}

TEST(Merge, AFragmentEndingAtANodeNobodyOwnsFails) {
  TwoTiles two;
  const SiteId key[3] = {1, 3, 7};
  two.tiles[0].refs.add_node(key, LPoint{10.0L, 9.0L});
  two.tiles[0].fragments.push_back({{FragmentEnd{FragmentEnd::owned, 0}, FragmentEnd{FragmentEnd::ref, 0}}, 1, 3});
  MaGraph g;
  const Status s = merge_tiles(two.grid, two.tiles, g);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("that no tile owns"), std::string::npos) << s.message();
}

class FailingBackend final : public Backend {
 public:
  std::string_view name() const override { return "failing"; }
  Status build(const TileInput&, Diagram&) const override {
    return Status::internal("CGAL error: precondition violation! (a deliberately broken tile)");
  }
};

TEST(Merge, AFailedTileIsReportedWithItsNameAndTheBackendsText) {
  Scene scene;
  const std::vector<double> box{0, 0, 64, 0, 64, 64, 0, 64}, rect{20, 20, 30, 20, 30, 30, 20, 30};
  ASSERT_TRUE(scene.add(Kind::boundary, box).ok());
  ASSERT_TRUE(scene.add(Kind::polygon, rect).ok());
  Sites sites;
  NormalizeReport report;
  NormalizeOptions n;
  n.grid = 1;
  ASSERT_TRUE(normalize(scene, n, sites, report).ok());
  const FreeSides free_sides(sites);
  const SiteIndex index(sites, 16);
  const FailingBackend backend;
  TileContext ctx;
  ctx.free_sides = &free_sides;
  ctx.index = &index;
  ctx.backend = &backend;
  ctx.grid = TileGrid::covering(index.bounds(), 16);
  ctx.halo = 2;
  TileOutput out;
  const Status s = run_tile(ctx, ctx.grid.nx + 2, out);  // tile (2, 1)
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("tile (2, 1)"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("precondition violation! (a deliberately broken tile)"), std::string::npos) << s.message();
}

// The real CGAL backend on input that breaks the backend contract (two
// crossing segments, which normalization never lets through): the tile fails
// with its name and CGAL's complaint; nothing crashes.
TEST(Merge, CgalOnCrossingSegmentsFailsItsTileWithItsName) {
  Sites sites;
  sites.grid.step = 1;
  sites.points = {{0, 0}, {0, 40}, {40, 0}, {40, 40}};
  sites.segments = {{0, 3, SegmentSide::both}, {1, 2, SegmentSide::both}};
  Status error;
  const auto cgal = make_backend("cgal", error);
  ASSERT_NE(cgal, nullptr);
  Diagram d;
  const Status direct = cgal->build(TileInput::whole(sites), d);
  ASSERT_FALSE(direct.ok());
  EXPECT_NE(direct.message().find("kept 5 of the tile's 6 sites"), std::string::npos) << direct.message();
  EXPECT_NE(direct.message().find("crossing segments"), std::string::npos) << direct.message();

  const FreeSides free_sides(sites);
  const SiteIndex index(sites, 16);
  TileContext ctx;
  ctx.free_sides = &free_sides;
  ctx.index = &index;
  ctx.backend = cgal.get();
  ctx.grid = TileGrid::covering(index.bounds(), 32);
  ctx.halo = 4;
  TileOutput out;
  const Status s = run_tile(ctx, 0, out);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("tile (0, 0)"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("CGAL Segment_Delaunay_graph_2 kept"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace tecm
