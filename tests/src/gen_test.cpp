// Each generator family keeps the promise docs/FORMAT.md makes for it, checked
// with exact integer geometry (or, for free-space components, an independent
// raster flood fill).
#include "tiled_ecm/src/gen/generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>

#include "tests/test_util.h"

namespace tecm::gen {
namespace {

using test::config;
using test::generated;
using test::ipoints;

std::vector<const Primitive*> of_kind(const Scene& s, Kind k) {
  std::vector<const Primitive*> out;
  for (const Primitive& p : s.primitives())
    if (p.kind == k) out.push_back(&p);
  return out;
}

Bbox ibox(const std::vector<IPoint>& ring) {
  Bbox b;
  for (const IPoint& p : ring) b.add(static_cast<double>(p.x), static_cast<double>(p.y));
  return b;
}

bool inside_box(const Bbox& inner, const Bbox& outer) {
  return inner.xmin >= outer.xmin && inner.xmax <= outer.xmax && inner.ymin >= outer.ymin && inner.ymax <= outer.ymax;
}

bool is_convex(const std::vector<IPoint>& r) {
  for (std::size_t i = 0; i < r.size(); ++i)
    if (orient(r[i], r[(i + 1) % r.size()], r[(i + 2) % r.size()]) <= 0) return false;
  return true;
}

TEST(GenAa, SquaresOnAGridWithCoCircularJunctions) {
  for (std::uint64_t n : {1u, 16u, 64u}) {
    const Scene s = generated(config(Family::aa, n));
    const auto squares = of_kind(s, Kind::polygon);
    ASSERT_EQ(squares.size(), n * n);
    ASSERT_EQ(of_kind(s, Kind::boundary).size(), 1u);
    std::vector<IPoint> corners;
    for (const Primitive* p : squares) {
      const auto r = ipoints(s, *p);
      ASSERT_EQ(r.size(), 4u);
      EXPECT_EQ(static_cast<long long>(twice_signed_area(r)), 2 * 64) << "side-8 square, counter-clockwise";
      EXPECT_EQ(r[0].x % 16, 4);
      EXPECT_EQ(r[0].y % 16, 4);
      corners.push_back(r[0]);
    }
    std::sort(corners.begin(), corners.end());
    EXPECT_EQ(std::unique(corners.begin(), corners.end()), corners.end()) << "no two squares coincide";
  }
  // The four corners around the junction (16, 16) are equidistant from it.
  const Scene s = generated(config(Family::aa, 2));
  std::vector<std::int64_t> d2;
  for (const Primitive* p : of_kind(s, Kind::polygon))
    for (const IPoint& q : ipoints(s, *p)) {
      const std::int64_t d = (q.x - 16) * (q.x - 16) + (q.y - 16) * (q.y - 16);
      d2.push_back(d);
    }
  std::sort(d2.begin(), d2.end());
  EXPECT_EQ(d2[0], 32);
  EXPECT_EQ(d2[3], 32);
  EXPECT_GT(d2[4], 32);
}

TEST(GenDegenerate, ExactlyCoCircularLatticePointsAtNearlyEqualAngles) {
  for (std::uint64_t n : {3u, 4u, 5u, 16u, 100u, 512u, 729u}) {
    const LatticeCircle c = lattice_circle(n);
    ASSERT_EQ(c.points.size(), n);
    std::vector<double> angles;
    for (const IPoint& p : c.points) {
      EXPECT_EQ(p.x * p.x + p.y * p.y, c.radius * c.radius) << "n=" << n;
      angles.push_back(std::atan2(static_cast<double>(p.y), static_cast<double>(p.x)));
    }
    std::vector<IPoint> sorted = c.points;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::unique(sorted.begin(), sorted.end()), sorted.end()) << "distinct points, n=" << n;
    std::sort(angles.begin(), angles.end());
    const double ideal = 2 * std::numbers::pi / static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) {
      double gap = (i + 1 < n ? angles[i + 1] : angles[0] + 2 * std::numbers::pi) - angles[i];
      EXPECT_GT(gap, 0.2 * ideal) << "n=" << n;
      EXPECT_LT(gap, 1.8 * ideal) << "n=" << n;
    }
  }
  // n = 4 hits the axes exactly: four points at equal angles.
  const LatticeCircle four = lattice_circle(4);
  EXPECT_EQ(four.points[0], (IPoint{four.radius, 0}));
  EXPECT_EQ(four.points[1], (IPoint{0, four.radius}));
}

