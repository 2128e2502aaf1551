// Brute-force geometry for the tests' independent references: distances and
// winding numbers counted directly, edge by edge.
#pragma once

#include <algorithm>
#include <cmath>

#include "src/geometry.h"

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

}  // namespace tecm::test
