#include "tiled_ecm/src/normalize.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "tiled_ecm/io/pri_reader.h"
#include "tests/test_geometry.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

Scene parse(const std::string& text) { return test::parsed(text, "n.pri"); }

Sites norm(const std::string& text, NormalizeReport* report_out = nullptr, double grid = 1) {
  Sites sites;
  NormalizeReport report;
  NormalizeOptions o;
  o.grid = grid;
  const Status st = normalize(parse(text), o, sites, report);
  EXPECT_TRUE(st.ok()) << st.to_string();
  EXPECT_EQ(sites.validate(), "");
  if (report_out) *report_out = report;
  return sites;
}

/// Brute-force check of the output contract: segments meet only at shared
/// endpoints, no isolated point touches a segment.
void expect_contract(const Sites& s) {
  for (std::size_t i = 0; i < s.segments.size(); ++i) {
    const IPoint a = s.points[s.segments[i].a], b = s.points[s.segments[i].b];
    for (std::size_t j = i + 1; j < s.segments.size(); ++j) {
      const IPoint c = s.points[s.segments[j].a], d = s.points[s.segments[j].b];
      if (!segments_intersect(a, b, c, d)) continue;
      // They may share one endpoint, and must not overlap beyond it.
      const bool shared = a == c || a == d || b == c || b == d;
      ASSERT_TRUE(shared) << "segments " << i << " and " << j << " cross";
      const IPoint s0 = (a == c || a == d) ? a : b;
      const IPoint p = s0 == a ? b : a, q = (c == s0) ? d : c;
      const bool overlap = orient(p, s0, q) == 0 && (p.x - s0.x) * (q.x - s0.x) + (p.y - s0.y) * (q.y - s0.y) > 0;
      ASSERT_FALSE(overlap) << "segments " << i << " and " << j << " overlap";
    }
    for (std::uint32_t k : s.isolated) ASSERT_FALSE(segments_intersect(a, b, s.points[k], s.points[k]));
  }
}

int segments_with(const Sites& s, SegmentSide side) {
  return static_cast<int>(
      std::count_if(s.segments.begin(), s.segments.end(), [&](const SiteSegment& x) { return x.side == side; }));
}

TEST(Normalize, RoomWithASquareObstacleOrientedWithFreeSpaceOnTheLeft) {
  const Sites s = norm("boundary 0 0 10 0 10 10 0 10\nrect 4 4 6 6\n");
  ASSERT_EQ(s.points.size(), 8u);
  ASSERT_EQ(s.segments.size(), 8u);
  EXPECT_EQ(s.grid.step, 1);
  // Free space is left of every segment: the room's centre-side.
  for (const SiteSegment& seg : s.segments) {
    const IPoint a = s.points[seg.a], b = s.points[seg.b];
    const bool outer = a.x == 0 || a.x == 10 || a.y == 0 || a.y == 10;
    const IPoint probe = outer ? IPoint{5, 1} : IPoint{1, 1};  // a point of F near each ring
    if (outer) {
      EXPECT_EQ(orient(a, b, {5, 5}), 1) << "boundary counter-clockwise";
    } else {
      EXPECT_EQ(orient(a, b, {5, 5}), -1) << "obstacle clockwise: F is outside it";
    }
    (void)probe;
  }
  expect_contract(s);
}

TEST(Normalize, TouchingSquaresBecomeTheirUnion) {
  NormalizeReport r;
  const Sites grid =
      norm("boundary -5 -5 15 -5 15 15 -5 15\nrect 0 0 5 5\nrect 5 0 10 5\nrect 0 5 5 10\nrect 5 5 10 10\n", &r);
  const Sites whole = norm("boundary -5 -5 15 -5 15 15 -5 15\npolygon 0 0 10 0 10 10 0 10\n");
  EXPECT_EQ(grid.points, whole.points);
  EXPECT_EQ(grid.segments, whole.segments);
  EXPECT_EQ(grid.segments.size(), 8u);
}

