// Sparse tiles and --tile auto (issue 23), against independent references:
// the site index's free-space test against Embree's inside-obstacle index and
// a brute-force boundary winding on the scene as written, its nearest-site
// distance against the minimum over every site, the skipped tiles against a
// brute-force test of every core, and every tiled ECM against the single tile.
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <random>
#include <set>

#include "tiled_ecm/src/normalize.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tests/test_util.h"
#include "tiled_ecm/tiler/auto_tile.h"
#include "tiled_ecm/tiler/inside_index.h"
#include "tiled_ecm/tiler/site_index.h"

namespace tecm {
namespace {

using LD = long double;

Sites sites_of(const Scene& scene, double grid = 0) {
  NormalizeOptions n;
  n.grid = grid;
  Sites s;
  NormalizeReport report;
  EXPECT_TRUE(normalize(scene, n, s, report).ok());
  return s;
}

LD brute_nearest(const Sites& s, const LPoint& q) {
  LD best = std::numeric_limits<LD>::infinity();
  for (std::uint32_t j = 0; j < s.segments.size(); ++j)
    best = std::min(best, site_distance(site_shape(s, segment_site(j)), q));
  for (std::uint32_t i : s.isolated) best = std::min(best, site_distance(site_shape(s, point_site(i)), q));
  return best;
}

bool brute_meets(const Sites& s, const IBox& box) {
  for (const SiteSegment& g : s.segments)
    if (segment_meets_box(s.points[g.a], s.points[g.b], box)) return true;
  for (std::uint32_t i : s.isolated) {
    const IPoint p = s.points[i];
    if (p.x >= box.x0 && p.x <= box.x1 && p.y >= box.y0 && p.y <= box.y1) return true;
  }
  return false;
}

/// Free space of the scene as written: inside the boundary (its winding,
/// counted here), in no obstacle (Embree's index).
class WrittenSpace {
 public:
  explicit WrittenSpace(const Scene& scene) : rings_(scene_rings(scene)) {
    EXPECT_TRUE(InsideIndex::build(rings_.obstacles, 1, index_).ok());
  }
  bool free_at(const Vec2& q) const {
    int w = 0;
    const auto& r = rings_.boundary;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const Vec2 a = r[i], b = r[(i + 1) % r.size()];
      const LD cross = (LD{b.x} - a.x) * (LD{q.y} - a.y) - (LD{b.y} - a.y) * (LD{q.x} - a.x);
      if (a.y <= q.y && b.y > q.y && cross > 0) ++w;
      if (a.y > q.y && b.y <= q.y && cross < 0) --w;
    }
    return w != 0 && !index_->inside(q);
  }

