#include "tiled_ecm/src/geometry.h"

#include "tiled_ecm/src/kernel/bisector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace tecm {
namespace {

TEST(Orient, SignsAndExactnessFarFromTheOrigin) {
  EXPECT_EQ(orient({0, 0}, {1, 0}, {0, 1}), 1);
  EXPECT_EQ(orient({0, 0}, {0, 1}, {1, 0}), -1);
  EXPECT_EQ(orient({0, 0}, {2, 2}, {5, 5}), 0);
  // Products near 2^124: doubles would round these to zero.
  const std::int64_t big = std::int64_t{1} << 61;
  EXPECT_EQ(orient({-big, -big}, {big, big}, {big - 1, big}), 1);
  EXPECT_EQ(orient({-big, -big}, {big, big}, {big, big - 1}), -1);
}

TEST(SegmentsIntersect, CrossingTouchingCollinearAndApart) {
  EXPECT_TRUE(segments_intersect({0, 0}, {4, 4}, {0, 4}, {4, 0}));    // X
  EXPECT_TRUE(segments_intersect({0, 0}, {4, 0}, {2, 0}, {2, 5}));    // T: endpoint on interior
  EXPECT_TRUE(segments_intersect({0, 0}, {4, 0}, {4, 0}, {6, 3}));    // shared endpoint
  EXPECT_TRUE(segments_intersect({0, 0}, {4, 0}, {2, 0}, {8, 0}));    // collinear overlap
  EXPECT_FALSE(segments_intersect({0, 0}, {4, 0}, {5, 0}, {8, 0}));   // collinear, apart
  EXPECT_FALSE(segments_intersect({0, 0}, {4, 4}, {0, 1}, {3, 4}));   // parallel
  EXPECT_FALSE(segments_intersect({0, 0}, {4, 0}, {2, 1}, {2, 5}));   // T that stops short
}

TEST(RingIsSimple, AcceptsSimpleRejectsEachDefect) {
  const std::vector<IPoint> square{{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  EXPECT_TRUE(ring_is_simple(square));
  const std::vector<IPoint> bowtie{{0, 0}, {4, 4}, {4, 0}, {0, 4}};
  EXPECT_FALSE(ring_is_simple(bowtie));
  const std::vector<IPoint> repeated{{0, 0}, {4, 0}, {4, 4}, {4, 0}, {0, 4}};
  EXPECT_FALSE(ring_is_simple(repeated));
  const std::vector<IPoint> spike{{0, 0}, {4, 0}, {8, 0}, {2, 0}, {0, 4}};  // folds back on itself
  EXPECT_FALSE(ring_is_simple(spike));
  const std::vector<IPoint> touching{{0, 0}, {8, 0}, {8, 8}, {4, 0}, {0, 8}};  // vertex on an edge
  EXPECT_FALSE(ring_is_simple(touching));
  const std::vector<IPoint> collinear{{0, 0}, {2, 0}, {4, 0}, {4, 4}, {0, 4}};  // allowed: no fold
  EXPECT_TRUE(ring_is_simple(collinear));
}

TEST(SignedArea, OrientationAndValue) {
  const std::vector<IPoint> ccw{{0, 0}, {4, 0}, {4, 3}, {0, 3}};
  EXPECT_EQ(static_cast<long long>(twice_signed_area(ccw)), 24);
  const std::vector<IPoint> cw{{0, 0}, {0, 3}, {4, 3}, {4, 0}};
  EXPECT_EQ(static_cast<long long>(twice_signed_area(cw)), -24);
}

TEST(PointInRing, InsideOutside) {
  const std::vector<Vec2> tri{{0, 0}, {10, 0}, {0, 10}};
  EXPECT_TRUE(point_in_ring({1, 1}, tri));
  EXPECT_FALSE(point_in_ring({6, 6}, tri));
  EXPECT_FALSE(point_in_ring({-1, 1}, tri));
}

TEST(CirclePolygon, ContainsTheCircleWithTangentEdges) {
  for (int n : {3, 4, 7, 32, 1000}) {
    const auto p = circle_polygon(5, -3, 2, n);
    ASSERT_EQ(p.size(), static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const Vec2 a = p[k], b = p[(k + 1) % n];
      // Distance from the centre to each edge's line is the radius: edges are tangent.
      const double cross = (b.x - a.x) * (-3 - a.y) - (b.y - a.y) * (5 - a.x);
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      EXPECT_NEAR(cross / len, 2.0, 1e-12) << "n=" << n << " edge " << k;
    }
    EXPECT_NEAR(p[0].x, 5 + 2 / std::cos(std::numbers::pi / n), 1e-12);
    EXPECT_DOUBLE_EQ(p[0].y, -3);
  }
}

TEST(Bbox, GrowAndIntersect) {
  Bbox b;
  EXPECT_TRUE(b.empty());
  b.add(0, 0);
  b.add(10, 20);
  const Bbox g = b.grown(0.05);
  EXPECT_DOUBLE_EQ(g.xmin, -0.5);
  EXPECT_DOUBLE_EQ(g.ymax, 21);
  Bbox touching;
  touching.add(10, 20);
  touching.add(11, 30);
  EXPECT_TRUE(b.intersects(touching));
  Bbox apart;
  apart.add(10.5, 0);
  apart.add(11, 1);
  EXPECT_FALSE(b.intersects(apart));
}

}  // namespace
}  // namespace tecm

// bisector_point inverts bisector_param, and its points are equidistant from
// the two sites (brute-force distances): a line of two points, a line of two
// segments, and a parabola of a point and a segment.
TEST(Bisector, PointAtAParameterIsOnTheCurve) {
  using namespace tecm;
  Sites s;
  s.points = {{0, 0}, {10, 0}, {3, 7}, {-20, 30}, {40, 35}, {-5, -40}, {30, -55}};
  s.segments = {{3, 4, SegmentSide::both}, {5, 6, SegmentSide::both}};
  struct Case {
    SiteId a, b;
    LPoint on;
  };
  const Case cases[] = {{point_site(0), point_site(1), {5, 3}},
                        {point_site(2), segment_site(0), {3, 20}},
                        {segment_site(0), segment_site(1), {10, -5}}};
  for (const Case& k : cases) {
    const Bisector c = make_bisector(s, k.a, k.b, k.on);
    ASSERT_NE(c.kind, Bisector::Kind::none);
    const long double t0 = bisector_param(c, k.on);
    for (long double dt : {-3.0L, -0.5L, 0.0L, 0.25L, 2.0L}) {
      const long double t = t0 + dt * (c.kind == Bisector::Kind::parabola ? 30 : 1);
      const LPoint p = bisector_point(c, t);
      EXPECT_NEAR(static_cast<double>(bisector_param(c, p)), static_cast<double>(t), 1e-9 * (1 + std::fabs(static_cast<double>(t))));
      // Equidistant, by distances to the whole lines/points (the curve's own
      // definition, not clamped to the segments).
      auto dist = [&](SiteId id) -> long double {
        const SiteShape sh = site_shape(s, id);
        if (!sh.segment) return std::hypot(p.x - sh.p.x, p.y - sh.p.y);
        const long double dx = sh.q.x - sh.p.x, dy = sh.q.y - sh.p.y;
        return std::fabs(dx * (p.y - sh.p.y) - dy * (p.x - sh.p.x)) / std::hypot(dx, dy);
      };
      EXPECT_NEAR(static_cast<double>(dist(k.a)), static_cast<double>(dist(k.b)), 1e-9) << k.a << " " << k.b << " t " << static_cast<double>(t);
    }
  }
}