TEST(Normalize, OverlappingRectanglesUnion) {
  const Sites s = norm("boundary -5 -5 20 -5 20 20 -5 20\nrect 0 0 10 10\nrect 5 5 15 15\n");
  EXPECT_EQ(s.segments.size(), 4u + 8u) << "the boundary and an 8-sided union";
  expect_contract(s);
}

TEST(Normalize, CrossingWallsAreSplitAtTheirCrossing) {
  NormalizeReport r;
  const Sites s = norm("boundary -5 -5 15 -5 15 15 -5 15\nsegment 0 0 10 10\nsegment 0 10 10 0\n", &r);
  EXPECT_EQ(segments_with(s, SegmentSide::both), 4);
  EXPECT_TRUE(std::binary_search(s.points.begin(), s.points.end(), IPoint{5, 5}));
  EXPECT_EQ(r.split_pieces, 2u);
  expect_contract(s);
}

TEST(Normalize, WallPiecesInsideObstaclesAndPointsOnSitesAreDropped) {
  NormalizeReport r;
  const Sites s = norm(
      "boundary -10 -10 30 -10 30 30 -10 30\n"
      "rect 0 0 10 10\n"
      "segment 5 5 20 5\n"       // half inside the rect
      "point 3 3\n"              // inside the rect
      "point 15 5\n"             // on the wall
      "point 20 20\n"            // free
      "polyline 0 20 5 20 10 20\n",  // collinear vertex
      &r);
  EXPECT_EQ(r.hidden_walls, 1u);
  EXPECT_EQ(r.hidden_points, 2u);
  EXPECT_EQ(r.collinear_vertices, 1u);
  ASSERT_EQ(s.isolated.size(), 1u);
  EXPECT_EQ(s.points[s.isolated[0]], (IPoint{20, 20}));
  EXPECT_FALSE(std::binary_search(s.points.begin(), s.points.end(), IPoint{5, 20})) << "collinear vertex removed";
  EXPECT_TRUE(std::binary_search(s.points.begin(), s.points.end(), IPoint{10, 5})) << "the wall meets the rect";
  expect_contract(s);
}

TEST(Normalize, ZeroAreaPolygonBecomesAWall) {
  NormalizeReport r;
  const Sites s = norm("boundary -10 -10 30 -10 30 30 -10 30\npolygon 0 0 10 0 5 0\n", &r);
  EXPECT_EQ(r.degenerate_polygons, 1u);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("polygon at line 2 has zero area"), std::string::npos) << r.warnings[0];
  EXPECT_EQ(segments_with(s, SegmentSide::both), 1) << "one wall 0..10 after dedupe and collinear merge";
}

TEST(Normalize, SelfIntersectingPolygonIsRefusedWithItsLineUnderStrict) {
  Sites s;
  NormalizeReport r;
  NormalizeOptions o;
  o.grid = 1;
  o.source = "bow.pri";
  o.strict = true;
  const Status st = normalize(parse("boundary -10 -10 30 -10 30 30 -10 30\n\npolygon 0 0 10 10 10 0 0 10\n"), o, s, r);
  EXPECT_EQ(st.code(), StatusCode::bad_input);
  EXPECT_EQ(st.where().file, "bow.pri");
  EXPECT_EQ(st.where().line, 3u);
  EXPECT_NE(st.message().find("polygon at line 3 intersects itself"), std::string::npos) << st.message();
}

/// Issue 14: without --strict the bow tie is the region it winds around: two
/// triangles meeting at (5, 5), six segments, the crossing a vertex.
TEST(Normalize, SelfIntersectingPolygonIsRepairedByNonzeroWinding) {
  NormalizeReport r;
  const Sites s = norm("boundary -10 -10 30 -10 30 30 -10 30\n\npolygon 0 0 10 10 10 0 0 10\n", &r);
  EXPECT_EQ(r.rings_repaired, 1u);
  EXPECT_EQ(r.repaired_lines, std::vector<std::uint64_t>{3});
  EXPECT_EQ(segments_with(s, SegmentSide::left), 4 + 6);
  EXPECT_TRUE(std::binary_search(s.points.begin(), s.points.end(), IPoint{5, 5}));
  EXPECT_NE(describe(r).find("1 self-crossing ring repaired"), std::string::npos) << describe(r);
  EXPECT_EQ(r.self_crossing_rings, 1u);
  EXPECT_NE(describe(r).find("(line 3)"), std::string::npos) << describe(r);
  expect_contract(s);
}

