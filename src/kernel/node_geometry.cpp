#include "tiled_ecm/src/kernel/node_geometry.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <limits>
#include <cmath>
#include <vector>

#include "tiled_ecm/src/kernel/multiprecision.h"

namespace tecm {
namespace {

using LD = long double;

LPoint lp(const IPoint& p) { return {static_cast<LD>(p.x), static_cast<LD>(p.y)}; }

/// The number types of the canonical routine: long double first, and
/// __float128 (113-bit mantissa) for a node whose system long double cannot
/// resolve (three nearly parallel segments far from their node: a vertex of a
/// dense circle's polygon has a determinant 1e-13 of its terms' size).
using Q = __float128;
inline LD num_sqrt(LD v) { return std::sqrt(v); }
inline LD num_fabs(LD v) { return std::fabs(v); }
/// sqrt in __float128 without libquadmath: long double's root, then two
/// Newton steps (each doubles the 64 correct bits, past the 113 of Q).
inline Q num_sqrt(Q v) {
  if (!(v > 0)) return 0;
  Q y = static_cast<Q>(std::sqrt(static_cast<LD>(v)));
  y = (y + v / y) / 2;
  y = (y + v / y) / 2;
  return y;
}
inline Q num_fabs(Q v) { return v < 0 ? -v : v; }
/// MPFR, for the rounding step's last resort (place_for_world).
inline Mp num_sqrt(const Mp& v) { return v > 0 ? sqrt(v) : Mp(0); }
inline Mp num_fabs(const Mp& v) { return fabs(v); }
/// Relative size below which a determinant counts as singular.
template <typename T>
T singular() {
  return T(1e-13L);
}
template <>
Q singular<Q>() {
  return Q(1e-28L);
}
template <>
Mp singular<Mp>() {
  return Mp::pow2(-(Mp::bits() * 3 / 4));
}

/// a x + b y + c r = h
template <typename T>
struct Linear {
  T a, b, c, h;
};

/// A node in the number type that solved it (its position and radius).
template <typename T>
struct Solved {
  T x = 0, y = 0, r = 0;
  NodeSolution ld() const { return {{static_cast<LD>(x), static_cast<LD>(y)}, static_cast<LD>(r)}; }
};

template <typename T>
T det3(const Linear<T>& e0, const Linear<T>& e1, const Linear<T>& e2) {
  return e0.a * (e1.b * e2.c - e1.c * e2.b) - e0.b * (e1.a * e2.c - e1.c * e2.a) + e0.c * (e1.a * e2.b - e1.b * e2.a);
}

template <typename T>
T norm3(const Linear<T>& e) { return num_sqrt(e.a * e.a + e.b * e.b + e.c * e.c); }

/// Set when a system was refused as nearly (not exactly) singular: the case
/// the wider type may resolve.
thread_local bool g_ill_conditioned = false;
/// Set when the system solved was poorly conditioned: planes within kPoor
/// (a sine) of dependent, such as two walls bent by 1e-7 rad.  Long double's
/// 5e-20 times the condition then misses the exact node rounded to doubles
/// (1e-16 of its coordinates): a vertex 76 world units from such a bend was
/// 1.6e-5 steps off, 7 times the floor on its scene's mean.
thread_local bool g_poor = false;
constexpr long double kPoor = 1e-3L;
/// The least sine of the last solve's systems (planes' independence; for
/// two planes' line, its square): its error grows as the inverse.
thread_local long double g_sine = 1;
/// The last quadratic solve's bound on its root's displacement (grid units):
/// C = |x0 - p|^2 - x0_r^2 cancels terms of the node's size squared down to
/// what its root needs (a point 10^8 steps from its node: 5e16 to 4e9), and
/// the root moves by C's rounding over the discriminant's root.
thread_local long double g_root_error = 0;

template <typename T>
bool solve3(const Linear<T>& e0, const Linear<T>& e1, const Linear<T>& e2, Solved<T>& out) {
  const T d = det3(e0, e1, e2);
  if (!(num_fabs(d) > singular<T>() * norm3(e0) * norm3(e1) * norm3(e2))) {
    g_ill_conditioned = g_ill_conditioned || d != 0;
    return false;
  }
  const T sine = num_fabs(d) / (norm3(e0) * norm3(e1) * norm3(e2));
  if (sine < T(kPoor)) g_poor = true;
  g_sine = std::min(g_sine, static_cast<LD>(sine));
  const Linear<T> x0{e0.h, e0.b, e0.c, 0}, x1{e1.h, e1.b, e1.c, 0}, x2{e2.h, e2.b, e2.c, 0};
  const Linear<T> y0{e0.a, e0.h, e0.c, 0}, y1{e1.a, e1.h, e1.c, 0}, y2{e2.a, e2.h, e2.c, 0};
  const Linear<T> r0{e0.a, e0.b, e0.h, 0}, r1{e1.a, e1.b, e1.h, 0}, r2{e2.a, e2.b, e2.h, 0};
  out = {det3(x0, x1, x2) / d, det3(y0, y1, y2) / d, det3(r0, r1, r2) / d};
  return true;
}

/// Two planes and |q - p|^2 = r^2: the root nearest the hint with r >= 0
/// (pick 1: the other one, where there are two; pick 2 or 3: the first or
/// second root as computed, whatever the hint).
template <typename T>
bool solve2q(const Linear<T>& e0, const Linear<T>& e1, const IPoint& p, const Vec2& hint, Solved<T>& out,
             int pick = 0) {
  const T n0[3] = {e0.a, e0.b, e0.c}, n1[3] = {e1.a, e1.b, e1.c};
  const T dir[3] = {n0[1] * n1[2] - n0[2] * n1[1], n0[2] * n1[0] - n0[0] * n1[2], n0[0] * n1[1] - n0[1] * n1[0]};
  const T dd = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
  const T a00 = n0[0] * n0[0] + n0[1] * n0[1] + n0[2] * n0[2], a11 = n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2];
  const T a01 = n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2];
  if (!(dd > singular<T>() * singular<T>() * a00 * a11)) {
    g_ill_conditioned = g_ill_conditioned || dd != 0;
    return false;
  }
  // Nearly parallel planes (two nearly collinear segments): the roots lose
  // digits to cancellation, and a wrong near root lets a far one win.
  if (dd < T(kPoor * kPoor) * a00 * a11) g_poor = true;
  // The error grows as the sine squared's inverse, not the sine's: the
  // line's point x0 is the difference of two terms of 1 / sine^2 times its
  // size along the planes' common normal (two walls 7e-8 rad apart, a point
  // 2e8 steps away: long double's node was 2354 steps off, __float128's
  // 6.5e-12, 2^-65 of its size, where its bound said 2^-62 of it and the
  // rounding step's 2^-20 of that; fuzz seed 5821 scene 1019).
  g_sine = std::min(g_sine, static_cast<LD>(dd / (a00 * a11)));
  // |n0|^2 |n1|^2 - (n0.n1)^2 = |n0 x n1|^2 (Lagrange): taking the cross
  // product avoids cancelling two huge numbers when the planes are nearly
  // parallel (two close points far from a third); its terms are products of
  // integers, exact in long double.
  const T g = dd;
  const T c0 = (e0.h * a11 - e1.h * a01) / g, c1 = (e1.h * a00 - e0.h * a01) / g;
  T x0[3];
  for (int i = 0; i < 3; ++i) x0[i] = c0 * n0[i] + c1 * n1[i];
  // (x0 + t dir - p)_xy^2 - (x0 + t dir)_r^2 = 0
  const T px = x0[0] - static_cast<T>(p.x), py = x0[1] - static_cast<T>(p.y);
  // A = |dir_xy|^2 - dir_r^2 from the planes' Lorentz products: it is
  // (n0.n1)_L^2 - |n0|_L^2 |n1|_L^2 (a . b = a_x b_x + a_y b_y - a_r b_r), and
  // a segment's plane is null (c^2 = a^2 + b^2), so a segment and a point
  // give (n.e)^2, exact in integers.  The squares of dir cancelled terms of
  // dd's size down to it: a point 0.0067 steps and another 0.029 steps from
  // a wall, 2.6e7 steps apart, have two circles tangent to it through both,
  // of radius 5.4e15 and 4.4e16, and A was 7e-19 of dd; taken as rounding
  // noise and dropped, both were placed at -C / B (4.8e15), one node, and a
  // tile lost the piece between them (a seam point without a partner).
  const T dot_l = e0.a * e1.a + e0.b * e1.b - e0.c * e1.c;
  auto null_or_norm = [](const Linear<T>& e) { return e.c == 0 ? e.a * e.a + e.b * e.b : T(0); };
  const T A = dot_l * dot_l - null_or_norm(e0) * null_or_norm(e1);
  const T B = 2 * (px * dir[0] + py * dir[1] - x0[2] * dir[2]);
  const T C = px * px + py * py - x0[2] * x0[2];
  T roots[2];
  int count = 0;
  T spread = num_fabs(B);  // how fast the quadratic moves at its roots
  if (A == 0) {
    if (B == 0) return false;
    roots[count++] = -C / B;
  } else {
    T disc = B * B - 4 * A * C;
    if (disc < 0) disc = 0;  // a double root, perturbed by rounding
    // Nearly a double root (two circles of the same sites close together: a
    // point two steps from a wall, 10^8 steps from its node): the roots'
    // error grows as B^2 / disc.
    if (disc < T(kPoor) * B * B) g_poor = true;
    const T sq = num_sqrt(disc);
    spread = sq;
    // The stable pair of roots: C / qq is the near one however small A is
    // (fuzz seed 4402 scene 1547: -C / B alone dropped A = 3.7e-4 beside
    // C = 7.9e15, and a node was 4.6e-4 steps off), qq / A the far one.
    // The near one first: a hint that tells nothing (a NaN backend position
    // beside two shallow crossing walls, placed fuzz seed 301 scene 60: the
    // far root, 6e24 steps out, was taken) takes it.
    const T qq = T(-0.5L) * (B + (B >= 0 ? sq : -sq));
    if (qq != 0) roots[count++] = C / qq;
    roots[count++] = qq / A;
  }
  bool found = false;
  T best = 0;
  for (int i = 0; i < count; ++i) {
    if (pick >= 2 && i != pick - 2) continue;
    const T t = roots[i];
    const T x = x0[0] + t * dir[0], y = x0[1] + t * dir[1], r = x0[2] + t * dir[2];
    if (r < T(-1e-9L) * (num_fabs(x) + num_fabs(y) + 1)) continue;
    const T hx = static_cast<T>(static_cast<LD>(hint.x)), hy = static_cast<T>(static_cast<LD>(hint.y));
    const T dist = (x - hx) * (x - hx) + (y - hy) * (y - hy);
    if (!found || (pick == 0 ? dist < best : dist > best)) {
      found = true;
      best = dist;
      out = {x, y, r < 0 ? T(0) : r};
      const LD at = std::fabs(static_cast<LD>(t)), d0 = static_cast<LD>(dir[0]), d1 = static_cast<LD>(dir[1]),
               d2 = static_cast<LD>(dir[2]), lx = static_cast<LD>(px), ly = static_cast<LD>(py),
               lr = static_cast<LD>(x0[2]);
      const LD terms = lx * lx + ly * ly + lr * lr +
                       2 * at * (std::fabs(lx * d0) + std::fabs(ly * d1) + std::fabs(lr * d2)) +
                       at * at * (d0 * d0 + d1 * d1 + d2 * d2);
      g_root_error = 0x1p-64L * terms / std::max(static_cast<LD>(spread), 1e-300L) * std::sqrt(d0 * d0 + d1 * d1);
    }
  }
  return found;
}

}  // namespace