 private:
  SceneRings rings_;
  std::unique_ptr<InsideIndex> index_;
};

std::vector<gen::GenConfig> scenes() {
  std::vector<gen::GenConfig> out{test::config(gen::Family::city, 300, 3), test::config(gen::Family::overlap, 120, 4),
                                  test::config(gen::Family::mccmp, 3), test::config(gen::Family::random, 200, 5)};
  gen::GenConfig two_opt = test::config(gen::Family::random, 200, 6);
  two_opt.random_kind = gen::RandomKind::two_opt;
  out.push_back(two_opt);
  return out;
}

TEST(SiteIndex, FreeAtAgreesWithTheWrittenSceneAwayFromSites) {
  for (const gen::GenConfig& c : scenes()) {
    const Scene scene = test::generated(c);
    const Sites sites = sites_of(scene);
    const IBox b = site_bounds(sites);
    const SiteIndex index(sites, std::max<std::int64_t>(1, (b.x1 - b.x0) / 16));
    const WrittenSpace space(scene);
    std::mt19937_64 rng(7);
    const std::int64_t pad = (b.x1 - b.x0) / 20;
    std::uniform_int_distribution<std::int64_t> ux(b.x0 - pad, b.x1 + pad), uy(b.y0 - pad, b.y1 + pad);
    int compared = 0, free = 0;
    for (int k = 0; k < 3000; ++k) {
      const IPoint p{ux(rng), uy(rng)};
      // Snapping moves the sites by under a step: points farther than that
      // are on the same side in the scene as written and in its sites.
      if (brute_nearest(sites, {LD(p.x), LD(p.y) + 0.5L}) < 4) continue;
      const Vec2 w = sites.world(p);
      const bool expected = space.free_at({w.x, w.y + sites.grid.step / 2});
      EXPECT_EQ(index.free_at(p.x, p.y), expected) << gen::describe(c) << " at (" << p.x << ", " << p.y << ")";
      ++compared;
      free += expected;
    }
    EXPECT_GT(compared, 1000) << gen::describe(c);
    EXPECT_GT(free, 50) << gen::describe(c) << ": some probes must be in free space";
    EXPECT_GT(compared - free, 50) << gen::describe(c) << ": and some outside it";
  }
}

TEST(SiteIndex, NearestDistanceIsTheLeastOverAllSites) {
  for (const gen::GenConfig& c : scenes()) {
    const Sites sites = sites_of(test::generated(c));
    const IBox b = site_bounds(sites);
    for (std::int64_t cells : {1, 7, 64}) {
      const SiteIndex index(sites, std::max<std::int64_t>(1, (b.x1 - b.x0) / cells));
      std::mt19937_64 rng(11);
      const LD span = LD(b.x1 - b.x0);
      std::uniform_real_distribution<double> u(-0.5, 1.5);  // far outside the sites too
      for (int k = 0; k < 300; ++k) {
        const LPoint q{LD(b.x0) + span * u(rng), LD(b.y0) + span * u(rng)};
        EXPECT_EQ(index.nearest_distance(q), brute_nearest(sites, q)) << gen::describe(c) << ", " << cells;
      }
    }
  }
}

/// The tiled ECM equals the single tile's, bitwise.
BuildResult expect_tiled_equals_single(const Scene& scene, BuildOptions o, const std::string& what) {
  BuildResult ref, r;
  EXPECT_TRUE(build_single_tile(scene, o, ref).ok());
  const Status s = build(scene, o, r);
  EXPECT_TRUE(s.ok()) << what << ": " << s.to_string();
  EXPECT_TRUE(ref.ecm == r.ecm) << what << ": tiled " << r.ecm.vertices.size() << " vertices, single "
                                << ref.ecm.vertices.size();
  EXPECT_GT(r.ecm.vertices.size(), 0u) << what;
  return r;
}

TEST(SparseTiles, SkipsExactlyTheSitelessCoresOutsideFreeSpace) {
  // A sea (a polygon with a harbour cut out of it) inside the boundary, an
  // island in the harbour and a lake drawn inside the sea.
  const Scene scene = test::parsed(
      "boundary 0 0 1000 0 1000 1000 0 1000\n"
      "polygon 50 50 950 50 950 950 50 950\nhole 400 400 600 400 600 610 400 600\n"
      "rect 450 450 470 470\nrect 100 700 300 900\npoint 500 560\n");
  WrittenSpace space(scene);
  for (int threads : {1, 2}) {
    BuildOptions o;
    o.grid = 1;
    o.tile = 37;
    o.threads = threads;
    const BuildResult r = expect_tiled_equals_single(scene, o, "sea, tile 37");
    std::uint64_t skipped = 0;
    for (const TileSummary& t : r.tiles) {
      const Vec2 centre = r.sites.world({t.core.x0 + t.core.width() / 2, t.core.y0 + t.core.height() / 2});
      const bool expected = !brute_meets(r.sites, t.core) && !space.free_at({centre.x, centre.y + 0.5});
      EXPECT_EQ(t.iterations == 0, expected)
          << "core [" << t.core.x0 << ", " << t.core.x1 << "] x [" << t.core.y0 << ", " << t.core.y1 << "]";
      skipped += t.iterations == 0;
    }
    EXPECT_EQ(skipped, r.skipped_tiles);
    EXPECT_GT(skipped, 300u) << "most of the sea's tiles";
  }
}

TEST(SparseTiles, EmptyFreeCoresTakeOneWindowAndEqualTheSingleTile) {
  // A star spanning about 2M units: most tiles are empty, in or outside it.
  gen::GenConfig c = test::config(gen::Family::random, 300, 9);
  const Scene scene = test::generated(c);
  const Sites sites = sites_of(scene);
  const IBox b = site_bounds(sites);
  BuildOptions o;
  o.tile = static_cast<double>(b.x1 - b.x0) * sites.grid.step / 40;
  o.threads = 2;
  const BuildResult r = expect_tiled_equals_single(scene, o, "star 300, tile extent/40");
  std::uint64_t empty_free = 0;
  for (const TileSummary& t : r.tiles) {
    if (t.iterations == 0 || brute_meets(r.sites, t.core)) continue;
    ++empty_free;
    EXPECT_EQ(t.iterations, 1u) << "an empty core in free space takes the window its nearest site proves";
  }
  EXPECT_GT(empty_free, 200u);
  EXPECT_GT(r.skipped_tiles, 20u) << "outside the star";
}

TEST(AutoTile, TheIssuesStarIsOneTileEqualToTheReference) {
  const Scene scene = test::generated(test::config(gen::Family::random, 256, 1));
  for (int threads : {1, 2}) {
    BuildOptions o;
    o.tile_auto = true;
    o.threads = threads;
    BuildResult ref, r;
    ASSERT_TRUE(build_single_tile(scene, BuildOptions{}, ref).ok());
    ASSERT_TRUE(build(scene, o, r).ok());
    EXPECT_TRUE(r.tile_auto);
    EXPECT_TRUE(r.tiles.empty()) << r.tile_reason;
    EXPECT_TRUE(ref.ecm == r.ecm);
  }
}

// Scaled by 1000 and 1/1000: the same tiles (the grid follows the scene's
// span).  By 1000 and 1/1024 the snapped sites are the same integers up to a
// power of two, so the ECM is the same up to the scale; 1/1000 is no binary
// fraction, and its rounded coordinates may split an exactly co-circular
// junction of the city (both single and tiled): there the tiled ECM equals
// its own single tile.
TEST(AutoTile, ScalingTheSceneChangesNeitherTheTilesNorTheEcm) {
  const gen::GenConfig c = test::config(gen::Family::city, 3000, 2);
  struct Built {
    BuildResult r;
    double scale;
  };
  std::vector<Built> built;
  for (double scale : {1.0, 1000.0, 1.0 / 1024, 0.001}) {
    Scene scene;
    ValidatingSink checked(scene);
    TransformSink scaled(checked, scale, {0, 0});
    ASSERT_TRUE(gen::generate(c, scaled).ok());
    BuildOptions o;
    o.tile_auto = true;
    o.threads = 2;
    Built b{expect_tiled_equals_single(scene, o, fmt::format("city 3000 scaled by {}", scale)), scale};
    built.push_back(std::move(b));
  }
  const BuildResult& one = built[0].r;
  EXPECT_GE(one.tiles.size(), 4u) << one.tile_reason << ": the city must be tiled";
  const IBox box = site_bounds(one.sites);
  const double extent = static_cast<double>(box.x1 - box.x0) * one.sites.grid.step;
  for (const Built& b : built) {
    EXPECT_EQ(b.r.tiles_x, one.tiles_x) << "scale " << b.scale << ": " << b.r.tile_reason;
    EXPECT_EQ(b.r.tiles_y, one.tiles_y) << "scale " << b.scale;
    if (b.scale == 0.001) continue;
    ASSERT_EQ(b.r.ecm.vertices.size(), one.ecm.vertices.size()) << "scale " << b.scale;
    ASSERT_EQ(b.r.ecm.edges.size(), one.ecm.edges.size()) << "scale " << b.scale;
    for (std::size_t i = 0; i < one.ecm.vertices.size(); ++i) {
      const EcmVertex &u = one.ecm.vertices[i], &v = b.r.ecm.vertices[i];
      ASSERT_NEAR(v.x / b.scale, u.x, 1e-9 * extent) << "scale " << b.scale << ", vertex " << i;
      ASSERT_NEAR(v.y / b.scale, u.y, 1e-9 * extent) << "scale " << b.scale << ", vertex " << i;
      ASSERT_EQ(v.degree, u.degree);
    }
  }
}

TEST(AutoTile, AimsAtTheSitesPerOccupiedTileAndCountsThemRight) {
  for (const gen::GenConfig& c : {test::config(gen::Family::city, 3000, 2), test::config(gen::Family::aa, 128),
                                  test::config(gen::Family::huge, 60000, 3)}) {
    const Sites sites = sites_of(test::generated(c));
    const IBox b = site_bounds(sites);
    for (int threads : {2, 8}) {
      const AutoTile a = choose_auto_tile(sites, threads);
      ASSERT_GT(a.steps, 0) << gen::describe(c) << ": " << a.reason;
      EXPECT_EQ(a.steps & (a.steps - 1), 0) << "a power of two";
      std::set<std::pair<std::int64_t, std::int64_t>> occupied;
      for (const IPoint& p : sites.points) occupied.insert({(p.x - b.x0) / a.steps, (p.y - b.y0) / a.steps});
      EXPECT_EQ(a.occupied, occupied.size()) << gen::describe(c);
      const double per = static_cast<double>(a.sites) / static_cast<double>(a.occupied);
      EXPECT_GT(per, static_cast<double>(a.wanted) / 3) << gen::describe(c) << ": " << a.reason;
      EXPECT_LT(per, static_cast<double>(a.wanted) * 3) << gen::describe(c) << ": " << a.reason;
      EXPECT_GE(a.occupied, 2u * static_cast<std::uint64_t>(threads)) << "every thread busy: " << a.reason;
    }
    // One thread: one tile below kSingleBelowOneThread sites.
    const AutoTile one = choose_auto_tile(sites, 1);
    EXPECT_EQ(one.steps == 0, sites.points.size() + sites.segments.size() < AutoTile::kSingleBelowOneThread)
        << one.reason;
  }
  // Two far clusters: most of the box is empty, and stays a few tiles per
  // occupied one.
  std::string text;
  for (int k = 0; k < 1500; ++k)
    for (int far : {0, 50000000})
      text += fmt::format("rect {} {} {} {}\n", far + (k % 40) * 20, (k / 40) * 20, far + (k % 40) * 20 + 10,
                          (k / 40) * 20 + 10);
  const Sites sites = sites_of(test::parsed(text));
  const AutoTile a = choose_auto_tile(sites, 2);
  const IBox b = site_bounds(sites);
  ASSERT_GT(a.steps, 0) << "24,000 sites are tiled: " << a.reason;
  const double box =
      static_cast<double>((b.x1 - b.x0) / a.steps + 1) * static_cast<double>((b.y1 - b.y0) / a.steps + 1);
  EXPECT_LE(box, static_cast<double>(AutoTile::kBoxTilesPerOccupied * a.occupied)) << a.reason;
  // The cap, not the aim, set that size: each cluster is then one or two tiles.
  EXPECT_LE(a.occupied, 8u) << a.reason;
}

TEST(AutoTile, TheAimGrowsPastSixMillionSitesSoThatAbout512TilesAreOccupied) {
  // Small scenes: enough tiles for the threads, at least kLeastSites each.
  EXPECT_EQ(auto_tile_aim(40000, 2), 5000u);
  EXPECT_EQ(auto_tile_aim(12000, 8), AutoTile::kLeastSites);
  // The flat bottom of the curve up to kTargetSites x kMostTiles sites.
  for (const std::uint64_t n : {std::uint64_t{2200000}, std::uint64_t{6000000}})
    for (const int threads : {1, 2, 16}) EXPECT_EQ(auto_tile_aim(n, threads), AutoTile::kTargetSites) << n;
  EXPECT_EQ(auto_tile_aim(200000, 2), AutoTile::kTargetSites);
  EXPECT_EQ(auto_tile_aim(200000, 16), 200000u / (AutoTile::kTilesPerThread * 16)) << "every thread busy";
  // Beyond: about kMostTiles tiles (gen huge 10M has 20M sites: tiles of
  // about 39,000, which the nearest power of two makes 400 of 2048 units).
  EXPECT_EQ(auto_tile_aim(20000000, 2), 20000000u / AutoTile::kMostTiles);
  EXPECT_EQ(auto_tile_aim(200000000, 64), 200000000u / AutoTile::kMostTiles);
  for (std::uint64_t n = 1000000; n < 1000000000; n = n * 3 / 2)
    EXPECT_GE(auto_tile_aim(n + n / 2, 2), auto_tile_aim(n, 2)) << "never fewer sites a tile for more sites";
}

}  // namespace
}  // namespace tecm