TEST(Normalize, ObstaclesOutsideTheBoundaryAreDroppedAndCrossingOnesClipped) {
  NormalizeReport r;
  const Sites s = norm("boundary 0 0 10 0 10 10 0 10\nrect 20 20 30 30\nrect 40 0 50 5\n", &r);
  EXPECT_EQ(r.outside_boundary, 2u);
  EXPECT_EQ(s.segments.size(), 4u);
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || w.find("every obstacle lies outside") != std::string::npos;
  EXPECT_TRUE(warned);

  const Sites c = norm("boundary 0 0 10 0 10 10 0 10\nrect 5 5 20 20\n", &r);
  EXPECT_EQ(r.clipped, 1u);
  for (const IPoint& p : c.points) EXPECT_TRUE(p.x >= 0 && p.x <= 10 && p.y >= 0 && p.y <= 10);
  EXPECT_EQ(c.segments.size(), 6u) << "an L-shaped room";
}

TEST(Normalize, NoFreeSpaceIsAnError) {
  Sites s;
  NormalizeReport r;
  const Status st = normalize(parse("boundary 0 0 10 0 10 10 0 10\nrect -1 -1 11 11\n"), {}, s, r);
  EXPECT_EQ(st.code(), StatusCode::bad_input);
  EXPECT_NE(st.message().find("no free space"), std::string::npos);
}

TEST(Normalize, GeneratedFamiliesMeetTheContract) {
  using gen::Family;
  const std::pair<Family, std::uint64_t> cases[] = {{Family::overlap, 60}, {Family::city, 60},
                                                    {Family::mccmp, 2},    {Family::random, 200},
                                                    {Family::aa, 6},       {Family::degsegments, 16}};
  for (const auto& [family, size] : cases) {
    const Scene scene = test::generated(test::config(family, size, 3));
    Sites s;
    NormalizeReport r;
    const Status st = normalize(scene, {}, s, r);
    ASSERT_TRUE(st.ok()) << st.to_string();
    EXPECT_EQ(s.validate(), "");
    expect_contract(s);
    EXPECT_FALSE(s.segments.empty());
  }
}

TEST(Normalize, TranslationByWholeUnitsGivesTheSameSites) {
  const Scene a = test::generated(test::config(gen::Family::overlap, 30, 2));
  Scene b;
  TransformSink shift(b, 1, {1 << 20, -(1 << 22)});
  ASSERT_TRUE(replay(a, shift).ok());
  Sites sa, sb;
  NormalizeReport r;
  ASSERT_TRUE(normalize(a, {}, sa, r).ok());
  ASSERT_TRUE(normalize(b, {}, sb, r).ok());
  EXPECT_EQ(sa.grid.step, sb.grid.step);
  EXPECT_EQ(sa.points, sb.points);
  EXPECT_EQ(sa.segments, sb.segments);
}

}  // namespace
}  // namespace tecm

namespace tecm {
namespace {

TEST(Normalize, DisjointObstaclesSkipTheBooleanWithTheSameResult) {
  using gen::Family;
  for (const auto& [family, size] :
       {std::pair{Family::city, 300u}, {Family::plaza, 1536u}, {Family::aa, 8u}, {Family::random, 100u}}) {
    const Scene scene = test::generated(test::config(family, size, 5));
    Sites fast, slow;
    NormalizeReport rf, rs;
    NormalizeOptions o;
    ASSERT_TRUE(normalize(scene, o, fast, rf).ok());
    o.force_boolean = true;
    ASSERT_TRUE(normalize(scene, o, slow, rs).ok());
    EXPECT_EQ(fast.points, slow.points) << gen::family_info(family).name;
    EXPECT_EQ(fast.segments, slow.segments) << gen::family_info(family).name;
  }
}

}  // namespace
}  // namespace tecm

