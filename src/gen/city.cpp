// city M, huge S and plaza SIDE: buildings on lots.
//
// Every building stands inside its own lot, a square of side L, with a margin
// of L/12 on every side, so no two buildings overlap or touch.  A building is
// one of: a rotated rectangle, a convex footprint (the convex hull of 5-8
// points on an ellipse), or an L- or U-shaped (concave) footprint turned by a
// multiple of 90 degrees.  Coordinates are rounded to integers; hulls are taken
// after rounding so that convex footprints stay exactly convex.
//
// city and huge: lots of side 24 in blocks of 4 x 2 along a grid of 16-unit
// streets, filled row by row; the boundary comes last, once the rows are
// known, so nothing but the current building is ever held in memory.
// plaza: lots of side SIDE/64 in a ring 8 lots thick around an empty square
// plaza SIDE wide.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "tiled_ecm/src/gen/generator.h"
#include "tiled_ecm/src/gen/rng.h"

namespace tecm::gen {
namespace {

constexpr std::uint64_t kCityTag = 3, kPlazaTag = 4;
constexpr double kLot = 24, kStreet = 16;
constexpr int kLotsX = 4, kLotsY = 2;  // lots per block
constexpr double kBlockX = kLotsX * kLot + kStreet, kBlockY = kLotsY * kLot + kStreet;

/// Convex hull (counter-clockwise, no collinear points), Andrew's monotone chain.
std::vector<IPoint> convex_hull(std::vector<IPoint> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return {};
  std::vector<IPoint> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && orient(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && orient(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h.size() >= 3 ? h : std::vector<IPoint>{};
}

IPoint rounded(double x, double y) { return {std::llround(x), std::llround(y)}; }

std::vector<IPoint> rotated_rectangle(double cx, double cy, double half, Rng& rng) {
  const double angle = rng.uniform(-std::numbers::pi / 4, std::numbers::pi / 4);
  const double c = std::cos(angle), s = std::sin(angle);
  double a = rng.uniform(0.3, 1.0) * half, b = rng.uniform(0.3, 1.0) * half;
  // Keep the turned rectangle inside the lot's inner square.
  const double reach = a * std::fabs(c) + b * std::fabs(s), reach2 = a * std::fabs(s) + b * std::fabs(c);
  const double shrink = std::min(1.0, (half - 0.5) / std::max(reach, reach2));
  a *= shrink;
  b *= shrink;
  std::vector<IPoint> corners;
  for (const auto& [u, v] : {std::pair{-a, -b}, {a, -b}, {a, b}, {-a, b}})
    corners.push_back(rounded(cx + u * c - v * s, cy + u * s + v * c));
  return convex_hull(corners);
}

std::vector<IPoint> convex_footprint(double cx, double cy, double half, Rng& rng) {
  const int k = static_cast<int>(rng.between(5, 8));
  const double rx = rng.uniform(0.5, 1.0) * (half - 0.5), ry = rng.uniform(0.5, 1.0) * (half - 0.5);
  std::vector<IPoint> pts;
  for (int i = 0; i < k; ++i) {
    const double t = 2 * std::numbers::pi * (i + rng.uniform(0.0, 0.6)) / k;
    pts.push_back(rounded(cx + rx * std::cos(t), cy + ry * std::sin(t)));
  }
  return convex_hull(pts);
}

/// An L or U inside [x0, x0 + w] x [y0, y0 + h] (integers), counter-clockwise,
/// then turned by `quarter` * 90 degrees about (cx, cy).
std::vector<IPoint> concave_footprint(std::int64_t cx, std::int64_t cy, std::int64_t half, Rng& rng) {
  const std::int64_t w = rng.between(half * 6 / 5, 2 * half), h = rng.between(half * 6 / 5, 2 * half);
  const std::int64_t x0 = cx - w / 2, y0 = cy - h / 2, x1 = x0 + w, y1 = y0 + h;
  const std::int64_t arm = std::max<std::int64_t>(2, half / 3);
  std::vector<IPoint> p;
  if (rng.below(2) == 0) {  // L: the box without its upper-right corner
    const std::int64_t cw = rng.between(arm, w - arm), ch = rng.between(arm, h - arm);
    p = {{x0, y0}, {x1, y0}, {x1, y1 - ch}, {x1 - cw, y1 - ch}, {x1 - cw, y1}, {x0, y1}};
  } else {  // U: the box without a notch in the middle of its top
    const std::int64_t nw = rng.between(arm, std::max(arm, w - 2 * arm)), nd = rng.between(arm, h - arm);
    const std::int64_t nx = x0 + (w - nw) / 2;
    p = {{x0, y0}, {x1, y0}, {x1, y1}, {nx + nw, y1}, {nx + nw, y1 - nd}, {nx, y1 - nd}, {nx, y1}, {x0, y1}};
  }
  const int quarter = static_cast<int>(rng.below(4));
  for (IPoint& q : p)
    for (int r = 0; r < quarter; ++r) q = {cx - (q.y - cy), cy + (q.x - cx)};
  return p;
}

/// Emits the building of the lot [x0, x0 + lot]^2 and adds its segments to `segments`.
Status emit_building(double x0, double y0, double lot, Rng& rng, SceneSink& sink, std::uint64_t& segments) {
  const double half = lot / 2 - lot / 12;  // half the inner square
  const double cx = x0 + lot / 2, cy = y0 + lot / 2;
  std::vector<IPoint> ring;
  const std::uint64_t type = rng.below(10);
  if (type < 4) {
    ring = rotated_rectangle(cx, cy, half, rng);
  } else if (type < 7) {
    ring = convex_footprint(cx, cy, half, rng);
  } else {
    ring = concave_footprint(std::llround(cx), std::llround(cy), static_cast<std::int64_t>(half), rng);
  }
  if (ring.empty()) ring = rotated_rectangle(cx, cy, half, rng);
  double v[16];
  std::size_t n = 0;
  for (const IPoint& q : ring) {
    v[n++] = static_cast<double>(q.x);
    v[n++] = static_cast<double>(q.y);
  }
  segments += ring.size();
  return sink.add(Kind::polygon, std::span<const double>(v, n), 0);
}

Status emit_box(SceneSink& sink, double x0, double y0, double x1, double y1) {
  const double v[] = {x0, y0, x1, y0, x1, y1, x0, y1};
  return sink.add(Kind::boundary, v, 0);
}

}  // namespace

Status gen_city(std::uint64_t buildings, std::uint64_t target_segments, std::uint64_t seed, SceneSink& sink) {
  // Blocks per row so that the city comes out about square; a building has 5.6
  // segments on average.
  const double expected = buildings > 0 ? static_cast<double>(buildings) : static_cast<double>(target_segments) / 5.6;
  const double blocks = std::max(1.0, expected / (kLotsX * kLotsY));
  const auto per_row = static_cast<std::uint64_t>(std::max(1.0, std::ceil(std::sqrt(blocks * kBlockY / kBlockX))));
  std::uint64_t segments = 0, b = 0;
  for (; buildings > 0 ? b < buildings : segments < target_segments; ++b) {
    const std::uint64_t block = b / (kLotsX * kLotsY), lot = b % (kLotsX * kLotsY);
    const double bx = static_cast<double>(block % per_row) * kBlockX,
                 by = static_cast<double>(block / per_row) * kBlockY;
    const double x0 = bx + kStreet + static_cast<double>(lot % kLotsX) * kLot;
    const double y0 = by + kStreet + static_cast<double>(lot / kLotsX) * kLot;
    Rng rng = Rng::for_item(seed, kCityTag, b);
    TECM_RETURN_IF_ERROR(emit_building(x0, y0, kLot, rng, sink, segments));
  }
  const std::uint64_t blocks_used = (b + kLotsX * kLotsY - 1) / (kLotsX * kLotsY);
  const std::uint64_t rows = (blocks_used + per_row - 1) / per_row;
  const std::uint64_t cols = std::min(per_row, blocks_used);
  return emit_box(sink, 0, 0, static_cast<double>(cols) * kBlockX + kStreet,
                  static_cast<double>(rows) * kBlockY + kStreet);
}

Status gen_plaza(std::uint64_t side, std::uint64_t seed, SceneSink& sink) {
  if (side % 64 != 0)
    return Status::bad_input(fmt::format("plaza SIDE must be a multiple of 64 world units; found {}", side));
  constexpr int kRing = 8, kPlazaLots = 64, kLots = kPlazaLots + 2 * kRing;
  const double lot = static_cast<double>(side / 64);
  TECM_RETURN_IF_ERROR(emit_box(sink, 0, 0, kLots * lot, kLots * lot));
  std::uint64_t segments = 0;
  for (int j = 0; j < kLots; ++j)
    for (int i = 0; i < kLots; ++i) {
      const bool in_plaza = i >= kRing && i < kRing + kPlazaLots && j >= kRing && j < kRing + kPlazaLots;
      if (in_plaza) continue;
      Rng rng = Rng::for_item(seed, kPlazaTag, static_cast<std::uint64_t>(j) * kLots + static_cast<std::uint64_t>(i));
      TECM_RETURN_IF_ERROR(emit_building(i * lot, j * lot, lot, rng, sink, segments));
    }
  return {};
}

}  // namespace tecm::gen