SiteShape site_shape(const Sites& sites, SiteId id) {
  SiteShape s;
  if (is_segment_site(id)) {
    const SiteSegment& seg = sites.segments[site_index(id)];
    s.segment = true;
    s.p = sites.points[seg.a];
    s.q = sites.points[seg.b];
    s.side = seg.side;
  } else {
    s.p = s.q = sites.points[site_index(id)];
  }
  return s;
}

namespace {
/// A corner: every site passes through one point P (two or more segments
/// with the common endpoint P, and perhaps P itself).  No circle of positive
/// radius touches concurrent lines there, so the node is P with radius 0.
bool corner_point(const std::vector<SiteShape>& shapes, IPoint& out) {
  const SiteShape* first = nullptr;
  int segments = 0;
  for (const SiteShape& sh : shapes)
    if (sh.segment && segments++ == 0) first = &sh;
  if (segments < 2) return false;
  for (const IPoint& c : {first->p, first->q}) {
    bool all = true;
    for (const SiteShape& sh : shapes) all = all && (sh.segment ? (sh.p == c || sh.q == c) : sh.p == c);
    if (all) {
      out = c;
      return true;
    }
  }
  return false;
}
bool solve_local(const std::vector<SiteShape>& shapes, const Vec2& hint, NodeSolution& out);
bool touches_all(const std::vector<SiteShape>& shapes, const NodeSolution& s);
bool solve_sides(const std::vector<SiteShape>& shapes, const Vec2& hint, unsigned flip, int root, NodeSolution& out);
template <typename T>
bool solve_sides_in(const std::vector<SiteShape>& shapes, const Vec2& hint, unsigned flip, int root, Solved<T>& out);
}  // namespace