namespace tecm {
namespace {

TEST(Normalize, LargeSelfIntersectingPolygonsAreFoundToo) {
  // A 500-gon: simple as generated; refused under --strict (repaired
  // otherwise) once two vertices swap places (its edges then cross) or once
  // a vertex repeats far along the ring.
  gen::GenConfig c = test::config(gen::Family::random, 500, 2);
  const Scene simple = test::generated(c);
  Sites s;
  NormalizeReport r;
  ASSERT_TRUE(normalize(simple, {}, s, r).ok());
  const auto v = simple.values(simple.primitives()[0]);
  std::vector<double> swapped(v.begin(), v.end()), repeated(v.begin(), v.end());
  std::swap(swapped[20], swapped[400]);
  std::swap(swapped[21], swapped[401]);
  repeated[600] = repeated[100];
  repeated[601] = repeated[101];
  for (const auto& ring : {swapped, repeated}) {
    Scene bad;
    ASSERT_TRUE(bad.add(Kind::polygon, ring, 7).ok());
    NormalizeOptions strict;
    strict.strict = true;
    const Status st = normalize(bad, strict, s, r);
    EXPECT_EQ(st.code(), StatusCode::bad_input);
    EXPECT_NE(st.message().find("polygon at line 7 intersects itself"), std::string::npos) << st.message();
    ASSERT_TRUE(normalize(bad, {}, s, r).ok()) << "repaired without --strict";
    EXPECT_EQ(r.rings_repaired, 1u);
    EXPECT_EQ(s.validate(), "");
  }
}

}  // namespace
}  // namespace tecm

