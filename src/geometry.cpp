#include "tiled_ecm/src/geometry.h"

#include <numbers>

namespace tecm {

Int128 twice_signed_area(std::span<const IPoint> ring) {
  Int128 a = 0;
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i) {
    const IPoint& p = ring[i];
    const IPoint& q = ring[(i + 1) % n];
    a += static_cast<Int128>(p.x) * q.y - static_cast<Int128>(q.x) * p.y;
  }
  return a;
}

bool ring_is_simple(std::span<const IPoint> ring) {
  const std::size_t n = ring.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (ring[i] == ring[j]) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const IPoint& a = ring[i];
    const IPoint& b = ring[(i + 1) % n];
    for (std::size_t j = i + 1; j < n; ++j) {
      const IPoint& c = ring[j];
      const IPoint& d = ring[(j + 1) % n];
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      if (!adjacent) {
        if (segments_intersect(a, b, c, d)) return false;
        continue;
      }
      // Adjacent edges share one vertex; they must not fold back onto each other.
      const IPoint& shared = (j == i + 1) ? b : a;
      const IPoint& p = (j == i + 1) ? a : b;
      const IPoint& q = (j == i + 1) ? d : c;
      if (orient(p, shared, q) == 0) {
        const Int128 dot = static_cast<Int128>(p.x - shared.x) * (q.x - shared.x) +
                            static_cast<Int128>(p.y - shared.y) * (q.y - shared.y);
        const bool folds = dot > 0;
        if (folds) return false;
      }
    }
  }
  return true;
}

bool point_in_ring(const Vec2& p, std::span<const Vec2> ring) {
  bool inside = false;
  const std::size_t n = ring.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = ring[i];
    const Vec2& b = ring[j];
    if ((a.y > p.y) != (b.y > p.y)) {
      const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x < x) inside = !inside;
    }
  }
  return inside;
}

std::vector<Vec2> circle_polygon(double cx, double cy, double r, int n) {
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(n));
  const double pi = std::numbers::pi;
  const double circumradius = r / std::cos(pi / n);
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * pi * k / n;
    out.push_back({cx + circumradius * std::cos(a), cy + circumradius * std::sin(a)});
  }
  return out;
}

}  // namespace tecm
