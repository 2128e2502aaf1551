// The tiled build on the cases that make tiling hard (issue 4): a plaza whose
// first windows fail the finality rule, a corridor whose edge crosses whole
// tiles without a node, sites and vertices exactly on seams, seams through
// co-circular junctions, and the finality rule itself on a hand-made tile.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "tiled_ecm/backends/backend.h"
#include "tiled_ecm/io/pri_reader.h"
#include "tiled_ecm/src/kernel/free_sides.h"
#include "tiled_ecm/src/medial_axis.h"
#include "tiled_ecm/src/normalize.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tests/test_util.h"
#include "tiled_ecm/tiler/finality.h"
#include "tiled_ecm/tiler/site_index.h"

namespace tecm {
namespace {

/// Builds the single tile (Boost) and the tiled ECM with `backend` (grid 1:
/// world = grid units) and expects them equal; returns the tiled result.
BuildResult expect_tiled_equals_single(const Scene& scene, double tile, double overlap, const std::string& what,
                                       const std::string& backend = "boost") {
  BuildOptions single;
  single.grid = 1;
  BuildResult ref, r;
  EXPECT_TRUE(build_single_tile(scene, single, ref).ok());
  BuildOptions o = single;
  o.backend = backend;
  o.tile = tile;
  o.overlap = overlap;
  o.threads = 2;
  const Status s = build(scene, o, r);
  EXPECT_TRUE(s.ok()) << what << ": " << s.to_string();
  EXPECT_TRUE(ref.ecm == r.ecm) << what << ": tiled " << r.ecm.vertices.size() << " vertices, " << r.ecm.edges.size()
                                << " edges; single " << ref.ecm.vertices.size() << ", " << ref.ecm.edges.size();
  EXPECT_GT(r.ecm.vertices.size(), 0u);
  return r;
}

TEST(TileCases, PlazaProvesTheCentralWindowsAndStillEqualsOneTile) {
  const Scene scene = test::generated(test::config(gen::Family::plaza, 1536, 2));
  BuildOptions single, tiled;
  BuildResult ref, r;
  ASSERT_TRUE(build_single_tile(scene, single, ref).ok());
  const IBox b = site_bounds(ref.sites);
  const double extent = static_cast<double>(b.x1 - b.x0) * ref.sites.grid.step;
  tiled.tile = extent / 6;  // central tiles lie in the open plaza; halo tile/8
  ASSERT_TRUE(build(scene, tiled, r).ok());
  EXPECT_TRUE(ref.ecm == r.ecm);
  // The tile holding the scene's centre has no site in its first window: it
  // takes the window the nearest site proves at once (one window, grown far
  // past the halo); tiles nearer the buildings still grow theirs.
  const std::int64_t cx = (b.x0 + b.x1) / 2, cy = (b.y0 + b.y1) / 2;
  bool found = false;
  std::uint32_t most = 0;
  for (const TileSummary& t : r.tiles) {
    most = std::max(most, t.iterations);
    if (t.core.x0 <= cx && cx < t.core.x1 && t.core.y0 <= cy && cy < t.core.y1) {
      found = true;
      EXPECT_EQ(t.iterations, 1u) << "the central tile's proven window should pass the finality rule at once";
      EXPECT_LT(t.window.x0, t.core.x0 - r.halo) << "and reach past the halo";
    }
  }
  EXPECT_TRUE(found);
  EXPECT_GT(most, 1u);
}

TEST(TileCases, CorridorEdgeCrossesWholeTilesWithoutANode) {
  const Scene scene = test::parsed("boundary 0 0 4000 0 4000 10 0 10\n");
  const BuildResult r = expect_tiled_equals_single(scene, 100, -1, "corridor");
  std::size_t empty_but_crossed = 0;
  for (const TileSummary& t : r.tiles) empty_but_crossed += t.nodes == 0 && t.fragments > 0;
  EXPECT_GE(empty_but_crossed, 30u) << "tiles in the corridor's middle hold a stretch of an edge and no node";
  // One long edge along the middle, joined across every seam.
  double longest = 0;
  for (const EcmEdge& e : r.ecm.edges) longest = std::max(longest, e.length);
  EXPECT_GT(longest, 3980);
  EXPECT_GE(r.seam_points, 39u);
}

TEST(TileCases, SitesAndVerticesExactlyOnSeams) {
  const Scene scene = test::parsed(test::kSeamsThroughVerticesScene);  // seams through vertices, edges, corners
  for (double tile : {16.0, 8.0, 32.0}) {
    const BuildResult r = expect_tiled_equals_single(scene, tile, 2, "tile " + std::to_string(tile));
    std::size_t on_seam = 0;
    for (const EcmVertex& v : r.ecm.vertices)
      on_seam += std::fmod(v.x, tile) == 0 || std::fmod(v.y, tile) == 0;
    EXPECT_GT(on_seam, 0u) << "some ECM vertex lies exactly on a seam (tile " << tile << ")";
  }
}

TEST(TileCases, SeamsThroughCoCircularJunctions) {
  // aa: squares of side 8 at pitch 16; the streets' junctions at multiples of
  // 16 are co-circular (four corners).  Tiles of 16, 32 and 48 put seams
  // through them and along the streets' centre lines; 12 and 20 cut elsewhere.
  const Scene scene = test::generated(test::config(gen::Family::aa, 7));
  for (double tile : {16.0, 32.0, 48.0, 12.0, 20.0, 4.0}) {
    const BuildResult r = expect_tiled_equals_single(scene, tile, -1, "aa 7, tile " + std::to_string(tile));
    std::size_t junctions_on_seams = 0;
    for (const EcmVertex& v : r.ecm.vertices)
      junctions_on_seams += v.degree >= 4 && (std::fmod(v.x, tile) == 0 || std::fmod(v.y, tile) == 0);
    if (std::fmod(tile, 16) == 0) {
      EXPECT_GE(junctions_on_seams, 6u) << "tile " << tile;
    }
  }
}

/// The finality rule on a hand-made tile: core [40, 60]^2 with a point A in
/// it; a point S at (50, 63), just outside the window [38, 62]^2, is what makes
/// the diagram in the core what it is (their bisector y = 53.5 crosses it).
TEST(Finality, AMissingSiteFailsTheRuleUntilTheWindowHoldsIt) {
  const Scene scene = test::parsed("boundary 0 0 100 0 100 100 0 100\npoint 50 44\npoint 50 63\n");
  Sites sites;
  NormalizeReport report;
  NormalizeOptions n;
  n.grid = 1;
  ASSERT_TRUE(normalize(scene, n, sites, report).ok());
  ASSERT_EQ(sites.grid.origin.x, 0);  // grid units are world units here
  const FreeSides free_sides(sites);
  const SiteIndex index(sites, 16);
  Status error;
  const auto backend = make_backend("boost", error);
  const IBox core{40, 40, 60, 60};
  auto final_for = [&](const IBox& window, std::size_t expect_sites) {
    const TileInput input = index.gather(window);
    EXPECT_EQ(input.points.size() + input.segments.size(), expect_sites);
    Diagram d;
    EXPECT_TRUE(backend->build(input, d).ok());
    MaGraph g;
    DiagramPlacement placement;
    EXPECT_TRUE(extract_ma(free_sides, d, g, nullptr, nullptr, &placement).ok());
    return check_finality(free_sides, input, d, placement, core, window);
  };
  const FinalityReport small = final_for(core.grown(2), 1);  // A alone: S is missing
  EXPECT_FALSE(small.final);
  EXPECT_GT(small.failed, 0u);
  EXPECT_GT(small.need_y1, 62) << "the failed disks reach past the window, towards S";
  const FinalityReport grown = final_for(core.grown(20), 2);  // A and S; the boundary is still outside
  EXPECT_TRUE(grown.final) << grown.failed << " disks failed";
  EXPECT_GT(grown.checked, 4u);
}

/// A hand-made tile: the scene's sites, its free sides and site index, and the
/// finality report of one window (or of the given sites only).
struct HandTile {
  explicit HandTile(const std::string& text) : scene(test::parsed(text)) {
    NormalizeReport report;
    NormalizeOptions n;
    n.grid = 1;
    ok = normalize(scene, n, sites, report).ok() && sites.grid.origin.x == 0 && sites.grid.origin.y == 0;
    free_sides = std::make_unique<FreeSides>(sites);
    index = std::make_unique<SiteIndex>(sites, 16);
    Status error;
    backend = make_backend("boost", error);
  }
  FinalityReport final_for(const TileInput& input, const IBox& core, const IBox& window) {
    Diagram d;
    EXPECT_TRUE(backend->build(input, d).ok());
    MaGraph g;
    placement = {};
    EXPECT_TRUE(extract_ma(*free_sides, d, g, nullptr, nullptr, &placement).ok());
    diagram = d;
    return check_finality(*free_sides, input, d, placement, core, window);
  }
  FinalityReport final_for(const IBox& core, const IBox& window) {
    return final_for(index->gather(window), core, window);
  }