namespace {
/// The shapes of `ids` relative to the first site's point, in scratch space
/// reused across calls (one per thread: most nodes have three sites, and
/// allocating per node costs more than solving it).  Solving relative to it
/// keeps the squares small for a small configuration far from the origin (a
/// scene spanning 2^30 steps has coordinates near 2^30, whose squares would
/// eat the long double's 64 bits).  The shift is exact, in integers, and
/// canonical.  Returns the shift.
IPoint local_shapes(const Sites& sites, std::span<const SiteId> ids, std::vector<SiteShape>& shapes) {
  shapes.clear();
  for (SiteId id : ids) shapes.push_back(site_shape(sites, id));
  const IPoint ref = shapes[0].p;
  for (SiteShape& sh : shapes) {
    sh.p = {sh.p.x - ref.x, sh.p.y - ref.y};
    sh.q = {sh.q.x - ref.x, sh.q.y - ref.y};
  }
  return ref;
}
}  // namespace

namespace {
/// How far (in radii, plus one step) a node may lie from the origin of its
/// equations before it is solved again about itself.
constexpr LD kRecentre = 64;

void shift_shapes(std::vector<SiteShape>& shapes, const IPoint& by) {
  for (SiteShape& sh : shapes) {
    sh.p = {sh.p.x - by.x, sh.p.y - by.y};
    sh.q = {sh.q.x - by.x, sh.q.y - by.y};
  }
}

/// A solution (relative to the shapes' origin) solved again about itself
/// where it lies far from that origin: there the equations' constants are
/// large (h = n.p of a segment 10^8 steps away), and an ill-conditioned node
/// (two nearly collinear walls, condition 10^8) loses h's rounding times the
/// condition, 10^-4 steps where the exact node rounded to doubles is at
/// 10^-8.  About the grid point nearest the first solution, with that
/// solution as the hint, the constants are the size of the node's own
/// neighbourhood.  The first solution depends on the sites alone (and the
/// hint's choice of sides and roots, as before), so the second is as
/// canonical; it is kept only if it is the same node.
/// With `frame`, the solution is returned relative to the grid point it was
/// solved about, and that point (relative to the shapes' origin; zero where
/// it was not solved again) is written there.
NodeSolution recentred(const std::vector<SiteShape>& shapes, const NodeSolution& sol, IPoint* frame = nullptr) {
  if (frame) *frame = {0, 0};
  const LD far = std::max(std::fabs(sol.q.x), std::fabs(sol.q.y));
  if (!(far > kRecentre * (sol.r + 1)) || !(far < 0x1p62L)) return sol;  // near, or not a grid point's neighbour
  const IPoint c{std::llround(sol.q.x), std::llround(sol.q.y)};
  thread_local std::vector<SiteShape> moved;
  moved = shapes;
  shift_shapes(moved, c);
  const LPoint near{sol.q.x - static_cast<LD>(c.x), sol.q.y - static_cast<LD>(c.y)};
  NodeSolution again;
  if (!solve_local(moved, {static_cast<double>(near.x), static_cast<double>(near.y)}, again) ||
      !(std::hypot(again.q.x - near.x, again.q.y - near.y) <= 1e-2L * (sol.r + 1)))
    return sol;
  if (frame) {
    *frame = c;
    return again;
  }
  again.q = {again.q.x + static_cast<LD>(c.x), again.q.y + static_cast<LD>(c.y)};
  return again;
}

}  // namespace