TEST(GenDegenerate, PointsAndSegmentsFamilies) {
  const Scene pts = generated(config(Family::degpoints, 64));
  EXPECT_EQ(of_kind(pts, Kind::point).size(), 64u);
  const Scene segs = generated(config(Family::degsegments, 64));
  const auto all = of_kind(segs, Kind::segment);
  ASSERT_EQ(all.size(), 64u);
  const LatticeCircle c = lattice_circle(64);
  for (const Primitive* p : all) {
    const auto e = ipoints(segs, *p);
    EXPECT_EQ(e[0], (IPoint{0, 0})) << "every segment starts at the common centre";
    EXPECT_EQ(e[1].x * e[1].x + e[1].y * e[1].y, c.radius * c.radius);
  }
}

/// Free-space components by flood fill over sample points at half-integers,
/// 4-connected: a sample is free if inside the boundary and outside every
/// obstacle (a polygon minus its holes).
int raster_components(const Scene& s) {
  std::vector<Vec2> boundary;
  std::vector<std::vector<Vec2>> outer;
  std::vector<std::vector<std::vector<Vec2>>> holes;
  for (const Primitive& p : s.primitives()) {
    const auto v = s.values(p);
    std::vector<Vec2> ring;
    for (std::size_t i = 0; i + 1 < v.size(); i += 2) ring.push_back({v[i], v[i + 1]});
    if (p.kind == Kind::boundary) boundary = ring;
    if (p.kind == Kind::polygon) {
      outer.push_back(ring);
      holes.emplace_back();
    }
    if (p.kind == Kind::hole) holes.back().push_back(ring);
  }
  const Bbox b = s.bbox();
  const int w = static_cast<int>(b.width()), h = static_cast<int>(b.height());
  auto free_at = [&](int i, int j) {
    const Vec2 q{b.xmin + i + 0.5, b.ymin + j + 0.5};
    if (!point_in_ring(q, boundary)) return false;
    for (std::size_t k = 0; k < outer.size(); ++k) {
      if (!point_in_ring(q, outer[k])) continue;
      bool in_hole = false;
      for (const auto& hole : holes[k]) in_hole = in_hole || point_in_ring(q, hole);
      if (!in_hole) return false;
    }
    return true;
  };
  std::vector<int> label(static_cast<std::size_t>(w) * h, -1);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) label[j * w + i] = free_at(i, j) ? 0 : -2;
  int count = 0;
  for (int start = 0; start < w * h; ++start) {
    if (label[start] != 0) continue;
    ++count;
    std::queue<int> q;
    q.push(start);
    label[start] = count;
    while (!q.empty()) {
      const int c = q.front();
      q.pop();
      const int i = c % w, j = c / w;
      const int next[4][2] = {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}};
      for (const auto& n : next) {
        if (n[0] < 0 || n[0] >= w || n[1] < 0 || n[1] >= h) continue;
        const int k = n[1] * w + n[0];
        if (label[k] == 0) {
          label[k] = count;
          q.push(k);
        }
      }
    }
  }
  return count;
}

