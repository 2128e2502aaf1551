#include "tiled_ecm/src/kernel/bisector.h"

#include <cmath>

namespace tecm {
namespace {

using LD = long double;

int sign_of(Int128 v) { return v > 0 ? 1 : (v < 0 ? -1 : 0); }
LD coord(const LPoint& p, int axis) { return axis == 0 ? p.x : p.y; }
std::int64_t coord(const IPoint& p, int axis) { return axis == 0 ? p.x : p.y; }
LPoint on_axes(int axis, LD along, LD other) { return axis == 0 ? LPoint{along, other} : LPoint{other, along}; }

}  // namespace

Bisector make_bisector(const Sites& sites, SiteId a, SiteId b, const LPoint& on_piece) {
  Bisector c;
  if (b < a) std::swap(a, b);
  c.a = a;
  c.b = b;
  const SiteShape sa = site_shape(sites, a), sb = site_shape(sites, b);
  if (!sa.segment && !sb.segment) {
    c.kind = Bisector::Kind::line;
    c.o = {(static_cast<LD>(sa.p.x) + sb.p.x) / 2, (static_cast<LD>(sa.p.y) + sb.p.y) / 2};
    c.d = {static_cast<LD>(-(sb.p.y - sa.p.y)), static_cast<LD>(sb.p.x - sa.p.x)};
    return c;
  }
  if (sa.segment != sb.segment) {
    const SiteShape& pt = sa.segment ? sb : sa;
    const SiteShape& seg = sa.segment ? sa : sb;
    const IPoint dir{seg.q.x - seg.p.x, seg.q.y - seg.p.y};
    const IPoint normal{-dir.y, dir.x};
    if (pt.p == seg.p || pt.p == seg.q) {  // a segment and its endpoint: the perpendicular there
      c.kind = Bisector::Kind::line;
      c.o = {static_cast<LD>(pt.p.x), static_cast<LD>(pt.p.y)};
      c.d = {static_cast<LD>(normal.x), static_cast<LD>(normal.y)};
      return c;
    }
    const Int128 side = Int128{normal.x} * (pt.p.x - seg.p.x) + Int128{normal.y} * (pt.p.y - seg.p.y);
    if (side == 0) return c;
    c.kind = Bisector::Kind::parabola;
    c.focus = pt.p;
    c.base = seg.p;
    c.dir = dir;
    c.toward = side > 0 ? normal : IPoint{-normal.x, -normal.y};
    return c;
  }
  // Two segments: sigma_a n_a . (m - P_a) = sigma_b n_b . (m - P_b) with unit
  // normals n and the sides sigma of the piece, in coordinates relative to P_a.
  auto unit_normal = [](const SiteShape& s) {
    const LD dx = static_cast<LD>(s.q.x - s.p.x), dy = static_cast<LD>(s.q.y - s.p.y),
             len = std::sqrt(dx * dx + dy * dy);
    return LPoint{-dy / len, dx / len};
  };
  auto side = [&](const SiteShape& s) {
    const LD cross =
        static_cast<LD>(s.q.x - s.p.x) * (on_piece.y - s.p.y) - static_cast<LD>(s.q.y - s.p.y) * (on_piece.x - s.p.x);
    return cross >= 0 ? 1 : -1;
  };
  const int sga = side(sa), sgb = side(sb);
  const LPoint na = unit_normal(sa), nb = unit_normal(sb);
  const LPoint n{sga * na.x - sgb * nb.x, sga * na.y - sgb * nb.y};
  const LD nn = n.x * n.x + n.y * n.y;
  if (!(nn > 1e-30L)) return c;
  const LD k = -sgb * (nb.x * static_cast<LD>(sb.p.x - sa.p.x) + nb.y * static_cast<LD>(sb.p.y - sa.p.y));
  c.kind = Bisector::Kind::line;
  c.sides = static_cast<std::uint8_t>((sga > 0 ? 1 : 0) | (sgb > 0 ? 2 : 0));
  c.o = {sa.p.x + n.x * (k / nn), sa.p.y + n.y * (k / nn)};
  c.d = {-n.y, n.x};
  return c;
}

LPoint bisector_point(const Bisector& c, long double t) {
  if (c.kind == Bisector::Kind::line) {
    const LD dd = c.d.x * c.d.x + c.d.y * c.d.y;
    return {c.o.x + c.d.x * t / dd, c.o.y + c.d.y * t / dd};
  }
  // The point above the directrix point at t that is as far from the focus
  // as from the directrix: foot + h n with |foot + h n - f|^2 = h^2.
  const LD dx = static_cast<LD>(c.dir.x), dy = static_cast<LD>(c.dir.y), dd = dx * dx + dy * dy;
  const LPoint foot{c.base.x + dx * t / dd, c.base.y + dy * t / dd};
  const LD nl = std::hypot(static_cast<LD>(c.toward.x), static_cast<LD>(c.toward.y));
  const LPoint n{c.toward.x / nl, c.toward.y / nl};
  const LD fx = c.focus.x - foot.x, fy = c.focus.y - foot.y;
  const LD h = (fx * fx + fy * fy) / (2 * (n.x * fx + n.y * fy));
  return {foot.x + n.x * h, foot.y + n.y * h};
}

long double bisector_param(const Bisector& c, const LPoint& m) {
  if (c.kind == Bisector::Kind::parabola)
    return (m.x - c.base.x) * static_cast<LD>(c.dir.x) + (m.y - c.base.y) * static_cast<LD>(c.dir.y);
  return (m.x - c.o.x) * c.d.x + (m.y - c.o.y) * c.d.y;
}

int bisector_crossings(const Bisector& c, int axis, std::int64_t line, Crossing out[2]) {
  const int other = 1 - axis;
  if (c.kind == Bisector::Kind::line) {
    const LD dax = coord(c.d, axis);
    if (dax == 0) return 0;
    const LD s = (static_cast<LD>(line) - coord(c.o, axis)) / dax;
    out[0].q = on_axes(axis, static_cast<LD>(line), coord(c.o, other) + s * coord(c.d, other));
    out[0].t = bisector_param(c, out[0].q);
    out[0].multiplicity = 1;
    return 1;
  }
  if (c.kind != Bisector::Kind::parabola) return 0;
  // Relative to the focus: q - focus = (u, v) on (axis, other).  With w =
  // focus - base and n the normal, |q - focus|^2 |n|^2 = ((q - base) . n)^2
  // gives n_u^2 v^2 - 2 n_v D v + (u^2 |n|^2 - D^2) = 0, D = n_u u + w . n,
  // whose discriminant has the sign of (w . n)(2 n_u u + w . n): exact.
  const std::int64_t nu = coord(c.toward, axis), nv = coord(c.toward, other);
  const std::int64_t u = line - coord(c.focus, axis);
  const Int128 wn = Int128{c.focus.x - c.base.x} * c.toward.x + Int128{c.focus.y - c.base.y} * c.toward.y;
  const Int128 D = Int128{nu} * u + wn;
  const LD nn = static_cast<LD>(nu) * nu + static_cast<LD>(nv) * nv;
  const LD Dl = static_cast<LD>(D), ul = static_cast<LD>(u);
  auto emit = [&](Crossing& x, LD v, std::uint8_t mult) {
    x.q = on_axes(axis, static_cast<LD>(line), coord(c.focus, other) + v);
    x.t = bisector_param(c, x.q);
    x.multiplicity = mult;
  };
  if (nu == 0) {  // the directrix is parallel to the line: one crossing
    if (D == 0) return 0;
    emit(out[0], (ul * ul * nn - Dl * Dl) / (2 * static_cast<LD>(nv) * Dl), 1);
    return 1;
  }
  const int disc = sign_of(wn) * sign_of(Int128{2} * nu * u + wn);
  const LD a = static_cast<LD>(nu) * nu;
  if (disc < 0) return 0;
  if (disc == 0) {
    emit(out[0], static_cast<LD>(nv) * Dl / a, 2);
    return 1;
  }
  const LD root = std::sqrt(nn) * std::sqrt(static_cast<LD>(wn) * static_cast<LD>(Int128{2} * nu * u + wn));
  emit(out[0], (static_cast<LD>(nv) * Dl - root) / a, 1);
  emit(out[1], (static_cast<LD>(nv) * Dl + root) / a, 1);
  if (out[1].t < out[0].t) std::swap(out[0], out[1]);
  return 2;
}

int bisector_side(const Bisector& c, int axis, std::int64_t line, const Crossing* crossings, int count, long double t) {
  int at_end;  // the side as t goes to +infinity
  if (c.kind == Bisector::Kind::line) {
    const LD dax = coord(c.d, axis);
    if (dax == 0) return coord(c.o, axis) >= static_cast<LD>(line) ? 1 : -1;
    at_end = dax > 0 ? 1 : -1;
  } else {
    const std::int64_t nu = coord(c.toward, axis);
    at_end = nu != 0 ? (nu > 0 ? 1 : -1) : (coord(c.dir, axis) > 0 ? 1 : -1);
  }
  int flips = 0;
  for (int i = 0; i < count; ++i)
    if (crossings[i].t > t) flips += crossings[i].multiplicity;
  return (flips % 2 == 0) ? at_end : -at_end;
}

}  // namespace tecm