namespace {

/// The double nearest hi + lo (an exact sum, lo below half an ulp of hi),
/// and in `margin` how far that sum is from the nearest point halfway
/// between two doubles (to within lo's rounding).
double nearest_double(LD hi, LD lo, LD& margin) {
  double d = static_cast<double>(hi);
  const LD past = (hi - static_cast<LD>(d)) + lo;  // hi - d is exact: hi's bits below d's
  // The neighbour of d on past's side: one more or one less in d's bits, by
  // whether that side is away from zero (d is finite; the caller checked).
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(d);
  const bool away = (past > 0) == !std::signbit(d);
  const double next = d == 0 ? std::copysign(std::numeric_limits<double>::denorm_min(), static_cast<double>(past))
                             : std::bit_cast<double>(away ? bits + 1 : bits - 1);
  const LD half = std::fabs(static_cast<LD>(next) - static_cast<LD>(d)) / 2;
  margin = half - std::fabs(past);
  if (margin < 0) {
    d = next;
    margin = -margin;
  }
  return d;
}

/// The circumcentre of the first three of `shapes` (all points, local
/// coordinates below 2^32 in magnitude) that are not collinear, from
/// numerators and denominator exact in 128-bit integers, so that two close
/// points far from the third lose nothing.
template <typename T>
bool circumcentre(const std::vector<SiteShape>& shapes, Solved<T>& out) {
  for (std::size_t i = 2; i < shapes.size(); ++i)
    for (std::size_t j = 1; j < i; ++j) {
      const IPoint &a = shapes[0].p, &b = shapes[j].p, &c = shapes[i].p;
      const Int128 bx = b.x - a.x, by = b.y - a.y, cx = c.x - a.x, cy = c.y - a.y;
      const Int128 d = 2 * (bx * cy - by * cx);
      if (d == 0) continue;
      const Int128 b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
      const T x = static_cast<T>(cy * b2 - by * c2) / static_cast<T>(d);
      const T y = static_cast<T>(bx * c2 - cx * b2) / static_cast<T>(d);
      out = {static_cast<T>(a.x) + x, static_cast<T>(a.y) + y, num_sqrt(x * x + y * y)};
      return true;
    }
  return false;
}

/// The node of `shapes` near `hint` in a wider type (__float128 or Mp): the
/// circumcentre of points, or the hint's own sides and root.  False where
/// there is none, or it is not the node near the hint (it misses some site,
/// or lies more than a millionth of its radius, plus a step, from it).
template <typename T>
bool wide_solution(const std::vector<SiteShape>& shapes, const LPoint& hint, LD radius, Solved<T>& out) {
  const Vec2 h{static_cast<double>(hint.x), static_cast<double>(hint.y)};
  const bool any_segment = std::any_of(shapes.begin(), shapes.end(), [](const SiteShape& sh) { return sh.segment; });
  if (!(any_segment ? solve_sides_in<T>(shapes, h, 0, 0, out) : circumcentre(shapes, out))) return false;
  const NodeSolution check = out.ld();
  return touches_all(shapes, check) && std::hypot(check.q.x - hint.x, check.q.y - hint.y) <= 1e-6L * (radius + 1);
}

/// A world coordinate against double rounding: the double nearest it, and
/// its distance from the nearest point halfway between two doubles.
struct WorldRounding {
  double nearest = 0;
  Mp margin;
  /// The double that the midpoint nearest it rounds to (to even).
  double tie = 0;
};

WorldRounding world_rounding(const Mp& v) {
  WorldRounding out;
  out.nearest = v.nearest();
  const Mp past = v - Mp(out.nearest);
  const double next = std::nextafter(out.nearest, past < 0 ? -HUGE_VAL : HUGE_VAL);
  const Mp half = (Mp(next) - Mp(out.nearest)) / 2;
  out.margin = fabs(half) - fabs(past);
  out.tie = (Mp(out.nearest) + half).nearest();
  return out;
}

/// origin + step (frame + local) in MPFR at `bits` (exact where they fit).
template <typename T>
Mp world_value(double origin, double step, std::int64_t frame, const T& local, long bits) {
  const MpPrecision precision(bits);
  return Mp(origin) + Mp(step) * (Mp(static_cast<long>(frame)) + Mp(local));
}

/// How much nearer than long double's bound a __float128 solve of the same
/// equations in the same frame is taken to be: its rounding is 2^-49 of long
/// double's, and an error that grows as its square root (a nearly double
/// root) 2^-24.5; 2^-20 leaves a margin.
constexpr LD kWideBound = 0x1p-20L;
/// The precisions of the MPFR solves that decide what __float128 cannot.
constexpr long kFirstBits = 256, kDeepestBits = 4096;

/// One coordinate of a node, made to round to `w` (a world coordinate, a
/// double) through to_world, moving it by at most `limit` grid units: the
/// long double nearest (w - origin) / step, or a neighbour of it; where that
/// is farther (a world whose doubles are as coarse as its steps, a scene
/// 0.06 units wide 8.9e6 from the origin), the nearest long double whose sum
/// with the origin is inside w's rounding interval, or a neighbour of it.
/// Unchanged where none is near enough (a coordinate whose world value is
/// far smaller than the origin's: long double's grid there is coarser than
/// double's).  Moving the node to w's own value there put a node of radius
/// 0.5 steps, 1e-9 steps below a midpoint of the doubles, on its wall, and
/// its edge's sample with it.
void make_round_to(LD& v, double w, double origin, double step, LD limit) {
  auto settle = [&](LD c) {
    for (int k = 0; k < 3; ++k) {
      const double got = to_world(c, origin, step);
      if (got == w) {
        if (!(std::fabs(c - v) <= limit)) return false;
        v = c;
        return true;
      }
      c = std::nextafter(c, got < w ? HUGE_VALL : -HUGE_VALL);
    }
    return false;
  };
  const Q qo = origin, qs = step;
  if (settle(static_cast<LD>((static_cast<Q>(w) - qo) / qs))) return;
  // The edge of w's interval on v's side: the midpoint of w and the double v
  // gives (exact in long double: both are multiples of the step), then the
  // long double just inside it.
  const double got = to_world(v, origin, step);
  if (std::nextafter(w, got) != got) return;  // not a neighbour of w
  const LD edge = std::nextafter((static_cast<LD>(w) + static_cast<LD>(got)) / 2, static_cast<LD>(w));
  settle(static_cast<LD>((static_cast<Q>(edge) - qo) / qs));
}

/// The world coordinates of a node solved at `local` (error bound
/// `local.error`) about the integer point `frame`, rounded correctly to
/// doubles, and its position in grid units made to give them through
/// to_world.  On the default grid (a power-of-two step, and an origin a whole
/// number of steps) origin + step * frame is exact in long double and
/// step * local is exact, so their sum, split into two long doubles, is the
/// world coordinate of the solution with no rounding but the solve's; where
/// that sum lies within the solve's error of a rounding midpoint, the node
/// is solved again in __float128 (and where that is within its own bound of
/// the midpoint, in MPFR), and that coordinate (only: the other one, decided,
/// keeps long double's) is taken from it.  Storing frame + local in
/// long double and to_world's own rounding can then still land on the other
/// double (0.04 to 0.8% of the nodes of the generated families did, one ulp
/// off); such a coordinate is moved within its rounding interval to one that
/// converts to the right double.  Without this, a vertex 0.47 steps from its
/// sites had its x 2e-4 ulp from a midpoint and its long double position
/// rounded to the other double, a Held imprecision of 7.4e-8 where the floor
/// was 2e-16 (fuzz seed 2017 scene 556).  A coordinate far smaller than the origin's
/// (long double's grid there is coarser than double's) may stay one ulp off.
/// Canonical: it depends on the sites and the first solution only.
void place_for_world(const std::vector<SiteShape>& shapes, const IPoint& ref, const IPoint& shift, const GridSpec& g,
                     NodeSolution& out) {
  const IPoint frame{ref.x + shift.x, ref.y + shift.y};
  const LPoint local = out.q;
  out.q = {local.x + static_cast<LD>(frame.x), local.y + static_cast<LD>(frame.y)};
  const std::uint64_t step_bits = std::bit_cast<std::uint64_t>(g.step);
  const bool power_of_two = (step_bits & 0xFFFFFFFFFFFFFull) == 0 && (step_bits >> 52) - 1 < 0x7FEull;
  if (!(out.r > 0) || !power_of_two || !(std::fabs(out.q.x) < 0x1p62L) || !(std::fabs(out.q.y) < 0x1p62L))
    return;  // a corner (a grid point), a grid whose step is not a power of two, or no grid point's neighbour
  const LD step = g.step, tol = 2 * step * out.error;
  double w[2];
  bool axis_sure[2] = {true, true};
  for (int axis = 0; axis < 2; ++axis) {
    const LD a = static_cast<LD>(axis ? g.origin.y : g.origin.x) + step * static_cast<LD>(axis ? frame.y : frame.x);
    const LD b = step * (axis ? local.y : local.x);
    const LD hi = a + b, bb = hi - a, lo = (a - (hi - bb)) + (b - bb);  // Knuth's two-sum: hi + lo == a + b
    LD margin = 0;
    w[axis] = nearest_double(hi, lo, margin);
    axis_sure[axis] = margin > tol + std::fabs(hi) * 0x1p-120L;
  }
  if (!axis_sure[0] || !axis_sure[1]) {
    // Too near a midpoint for the long double solution: __float128, on the
    // same equations in the same frame (about another point, such as the
    // grid point nearest the node, a node of radius 1e8 steps between walls
    // 2e-7 rad apart has constants of 1e8 steps where its sites' own frame
    // has small ones, and the line of two nearly parallel planes loses their
    // rounding over the sine squared: 2.6e-12 steps, one ulp, off; fuzz seed
    // 5004 scene 1377).
    thread_local std::vector<SiteShape> moved;
    moved = shapes;
    shift_shapes(moved, shift);
    const double origin[2] = {g.origin.x, g.origin.y};
    const std::int64_t at[2] = {frame.x, frame.y};
    // A node solved in __float128 already (out.wide) goes on to MPFR from
    // its own bits.
    Mp before[2];
    if (out.wide) {
      for (int axis = 0; axis < 2; ++axis)
        if (!axis_sure[axis])
          before[axis] = world_value(origin[axis], g.step, at[axis], axis ? local.y : local.x, 2 * kFirstBits);
    } else {
      Solved<Q> wide;
      if (!wide_solution(moved, local, out.r, wide)) return;
      for (int axis = 0; axis < 2; ++axis) {
        if (axis_sure[axis]) continue;
        before[axis] = world_value(origin[axis], g.step, at[axis], axis ? wide.y : wide.x, 2 * kFirstBits);
        const WorldRounding r = world_rounding(before[axis]);
        w[axis] = r.nearest;
        axis_sure[axis] =
            static_cast<LD>(r.margin) > kWideBound * tol + std::fabs(static_cast<LD>(w[axis])) * 0x1p-120L;
      }
    }
    // Where __float128 is within its bound of a midpoint too: MPFR at twice
    // the bits of the solve before, until two solves differ by less than
    // half the deeper one's distance from the midpoint.  The deeper one's
    // error is then far below that distance, and its double is the exact
    // node's correctly rounded.  A node on a midpoint is a tie (below); one
    // MPFR does not solve, or does not settle by kDeepestBits, keeps
    // __float128's double.
    for (long bits = kFirstBits; bits <= kDeepestBits && (!axis_sure[0] || !axis_sure[1]); bits *= 2) {
      Solved<Mp> deep;
      bool solved = false;
      {
        const MpPrecision precision(bits);
        solved = wide_solution(moved, local, out.r, deep);
      }
      if (!solved) break;
      for (int axis = 0; axis < 2; ++axis) {
        if (axis_sure[axis]) continue;
        const Mp now = world_value(origin[axis], g.step, at[axis], axis ? deep.y : deep.x, 2 * bits);
        const WorldRounding r = world_rounding(now);
        const Mp apart = fabs(now - before[axis]);
        if (apart.zero() || apart * 2 < r.margin) {
          w[axis] = r.nearest;
          axis_sure[axis] = true;
        } else if (bits >= 1024 && r.margin <= 4 * apart) {
          // At a midpoint to within what 1024 bits and more still move: a
          // tie (fuzz seed 5612 scene 948: a node of two points and a wall
          // whose x lies halfway between two doubles; every solve was a
          // rounding to one side of it, and __float128's side was kept, the
          // odd double), rounded to even as the exact value is.
          w[axis] = r.tie;
          axis_sure[axis] = true;
        }
        before[axis] = now;
      }
    }
  }
  // A move of a 64th of the node's radius (and 2^-20 steps) at most: on a
  // grid whose doubles are finer than its steps (any scene less than 2^22
  // times its size from the origin), w's own value is within 2^-23 steps.
  const LD limit = out.r / 64 + 0x1p-20L;
  if (to_world(out.q.x, g.origin.x, g.step) != w[0]) make_round_to(out.q.x, w[0], g.origin.x, g.step, limit);
  if (to_world(out.q.y, g.origin.y, g.step) != w[1]) make_round_to(out.q.y, w[1], g.origin.y, g.step, limit);
}

}  // namespace