TEST(GenMccmp, KSquaredPlusThreeComponentsAndTrianglesSharingOneVertex) {
  for (std::uint64_t k : {1u, 2u, 3u}) {
    const Scene s = generated(config(Family::mccmp, k));
    EXPECT_EQ(of_kind(s, Kind::polygon).size(), k * k + 1);
    const auto holes = of_kind(s, Kind::hole);
    ASSERT_EQ(holes.size(), k * k + 2);
    EXPECT_EQ(raster_components(s), static_cast<int>(k * k + 3)) << "k=" << k;
    // The last two holes are triangles sharing exactly one vertex.
    auto a = ipoints(s, *holes[holes.size() - 2]), b = ipoints(s, *holes.back());
    ASSERT_EQ(a.size(), 3u);
    ASSERT_EQ(b.size(), 3u);
    int shared = 0;
    for (const IPoint& p : a) shared += static_cast<int>(std::count(b.begin(), b.end(), p));
    EXPECT_EQ(shared, 1);
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t j = 0; j < 3; ++j) {
        // Edges meet only at the shared vertex: no edge of one crosses the other.
        const IPoint &p = a[i], &q = a[(i + 1) % 3], &r = b[j], &t = b[(j + 1) % 3];
        const bool at_shared = p == r || p == t || q == r || q == t;
        if (!at_shared) {
          EXPECT_FALSE(segments_intersect(p, q, r, t));
        }
      }
  }
}

class GenRandom : public ::testing::TestWithParam<std::tuple<RandomKind, bool>> {};

TEST_P(GenRandom, SimplePolygonWithNVerticesDeterministicPerSeed) {
  const auto [kind, smooth] = GetParam();
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    GenConfig c = config(Family::random, 300, seed);
    c.random_kind = kind;
    c.smooth = smooth;
    const Scene s = generated(c);
    ASSERT_EQ(s.primitives().size(), 1u);
    const auto ring = ipoints(s, s.primitives()[0]);
    ASSERT_EQ(ring.size(), 300u);
    EXPECT_TRUE(ring_is_simple(ring)) << "seed " << seed;
    EXPECT_GT(twice_signed_area(ring), 0) << "counter-clockwise";
    if (kind == RandomKind::star) {
      for (std::size_t i = 0; i < ring.size(); ++i)
        EXPECT_GT(orient({0, 0}, ring[i], ring[(i + 1) % ring.size()]), 0) << "star-shaped from the origin";
    }
    EXPECT_TRUE(generated(c) == s) << "same seed, same polygon";
    GenConfig other = c;
    other.seed = seed + 100;
    EXPECT_FALSE(generated(other) == s) << "another seed, another polygon";
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, GenRandom,
                         ::testing::Combine(::testing::Values(RandomKind::star, RandomKind::two_opt),
                                            ::testing::Bool()));

TEST(GenRandomOptions, RefusesWhatItCannotMake) {
  Scene s;
  GenConfig c = config(Family::random, 301);
  c.smooth = true;
  EXPECT_EQ(generate(c, s).code(), StatusCode::bad_input) << "smooth needs an even N";
  c = config(Family::random, 6000);
  c.random_kind = RandomKind::two_opt;
  EXPECT_EQ(generate(c, s).code(), StatusCode::bad_input);
  c = config(Family::city, 10);
  c.smooth = true;
  EXPECT_EQ(generate(c, s).code(), StatusCode::bad_input) << "--smooth is for random only";
  EXPECT_EQ(generate(config(Family::aa, 5000), s).code(), StatusCode::bad_input) << "N above the range";
  EXPECT_TRUE(s.primitives().empty());
}