namespace tecm {
namespace {

// Found by libFuzzer: with no boundary line, a hole reaching 1e12 past its
// polygon coarsens the grid until the default boundary snaps to one point; it
// used to become a zero-length site.  Now a clear bad-input error.
TEST(Normalize, DefaultBoundaryCollapsedByAFarHoleIsRefusedClearly) {
  Sites sites;
  NormalizeReport report;
  NormalizeOptions o;
  o.source = "far.pri";
  const Status st =
      normalize(parse("polygon 10 10 90 10 90 90 18 90\nhole 20 20 60 2588099275631 1008 4\n"), o, sites, report);
  EXPECT_EQ(st.code(), StatusCode::bad_input) << st.to_string();
  EXPECT_NE(st.message().find("default boundary"), std::string::npos) << st.message();
  EXPECT_NE(st.to_string().find("far.pri"), std::string::npos) << st.to_string();
}

/// Issue 24: Boost.Polygon's union turned the second (thin) quadrilateral
/// into a degenerate shape and kept 2 of its 4 edges.  Exactly: all 8
/// obstacle vertices and edges stay, each once, obstacles on their right.
TEST(Normalize, ThinQuadrilateralsKeepEveryVertex) {
  const std::string text =
      "boundary 0 0 8000 0 8000 8000 0 8000\npolygon 1935 2650 2965 3280 4466 4186 781 1933\n"
      "polygon 2612 4697 1949 5453 1727 5709 3088 4155\n";
  const Sites s = norm(text);
  EXPECT_EQ(s.segments.size(), 12u);
  for (const IPoint q : {IPoint{1935, 2650}, IPoint{2965, 3280}, IPoint{4466, 4186}, IPoint{781, 1933},
                         IPoint{2612, 4697}, IPoint{1949, 5453}, IPoint{1727, 5709}, IPoint{3088, 4155}})
    EXPECT_TRUE(std::binary_search(s.points.begin(), s.points.end(), q)) << q.x << ", " << q.y;
  expect_contract(s);
}

/// Issue 24: the free space of fuzzed thin and sliver polygons (overlapping,
/// crossing, nested) against the input's nonzero-winding region computed
/// here from the scene's own rings: at every sample point farther than one
/// step from every input edge (snap rounding moves nothing farther), F from
/// the sites (winding of the free-side segments) agrees.  Where no two input
/// edges meet, nothing is rounded, and every input vertex must be a site.
TEST(Normalize, FuzzedSliversKeepTheNonzeroWindingRegion) {
  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<int> coord(100, 3900);
  std::uniform_real_distribution<double> t(0.1, 0.9), off(0.6, 30), u(0, 4000);
  int disjoint_scenes = 0;
  for (int scene = 0; scene < 150; ++scene) {
    std::string text = "boundary 0 0 4000 0 4000 4000 0 4000\n";
    std::vector<std::vector<IPoint>> rings;
    const int k = 1 + scene % 6;
    for (int i = 0; i < k; ++i) {
      const IPoint a{coord(rng), coord(rng)}, b{coord(rng), coord(rng)};
      const double dx = static_cast<double>(b.x - a.x), dy = static_cast<double>(b.y - a.y), len = std::hypot(dx, dy);
      if (len < 40) continue;
      const double ax = static_cast<double>(a.x), ay = static_cast<double>(a.y);
      const double t1 = t(rng), t2 = t(rng), o1 = off(rng), o2 = off(rng);
      const IPoint c{std::llround(ax + t1 * dx - o1 * dy / len), std::llround(ay + t1 * dy + o1 * dx / len)};
      const IPoint d{std::llround(ax + t2 * dx + o2 * dy / len), std::llround(ay + t2 * dy - o2 * dx / len)};
      const std::vector<IPoint> ring{a, d, b, c};
      if (twice_signed_area(ring) == 0) continue;
      bool simple = true;  // the reader refuses self-crossing rings (issue 14 repairs them)
      for (int e = 0; e < 4 && simple; ++e)
        simple = !segments_intersect(ring[e], ring[(e + 1) % 4], ring[(e + 2) % 4], ring[(e + 3) % 4]);
      if (!simple) continue;
      rings.push_back(ring);
      text += "polygon";
      for (const IPoint& q : ring) text += " " + std::to_string(q.x) + " " + std::to_string(q.y);
      text += "\n";
    }
    Sites s;
    NormalizeReport report;
    NormalizeOptions o;
    o.grid = 1;
    o.force_boolean = true;
    const Status st = normalize(parse(text), o, s, report);
    ASSERT_TRUE(st.ok()) << st.to_string() << "\n" << text;
    ASSERT_EQ(s.validate(), "") << text;
    int compared = 0;
    for (int sample = 0; sample < 300; ++sample) {
      const IPoint q2{static_cast<std::int64_t>(2 * u(rng)) | 1, static_cast<std::int64_t>(2 * u(rng)) | 1};
      const double qx = static_cast<double>(q2.x) / 2, qy = static_cast<double>(q2.y) / 2;
      bool near = false;
      for (const auto& r : rings) near = near || test::distance_to_ring(qx, qy, r) < 1.5;
      if (near) continue;
      const bool obstacle = test::in_obstacle(rings, std::vector<char>(rings.size(), 0), q2);
      const int f = test::free_winding(s, q2);
      ASSERT_TRUE(f == 0 || f == 1) << text;
      EXPECT_EQ(f == 1, !obstacle) << "at (" << qx << ", " << qy << ")\n" << text;
      ++compared;
    }
    EXPECT_GT(compared, 100);
    // No two input edges meet: every vertex is kept.
    bool meet = false;
    for (std::size_t i = 0; i < rings.size() && !meet; ++i)
      for (std::size_t j = i + 1; j < rings.size() && !meet; ++j)
        for (std::size_t e = 0; e < 4 && !meet; ++e)
          for (std::size_t g = 0; g < 4 && !meet; ++g)
            meet = segments_intersect(rings[i][e], rings[i][(e + 1) % 4], rings[j][g], rings[j][(g + 1) % 4]);
    if (meet) continue;
    ++disjoint_scenes;
    for (const auto& r : rings)
      for (const IPoint& q : r) EXPECT_TRUE(std::binary_search(s.points.begin(), s.points.end(), q)) << text;
  }
  EXPECT_GT(disjoint_scenes, 30);
}

/// Found by the tile fuzz (issue 24): a wall's end at (1, 5) is a hot pixel
/// that the triangle's lower edge passes through; rounded there, the tip of
/// the triangle between x = 0 and 1 closes to zero width.  Rounded after the
/// union, the two edges of the tip came back as one sided segment with free
/// space on both sides (the Voronoi edges next to it disagreed about F).
/// Rounded with the union, the closed tip is a wall.
TEST(Normalize, ASliverClosedByRoundingBecomesAWall) {
  const Sites s = norm("pri 1\nboundary 0 0 13 0 13 13 0 13\npolygon 2 5 0 5 3 3\nrect 8 8 11 11\n"
                       "polyline 4 8 2 6 1 5 3 5 5 7 3 5 1 6\n");
  auto side_of = [&](IPoint a, IPoint b) -> int {
    for (const SiteSegment& seg : s.segments)
      if ((s.points[seg.a] == a && s.points[seg.b] == b) || (s.points[seg.a] == b && s.points[seg.b] == a))
        return static_cast<int>(seg.side);
    return -1;
  };
  EXPECT_EQ(side_of({0, 5}, {1, 5}), static_cast<int>(SegmentSide::both)) << "the closed tip";
  EXPECT_EQ(side_of({1, 5}, {2, 5}), static_cast<int>(SegmentSide::left)) << "the rest of the triangle's top";
  EXPECT_EQ(side_of({1, 5}, {3, 3}), static_cast<int>(SegmentSide::left)) << "its lower edge, rerouted";
  EXPECT_EQ(side_of({0, 5}, {3, 3}), -1);
  expect_contract(s);
}

}  // namespace
}  // namespace tecm

