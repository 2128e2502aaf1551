#include "tiled_ecm/src/check/floor.h"

#include <algorithm>
#include <cmath>

#include "tiled_ecm/src/kernel/multiprecision.h"

namespace tecm {
namespace {

/// MPFR numbers at 256 bits (the default of kernel/multiprecision.h).
using Big = Mp;

/// What a site is near the node: a point, or the line of a segment's interior
/// (a x + b y + c = 0, with a^2 + b^2 = n2).  A segment whose own endpoint is
/// also a defining site gives, at an event point, the perpendicular there.
struct Feature {
  enum Kind { point, line, perpendicular } kind;
  double px = 0, py = 0;  // the point, or the line's first end / the perpendicular's foot
  double dx = 0, dy = 0;  // the segment's direction
};

/// Squared distance to a point or line, and its gradient; for the
/// perpendicular condition t.(q - P), its value and gradient (linear).
void eval(const Feature& f, const Big& x, const Big& y, Big& v, Big& gx, Big& gy) {
  const Big px(f.px), py(f.py), dx(f.dx), dy(f.dy), two(2.0);
  const Big rx = x - px, ry = y - py;
  switch (f.kind) {
    case Feature::point:
      v = rx * rx + ry * ry;
      gx = two * rx;
      gy = two * ry;
      return;
    case Feature::line: {
      // (n.(q - P))^2 / |n|^2, n = (-dy, dx)
      const Big n2 = dx * dx + dy * dy, s = dx * ry - dy * rx;
      v = s * s / n2;
      gx = Big(-2.0) * s * dy / n2;
      gy = two * s * dx / n2;
      return;
    }
    case Feature::perpendicular:
      v = dx * rx + dy * ry;
      gx = dx;
      gy = dy;
      return;
  }
}

}  // namespace

namespace {

/// Whether every feature meets the root Newton found from two of their
/// equations: each distance feature as far as the first, each perpendicular
/// through it, to within 2^-180 of the terms (256-bit Newton converges to
/// 2^-250 of them).  A node of four or more sites that is a collapse of
/// nearby vertices (sites 1e-9 steps from one circle) meets some of them
/// only to its own width, and has no exact node.
bool meets_all(const std::vector<Feature>& features, const Big& x, const Big& y) {
  const Feature* ref = nullptr;
  double scale = std::fabs(x.nearest()) + std::fabs(y.nearest()) + 1;
  for (const Feature& ft : features) {
    scale = std::max(scale, std::fabs(ft.px) + std::fabs(ft.py) + std::fabs(ft.dx) + std::fabs(ft.dy));
    if (!ref && ft.kind != Feature::perpendicular) ref = &ft;
  }
  if (!ref) return true;
  Big v0, gx, gy;
  eval(*ref, x, y, v0, gx, gy);
  const double bound = std::ldexp(scale * scale, -180);
  for (const Feature& ft : features) {
    if (&ft == ref) continue;
    Big v;
    eval(ft, x, y, v, gx, gy);
    const Big off = ft.kind == Feature::perpendicular ? v : v - v0;
    if (!(std::fabs(off.nearest()) <= bound)) return false;
  }
  return true;
}

/// Newton on the first two independent equations of `features` (every
/// distance feature against the first, and the perpendiculars as they are)
/// from (x, y); the root if it converged near there.
std::optional<std::pair<Big, Big>> newton(const std::vector<Feature>& features, double x, double y) {
  const Feature* ref = nullptr;
  for (const Feature& ft : features)
    if (ft.kind != Feature::perpendicular) {
      ref = &ft;
      break;
    }
  if (!ref) return std::nullopt;
  std::vector<const Feature*> eqs;
  for (const Feature& ft : features)
    if (&ft != ref) eqs.push_back(&ft);
  if (eqs.size() < 2) return std::nullopt;
  Big qx(x), qy(y);
  auto residual = [&](const Feature* e, Big& v, Big& gx, Big& gy) {
    eval(*e, qx, qy, v, gx, gy);
    if (e->kind == Feature::perpendicular) return;
    Big v0, g0x, g0y;
    eval(*ref, qx, qy, v0, g0x, g0y);
    v = v - v0;
    gx = gx - g0x;
    gy = gy - g0y;
  };
  for (std::size_t i = 0; i < eqs.size(); ++i)
    for (std::size_t j = i + 1; j < eqs.size(); ++j) {
      qx = Big(x);
      qy = Big(y);
      bool ok = true;
      for (int it = 0; it < 12 && ok; ++it) {
        Big v1, a11, a12, v2, a21, a22;
        residual(eqs[i], v1, a11, a12);
        residual(eqs[j], v2, a21, a22);
        const Big det = a11 * a22 - a12 * a21;
        if (det.zero()) {
          ok = false;
          break;
        }
        qx = qx - (v1 * a22 - v2 * a12) / det;
        qy = qy - (a11 * v2 - a21 * v1) / det;
      }
      const double rx = qx.nearest(), ry = qy.nearest();
      // Converged near the stored node (a far root is not this node).
      if (ok && std::isfinite(rx) && std::isfinite(ry) &&
          std::hypot(rx - x, ry - y) <= 1e-6 * (1 + std::fabs(x) + std::fabs(y)))
        return std::pair{qx, qy};
    }
  return std::nullopt;
}

/// Where the foot of (x, y) lies along a segment feature's line, in MPFR:
/// negative before its first end, above one past its second.
Big foot_along(const Feature& f, const Big& x, const Big& y) {
  const Big px(f.px), py(f.py), dx(f.dx), dy(f.dy);
  return ((x - px) * dx + (y - py) * dy) / (dx * dx + dy * dy);
}

/// The point that every site of `ids` passes through (each segment an end
/// of it, each point it), where two or more segments are among them: no
/// circle of positive radius touches them there, and the node is that
/// point, radius 0 (three walls of one step meeting at a grid point, two of
/// them collinear: Newton on their lines found a point that touches none
/// of them, half a step away; placed fuzz seed 601 scene 312).
std::optional<std::uint32_t> common_corner(const EcmFile& f, const std::vector<SiteId>& ids) {
  auto end = [&](SiteId id, int k) { return f.segment_ends[2 * site_index(id) + k]; };
  auto same = [&](std::uint32_t p, std::uint32_t q) {
    return f.site_points[p].x == f.site_points[q].x && f.site_points[p].y == f.site_points[q].y;
  };
  const auto first = std::find_if(ids.begin(), ids.end(), is_segment_site);
  if (std::count_if(ids.begin(), ids.end(), is_segment_site) < 2) return std::nullopt;
  for (int k = 0; k < 2; ++k) {
    const std::uint32_t c = end(*first, k);
    const bool all = std::all_of(ids.begin(), ids.end(), [&](SiteId id) {
      return is_segment_site(id) ? same(end(id, 0), c) || same(end(id, 1), c) : same(site_index(id), c);
    });
    if (all) return c;
  }
  return std::nullopt;
}

}  // namespace

std::optional<Vec2> exact_node_rounded(const EcmFile& f, const std::vector<SiteId>& ids, double x, double y,
                                       bool* unmet) {
  if (unmet) *unmet = false;
  if (const auto corner = common_corner(f, ids)) return f.site_points[*corner];
  std::vector<Feature> features;
  std::vector<std::uint32_t> points;  // point sites among ids
  // A segment whose foot from the stored node is within rounding of one of
  // its ends (a node beside a corner of two walls bent by 1e-7 rad) is first
  // taken as its line, and as its end only if the exact node's foot is past
  // it: the stored node's own t, in doubles, cannot tell (fuzz seed 12 scene
  // 111: t = 1 - 1e-17 rounded to 1 made the floor the node of the end, one
  // ulp from the exact node of the line).  "Within rounding" is the stored
  // node's: an ulp of each world coordinate moves the foot along a short
  // segment by that over its length (fuzz seed 4904 scene 540: a node 0.11
  // steps from a wall of 1.4 steps, its y at -69.9 world units, an ulp there
  // 3e-8 steps; its foot at t = -2.7e-9 from the stored node, +3.9e-10 from
  // the exact one, and the floor took the wall's end, two ulps off).
  struct Choice {
    std::size_t feature;
    Feature end;
    bool second;
    double t;  // the stored node's foot
  };
  std::vector<Choice> near_ends;
  for (SiteId id : ids)
    if (!is_segment_site(id)) points.push_back(site_index(id));
  for (SiteId id : ids) {
    if (!is_segment_site(id)) {
      const Vec2 p = f.site_points[site_index(id)];
      features.push_back({Feature::point, p.x, p.y});
      continue;
    }
    const std::uint32_t ia = f.segment_ends[2 * site_index(id)], ib = f.segment_ends[2 * site_index(id) + 1];
    const Vec2 a = f.site_points[ia], b = f.site_points[ib];
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double t = ((x - a.x) * dx + (y - a.y) * dy) / (dx * dx + dy * dy);
    const bool own_a = std::find(points.begin(), points.end(), ia) != points.end();
    const bool own_b = std::find(points.begin(), points.end(), ib) != points.end();
    const double kNearEnd = 1e-9 + 4 * 0x1p-52 * (std::fabs(x) + std::fabs(y)) / std::sqrt(dx * dx + dy * dy);
    // Nearest its end: the end's own point (a defining site, or not).
    if (own_a && std::fabs(t) < 1e-6) {
      features.push_back({Feature::perpendicular, a.x, a.y, dx, dy});
    } else if (own_b && std::fabs(t - 1) < 1e-6) {
      features.push_back({Feature::perpendicular, b.x, b.y, dx, dy});
    } else if (t <= -kNearEnd) {
      features.push_back({Feature::point, a.x, a.y});
    } else if (t >= 1 + kNearEnd) {
      features.push_back({Feature::point, b.x, b.y});
    } else {
      if (t < kNearEnd) near_ends.push_back({features.size(), {Feature::point, a.x, a.y}, false, t});
      if (t > 1 - kNearEnd) near_ends.push_back({features.size(), {Feature::point, b.x, b.y}, true, t});
      features.push_back({Feature::line, a.x, a.y, dx, dy});
    }
  }
  auto root = newton(features, x, y);
  if (!near_ends.empty()) {
    bool past = false;
    for (const Choice& c : near_ends) {
      // No node of the lines near the stored one: the node of the ends, the
      // end nearer the stored node's foot where both are within rounding of
      // it (a wall two steps long 7.6e6 units from the origin, whose doubles
      // there are a step apart: its far end was taken; placed fuzz seed 601
      // scene 1318).
      const bool nearer_end = c.second ? c.t >= 0.5 : c.t < 0.5;
      const bool beyond = (!root && nearer_end) || (root && [&] {
                            const Big t = foot_along(features[c.feature], root->first, root->second);
                            return c.second ? t.compare(1) > 0 : t.compare(0) < 0;
                          }());
      if (beyond) {
        features[c.feature] = c.end;
        past = true;
      }
    }
    if (past) root = newton(features, x, y);
  }
  if (!root) return std::nullopt;
  if (!meets_all(features, root->first, root->second)) {
    if (unmet) *unmet = true;
    return std::nullopt;
  }
  return Vec2{root->first.nearest(), root->second.nearest()};
}

}  // namespace tecm
