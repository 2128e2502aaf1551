#include "backends/one_point.h"

#include <gmpxx.h>

#include <cmath>
#include <optional>
#include <vector>

namespace tecm {
namespace {

mpz_class big(std::int64_t v) { return mpz_class(static_cast<long>(v)); }

/// a x + b y = c.  `necessary`: every point of the key satisfies it (not
/// derived from the backend's position).
struct Condition {
  mpq_class a, b, c;
  bool necessary = true;
};

struct Point2 {
  mpq_class x, y;
};

struct Segment {
  IPoint a, b;
  mpz_class dx, dy, len2;
};

Segment segment_of(const Sites& sites, SiteId s) {
  const SiteSegment& g = sites.segments[site_index(s)];
  Segment seg{sites.points[g.a], sites.points[g.b], 0, 0, 0};
  seg.dx = big(seg.b.x - seg.a.x);
  seg.dy = big(seg.b.y - seg.a.y);
  seg.len2 = seg.dx * seg.dx + seg.dy * seg.dy;
  return seg;
}

/// The conditions of the key on its point (see the header), necessary ones
/// first.
class Conditions {
 public:
  Conditions(const Sites& sites, std::span<const SiteId> key, const Vec2& hint) {
    std::vector<std::uint32_t> points;
    for (SiteId s : key)
      if (!is_segment_site(s)) points.push_back(site_index(s));
    for (SiteId s : key) {
      if (!is_segment_site(s)) continue;
      const SiteSegment& g = sites.segments[site_index(s)];
      const Segment seg = segment_of(sites, s);
      for (std::uint32_t end : {g.a, g.b})
        for (std::uint32_t p : points)
          if (p == end) perpendicular_at(seg, sites.points[end]);
      segments_.push_back(seg);
    }
    for (std::size_t k = 1; k < points.size(); ++k) bisector(sites.points[points[0]], sites.points[points[k]]);
    for (std::size_t i = 0; i < segments_.size(); ++i)
      for (std::size_t k = i + 1; k < segments_.size(); ++k) line_bisector(segments_[i], segments_[k], hint);
  }

  const std::vector<Condition>& all() const { return rows_; }
  const std::vector<Segment>& segments() const { return segments_; }

 private:
  void perpendicular_at(const Segment& s, const IPoint& e) {
    rows_.push_back({s.dx, s.dy, s.dx * big(e.x) + s.dy * big(e.y), true});
  }
  void bisector(const IPoint& p, const IPoint& q) {
    const mpz_class dx = big(q.x) - big(p.x), dy = big(q.y) - big(p.y);
    const mpz_class rhs = big(q.x) * big(q.x) + big(q.y) * big(q.y) - big(p.x) * big(p.x) - big(p.y) * big(p.y);
    rows_.push_back({2 * dx, 2 * dy, rhs, true});
  }
  /// The side of s's line the hint is on: +1 left, -1 right, 0 too close.
  static int side(const Segment& s, const Vec2& hint) {
    const long double dx = static_cast<long double>(s.b.x - s.a.x), dy = static_cast<long double>(s.b.y - s.a.y);
    const long double f =
        dx * (hint.y - static_cast<long double>(s.a.y)) - dy * (hint.x - static_cast<long double>(s.a.x));
    const long double len = std::sqrt(dx * dx + dy * dy);
    if (f > 1e-6L * len) return 1;
    if (f < -1e-6L * len) return -1;
    return 0;
  }
  /// s's signed distance = t's, with the signs the hint sees: linear with
  /// rational coefficients when |s| |t| is an integer (|s| / |t| rational:
  /// parallel, perpendicular or axis-aligned segments, 45-degree ones, ...).
  /// Signed distance to s's line: f_s / |s|, f_s = dx (y - ay) - dy (x - ax);
  /// the condition ss f_s / |s| = st f_t / |t|, times |s| |t| = m:
  /// times |s| (integral): ss f_s m = st f_t |s|^2.
  void line_bisector(const Segment& s, const Segment& t, const Vec2& hint) {
    const mpz_class product = s.len2 * t.len2;
    if (!mpz_perfect_square_p(product.get_mpz_t())) return;
    mpz_class m;
    mpz_sqrt(m.get_mpz_t(), product.get_mpz_t());
    const int ss = side(s, hint), st = side(t, hint);
    if (ss == 0 || st == 0) return;
    const mpz_class ks = ss * m, kt = st * s.len2;  // ks f_s = kt f_t
    Condition c;
    c.a = -ks * s.dy + kt * t.dy;
    c.b = ks * s.dx - kt * t.dx;
    c.c = ks * (s.dx * big(s.a.y) - s.dy * big(s.a.x)) - kt * (t.dx * big(t.a.y) - t.dy * big(t.a.x));
    c.necessary = false;
    rows_.push_back(c);
  }