TEST(GenCity, MBuildingsOfEveryShapeNoneOverlappingOrTouching) {
  const std::uint64_t m = 700;
  const Scene s = generated(config(Family::city, m, 7));
  const auto buildings = of_kind(s, Kind::polygon);
  ASSERT_EQ(buildings.size(), m);
  const auto boundary = of_kind(s, Kind::boundary);
  ASSERT_EQ(boundary.size(), 1u);
  const Bbox walk = ibox(ipoints(s, *boundary[0]));
  int rectangles = 0, convex = 0, concave = 0, turned = 0;
  std::vector<Bbox> boxes;
  for (const Primitive* p : buildings) {
    const auto r = ipoints(s, *p);
    ASSERT_TRUE(ring_is_simple(r));
    ASSERT_GT(twice_signed_area(r), 0);
    if (is_convex(r)) {
      (r.size() == 4 ? rectangles : convex) += 1;
      if (r.size() == 4 && r[0].x != r[1].x && r[0].y != r[1].y) ++turned;
    } else {
      ++concave;
    }
    boxes.push_back(ibox(r));
    EXPECT_TRUE(inside_box(boxes.back(), walk));
  }
  EXPECT_GT(rectangles, 100);
  EXPECT_GT(turned, 100) << "rotated rectangles";
  EXPECT_GT(convex, 100);
  EXPECT_GT(concave, 100);
  // Bounding boxes are pairwise disjoint with a gap, so the buildings neither
  // overlap nor touch.
  std::sort(boxes.begin(), boxes.end(), [](const Bbox& a, const Bbox& b) { return a.xmin < b.xmin; });
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (std::size_t j = i + 1; j < boxes.size() && boxes[j].xmin <= boxes[i].xmax + 1; ++j) {
      Bbox grown = boxes[i];
      grown.xmax += 1;
      grown.ymax += 1;
      grown.xmin -= 1;
      grown.ymin -= 1;
      EXPECT_FALSE(grown.intersects(boxes[j])) << "buildings " << i << " and " << j << " come within 1 unit";
    }
  EXPECT_TRUE(generated(config(Family::city, m, 7)) == s);
}

TEST(GenHuge, AboutSSegmentsStreamed) {
  for (std::uint64_t target : {1000u, 123456u}) {
    CountingSink counts;
    ValidatingSink checked(counts);
    ASSERT_TRUE(generate(config(Family::huge, target), checked).ok());
    EXPECT_GE(counts.counts.segments, target + 4) << "S segments of buildings plus the boundary";
    EXPECT_LE(counts.counts.segments, target + 4 + 8);
    EXPECT_EQ(counts.counts.of(Kind::boundary), 1u);
  }
}

TEST(GenPlaza, AnEmptySquareRingedByBuildings) {
  const std::uint64_t side = 2048;
  const Scene s = generated(config(Family::plaza, side, 3));
  const auto buildings = of_kind(s, Kind::polygon);
  EXPECT_EQ(buildings.size(), 2304u);
  const double lot = side / 64.0;
  Bbox plaza;
  plaza.add(8 * lot, 8 * lot);
  plaza.add(72 * lot, 72 * lot);
  for (const Primitive* p : buildings) {
    const auto r = ipoints(s, *p);
    EXPECT_TRUE(ring_is_simple(r));
    const Bbox b = ibox(r);
    const bool outside = b.xmax <= plaza.xmin || b.xmin >= plaza.xmax || b.ymax <= plaza.ymin || b.ymin >= plaza.ymax;
    EXPECT_TRUE(outside) << "no building on the plaza";
  }
  // The plaza's centre has clearance at least SIDE/2: far more than a tile's halo.
  double nearest = 1e300;
  const double c = 40 * lot;
  for (const Primitive* p : buildings)
    for (const IPoint& q : ipoints(s, *p)) nearest = std::min(nearest, std::hypot(static_cast<double>(q.x) - c, static_cast<double>(q.y) - c));
  EXPECT_GE(nearest, side / 2.0);
  Scene refused;
  EXPECT_EQ(generate(config(Family::plaza, 2050), refused).code(), StatusCode::bad_input);
}

/// An obstacle as closed geometry: its edges, and its rings if it has area.
struct Shape {
  std::vector<std::pair<Vec2, Vec2>> edges;
  std::vector<std::vector<Vec2>> rings;  // outer ring first, then holes
  std::vector<Vec2> vertices;
};

int orient_ld(const Vec2& a, const Vec2& b, const Vec2& c) {
  const long double d = static_cast<long double>(b.x - a.x) * (c.y - a.y) - static_cast<long double>(b.y - a.y) * (c.x - a.x);
  return (d > 0) - (d < 0);
}

bool edges_meet(const std::pair<Vec2, Vec2>& s, const std::pair<Vec2, Vec2>& t) {
  const auto on = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y && r.y <= std::max(p.y, q.y);
  };
  const auto &[a, b] = s;
  const auto &[c, d] = t;
  const int o1 = orient_ld(a, b, c), o2 = orient_ld(a, b, d), o3 = orient_ld(c, d, a), o4 = orient_ld(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on(a, b, c)) || (o2 == 0 && on(a, b, d)) || (o3 == 0 && on(c, d, a)) || (o4 == 0 && on(c, d, b));
}