bool solve_node(const Sites& sites, std::span<const SiteId> ids, const Vec2& hint, NodeSolution& out,
                NodeSolution* unrounded) {
  thread_local std::vector<SiteShape> shapes;
  const IPoint ref = local_shapes(sites, ids, shapes);
  const Vec2 local_hint{hint.x - static_cast<double>(ref.x), hint.y - static_cast<double>(ref.y)};
  if (!solve_local(shapes, local_hint, out)) return false;
  IPoint shift;
  out = recentred(shapes, out, &shift);
  if (unrounded) {
    *unrounded = out;
    unrounded->q = {out.q.x + static_cast<LD>(ref.x + shift.x), out.q.y + static_cast<LD>(ref.y + shift.y)};
  }
  place_for_world(shapes, ref, shift, sites.grid, out);
  return true;
}

int solve_node_all(const Sites& sites, std::span<const SiteId> ids, NodeSolution* out, int cap) {
  thread_local std::vector<SiteShape> shapes;
  const IPoint ref = local_shapes(sites, ids, shapes);
  int count = 0;
  auto add = [&](NodeSolution sol) {
    sol = recentred(shapes, sol);  // as solve_node places it
    for (int i = 0; i < std::min(count, cap); ++i) {
      const LD tol = 1e-9L * std::max<LD>({1, sol.r, out[i].r});
      if (std::fabs(out[i].q.x - sol.q.x - ref.x) <= tol && std::fabs(out[i].q.y - sol.q.y - ref.y) <= tol) return;
    }
    sol.q = {sol.q.x + static_cast<LD>(ref.x), sol.q.y + static_cast<LD>(ref.y)};
    if (count < cap) out[count] = sol;
    ++count;
  };
  int segment_count = 0;
  for (const SiteShape& sh : shapes) segment_count += sh.segment;
  if (segment_count == 0) {  // points: one circumcentre
    NodeSolution sol;
    if (solve_local(shapes, {0, 0}, sol) && touches_all(shapes, sol)) add(sol);
    return count;
  }
  if (IPoint c; corner_point(shapes, c)) {
    add({lp(c), 0});
    return count;
  }
  const int flips = std::min(segment_count, 6);
  for (unsigned mask = 0; mask < (1u << flips); ++mask)
    for (int root = 2; root < 4; ++root) {  // each root by index: the hint would not tell them apart
      NodeSolution sol;
      if (solve_sides(shapes, {0, 0}, mask, root, sol) && touches_all(shapes, sol)) add(sol);
    }
  return count;
}

