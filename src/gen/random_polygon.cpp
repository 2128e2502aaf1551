// random N --kind star|2opt [--smooth]: random simple polygons, as in the
// random-polygon suites the study used.
//
// star: N vertices at increasing angles around the origin (jittered by up to
//   half a slot, so every gap is below pi and the origin is in the kernel) and
//   random radii; with --smooth the radius is a smooth function of the angle.
// 2opt: N distinct random points in a random order, untangled by 2-opt moves
//   (reverse the path between two crossing edges) until no two edges meet.
// --smooth: the polygon is made with N/2 vertices on a grid of 4 and cut once
//   at 1/4 and 3/4 of every edge (Chaikin), which keeps integer coordinates.
// Each result is checked exactly (orientation tests on integers) and remade
// from the next random stream if rounding broke it.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <numeric>
#include <unordered_set>

#include "tiled_ecm/src/gen/generator.h"
#include "tiled_ecm/src/gen/rng.h"

namespace tecm::gen {
namespace {

constexpr double kRadius = 1 << 20;
constexpr int kAttempts = 32;
constexpr std::uint64_t kMaxTwoOpt = 5000;

std::int64_t snap(double v, std::int64_t unit) {
  return static_cast<std::int64_t>(std::llround(v / static_cast<double>(unit))) * unit;
}

/// Every consecutive pair turns left around the origin: a simple polygon,
/// star-shaped from the origin, counter-clockwise (angles cover one turn).
bool star_shaped_from_origin(const std::vector<IPoint>& ring) {
  const IPoint o{0, 0};
  for (std::size_t i = 0; i < ring.size(); ++i)
    if (orient(o, ring[i], ring[(i + 1) % ring.size()]) <= 0) return false;
  return true;
}

std::vector<IPoint> star(std::uint64_t n, bool smooth, std::int64_t unit, Rng& rng) {
  const double two_pi = 2.0 * std::numbers::pi;
  double amp[4], phase[4];
  for (int j = 0; j < 4; ++j) {
    amp[j] = rng.uniform(0.0, 0.35 / (j + 1));
    phase[j] = rng.uniform(0.0, two_pi);
  }
  std::vector<IPoint> ring;
  ring.reserve(n);
  for (std::uint64_t k = 0; k < n; ++k) {
    const double theta = two_pi * (static_cast<double>(k) + rng.uniform(0.0, smooth ? 0.1 : 0.5)) /
                         static_cast<double>(n);
    double r = kRadius * rng.uniform(0.15, 1.0);
    if (smooth) {
      r = 0.55;
      for (int j = 0; j < 4; ++j) r += amp[j] * std::sin((j + 1) * theta + phase[j]);
      r *= kRadius;
    }
    ring.push_back({snap(r * std::cos(theta), unit), snap(r * std::sin(theta), unit)});
  }
  return ring;
}

/// Removes crossings by 2-opt moves; false if it gave up.
bool untangle(std::vector<IPoint>& p) {
  const std::size_t n = p.size();
  const std::size_t max_moves = 64 * n * n;
  std::size_t moves = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i + 2 < n; ++i) {
      for (std::size_t j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;  // the edge that closes the ring is adjacent to edge 0
        const IPoint &a = p[i], &b = p[i + 1], &c = p[j], &d = p[(j + 1) % n];
        if (std::max(a.x, b.x) < std::min(c.x, d.x) || std::max(c.x, d.x) < std::min(a.x, b.x) ||
            std::max(a.y, b.y) < std::min(c.y, d.y) || std::max(c.y, d.y) < std::min(a.y, b.y))
          continue;
        if (!segments_intersect(a, b, c, d)) continue;
        std::reverse(p.begin() + static_cast<std::ptrdiff_t>(i) + 1, p.begin() + static_cast<std::ptrdiff_t>(j) + 1);
        changed = true;
        if (++moves > max_moves) return false;
      }
    }
  }
  return true;
}

std::vector<IPoint> two_opt(std::uint64_t n, std::int64_t unit, Rng& rng) {
  std::vector<IPoint> p;
  std::unordered_set<std::uint64_t> seen;
  const auto span = static_cast<std::int64_t>(kRadius) / unit;
  while (p.size() < n) {
    const IPoint q{rng.between(0, span - 1) * unit, rng.between(0, span - 1) * unit};
    if (seen.insert(static_cast<std::uint64_t>(q.x) << 32 | static_cast<std::uint64_t>(q.y)).second) p.push_back(q);
  }
  // Fisher-Yates with our own generator (std::shuffle differs between libraries).
  for (std::size_t i = p.size(); i > 1; --i) std::swap(p[i - 1], p[rng.below(i)]);
  if (!untangle(p)) return {};
  return p;
}

std::vector<IPoint> chaikin(const std::vector<IPoint>& ring) {
  std::vector<IPoint> out;
  out.reserve(ring.size() * 2);
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const IPoint& a = ring[i];
    const IPoint& b = ring[(i + 1) % ring.size()];
    out.push_back({(3 * a.x + b.x) / 4, (3 * a.y + b.y) / 4});
    out.push_back({(a.x + 3 * b.x) / 4, (a.y + 3 * b.y) / 4});
  }
  return out;
}

}  // namespace

Status gen_random(std::uint64_t n, RandomKind kind, bool smooth, std::uint64_t seed, SceneSink& sink) {
  if (kind == RandomKind::two_opt && n > kMaxTwoOpt)
    return Status::bad_input(fmt::format(
        "random --kind 2opt takes N up to {} (untangling is quadratic); found {}; use --kind star", kMaxTwoOpt, n));
  if (smooth && (n % 2 != 0 || n < 6))
    return Status::bad_input(
        fmt::format("random --smooth needs an even N >= 6 (it cuts the corners of an N/2-gon); found {}", n));
  const std::uint64_t base = smooth ? n / 2 : n;
  const std::int64_t unit = smooth ? 4 : 1;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    Rng rng = Rng::for_item(seed, kind == RandomKind::star ? 1 : 2, static_cast<std::uint64_t>(attempt));
    std::vector<IPoint> ring = kind == RandomKind::star ? star(base, smooth, unit, rng) : two_opt(base, unit, rng);
    if (ring.empty()) continue;
    if (smooth) ring = chaikin(ring);
    const bool ok = kind == RandomKind::star ? star_shaped_from_origin(ring) : ring_is_simple(ring);
    if (!ok) continue;
    if (twice_signed_area(ring) < 0) std::reverse(ring.begin(), ring.end());
    std::vector<double> v;
    v.reserve(ring.size() * 2);
    for (const IPoint& q : ring) {
      v.push_back(static_cast<double>(q.x));
      v.push_back(static_cast<double>(q.y));
    }
    return sink.add(Kind::polygon, v, 0);
  }
  return Status::internal(fmt::format("random: no simple polygon after {} attempts", kAttempts));
}

}  // namespace tecm::gen