  std::vector<Condition> rows_;
  std::vector<Segment> segments_;
};

/// The point every site of the key touches, if there is one: an end of
/// every segment, and every point.
std::optional<Point2> common_end(const Sites& sites, std::span<const SiteId> key) {
  const auto touches = [&](SiteId s, std::uint32_t end) {
    if (!is_segment_site(s)) return site_index(s) == end;
    const SiteSegment& g = sites.segments[site_index(s)];
    return g.a == end || g.b == end;
  };
  const SiteId first = key.front();
  std::uint32_t candidates[2] = {site_index(first), site_index(first)};
  if (is_segment_site(first)) {
    candidates[0] = sites.segments[site_index(first)].a;
    candidates[1] = sites.segments[site_index(first)].b;
  }
  for (std::uint32_t end : candidates) {
    bool all = true;
    for (SiteId s : key) all = all && touches(s, end);
    if (all) {
      const IPoint& e = sites.points[end];
      return Point2{mpq_class(big(e.x)), mpq_class(big(e.y))};
    }
  }
  return std::nullopt;
}

// The point is X(t) = x0 + t u (u = 0 for a rational point); along a line
// every site's squared distance is a polynomial in t of degree 2 at most,
// with rational coefficients (a segment's line: f(t)^2 / |s|^2), and the
// key's point is a common root of their differences: a root of their gcd.

/// Coefficients, constant first, without trailing zeros (the zero
/// polynomial is empty).
using Poly = std::vector<mpq_class>;

void trim(Poly& p) {
  while (!p.empty() && p.back() == 0) p.pop_back();
}

Poly minus(Poly a, const Poly& b) {
  if (a.size() < b.size()) a.resize(b.size(), 0);
  for (std::size_t k = 0; k < b.size(); ++k) a[k] -= b[k];
  trim(a);
  return a;
}

/// The remainder of a by b (b not zero).
Poly remainder(Poly a, const Poly& b) {
  while (a.size() >= b.size() && !a.empty()) {
    const mpq_class f = a.back() / b.back();
    const std::size_t shift = a.size() - b.size();
    for (std::size_t k = 0; k < b.size(); ++k) a[shift + k] -= f * b[k];
    trim(a);
  }
  return a;
}

Poly gcd(Poly a, Poly b) {
  while (!b.empty()) {
    Poly r = remainder(a, b);
    a = std::move(b);
    b = std::move(r);
  }
  return a;
}

/// p + q sqrt(d): q = 0 for a rational number; d > 0 and not a square.
struct Quadratic {
  mpq_class p, q, d;
  double value() const { return p.get_d() + q.get_d() * std::sqrt(d.get_d()); }
};

/// The sign of a + b sqrt(d), exactly.
int sign(const mpq_class& a, const mpq_class& b, const mpq_class& d) {
  const int sa = sgn(a), sb = sgn(b);
  if (sb == 0 || d == 0) return sa;
  if (sa == 0 || sa == sb) return sb;
  return a * a > b * b * d ? sa : sb;  // never equal: d is not a square
}

bool is_square(const mpq_class& v) {
  return v >= 0 && mpz_perfect_square_p(v.get_num_mpz_t()) && mpz_perfect_square_p(v.get_den_mpz_t());
}
mpq_class root(const mpq_class& v) {
  mpz_class n, d;
  mpz_sqrt(n.get_mpz_t(), v.get_num_mpz_t());
  mpz_sqrt(d.get_mpz_t(), v.get_den_mpz_t());
  return mpq_class(n, d);
}

/// The real roots of g (degree 1 or 2).
std::vector<Quadratic> roots(const Poly& g) {
  if (g.size() == 2) return {Quadratic{-g[0] / g[1], 0, 0}};
  const mpq_class disc = g[1] * g[1] - 4 * g[2] * g[0];
  if (disc < 0) return {};
  const mpq_class p = -g[1] / (2 * g[2]);
  if (is_square(disc)) {
    const mpq_class w = root(disc) / (2 * g[2]);
    return {Quadratic{p - w, 0, 0}, Quadratic{p + w, 0, 0}};
  }
  const mpq_class q = 1 / (2 * g[2]);
  return {Quadratic{p, -q, disc}, Quadratic{p, q, disc}};
}

/// The value a + b sqrt(d) of an expression at the point.
struct Value {
  mpq_class a, b;
};

/// A polynomial in t (degree 2 at most) at t = p + q sqrt(d):
/// t^2 = p^2 + q^2 d + 2 p q sqrt(d).
Value at(const Poly& c, const Quadratic& t) {
  const auto k = [&](std::size_t i) { return i < c.size() ? c[i] : mpq_class(0); };
  return {k(0) + k(1) * t.p + k(2) * (t.p * t.p + t.q * t.q * t.d), k(1) * t.q + 2 * k(2) * t.p * t.q};
}

}  // namespace

struct ExactVertex::Where {
  Point2 x0;
  mpq_class ux, uy;
  Quadratic t;
  Poly radius2;  ///< the squared distance to the key's first site, as a polynomial in t