namespace {

bool solve_local(const std::vector<SiteShape>& shapes, const Vec2& hint, NodeSolution& out) {
  // Only points: the circumcentre of the first three that are not collinear.
  if (std::none_of(shapes.begin(), shapes.end(), [](const SiteShape& sh) { return sh.segment; })) {
    Solved<LD> centre;
    if (!circumcentre(shapes, centre)) return false;
    out = centre.ld();
    // One rounding of each quotient, and of adding the first point.
    const LPoint a = lp(shapes[0].p);
    out.error = static_cast<double>((std::fabs(out.q.x - a.x) + std::fabs(out.q.y - a.y) + 1) * 0x1p-62L);
    return true;
  }

  int segment_count = 0;
  for (const SiteShape& sh : shapes) segment_count += sh.segment;
  if (IPoint c; corner_point(shapes, c)) {
    out.q = lp(c);
    out.r = 0;
    return true;
  }

  NodeSolution first;
  const bool have = solve_sides(shapes, hint, 0, 0, first);
  if (have && touches_all(shapes, first)) {
    out = first;
    return true;
  }
  // The hint (the backend's own position, in doubles) may be too coarse to
  // tell which side of a segment's line the node is on: a tiny corner far from
  // the origin.  Then try every choice of sides and roots, and keep the circle
  // that really touches every site, nearest the hint.
  const int flips = std::min(segment_count, 6);
  bool found = false;
  LD best = 0;
  for (unsigned mask = 0; mask < (1u << flips); ++mask)
    for (int root = 0; root < 2; ++root) {
      NodeSolution sol;
      if ((mask == 0 && root == 0) || !solve_sides(shapes, hint, mask, root, sol) || !touches_all(shapes, sol))
        continue;
      const LD dist = (sol.q.x - hint.x) * (sol.q.x - hint.x) + (sol.q.y - hint.y) * (sol.q.y - hint.y);
      if (!found || dist < best) {
        found = true;
        best = dist;
        out = sol;
      }
    }
  if (found) return true;
  // Four or more sites whose first equations are degenerate together: a
  // point and two walls that end at it give that point, radius 0, for every
  // choice of sides, while the node is where the walls' lines are tangent
  // at the point (fuzz seed 4921 scene 455: a star of three walls snapped
  // to a one-step triangle; the node of a point, the walls ending there and
  // another wall was placed at the point, 2.1 steps from it, and the ECM ran
  // along a wall).  Then the first three of the sites (in key order) whose
  // circle touches all of them.
  if (shapes.size() > 3) {
    std::vector<SiteShape> three(3);
    for (std::size_t i = 0; i < shapes.size(); ++i)
      for (std::size_t j = i + 1; j < shapes.size(); ++j)
        for (std::size_t k = j + 1; k < shapes.size(); ++k) {
          three = {shapes[i], shapes[j], shapes[k]};
          NodeSolution sol;
          if (solve_local(three, hint, sol) && touches_all(shapes, sol)) {
            out = sol;
            return true;
          }
        }
  }
  if (have) out = first;
  return have;
}

/// The size the canonical equations' rounding is relative to: each line's
/// constant h over |n| is its distance from the equations' origin, and each
/// point a site touches is within |q| + r of it, so the node's distance from
/// the origin plus its radius bounds every term's size over the divisor's.
LD error_scale(const NodeSolution& s) { return std::fabs(s.q.x) + std::fabs(s.q.y) + s.r + 1; }

/// Whether the circle touches every site: its distance to each (a segment
/// clamped to its ends) is its radius.
bool touches_all(const std::vector<SiteShape>& shapes, const NodeSolution& s) {
  const LD tol = 1e-9L * std::max<LD>({1, s.r, 1e-6L * (std::fabs(s.q.x) + std::fabs(s.q.y))});
  for (const SiteShape& sh : shapes)
    if (!(std::fabs(site_distance(sh, s.q) - s.r) <= tol)) return false;
  return true;
}

/// The node's equations with each segment's side taken from the hint, except
/// those flipped by `flip` (bit i: the i-th segment), solved; `root` picks
/// between two roots of the quadratic case.
template <typename T>
bool solve_sides_in(const std::vector<SiteShape>& shapes, const Vec2& hint, unsigned flip, int root, Solved<T>& out) {
  thread_local std::vector<Linear<T>> eqs;
  eqs.clear();
  const IPoint* first_point = nullptr;
  int segment = 0;
  for (const SiteShape& s : shapes) {
    if (s.segment) {
      const T nx = -static_cast<T>(s.q.y - s.p.y), ny = static_cast<T>(s.q.x - s.p.x);
      const T len = num_sqrt(nx * nx + ny * ny);
      // The side from the hint, in long double whatever T (the same choice).
      const LD lnx = static_cast<LD>(nx), lny = static_cast<LD>(ny);
      T side = lnx * (static_cast<LD>(hint.x) - static_cast<LD>(s.p.x)) +
                       lny * (static_cast<LD>(hint.y) - static_cast<LD>(s.p.y)) >=
                   0
               ? 1
               : -1;
      if (segment < 32 && (flip >> segment & 1u) != 0) side = -side;
      ++segment;
      eqs.push_back({nx, ny, -side * len, nx * static_cast<T>(s.p.x) + ny * static_cast<T>(s.p.y)});
      for (const SiteShape& pt : shapes)  // endpoints among the sites: the perpendicular there
        if (!pt.segment && (pt.p == s.p || pt.p == s.q)) {
          const T dx = static_cast<T>(s.q.x - s.p.x), dy = static_cast<T>(s.q.y - s.p.y);
          eqs.push_back({dx, dy, 0, dx * static_cast<T>(pt.p.x) + dy * static_cast<T>(pt.p.y)});
        }
    } else if (!first_point) {
      first_point = &s.p;
    } else {
      const T ax = static_cast<T>(first_point->x), ay = static_cast<T>(first_point->y);
      const T bx = static_cast<T>(s.p.x), by = static_cast<T>(s.p.y);
      eqs.push_back({2 * (bx - ax), 2 * (by - ay), 0, bx * bx + by * by - ax * ax - ay * ay});
    }
  }
  const std::size_t m = eqs.size();
  // Three independent conditions need one that involves r (a segment's);
  // co-circular points give only differences, which never do.
  const bool any_r = std::any_of(eqs.begin(), eqs.end(), [](const Linear<T>& e) { return e.c != 0; });
  for (std::size_t i = 0; i < m && any_r; ++i)
    for (std::size_t j = i + 1; j < m; ++j)
      for (std::size_t k = j + 1; k < m; ++k)
        if (solve3(eqs[i], eqs[j], eqs[k], out)) return true;
  if (!first_point) return false;
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j)
      if (solve2q(eqs[i], eqs[j], *first_point, hint, out, root)) return true;
  return false;
}