  Scene scene;
  Sites sites;
  bool ok = false;
  std::unique_ptr<FreeSides> free_sides;
  std::unique_ptr<SiteIndex> index;
  std::unique_ptr<Backend> backend;
  Diagram diagram;
  DiagramPlacement placement;
};

/// Issue 24: a vertex just outside the core (within the step a neighbour's
/// reference reaches) whose disk alone passes W.  Three points whose vertex
/// v = (100.55, 50) has radius 199.55: the disk reaches x = 300.1, past the
/// window [-200, 300]^2; the two rays into the core cross x = 100 at disks
/// that fit, the third ray leaves away from the core, and the corners' disks
/// fit.  All three edges are infinite, so a rule that checks vertices only
/// through finite edges, or skips them, calls the tile final.
TEST(Finality, AVertexWhoseDiskAloneLeavesTheWindowFailsTheRule) {
  HandTile t("boundary -1000 -1000 1000 -1000 1000 1000 -1000 1000\npoint 200 223\npoint 200 -123\npoint -99 50\n");
  ASSERT_TRUE(t.ok);
  const IBox core{0, 0, 100, 100}, window = core.grown(200);
  const TileInput input = t.index->gather(window);
  ASSERT_EQ(input.points.size(), 3u);
  ASSERT_TRUE(input.segments.empty()) << "the boundary stays outside the window";
  const FinalityReport r = t.final_for(input, core, window);
  ASSERT_EQ(t.diagram.vertex_count(), 1u);
  const NodeSolution& v = t.placement.place[0];
  EXPECT_NEAR(static_cast<double>(v.q.x), 60128.0 / 598.0, 1e-9);
  EXPECT_GT(v.q.x + v.r, 300) << "the vertex's disk passes the window";
  EXPECT_FALSE(r.final) << r.checked << " disks checked";
  EXPECT_EQ(r.failed, 1u) << "only the vertex's disk fails";
  EXPECT_GT(r.need_x1, 300);
  // Grown past it, the same tile is final.
  EXPECT_TRUE(t.final_for(t.index->gather(core.grown(210)), core, core.grown(210)).final);
}

/// Issue 24: whether an edge lies in F is asked of both its sites.  A thick
/// wall whose lower side is left out of the window: the edge between its
/// upper side and the point below runs under the wall, out of F by the wall
/// and in F by the point.  The tile marks it undecided (and its disks fail the
/// rule); the single tile, whose diagram has no such excuse, says it is a bug.
TEST(Finality, AnEdgeWhoseSitesDisagreeAboutFIsUndecided) {
  HandTile t("boundary 0 0 200 0 200 200 0 200\npolygon 20 90 180 90 180 110 20 110\npoint 100 40\npoint 100 160\n");
  ASSERT_TRUE(t.ok);
  TileInput input = TileInput::whole(t.sites);
  const auto lower = std::find_if(input.segments.begin(), input.segments.end(), [&](std::uint32_t j) {
    const SiteSegment& s = t.sites.segments[j];
    return t.sites.points[s.a].y == 90 && t.sites.points[s.b].y == 90;
  });
  ASSERT_NE(lower, input.segments.end());
  input.segments.erase(lower);
  const IBox core{80, 60, 120, 100};
  const FinalityReport r = t.final_for(input, core, core.grown(10));
  EXPECT_GT(t.placement.undecided, 0u);
  EXPECT_NE(t.placement.first_undecided.find("a bug"), std::string::npos);
  EXPECT_FALSE(r.final);
  MaGraph g;
  const Status single = extract_ma(*t.free_sides, t.diagram, g);
  EXPECT_FALSE(single.ok());
  EXPECT_NE(single.message().find("disagree whether it lies in free space"), std::string::npos) << single.message();
  // The whole input: nothing undecided.
  t.final_for(TileInput::whole(t.sites), core, core.grown(10));
  EXPECT_EQ(t.placement.undecided, 0u);
}

/// Issue 24: a CGAL tile whose window holds two points only (a diagram of
/// dimension 1, no faces) failed with "unordered_map::at".
TEST(TileCases, CgalWindowWithTwoPointsOnly) {
  const Scene scene = test::parsed("pri 1\nboundary 0 0 8192 0 8192 8192 0 8192\npoint 4000 4000\npoint 4010 4000\n");
  for (const char* backend : {"boost", "cgal"}) expect_tiled_equals_single(scene, 1000, 10, backend, backend);
}

}  // namespace
}  // namespace tecm