bool inside(const Vec2& p, const Shape& s) {
  if (s.rings.empty() || !point_in_ring(p, s.rings[0])) return false;
  for (std::size_t i = 1; i < s.rings.size(); ++i)
    if (point_in_ring(p, s.rings[i])) return false;
  return true;
}

bool shapes_meet(const Shape& a, const Shape& b) {
  for (const auto& e : a.edges)
    for (const auto& f : b.edges)
      if (edges_meet(e, f)) return true;
  for (const Vec2& v : a.vertices)
    if (inside(v, b)) return true;
  for (const Vec2& v : b.vertices)
    if (inside(v, a)) return true;
  return false;
}

std::vector<Shape> obstacle_shapes(const Scene& s) {
  std::vector<Shape> out;
  for (const Primitive& p : s.primitives()) {
    if (p.kind == Kind::boundary) continue;
    const auto v = s.values(p);
    std::vector<Vec2> pts;
    bool closed = true;
    switch (p.kind) {
      case Kind::circle: pts = circle_polygon(v[0], v[1], v[2], static_cast<int>(v[3])); break;
      case Kind::rect: pts = {{v[0], v[1]}, {v[2], v[1]}, {v[2], v[3]}, {v[0], v[3]}}; break;
      default:
        for (std::size_t i = 0; i + 1 < v.size(); i += 2) pts.push_back({v[i], v[i + 1]});
        closed = p.kind == Kind::polygon || p.kind == Kind::hole;
    }
    if (p.kind != Kind::hole) out.emplace_back();
    Shape& shape = out.back();
    const std::size_t n = pts.size();
    for (std::size_t i = 0; i + (closed ? 0 : 1) < n; ++i) shape.edges.push_back({pts[i], pts[(i + 1) % n]});
    if (n == 1) shape.edges.push_back({pts[0], pts[0]});
    if (closed) shape.rings.push_back(pts);
    shape.vertices.insert(shape.vertices.end(), pts.begin(), pts.end());
  }
  return out;
}

TEST(GenOverlap, MObstaclesEachMeetingAnother) {
  for (std::uint64_t m : {2u, 3u, 41u, 200u}) {
    const Scene s = generated(config(Family::overlap, m, 11));
    const auto shapes = obstacle_shapes(s);
    ASSERT_EQ(shapes.size(), m);
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      bool meets = false;
      for (std::size_t j = 0; j < shapes.size() && !meets; ++j) meets = i != j && shapes_meet(shapes[i], shapes[j]);
      EXPECT_TRUE(meets) << "obstacle " << i << " of overlap " << m << " touches nothing";
    }
    EXPECT_TRUE(inside_box(s.obstacle_bbox(), primitive_bbox(Kind::boundary, s.values(*of_kind(s, Kind::boundary)[0]))));
  }
  // Every kind of primitive appears in a large enough scene.
  const Scene big = generated(config(Family::overlap, 400, 5));
  for (Kind k : {Kind::polygon, Kind::hole, Kind::polyline, Kind::segment, Kind::point, Kind::circle, Kind::rect})
    EXPECT_GT(big.counts().of(k), 0u) << kind_name(k);
}

TEST(GenFamilies, EveryFamilyHasInfoAndRefusesSizesOutOfRange) {
  for (const FamilyInfo& f : families()) {
    EXPECT_EQ(find_family(f.name), &f);
    EXPECT_LE(f.min, f.fallback);
    EXPECT_LE(f.fallback, f.max);
    Scene s;
    EXPECT_EQ(generate(config(f.family, f.max + 1), s).code(), StatusCode::bad_input) << f.name;
    if (f.min > 1) {
      EXPECT_EQ(generate(config(f.family, f.min - 1), s).code(), StatusCode::bad_input) << f.name;
    }
  }
  EXPECT_EQ(find_family("nope"), nullptr);
}

}  // namespace
}  // namespace tecm::gen