  /// The squared distance to a point, as a polynomial in t.
  Poly to_point(const IPoint& p) const {
    const mpq_class ex = x0.x - big(p.x), ey = x0.y - big(p.y);
    Poly c{ex * ex + ey * ey, 2 * (ex * ux + ey * uy), ux * ux + uy * uy};
    trim(c);
    return c;
  }
  /// The squared distance to a segment's line.
  Poly to_line(const Segment& g) const {
    const mpq_class f0 = g.dx * (x0.y - big(g.a.y)) - g.dy * (x0.x - big(g.a.x));
    const mpq_class f1 = g.dx * uy - g.dy * ux;
    Poly c{f0 * f0 / g.len2, 2 * f0 * f1 / g.len2, f1 * f1 / g.len2};
    trim(c);
    return c;
  }
  /// Where the point projects on the segment: -1 before its start, +1 past
  /// its end, 0 within (its closed strip).
  int strip(const Segment& g) const {
    // lambda(t) = (X(t) - a) . d = beta + alpha t
    const mpq_class beta = (x0.x - big(g.a.x)) * g.dx + (x0.y - big(g.a.y)) * g.dy;
    const mpq_class alpha = ux * g.dx + uy * g.dy;
    if (sign(beta + alpha * t.p, alpha * t.q, t.d) < 0) return -1;
    if (sign(g.len2 - beta - alpha * t.p, -alpha * t.q, t.d) < 0) return 1;
    return 0;
  }
  /// The squared distance to a site (a segment's nearest point, clamped).
  Poly to_site(const Sites& sites, SiteId s) const {
    if (!is_segment_site(s)) return to_point(sites.points[site_index(s)]);
    const Segment g = segment_of(sites, s);
    const int k = strip(g);
    return k < 0 ? to_point(g.a) : k > 0 ? to_point(g.b) : to_line(g);
  }
  double distance_to(const Vec2& h) const {
    const double x = x0.x.get_d() + ux.get_d() * t.value(), y = x0.y.get_d() + uy.get_d() * t.value();
    return std::hypot(x - h.x, y - h.y);
  }
};

ExactVertex::ExactVertex() = default;
ExactVertex::~ExactVertex() = default;
ExactVertex::ExactVertex(ExactVertex&&) noexcept = default;
ExactVertex& ExactVertex::operator=(ExactVertex&&) noexcept = default;

int ExactVertex::compare(const Sites& sites, SiteId s) const {
  const Value v = at(minus(where_->to_site(sites, s), where_->radius2), where_->t);
  return sign(v.a, v.b, where_->t.d);
}

std::optional<ExactVertex> ExactVertex::of(const Sites& sites, std::span<const SiteId> key, const Vec2& hint,
                                           KeyPoint& verdict) {
  const Conditions conditions(sites, key, hint);
  const std::vector<Condition>& rows = conditions.all();
  verdict = KeyPoint::undecided;
  std::optional<Where> where;
  // A rational point: the first two independent conditions.  Two necessary
  // ones that are parallel and distinct cannot both hold.
  for (std::size_t i = 0; i < rows.size() && !where; ++i)
    for (std::size_t j = i + 1; j < rows.size() && !where; ++j) {
      const Condition &p = rows[i], &q = rows[j];
      const mpq_class det = p.a * q.b - p.b * q.a;
      if (det != 0) {
        where = Where{{(p.c * q.b - p.b * q.c) / det, (p.a * q.c - p.c * q.a) / det}, 0, 0, {0, 0, 0}, {}};
      } else if (p.necessary && q.necessary && (p.a * q.c != q.a * p.c || p.b * q.c != q.b * p.c)) {
        verdict = KeyPoint::none;
        return std::nullopt;
      }
    }
  // A vertex at the common end of all its segments (a corner, a star's
  // centre): the hint is on every segment's line, so no side is known.
  if (!where)
    if (const std::optional<Point2> e = common_end(sites, key)) where = Where{*e, 0, 0, {0, 0, 0}, {}};
  // One line of condition: a common root along it, the one nearest the hint.
  if (!where && !rows.empty()) {
    const Condition& line = rows.front();
    Where w{line.b != 0 ? Point2{0, line.c / line.b} : Point2{line.c / line.a, 0}, line.b, -line.a, {0, 0, 0}, {}};
    const Segment* next = conditions.segments().data();
    std::vector<Poly> d2;
    for (SiteId s : key)
      d2.push_back(is_segment_site(s) ? w.to_line(*next++) : w.to_point(sites.points[site_index(s)]));
    Poly g;
    for (std::size_t k = 1; k < d2.size(); ++k) g = gcd(g, minus(d2[k], d2[0]));
    if (g.empty()) return std::nullopt;  // every point of the line is as near to all: undecided
    const std::vector<Quadratic> ts = g.size() == 1 ? std::vector<Quadratic>{} : roots(g);
    if (ts.empty()) {
      verdict = KeyPoint::none;  // no common root
      return std::nullopt;
    }
    w.t = ts[0];
    if (ts.size() == 2) {
      Where other = w;
      other.t = ts[1];
      if (other.distance_to(hint) < w.distance_to(hint)) w.t = ts[1];
    }
    where = std::move(w);
  }
  if (!where) return std::nullopt;
  // Every site of the key exactly as near as the first, and a segment
  // reaching the point (within its strip).
  ExactVertex v;
  v.where_ = std::make_unique<Where>(std::move(*where));
  const Segment* next = conditions.segments().data();
  for (SiteId s : key) {
    if (is_segment_site(s) && v.where_->strip(*next++) != 0) {
      verdict = KeyPoint::none;
      return std::nullopt;
    }
  }
  v.where_->radius2 = v.where_->to_site(sites, key.front());
  for (SiteId s : key.subspan(1))
    if (v.compare(sites, s) != 0) {
      verdict = KeyPoint::none;
      return std::nullopt;
    }
  verdict = KeyPoint::one;
  return v;
}

KeyPoint one_point_of_key(const Sites& sites, std::span<const SiteId> key, const Vec2& hint) {
  KeyPoint verdict;
  (void)ExactVertex::of(sites, key, hint, verdict);
  return verdict;
}

}  // namespace tecm