namespace tecm {
namespace {

/// Normalizes the scene with the points added and expects exactly the points
/// that brute force keeps: in F (the sites' free winding) and on no site.
void expect_points_kept_as_brute_force(std::string text, std::vector<IPoint> points, const char* what) {
  SCOPED_TRACE(what);
  for (const IPoint& p : points) text += "point " + std::to_string(p.x) + " " + std::to_string(p.y) + "\n";
  NormalizeReport r;
  const Sites s = norm(text, &r);
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  std::vector<IPoint> expected;
  for (const IPoint& q : points) {
    if (test::free_winding(s, {2 * q.x, 2 * q.y}) != 1) continue;
    bool on_site =
        std::binary_search(s.points.begin(), s.points.end(), q) &&
        std::none_of(s.isolated.begin(), s.isolated.end(), [&](std::uint32_t i) { return s.points[i] == q; });
    for (const SiteSegment& g : s.segments)
      on_site = on_site || segments_intersect(s.points[g.a], s.points[g.b], q, q);
    if (!on_site) expected.push_back(q);
  }
  std::vector<IPoint> kept;
  for (std::uint32_t i : s.isolated) kept.push_back(s.points[i]);
  std::sort(kept.begin(), kept.end());
  EXPECT_EQ(kept, expected);
  EXPECT_GT(expected.size(), 1000u);
  EXPECT_GT(r.hidden_points, 300u);  // the scene does hide some
  EXPECT_GT(s.segments.size(), 80u * 80u);  // grids of more than 64 rows: long-edge lists in use
}

// Point obstacles are kept where they lie in F and on no site; normalization
// finds that through grids of the edges (not every edge for every point):
// the same answer as testing every segment, on points placed inside
// obstacles, on their edges and corners, on walls and in the open.  Two
// scenes: overlapping rects and walls (the exact Boolean, whose edges come
// out split), and disjoint rects (the fast path, whose boundary sides span
// the whole grid).
TEST(Normalize, PointObstaclesAreKeptExactlyWhereBruteForceKeepsThem) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> u(0, 1000);
  const std::string room = "boundary 0 0 1000 0 1000 1000 0 1000\n";
  std::string text = room;
  std::vector<IPoint> points;
  for (int i = 0; i < 4000; ++i) {
    const int x = u(rng) % 880, y = u(rng) % 985, w = 2 + u(rng) % 10, h = 2 + u(rng) % 10;
    text += "rect " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(x + w) + " " +
            std::to_string(y + h) + "\n";
    points.push_back({x, y});
    points.push_back({x + w, y + h / 2});  // on an edge
  }
  for (int i = 0; i < 40; ++i) {
    const int x = u(rng), y = u(rng), x2 = std::min(1000, x + u(rng) % 200), y2 = std::min(1000, y + u(rng) % 50);
    text += "segment " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(x2) + " " +
            std::to_string(y2) + "\n";
    if ((x2 - x) % 2 == 0 && (y2 - y) % 2 == 0) points.push_back({(x + x2) / 2, (y + y2) / 2});  // on the wall
  }
  text += "rect 950 1 952 999\nsegment 920 2 920 998\n";
  for (int y = 0; y <= 1000; y += 7)
    for (int x : {919, 920, 921, 949, 950, 951, 952, 953}) points.push_back({x, y});
  for (int i = 0; i < 3000; ++i) points.push_back({u(rng), u(rng)});
  expect_points_kept_as_brute_force(text, points, "overlapping rects and walls");

