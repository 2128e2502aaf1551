// The exact test of a vertex key with four or more sites
// (backends/one_point.h), on keys whose answer is known by construction:
// cocircular points, a square's centre, a corner, a straight wall split at
// a T, a kite (an irrational centre), and keys of two vertices merged.
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <vector>

#include "tiled_ecm/backends/one_point.h"

namespace tecm {
namespace {

/// Sites from points and segments (pairs of point indices); the key is every
/// site named.
struct Key {
  Sites sites;
  std::vector<SiteId> key;
  void point(std::int64_t x, std::int64_t y) {
    key.push_back(point_site(static_cast<std::uint32_t>(sites.points.size())));
    sites.points.push_back({x, y});
  }
  /// A segment between two points added with `end` (not in the key).
  std::uint32_t end(std::int64_t x, std::int64_t y) {
    sites.points.push_back({x, y});
    return static_cast<std::uint32_t>(sites.points.size() - 1);
  }
  void segment(std::uint32_t a, std::uint32_t b) {
    key.push_back(segment_site(static_cast<std::uint32_t>(sites.segments.size())));
    sites.segments.push_back({a, b, SegmentSide::left});
  }
  void in_key(std::uint32_t p) { key.push_back(point_site(p)); }
  KeyPoint test(double hx, double hy) {
    std::sort(key.begin(), key.end());
    return one_point_of_key(sites, key, {hx, hy});
  }
};

TEST(OnePoint, FourCocircularPointsMeetAndAMovedOneDoesNot) {
  for (std::int64_t dx : {0, 1}) {
    Key s;  // on the circle of radius 5 about (0, 0): 3-4-5 points
    s.point(5, 0);
    s.point(3 + dx, 4);
    s.point(-4, 3);
    s.point(0, -5);
    EXPECT_EQ(s.test(0, 0), dx == 0 ? KeyPoint::one : KeyPoint::none) << dx;
  }
}

TEST(OnePoint, TheCentreOfASquareRoomTouchesItsFourWalls) {
  // Walls of a 10 x 10 room, seen from inside; and of a 10 x 12 room.
  for (std::int64_t h : {10, 12}) {
    Key r;
    const auto a = r.end(0, 0), b = r.end(10, 0), c = r.end(10, h), d = r.end(0, h);
    r.segment(a, b);
    r.segment(b, c);
    r.segment(c, d);
    r.segment(d, a);
    EXPECT_EQ(r.test(5, static_cast<double>(h) / 2), h == 10 ? KeyPoint::one : KeyPoint::none) << h;
  }
}

TEST(OnePoint, ACornerOfFourSegmentsIsOnePoint) {
  Key s;
  const auto o = s.end(0, 0);
  for (auto [x, y] : std::vector<std::pair<int, int>>{{7, 1}, {-3, 5}, {-2, -9}, {4, -4}}) s.segment(o, s.end(x, y));
  s.in_key(o);
  EXPECT_EQ(s.test(0, 0), KeyPoint::one);
}

// P, the end of two segments, and a wall 3 below P.  Straight through P
// (both perpendiculars at P are one line): the point 1.5 below P touches all
// four.  Turning at P by any amount: the perpendiculars cross only at P.
TEST(OnePoint, AnEndOfTwoSegmentsMeetsAWallOnlyIfTheyGoStraightOn) {
  for (std::int64_t turn : {0, 1}) {
    Key s;
    const auto p = s.end(0, 0);
    s.segment(s.end(-1000, 0), p);
    s.segment(p, s.end(1000000, turn));
    s.in_key(p);
    s.segment(s.end(-2000, -3), s.end(2000, -3));
    EXPECT_EQ(s.test(0, -1.5), turn == 0 ? KeyPoint::one : KeyPoint::none) << turn;
  }
}

// Two nearly parallel segments whose left ends lie 2 apart on one vertical
// line, and the two ends (fuzz seed 7, scene 43).  The perpendiculars at the
// ends cross at y = 8/7, not on the ends' bisector y = 1; mirrored (slopes
// -3 and 3 in a million) they cross on it and the four sites meet.
TEST(OnePoint, TheEndsOfTwoNearlyParallelSegmentsAreTwoVertices) {
  for (std::int64_t rise : {3, 4}) {
    Key s;
    const auto p = s.end(0, 0), q = s.end(0, 2);
    s.segment(p, s.end(1000000, -3));
    s.segment(q, s.end(1000000, 2 + rise));
    s.in_key(p);
    s.in_key(q);
    EXPECT_EQ(s.test(0, 1), rise == 3 ? KeyPoint::one : KeyPoint::none) << rise;
  }
}

// A kite is tangential, and the centre of its incircle is irrational when
// its two pairs of sides have incommensurable lengths (9 sqrt 2 and
// sqrt 181): decided along the symmetry axis, a root in Q(sqrt D).  Moving
// the top corner up a grid step breaks the symmetry, and the incircle.
TEST(OnePoint, AKitesIrrationalIncentreIsOnePoint) {
  for (std::int64_t dx : {0, 1}) {
    Key s;
    const auto l = s.end(-9, 0), b = s.end(0, -9), r = s.end(10, 0), t = s.end(0, 9 + dx);
    s.segment(l, b);
    s.segment(b, r);
    s.segment(r, t);
    s.segment(t, l);
    // The incentre: on y = 0 at x = (9 sqrt 181 - 90 sqrt 2) / (9 sqrt 2 + sqrt 181) ~ 0.2446.
    EXPECT_EQ(s.test(0.2446, 0), dx == 0 ? KeyPoint::one : KeyPoint::none) << dx;
  }
}

// One line of condition (the walls y = -5 and y = 5 give y = 0) and a point
// and a segment on it that meet no common point of it: the point (5, 0) is
// 5 away from (0, 0) and (10, 0) only, and the slanted wall (length squared
// 68, incommensurable with the walls') is not 5 away from either.
TEST(OnePoint, NoCommonRootAlongTheOneLineIsNone) {
  Key s;
  s.segment(s.end(-10, -5), s.end(10, -5));
  s.segment(s.end(10, 5), s.end(-10, 5));
  s.point(5, 0);
  s.segment(s.end(-20, -4), s.end(-18, 4));
  EXPECT_EQ(s.test(0, 0), KeyPoint::none);
}

// Four segments at general angles (lengths squared 401, 404, 409, 442: no
// two commensurable) and no end among the sites give no condition linear in
// the point: not decided here.
TEST(OnePoint, FourSegmentsAtGeneralAnglesAreUndecided) {
  Key s;
  s.segment(s.end(-10, -3), s.end(10, -4));
  s.segment(s.end(7, -10), s.end(5, 10));
  s.segment(s.end(10, 5), s.end(-10, 2));
  s.segment(s.end(-6, 10), s.end(-7, -11));
  EXPECT_EQ(s.test(0, 0), KeyPoint::undecided);
}

// The exact comparison with a vertex's circle: the circumcentre of (0, 0),
// (1000000, 0) and (0, 1000001) against a fourth point exactly on, just
// inside and just outside the circle (by 1e-12 of its radius), and against
// the tangent at (0, 0) (direction (1000001, -1000000)), from (0, 0) and
// through it, and the tangent moved out and in by (1, 1).
TEST(OnePoint, AnotherSiteIsComparedWithTheCircleExactly) {
  Key s;
  s.point(0, 0);
  s.point(1000000, 0);
  s.point(0, 1000001);
  s.end(1000000, 1000001);  // on the circle
  s.end(1000000, 1000002);  // outside: farther
  s.end(999999, 1000001);   // inside: nearer
  const auto wall = [&](std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1) {
    const auto a = s.end(x0, y0), b = s.end(x1, y1);
    s.sites.segments.push_back({a, b, SegmentSide::both});
  };
  wall(0, 0, 1000001, -1000000);               // tangent, from the touching point
  wall(-1000001, 1000000, 1000001, -1000000);  // tangent, through it
  wall(-1000002, 999999, 1000000, -1000001);   // moved out
  wall(-1000000, 1000001, 1000002, -999999);   // moved in
  std::sort(s.key.begin(), s.key.end());
  KeyPoint verdict;
  const std::optional<ExactVertex> x = ExactVertex::of(s.sites, s.key, {500000, 500000.5}, verdict);
  ASSERT_TRUE(x.has_value());
  EXPECT_EQ(verdict, KeyPoint::one);
  EXPECT_EQ(x->compare(s.sites, point_site(3)), 0);
  EXPECT_EQ(x->compare(s.sites, point_site(4)), 1);
  EXPECT_EQ(x->compare(s.sites, point_site(5)), -1);
  EXPECT_EQ(x->compare(s.sites, segment_site(0)), 0);
  EXPECT_EQ(x->compare(s.sites, segment_site(1)), 0);
  EXPECT_EQ(x->compare(s.sites, segment_site(2)), 1);
  EXPECT_EQ(x->compare(s.sites, segment_site(3)), -1);
}

}  // namespace
}  // namespace tecm