/// solve_sides_in in long double; again in __float128 where that solved a
/// poorly conditioned system, or gave no circle touching every site and
/// refused a nearly singular one.  Well-conditioned nodes keep long double's
/// bits, and a wrong choice of sides (well conditioned, just not touching)
/// costs no __float128.
bool solve_sides(const std::vector<SiteShape>& shapes, const Vec2& hint, unsigned flip, int root, NodeSolution& out) {
  Solved<LD> solved;
  g_ill_conditioned = false;
  g_poor = false;
  g_sine = 1;
  g_root_error = 0;
  const bool have = solve_sides_in<LD>(shapes, hint, flip, root, solved);
  NodeSolution ld = solved.ld();
  // Cramer's rule and the planes' line: 2^-64 of the terms (each within the
  // node's distance plus radius of the origin, over their divisor) over the
  // sine, 18 of them at most; 128 for a margin.  The quadratic's root: 32
  // times its own bound.
  ld.error = static_cast<double>(std::max(error_scale(ld) * 0x1p-57L / std::max(g_sine, 1e-30L), 32 * g_root_error));
  const bool touches = have && touches_all(shapes, ld);
  if (touches && !g_poor) {
    out = ld;
    return true;
  }
  // A poorly conditioned node that long double placed is kept as that node:
  // __float128 may take other equations (a triple long double refused), and
  // only a place within a hundredth of its radius (plus a step) refines it.
  // The hint's own choice (flip 0, root 0) that long double could not make
  // touch is always tried again: otherwise another root that touches within
  // its own tolerance wins (fuzz seed 2005 scene 2, with kPoor = 0: the far
  // crossing, 7.7e22 steps up, of a wall's end perpendicular with the
  // parabola of a point 1.4e8 steps from it, instead of the near one).
  const bool primary = flip == 0 && root == 0;
  if (Solved<Q> wide; (g_ill_conditioned || g_poor || (primary && have && !touches)) &&
                      solve_sides_in<Q>(shapes, hint, flip, root, wide)) {
    NodeSolution q = wide.ld();
    if (touches_all(shapes, q) && (!touches || std::hypot(q.q.x - ld.q.x, q.q.y - ld.q.y) <= 1e-2L * (ld.r + 1))) {
      // __float128's rounding, 2^-113, with the same margin and sine as
      // long double's bound; at least its storing in long double.
      q.error = static_cast<double>(error_scale(q) * std::max(0x1p-62L, 0x1p-106L / std::max(g_sine, 1e-30L)));
      q.wide = true;
      out = q;
      return true;
    }
  }
  if (have) out = ld;
  return have;
}

}  // namespace