namespace tecm {

LPoint ray_point(const Bisector& c, const EdgeRay& r, long double dist) {
  const long double len = std::sqrt(c.d.x * c.d.x + c.d.y * c.d.y);
  return {r.from.x + r.sign * c.d.x / len * dist, r.from.y + r.sign * c.d.y / len * dist};
}

int infinite_edge_rays(const Sites& sites, const Diagram& d, const std::vector<NodeSolution>& place,
                       const Diagram::Edge& e, Bisector& c, EdgeRay out[2]) {
  using LD = long double;
  const SiteShape sa = site_shape(sites, e.a), sb = site_shape(sites, e.b);
  const std::uint32_t v = e.v0 != Diagram::kNone ? e.v0 : e.v1;
  LPoint ref;
  if (v != Diagram::kNone) {
    ref = place[v].q;
  } else if (!sa.segment && !sb.segment) {
    ref = {(static_cast<LD>(sa.p.x) + sb.p.x) / 2, (static_cast<LD>(sa.p.y) + sb.p.y) / 2};
  } else {
    const SiteShape& pt = sa.segment ? sb : sa;
    ref = {static_cast<LD>(pt.p.x), static_cast<LD>(pt.p.y)};
  }
  c = make_bisector(sites, e.a, e.b, ref);
  if (c.kind != Bisector::Kind::line) return 0;
  if (v == Diagram::kNone) {
    out[0] = {ref, 1};
    out[1] = {ref, -1};
    return 2;
  }
  const LD step = std::max<LD>(1, place[v].r);
  const auto key = d.sites_of(v);
  auto violation = [&](int s) {
    const LPoint x = ray_point(c, {ref, s}, step);
    const LD da = site_distance(sa, x);
    LD worst = -1e300L;
    for (SiteId id : key)
      if (id != e.a && id != e.b) worst = std::max(worst, da - site_distance(site_shape(sites, id), x));
    return worst;
  };
  out[0] = {ref, violation(1) <= violation(-1) ? 1 : -1};
  return 1;
}

}  // namespace tecm