  std::string grid = room;
  std::vector<IPoint> near;
  for (int i = 0; i < 45; ++i)
    for (int j = 0; j < 45; ++j) {
      const int x = 5 + 20 * i, y = 5 + 20 * j;
      grid += "rect " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(x + 9) + " " +
              std::to_string(y + 9) + "\n";
      near.push_back({x, y + 4});      // on an edge
      near.push_back({x + 9, y + 9});  // a corner
      near.push_back({x + 4, y + 4});  // inside
    }
  grid += "rect 950 1 952 999\n";
  for (int y = 0; y <= 1000; y += 7)
    for (int x : {0, 1, 949, 950, 951, 952, 953, 999, 1000}) near.push_back({x, y});
  for (int i = 0; i < 3000; ++i) near.push_back({u(rng), u(rng)});
  expect_points_kept_as_brute_force(grid, near, "disjoint rects");
}

// Issue 22: the automatic grid comes from the walkable box, not from
// obstacles far outside it, which are dropped before snapping.
TEST(Normalize, ObstaclesFarOutsideTheBoundaryNeitherChooseNorBreakTheGrid) {
  const std::string room = "boundary 0 0 100 0 100 100 0 100\npoint 50 50\n";
  NormalizeReport r0, r1, r2;
  const Sites plain = norm(room, &r0, 0);
  const Sites far_point = norm(room + "point 1e15 1e15\n", &r1, 0);
  const Sites far_rect =
      norm(room + "rect 1e9 1e9 2e9 2e9\npolygon 1e9 0 2e9 0 2e9 5\nhole 1.2e9 1 1.8e9 1 1.8e9 2\n", &r2, 0);
  EXPECT_EQ(far_point.grid.step, plain.grid.step);
  EXPECT_EQ(far_rect.grid.step, plain.grid.step);
  EXPECT_EQ(far_point.points, plain.points);
  EXPECT_EQ(far_rect.points, plain.points);
  EXPECT_EQ(far_rect.segments, plain.segments);
  EXPECT_EQ(r1.outside_boundary, 1u);
  EXPECT_EQ(r2.outside_boundary, 2u) << "a hole goes with its polygon";
  EXPECT_NE(describe(r1).find("1 obstacle outside the boundary dropped"), std::string::npos) << describe(r1);
  // One that meets the boundary's box still counts for the grid, and is clipped.
  NormalizeReport r3;
  const Sites crossing = norm(room + "rect 90 90 400 400\n", &r3, 0);
  EXPECT_EQ(r3.clipped, 1u);
  EXPECT_GT(crossing.grid.step, plain.grid.step);
}

}  // namespace
}  // namespace tecm