LPoint closest_point(const SiteShape& s, const LPoint& q) {
  if (!s.segment) return lp(s.p);
  const LD dx = static_cast<LD>(s.q.x - s.p.x), dy = static_cast<LD>(s.q.y - s.p.y);
  LD t = ((q.x - s.p.x) * dx + (q.y - s.p.y) * dy) / (dx * dx + dy * dy);
  t = std::clamp<LD>(t, 0, 1);
  return {s.p.x + t * dx, s.p.y + t * dy};
}

long double site_distance(const SiteShape& s, const LPoint& q) {
  const LPoint c = closest_point(s, q);
  return std::hypot(q.x - c.x, q.y - c.y);
}

namespace {

/// The parabola of focus f and directrix segment s, in the segment's frame:
/// coordinates (e along the line from the focus's foot, y the height), h the
/// focus's height above the line.
struct ParabolaFrame {
  LPoint origin, dir, normal;  // origin: the focus's foot; dir unit along; normal unit toward the focus
  LD h;
  LD along(const LPoint& p) const { return (p.x - origin.x) * dir.x + (p.y - origin.y) * dir.y; }
  LPoint at(LD e) const {
    const LD y = (e * e + h * h) / (2 * h);
    return {origin.x + e * dir.x + y * normal.x, origin.y + e * dir.y + y * normal.y};
  }
};

ParabolaFrame frame(const SiteShape& point, const SiteShape& seg) {
  const LD dx = static_cast<LD>(seg.q.x - seg.p.x), dy = static_cast<LD>(seg.q.y - seg.p.y);
  const LD len = std::sqrt(dx * dx + dy * dy);
  ParabolaFrame f;
  f.dir = {dx / len, dy / len};
  const LD fx = point.p.x - seg.p.x, fy = point.p.y - seg.p.y;
  const LD t = fx * f.dir.x + fy * f.dir.y;
  f.origin = {seg.p.x + t * f.dir.x, seg.p.y + t * f.dir.y};
  LD nx = -f.dir.y, ny = f.dir.x;
  LD h = fx * nx + fy * ny;
  if (h < 0) {
    nx = -nx;
    ny = -ny;
    h = -h;
  }
  f.normal = {nx, ny};
  f.h = h;
  return f;
}

}  // namespace

LPoint piece_midpoint(const SiteShape& a, const SiteShape& b, const LPoint& u, const LPoint& w) {
  if (a.segment != b.segment) {
    const ParabolaFrame f = a.segment ? frame(b, a) : frame(a, b);
    if (f.h > 0) return f.at((f.along(u) + f.along(w)) / 2);
  }
  return {(u.x + w.x) / 2, (u.y + w.y) / 2};
}

void piece_measure(const SiteShape& a, const SiteShape& b, const LPoint& u, const LPoint& w, long double& length,
                   long double& min_clearance) {
  const LD cu = site_distance(a, u), cw = site_distance(a, w);
  min_clearance = std::min(cu, cw);
  if (a.segment != b.segment) {
    const ParabolaFrame f = a.segment ? frame(b, a) : frame(a, b);
    if (f.h > 0) {
      LD e0 = f.along(u), e1 = f.along(w);
      auto primitive = [&](LD e) {
        return 0.5L * (e * std::sqrt(1 + (e / f.h) * (e / f.h)) + f.h * std::asinh(e / f.h));
      };
      length = std::fabs(primitive(e1) - primitive(e0));
      if (std::min(e0, e1) < 0 && std::max(e0, e1) > 0) min_clearance = std::min(min_clearance, f.h / 2);
      return;
    }
  }
  length = std::hypot(w.x - u.x, w.y - u.y);
  if (!a.segment && !b.segment) {
    // Between two points the clearance is least at their midpoint, if on the piece.
    const LPoint m{(a.p.x + b.p.x) / 2.0L, (a.p.y + b.p.y) / 2.0L};
    const LD ex = w.x - u.x, ey = w.y - u.y;
    const LD t = ((m.x - u.x) * ex + (m.y - u.y) * ey) / (ex * ex + ey * ey);
    if (t > 0 && t < 1) min_clearance = std::min(min_clearance, site_distance(a, {u.x + t * ex, u.y + t * ey}));
  }
}

}  // namespace tecm
