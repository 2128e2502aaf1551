// The exact region Booleans (src/region.h) against brute force: the winding
// number of every input ring at sample points, counted directly, decides
// whether a point is in the region; the output boundary must agree wherever
// a point is farther than snap rounding can move an edge (one step), its
// pieces must meet only at shared endpoints, and disjoint thin polygons (the
// slivers Boost.Polygon lost vertices of, issue 24) must come back exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "tiled_ecm/src/region.h"
#include "tiled_ecm/src/snap_round.h"
#include "tests/test_geometry.h"

namespace tecm {
namespace {

using Ring = std::vector<IPoint>;

int winding(const std::vector<DirectedEdge>& edges, const IPoint& q2) {
  int w = 0;
  for (const DirectedEdge& e : edges) w += test::winding_step(e.a, e.b, q2);
  return w;
}

void expect_planar(const std::vector<DirectedEdge>& edges, const std::string& what) {
  std::vector<SnapSegment> segs;
  for (const DirectedEdge& e : edges) segs.push_back({e.a, e.b, 0});
  const auto bad = find_improper_pair(segs);
  EXPECT_FALSE(bad.has_value()) << what << ": output pieces " << bad->first << " and " << bad->second << " cross";
  // Closed: every vertex has as many pieces in as out.
  std::map<IPoint, int> degree;
  for (const DirectedEdge& e : edges) {
    ++degree[e.a];
    --degree[e.b];
  }
  for (const auto& [p, d] : degree) EXPECT_EQ(d, 0) << what << ": open at (" << p.x << ", " << p.y << ")";
}

/// Random rings: star-shaped around a centre, or random walks that cross themselves.
Ring random_ring(std::mt19937_64& rng, std::int64_t extent, bool walk) {
  std::uniform_int_distribution<int> count(3, walk ? 30 : 12);
  const int n = count(rng);
  Ring r;
  std::uniform_int_distribution<std::int64_t> coord(0, extent);
  if (walk) {
    for (int i = 0; i < n; ++i) r.push_back({coord(rng), coord(rng)});
    return r;
  }
  const double cx = static_cast<double>(coord(rng)), cy = static_cast<double>(coord(rng));
  std::uniform_real_distribution<double> rad(0.05 * static_cast<double>(extent), 0.3 * static_cast<double>(extent));
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const double d = rad(rng);
    r.push_back({std::llround(cx + d * std::cos(a)), std::llround(cy + d * std::sin(a))});
  }
  return r;
}

TEST(Region, AgreesWithWindingNumbersCountedDirectly) {
  std::mt19937_64 rng(7);
  const std::int64_t extent = 1000;
  for (int scene = 0; scene < 60; ++scene) {
    // Channel 0: one or two rings (the "boundary", or a ring wound twice);
    // channel 1: several obstacles, some crossing themselves.
    std::vector<Ring> rings0, rings1;
    rings0.push_back({{0, 0}, {extent, 0}, {extent, extent}, {0, extent}});
    if (scene % 3 == 0) rings0.push_back(random_ring(rng, extent, true));
    const int k = 1 + scene % 7;
    for (int i = 0; i < k; ++i) rings1.push_back(random_ring(rng, extent, i % 3 == 2));
    std::vector<ChannelEdge> edges;
    for (const Ring& r : rings0) add_ring_edges(r, 0, false, edges);
    for (const Ring& r : rings1) add_ring_edges(r, 1, scene % 2 == 0, edges);
    const KeepRule rules[3] = {[](std::int64_t w0, std::int64_t w1) { return w0 != 0 && w1 == 0; },
                               [](std::int64_t w0, std::int64_t) { return w0 != 0; },
                               [](std::int64_t, std::int64_t w1) { return w1 != 0; }};
    // Even scenes one rule at a time, odd ones all three over one arrangement.
    std::vector<RegionResult> together;
    if (scene % 2 == 1) {
      ASSERT_TRUE(region_boundaries(edges, rules, together).ok());
    }
    for (int rule = 0; rule < 3; ++rule) {
      const std::string what = "scene " + std::to_string(scene) + " rule " + std::to_string(rule);
      RegionResult out;
      if (scene % 2 == 1) {
        out = together[static_cast<std::size_t>(rule)];
      } else {
        ASSERT_TRUE(region_boundary(edges, rules[rule], out).ok()) << what;
      }
      expect_planar(out.boundary, what);
      std::uniform_real_distribution<double> u(-10, static_cast<double>(extent) + 10);
      int compared = 0;
      for (int s = 0; s < 400; ++s) {
        const IPoint q2{static_cast<std::int64_t>(std::floor(2 * u(rng))) | 1, static_cast<std::int64_t>(std::floor(2 * u(rng))) | 1};
        const double qx = static_cast<double>(q2.x) / 2, qy = static_cast<double>(q2.y) / 2;
        bool near = false;
        for (const ChannelEdge& e : edges)
          if (test::distance_to_segment(qx, qy, e.a, e.b) < 1.5) {
            near = true;
            break;
          }
        if (near) continue;
        std::int64_t w0 = 0, w1 = 0;
        // Per channel, counted directly over the input edges.
        for (const ChannelEdge& e : edges) (e.channel == 0 ? w0 : w1) += test::winding_step(e.a, e.b, q2);
        const bool expected = rules[rule](w0, w1);
        const int got = winding(out.boundary, q2);
        ASSERT_TRUE(got == 0 || got == 1) << what << ": the output winds " << got << " times";
        EXPECT_EQ(got == 1, expected) << what << " at (" << qx << ", " << qy << ")";
        ++compared;
      }
      EXPECT_GT(compared, 50) << what;
    }
  }
}

/// Thin quadrilaterals and slivers that meet nothing, nor pass within a step
/// of any vertex not their own: the region is exactly their union, every
/// input vertex and edge kept.
TEST(Region, DisjointSliversComeBackExactly) {
  std::mt19937_64 rng(24);
  int scenes = 0;
  for (int attempt = 0; attempt < 2000 && scenes < 300; ++attempt) {
    std::uniform_int_distribution<std::int64_t> coord(0, 8000);
    std::uniform_int_distribution<int> count(1, 4);
    std::vector<Ring> rings;
    const int k = count(rng);
    for (int i = 0; i < k; ++i) {
      // A long thin shape: a spine a-b and two points just off it.
      const IPoint a{coord(rng), coord(rng)}, b{coord(rng), coord(rng)};
      std::uniform_real_distribution<double> t(0.1, 0.9), off(1.5, 40);
      const double dx = static_cast<double>(b.x - a.x), dy = static_cast<double>(b.y - a.y);
      const double len = std::hypot(dx, dy);
      if (len < 50) continue;
      const double t1 = t(rng), t2 = t(rng), o1 = off(rng), o2 = off(rng);
      const double ax = static_cast<double>(a.x), ay = static_cast<double>(a.y);
      const IPoint c{std::llround(ax + t1 * dx - o1 * dy / len), std::llround(ay + t1 * dy + o1 * dx / len)};
      const IPoint d{std::llround(ax + t2 * dx + o2 * dy / len), std::llround(ay + t2 * dy - o2 * dx / len)};
      rings.push_back({a, d, b, c});
    }
    if (rings.empty()) continue;
    std::vector<ChannelEdge> edges;
    for (const Ring& r : rings) add_ring_edges(r, 1, true, edges);
    // Simple and apart: no two edges meet but neighbours of one ring at their
    // shared vertex, and no vertex within 1.5 steps of an edge it is not on.
    bool clean = true;
    for (std::size_t i = 0; i < edges.size() && clean; ++i)
      for (std::size_t j = i + 1; j < edges.size() && clean; ++j) {
        const bool share = edges[i].b == edges[j].a || edges[j].b == edges[i].a;
        if (!share && segments_intersect(edges[i].a, edges[i].b, edges[j].a, edges[j].b)) clean = false;
        for (const IPoint& p : {edges[j].a, edges[j].b})
          if (p != edges[i].a && p != edges[i].b &&
              test::distance_to_segment(static_cast<double>(p.x), static_cast<double>(p.y), edges[i].a, edges[i].b) < 1.5)
            clean = false;
      }
    for (const Ring& r : rings)
      if (twice_signed_area(r) == 0) clean = false;
    if (!clean) continue;
    ++scenes;
    RegionResult out;
    ASSERT_TRUE(region_boundary(edges, [](std::int64_t, std::int64_t w1) { return w1 != 0; }, out).ok());
    std::vector<DirectedEdge> expected;
    for (const ChannelEdge& e : edges) expected.push_back({e.a, e.b});
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(out.boundary, expected) << "scene " << scenes << ": " << out.boundary.size() << " pieces for "
                                      << expected.size() << " edges";
    Int128 sum = 0;
    for (const Ring& r : rings) {
      const Int128 a = twice_signed_area(r);
      sum += a < 0 ? -a : a;
    }
    EXPECT_TRUE(twice_area(out.boundary) == sum) << "scene " << scenes;
  }
  EXPECT_GE(scenes, 200);
}

/// Hand-made cases: touching squares merge along the shared edge (which is
/// listed as inside the region); a spike
/// (a ring doubling back) is a thin piece outside the region; a square drawn
/// twice is wound twice and still one region; a bow tie under nonzero winding.
TEST(Region, HandMadeCases) {
  auto run = [](const std::vector<Ring>& rings, const KeepRule& keep) {
    std::vector<ChannelEdge> edges;
    for (const Ring& r : rings) add_ring_edges(r, 1, false, edges);
    RegionResult out;
    EXPECT_TRUE(region_boundary(edges, keep, out).ok());
    return out;
  };
  const KeepRule nonzero = [](std::int64_t, std::int64_t w1) { return w1 != 0; };
  // Two unit-10 squares side by side: one 20x10 rectangle, six pieces (the
  // shared vertices stay), area 200.
  RegionResult two = run({{{0, 0}, {10, 0}, {10, 10}, {0, 10}}, {{10, 0}, {20, 0}, {20, 10}, {10, 10}}}, nonzero);
  EXPECT_EQ(two.boundary.size(), 6u);
  EXPECT_TRUE(twice_area(two.boundary) == 400);
  EXPECT_EQ(two.inside, (std::vector<DirectedEdge>{{{10, 0}, {10, 10}}})) << "the shared edge, inside the union";
  EXPECT_TRUE(two.outside.empty());
  // A square with a spike out of its top: the spike is thin.
  RegionResult spike = run({{{0, 0}, {10, 0}, {10, 10}, {5, 10}, {5, 20}, {5, 10}, {0, 10}}}, nonzero);
  EXPECT_TRUE(twice_area(spike.boundary) == 200);
  ASSERT_EQ(spike.outside.size(), 1u);
  EXPECT_EQ(spike.outside[0], (DirectedEdge{{5, 10}, {5, 20}}));
  EXPECT_TRUE(spike.inside.empty());
  // Twice around: winding 2, one region.
  RegionResult twice = run({{{0, 0}, {10, 0}, {10, 10}, {0, 10}, {0, 0}, {10, 0}, {10, 10}, {0, 10}}}, nonzero);
  EXPECT_EQ(twice.boundary.size(), 4u);
  EXPECT_TRUE(twice_area(twice.boundary) == 200);
  // A bow tie: two triangles meeting at (5, 5), both kept under nonzero.
  RegionResult bow = run({{{0, 0}, {10, 10}, {10, 0}, {0, 10}}}, nonzero);
  EXPECT_EQ(bow.boundary.size(), 6u);
  EXPECT_TRUE(twice_area(bow.boundary) == 100);  // two triangles of area 25, wound -1 and +1: both kept
}

}  // namespace
}  // namespace tecm