namespace tecm {
namespace {

/// Rooms of polygons with a collinear vertex on every edge, and walls of
/// four collinear points in random directions, either way round, some of
/// them crossing (so that the Boolean path splits them).
std::string collinear_scene(int cells, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(-2, 2);
  std::string text = fmt::format("boundary 0 0 {0} 0 {0} {0} 0 {0}\n", 20 * cells);
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j) {
      const int x = 20 * i, y = 20 * j;
      text += fmt::format("polygon {} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {}\n", x + 2, y + 2, x + 4, y + 2,
                          x + 6, y + 2, x + 6, y + 4, x + 6, y + 6, x + 4, y + 6, x + 2, y + 6, x + 2, y + 4);
      int dx = d(rng), dy = d(rng);
      if (dx == 0 && dy == 0) dx = 1;
      const int s = rng() % 2 ? 1 : -1;
      const double cx = x + 14, cy = y + 14;
      text += fmt::format("polyline {} {} {} {} {} {} {} {}\n", cx - s * dx, cy - s * dy, cx - s * dx / 2.0,
                          cy - s * dy / 2.0, cx, cy, cx + s * dx, cy + s * dy);
      if ((i + j) % 5 == 0) text += fmt::format("segment {} {} {} {}\n", cx - 3, cy + 0.5, cx + 3, cy + 0.5);
    }
  return text;
}

TEST(Normalize, CollinearMergeInSlabsEqualsOneTable) {
  for (bool boolean : {false, true})
    for (std::uint32_t seed : {1u, 2u}) {
      const Scene scene = parse(collinear_scene(24, seed));
      NormalizeOptions o;
      o.force_boolean = boolean;
      Sites one;
      NormalizeReport r1;
      ASSERT_TRUE(normalize(scene, o, one, r1).ok());
      EXPECT_GT(r1.collinear_vertices, 1000u) << "the scene must have collinear vertices to merge";
      for (std::size_t slab : {8u, 100u, 1000u}) {
        o.collinear_slab_ends = slab;
        Sites many;
        NormalizeReport r;
        ASSERT_TRUE(normalize(scene, o, many, r).ok());
        EXPECT_EQ(r.collinear_vertices, r1.collinear_vertices) << "slabs of " << slab;
        EXPECT_EQ(many.points, one.points) << "slabs of " << slab;
        EXPECT_EQ(many.segments, one.segments) << "slabs of " << slab;
      }
    }
}

TEST(Normalize, ReleasingTheSceneAsItIsSnappedGivesTheSameSites) {
  // 360,000 squares: 2.9M values, more than one of the scene's blocks.
  Scene scene;
  ASSERT_TRUE(scene.add(Kind::boundary, std::vector<double>{0, 0, 6000, 0, 6000, 6000, 0, 6000}).ok());
  for (int i = 0; i < 600; ++i)
    for (int j = 0; j < 600; ++j) {
      const double x = 10 * i + 2, y = 10 * j + 2;
      ASSERT_TRUE(scene.add(Kind::polygon, std::vector<double>{x, y, x + 5, y, x + 5, y + 5 + (i % 3), x, y + 5}).ok());
    }
  Sites kept, released;
  NormalizeReport rk, rr;
  NormalizeOptions o;
  ASSERT_TRUE(normalize(scene, o, kept, rk).ok());
  std::size_t freed = 0, calls = 0;
  o.release_scene_before = [&](std::size_t first) {
    ++calls;
    freed += scene.release_before(first);
  };
  ASSERT_TRUE(normalize(scene, o, released, rr).ok());
  EXPECT_GT(calls, 1u);
  EXPECT_GE(freed, std::size_t{16} << 20) << "a block of the scene's values was freed while snapping";
  EXPECT_EQ(released.points, kept.points);
  EXPECT_EQ(released.segments, kept.segments);
  EXPECT_EQ(describe(rr), describe(rk));
}

}  // namespace
}  // namespace tecm
