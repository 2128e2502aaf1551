// The regular and degenerate families: aa, degpoints, degsegments, mccmp.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "tiled_ecm/src/gen/generator.h"

namespace tecm::gen {
namespace {

Status emit_rect_polygon(SceneSink& sink, Kind kind, double x0, double y0, double x1, double y1,
                         bool clockwise = false) {
  if (clockwise) {
    const double v[] = {x0, y0, x0, y1, x1, y1, x1, y0};
    return sink.add(kind, v, 0);
  }
  const double v[] = {x0, y0, x1, y0, x1, y1, x0, y1};
  return sink.add(kind, v, 0);
}

/// Gaussian primes a + bi with a^2 + b^2 = p, p = 1 mod 4: the primes whose
/// product is the radius of the lattice circle.
constexpr std::int64_t kGaussian[][2] = {{1, 2}, {2, 3}, {1, 4}, {2, 5}, {1, 6}, {4, 5}};

}  // namespace

Status gen_aa(std::uint64_t n, SceneSink& sink) {
  const double side = 16.0 * static_cast<double>(n);
  TECM_RETURN_IF_ERROR(emit_rect_polygon(sink, Kind::boundary, 0, 0, side, side));
  for (std::uint64_t j = 0; j < n; ++j)
    for (std::uint64_t i = 0; i < n; ++i) {
      const double x = 16.0 * static_cast<double>(i), y = 16.0 * static_cast<double>(j);
      TECM_RETURN_IF_ERROR(emit_rect_polygon(sink, Kind::polygon, x + 4, y + 4, x + 12, y + 12));
    }
  return {};
}

LatticeCircle lattice_circle(std::uint64_t n) {
  // R = product of the first k primes above; x^2 + y^2 = R^2 then has exactly
  // 4 * 3^k integer solutions: for each prime pick pi^2, p or conj(pi)^2, then a unit.
  int k = 1;
  std::uint64_t combos = 3;
  while (combos < n && k < 6) {
    ++k;
    combos *= 3;
  }
  std::vector<IPoint> factors{{1, 0}};
  std::int64_t radius = 1;
  for (int i = 0; i < k; ++i) {
    const std::int64_t a = kGaussian[i][0], b = kGaussian[i][1];
    radius *= a * a + b * b;
    const IPoint choices[3] = {{a * a - b * b, 2 * a * b}, {a * a + b * b, 0}, {a * a - b * b, -2 * a * b}};
    std::vector<IPoint> next;
    next.reserve(factors.size() * 3);
    for (const IPoint& f : factors)
      for (const IPoint& c : choices) next.push_back({f.x * c.x - f.y * c.y, f.x * c.y + f.y * c.x});
    factors = std::move(next);
  }
  std::vector<IPoint> all;
  for (const IPoint& f : factors) {
    all.push_back(f);
    all.push_back({-f.y, f.x});
    all.push_back({-f.x, -f.y});
    all.push_back({f.y, -f.x});
  }
  const double two_pi = 2.0 * std::numbers::pi;
  auto angle = [&](const IPoint& p) {
    const double a = std::atan2(static_cast<double>(p.y), static_cast<double>(p.x));
    return a < 0 ? a + two_pi : a;
  };
  std::sort(all.begin(), all.end(), [&](const IPoint& p, const IPoint& q) { return angle(p) < angle(q); });
  all.erase(std::unique(all.begin(), all.end()), all.end());

  LatticeCircle out;
  out.radius = radius;
  std::vector<bool> used(all.size(), false);
  for (std::uint64_t i = 0; i < n; ++i) {
    const double target = two_pi * static_cast<double>(i) / static_cast<double>(n);
    std::size_t best = all.size();
    double best_gap = 1e300;
    for (std::size_t j = 0; j < all.size(); ++j) {
      if (used[j]) continue;
      double gap = std::fabs(angle(all[j]) - target);
      gap = std::min(gap, two_pi - gap);
      if (gap < best_gap) {
        best_gap = gap;
        best = j;
      }
    }
    used[best] = true;
    out.points.push_back(all[best]);
  }
  return out;
}

Status gen_degpoints(std::uint64_t n, bool segments, SceneSink& sink) {
  const LatticeCircle circle = lattice_circle(n);
  // A square room of side 4R around the circle, so that the centre's nearest
  // sites are the circle's (a tight default boundary would come nearer).
  const double r2 = 2.0 * static_cast<double>(circle.radius);
  TECM_RETURN_IF_ERROR(emit_rect_polygon(sink, Kind::boundary, -r2, -r2, r2, r2));
  for (const IPoint& p : circle.points) {
    const double x = static_cast<double>(p.x), y = static_cast<double>(p.y);
    if (segments) {
      const double v[] = {0, 0, x, y};
      TECM_RETURN_IF_ERROR(sink.add(Kind::segment, v, 0));
    } else {
      const double v[] = {x, y};
      TECM_RETURN_IF_ERROR(sink.add(Kind::point, v, 0));
    }
  }
  return {};
}

Status gen_mccmp(std::uint64_t k, SceneSink& sink) {
  // Frames on a 32-unit pitch: outer square side 24, room side 16, walls 4.
  const double kd = static_cast<double>(k);
  const double width = 32.0 * kd + 80.0, height = std::max(32.0 * kd, 80.0);
  TECM_RETURN_IF_ERROR(emit_rect_polygon(sink, Kind::boundary, 0, 0, width, height));
  for (std::uint64_t j = 0; j < k; ++j)
    for (std::uint64_t i = 0; i < k; ++i) {
      const double x = 32.0 * static_cast<double>(i), y = 32.0 * static_cast<double>(j);
      TECM_RETURN_IF_ERROR(emit_rect_polygon(sink, Kind::polygon, x + 4, y + 4, x + 28, y + 28));
      TECM_RETURN_IF_ERROR(emit_rect_polygon(sink, Kind::hole, x + 8, y + 8, x + 24, y + 24, true));
    }
  // A block with two triangular rooms that touch at one vertex v: one opens to
  // the upper left of v, the other to the lower right, so they share only v.
  const double bx = 32.0 * kd + 8.0;
  TECM_RETURN_IF_ERROR(emit_rect_polygon(sink, Kind::polygon, bx, 8, bx + 64, 72));
  const double vx = bx + 32, vy = 40;
  const double upper_left[] = {vx, vy, vx - 4, vy + 24, vx - 24, vy + 4};
  const double lower_right[] = {vx, vy, vx + 4, vy - 24, vx + 24, vy - 4};
  TECM_RETURN_IF_ERROR(sink.add(Kind::hole, upper_left, 0));
  return sink.add(Kind::hole, lower_right, 0);
}

}  // namespace tecm::gen
