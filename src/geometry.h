// Plain 2D geometry shared by every stage: points, boxes, exact integer
// predicates, and the one definition of how a `circle` becomes a polygon.
//
// Exactness: orient() and segments_intersect() on IPoint are exact for
// coordinates up to 2^62 in magnitude (products are taken in 128 bits).  The
// double versions are exact when the coordinates are integers below 2^26.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

namespace tecm {

/// 128-bit integers for exact products of 64-bit coordinates (a GCC/Clang extension).
__extension__ typedef __int128 Int128;
__extension__ typedef unsigned __int128 UInt128;

struct Vec2 {
  double x = 0;
  double y = 0;
  friend bool operator==(const Vec2&, const Vec2&) = default;
};

struct IPoint {
  std::int64_t x = 0;
  std::int64_t y = 0;
  friend bool operator==(const IPoint&, const IPoint&) = default;
  friend auto operator<=>(const IPoint&, const IPoint&) = default;
};

/// A grid point in 8 bytes, for the large arrays of points whose coordinates
/// the grid keeps within int32 (the normalized sites, normalization's pieces:
/// the walkable region spans at most 2^30 steps, src/grid.h).  Orders as the
/// IPoint it holds.
struct PackedPoint {
  std::int32_t x = 0, y = 0;
  PackedPoint() = default;
  explicit PackedPoint(const IPoint& p) : x(static_cast<std::int32_t>(p.x)), y(static_cast<std::int32_t>(p.y)) {}
  operator IPoint() const { return {x, y}; }
  /// Whether p's coordinates fit (the constructor's precondition).
  static bool fits(const IPoint& p) {
    constexpr std::int64_t lo = std::numeric_limits<std::int32_t>::min(), hi = std::numeric_limits<std::int32_t>::max();
    return p.x >= lo && p.x <= hi && p.y >= lo && p.y <= hi;
  }
  friend bool operator==(const PackedPoint&, const PackedPoint&) = default;
  friend auto operator<=>(const PackedPoint&, const PackedPoint&) = default;
};

/// A closed box of integer grid coordinates (a tile's core is read half-open).
struct IBox {
  std::int64_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool contains(const IBox& b) const { return x0 <= b.x0 && y0 <= b.y0 && b.x1 <= x1 && b.y1 <= y1; }
  IBox grown(std::int64_t h) const { return {x0 - h, y0 - h, x1 + h, y1 + h}; }
  std::int64_t width() const { return x1 - x0; }
  std::int64_t height() const { return y1 - y0; }
  friend bool operator==(const IBox&, const IBox&) = default;
};

/// The bounding box of integer points (closed); none for no points.
inline std::optional<IBox> integer_bounds(std::span<const IPoint> points) {
  if (points.empty()) return std::nullopt;
  IBox box{points[0].x, points[0].y, points[0].x, points[0].y};
  for (const IPoint& p : points) {
    box.x0 = std::min(box.x0, p.x);
    box.y0 = std::min(box.y0, p.y);
    box.x1 = std::max(box.x1, p.x);
    box.y1 = std::max(box.y1, p.y);
  }
  return box;
}

/// Axis-aligned box; empty() until something is added.
struct Bbox {
  double xmin = std::numeric_limits<double>::infinity();
  double ymin = std::numeric_limits<double>::infinity();
  double xmax = -std::numeric_limits<double>::infinity();
  double ymax = -std::numeric_limits<double>::infinity();

  bool empty() const { return !(xmin <= xmax && ymin <= ymax); }
  void add(double x, double y) {
    xmin = std::min(xmin, x);
    ymin = std::min(ymin, y);
    xmax = std::max(xmax, x);
    ymax = std::max(ymax, y);
  }
  void add(const Bbox& b) {
    if (b.empty()) return;
    add(b.xmin, b.ymin);
    add(b.xmax, b.ymax);
  }
  void add(const Vec2& p) { add(p.x, p.y); }
  void grow(double d) {
    xmin -= d;
    ymin -= d;
    xmax += d;
    ymax += d;
  }
  double width() const { return empty() ? 0.0 : xmax - xmin; }
  double height() const { return empty() ? 0.0 : ymax - ymin; }
  double extent() const { return std::max(width(), height()); }
  /// Whether b lies inside (closed); an empty b does.
  bool contains(const Bbox& b) const {
    return b.empty() || (!empty() && xmin <= b.xmin && ymin <= b.ymin && b.xmax <= xmax && b.ymax <= ymax);
  }
  /// Closed boxes: touching counts as intersecting.
  bool intersects(const Bbox& b) const {
    return !empty() && !b.empty() && xmin <= b.xmax && b.xmin <= xmax && ymin <= b.ymax &&
           b.ymin <= ymax;
  }
  /// The box grown by `fraction` of its width and height on each side.
  Bbox grown(double fraction) const {
    Bbox g = *this;
    if (empty()) return g;
    const double dx = width() * fraction, dy = height() * fraction;
    g.xmin -= dx;
    g.xmax += dx;
    g.ymin -= dy;
    g.ymax += dy;
    return g;
  }
  friend bool operator==(const Bbox&, const Bbox&) = default;
};

/// Sign of the turn a -> b -> c: +1 left (counter-clockwise), -1 right, 0 collinear.  Exact.
inline int orient(const IPoint& a, const IPoint& b, const IPoint& c) {
  const Int128 d = static_cast<Int128>(b.x - a.x) * (c.y - a.y) -
                     static_cast<Int128>(b.y - a.y) * (c.x - a.x);
  return (d > 0) - (d < 0);
}

/// Whether the closed segments [a,b] and [c,d] share a point.  Exact.
inline bool segments_intersect(const IPoint& a, const IPoint& b, const IPoint& c, const IPoint& d) {
  const auto on_box = [](const IPoint& p, const IPoint& q, const IPoint& r) {
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
           r.y <= std::max(p.y, q.y);
  };
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on_box(a, b, c)) || (o2 == 0 && on_box(a, b, d)) ||
         (o3 == 0 && on_box(c, d, a)) || (o4 == 0 && on_box(c, d, b));
}

/// Twice the signed area of a ring (positive when counter-clockwise).  Exact.
Int128 twice_signed_area(std::span<const IPoint> ring);

/// Whether a closed ring (last vertex joins the first) is simple: no two
/// non-adjacent edges share a point, adjacent edges share only their common
/// vertex, and no vertex repeats.  Exact; O(n^2), for tests and small rings.
bool ring_is_simple(std::span<const IPoint> ring);

/// Even-odd point-in-ring test for a point not on the ring.
bool point_in_ring(const Vec2& p, std::span<const Vec2> ring);

/// The regular n-gon that a `circle cx cy r n` primitive stands for: it
/// contains the circle (its edges are tangent to it), vertex k at angle 2*pi*k/n
/// with circumradius r / cos(pi / n), counter-clockwise.
std::vector<Vec2> circle_polygon(double cx, double cy, double r, int n);

}  // namespace tecm
