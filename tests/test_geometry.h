// Brute-force geometry for the tests' independent references: distances and
// winding numbers counted directly, edge by edge.
#pragma once

#include <algorithm>
#include <cmath>

#include <vector>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/sites.h"

namespace tecm::test {

/// Distance from (px, py) to the closed segment a-b.
inline double distance_to_segment(double px, double py, const IPoint& a, const IPoint& b) {
  const double dx = static_cast<double>(b.x - a.x), dy = static_cast<double>(b.y - a.y);
  const double qx = px - static_cast<double>(a.x), qy = py - static_cast<double>(a.y);
  const double len2 = dx * dx + dy * dy;
  const double t = len2 > 0 ? std::clamp((qx * dx + qy * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(qx - t * dx, qy - t * dy);
}

/// What the directed edge a-b adds to the winding number around q2 (q2 in
/// doubled coordinates, on no edge): +1 crossing q's rightward ray upwards
/// with q on its left, -1 downwards with q on its right.
inline int winding_step(const IPoint& a, const IPoint& b, const IPoint& q2) {
  const IPoint a2{2 * a.x, 2 * a.y}, b2{2 * b.x, 2 * b.y};
  if (a2.y <= q2.y) return b2.y > q2.y && orient(a2, b2, q2) > 0 ? 1 : 0;
  return b2.y <= q2.y && orient(a2, b2, q2) < 0 ? -1 : 0;
}

/// The winding number of a ring around q2 (doubled coordinates, on no edge).
inline int ring_winding(const std::vector<IPoint>& ring, const IPoint& q2) {
  int w = 0;
  for (std::size_t k = 0; k < ring.size(); ++k) w += winding_step(ring[k], ring[(k + 1) % ring.size()], q2);
  return w;
}

/// The distance from (px, py) to a ring's edges.
inline double distance_to_ring(double px, double py, const std::vector<IPoint>& ring) {
  double d = INFINITY;
  for (std::size_t k = 0; k < ring.size(); ++k) d = std::min(d, distance_to_segment(px, py, ring[k], ring[(k + 1) % ring.size()]));
  return d;
}

/// Whether q2 (doubled) lies in an obstacle of rings as written, by the
/// scene's rule counted directly: a polygon is where its ring winds a
/// nonzero number of times, less where one of its holes (the rings marked
/// hole that follow it) does.
inline bool in_obstacle(const std::vector<std::vector<IPoint>>& rings, const std::vector<char>& hole, const IPoint& q2) {
  for (std::size_t r = 0; r < rings.size(); ++r) {
    if (hole[r] || ring_winding(rings[r], q2) == 0) continue;
    bool in_hole = false;
    for (std::size_t h = r + 1; h < rings.size() && hole[h] && !in_hole; ++h) in_hole = ring_winding(rings[h], q2) != 0;
    if (!in_hole) return true;
  }
  return false;
}

/// The winding number around q2 of the free-side segments of normalized
/// sites (free space on their left): 1 in F, 0 outside it.
inline int free_winding(const Sites& s, const IPoint& q2) {
  int f = 0;
  for (const SiteSegment& seg : s.segments)
    if (seg.side == SegmentSide::left) f += winding_step(s.points[seg.a], s.points[seg.b], q2);
  return f;
}

}  // namespace tecm::test
