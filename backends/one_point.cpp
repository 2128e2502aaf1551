#include "tiled_ecm/backends/one_point.h"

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
  mpz_class a, b, c;  // integers: every kind of condition has integer coefficients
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
      for (const std::uint32_t end : {g.a, std::uint32_t{g.b}})
        for (std::uint32_t p : points)
          if (p == end) perpendicular_at(seg, sites.points[end]);
      segments_.push_back(seg);
    }
    // Each kind only while two independent conditions are still missing.
    for (std::size_t k = 1; k < points.size() && !enough(); ++k)
      bisector(sites.points[points[0]], sites.points[points[k]]);
    for (std::size_t i = 0; i < segments_.size() && !enough(); ++i)
      for (std::size_t k = i + 1; k < segments_.size() && !enough(); ++k)
        line_bisector(segments_[i], segments_[k], hint);
  }

  const std::vector<Condition>& all() const { return rows_; }
  /// Whether two of the conditions so far are independent.
  bool enough() {
    for (; !enough_ && checked_ < rows_.size(); ++checked_)
      for (std::size_t i = 0; i < checked_ && !enough_; ++i)
        enough_ = rows_[i].a * rows_[checked_].b != rows_[i].b * rows_[checked_].a;
    return enough_;
  }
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
  std::size_t checked_ = 0;
  bool enough_ = false;
};

/// The point every site of the key touches, if there is one: an end of
/// every segment, and every point.
std::optional<IPoint> common_end(const Sites& sites, std::span<const SiteId> key) {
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
    if (all) return sites.points[end];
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

/// A rational point in homogeneous integers, X = (nx, ny) / d with d > 0,
/// and its squared distances as fractions num / (scale d^2) (scale 1 for a
/// point, |s|^2 for a segment's line): compared by cross-multiplying, with
/// no gcd (GMP's rationals reduce after every operation, several times
/// slower).
struct RationalPoint {
  mpz_class nx, ny, d;

  struct Distance2 {
    mpz_class num, scale;
  };
  Distance2 to_point(const IPoint& p) const {
    const mpz_class ex = nx - big(p.x) * d, ey = ny - big(p.y) * d;
    return {ex * ex + ey * ey, 1};
  }
  /// -1 before the segment's start, +1 past its end, 0 within its strip.
  int strip(const Segment& g) const {
    const mpz_class lambda = (nx - big(g.a.x) * d) * g.dx + (ny - big(g.a.y) * d) * g.dy;
    if (sgn(lambda) < 0) return -1;
    if (lambda > g.len2 * d) return 1;
    return 0;
  }
  Distance2 to_line(const Segment& g) const {
    const mpz_class f = g.dx * (ny - big(g.a.y) * d) - g.dy * (nx - big(g.a.x) * d);
    return {f * f, g.len2};
  }
  Distance2 to_site(const Sites& sites, SiteId s) const {
    if (!is_segment_site(s)) return to_point(sites.points[site_index(s)]);
    const Segment g = segment_of(sites, s);
    const int k = strip(g);
    return k < 0 ? to_point(g.a) : k > 0 ? to_point(g.b) : to_line(g);
  }
  static int compare(const Distance2& a, const Distance2& b) {
    const mpz_class l = a.num * b.scale, r = b.num * a.scale;
    return l < r ? -1 : l > r ? 1 : 0;
  }
};

/// A point on a line of condition, X(t) = x0 + t u with t in Q(sqrt d).
struct LinePoint {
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

}  // namespace

struct ExactVertex::Where {
  std::optional<RationalPoint> rational;  ///< the point, where it is rational
  RationalPoint::Distance2 radius2_rational;
  std::unique_ptr<LinePoint> line;  ///< else the point, a root along a line
};

ExactVertex::ExactVertex() = default;
ExactVertex::~ExactVertex() = default;
ExactVertex::ExactVertex(ExactVertex&&) noexcept = default;
ExactVertex& ExactVertex::operator=(ExactVertex&&) noexcept = default;

int ExactVertex::compare(const Sites& sites, SiteId s) const {
  if (where_->rational) return RationalPoint::compare(where_->rational->to_site(sites, s), where_->radius2_rational);
  const LinePoint& w = *where_->line;
  const Value v = at(minus(w.to_site(sites, s), w.radius2), w.t);
  return sign(v.a, v.b, w.t.d);
}

namespace {

/// The common root, along the line of `line`, of the key's squared distances
/// (the one nearest the hint of two): null with `verdict` none where there
/// is none, or undecided where every point of the line is as near to all.
std::unique_ptr<LinePoint> root_along(const Sites& sites, std::span<const SiteId> key,
                                      const std::vector<Segment>& segments, const Condition& line, const Vec2& hint,
                                      KeyPoint& verdict) {
  if (line.a == 0 && line.b == 0) {  // 0 = c: never (c != 0) or always
    if (line.c != 0) verdict = KeyPoint::none;
    return nullptr;
  }
  LinePoint w;
  w.x0 = line.b != 0 ? Point2{0, mpq_class(line.c) / line.b} : Point2{mpq_class(line.c) / line.a, 0};
  w.ux = line.b;
  w.uy = -line.a;
  const Segment* next = segments.data();
  std::vector<Poly> d2;
  for (SiteId s : key) d2.push_back(is_segment_site(s) ? w.to_line(*next++) : w.to_point(sites.points[site_index(s)]));
  Poly g;
  for (std::size_t k = 1; k < d2.size(); ++k) g = gcd(g, minus(d2[k], d2[0]));
  if (g.empty()) return nullptr;  // undecided
  const std::vector<Quadratic> ts = g.size() == 1 ? std::vector<Quadratic>{} : roots(g);
  if (ts.empty()) {
    verdict = KeyPoint::none;  // no common root
    return nullptr;
  }
  w.t = ts[0];
  if (ts.size() == 2) {
    LinePoint other = w;
    other.t = ts[1];
    if (other.distance_to(hint) < w.distance_to(hint)) w.t = ts[1];
  }
  return std::make_unique<LinePoint>(std::move(w));
}

}  // namespace

std::optional<ExactVertex> ExactVertex::of(const Sites& sites, std::span<const SiteId> key, const Vec2& hint,
                                           KeyPoint& verdict) {
  Conditions conditions(sites, key, hint);
  const std::vector<Condition>& rows = conditions.all();
  verdict = KeyPoint::undecided;
  std::optional<Where> where;
  // A rational point: the first two independent conditions.  Two necessary
  // ones that are parallel and distinct cannot both hold.
  for (std::size_t i = 0; i < rows.size() && !where; ++i)
    for (std::size_t j = i + 1; j < rows.size() && !where; ++j) {
      const Condition &p = rows[i], &q = rows[j];
      const mpz_class det = p.a * q.b - p.b * q.a;
      if (det != 0) {
        RationalPoint x{p.c * q.b - p.b * q.c, p.a * q.c - p.c * q.a, det};
        if (sgn(x.d) < 0) {
          x.nx = -x.nx;
          x.ny = -x.ny;
          x.d = -x.d;
        }
        where = Where{};
        where->rational = std::move(x);
      } else if (p.necessary && q.necessary && (p.a * q.c != q.a * p.c || p.b * q.c != q.b * p.c)) {
        verdict = KeyPoint::none;
        return std::nullopt;
      }
    }
  // A vertex at the common end of all its segments (a corner, a star's
  // centre): the hint is on every segment's line, so no side is known.
  if (!where)
    if (const std::optional<IPoint> e = common_end(sites, key)) {
      where = Where{};
      where->rational = RationalPoint{big(e->x), big(e->y), 1};
    }
  // One line of condition: a common root along it, the one nearest the hint.
  if (!where && !rows.empty()) {
    std::unique_ptr<LinePoint> root = root_along(sites, key, conditions.segments(), rows.front(), hint, verdict);
    if (!root) return std::nullopt;
    where = Where{};
    where->line = std::move(root);
  }
  if (!where) return std::nullopt;
  // Every site of the key exactly as near as the first, and a segment
  // reaching the point (within its strip).
  ExactVertex v;
  v.where_ = std::make_unique<Where>(std::move(*where));
  const Segment* next = conditions.segments().data();
  const std::optional<RationalPoint>& rational = v.where_->rational;
  for (SiteId s : key) {
    if (is_segment_site(s) && (rational ? rational->strip(*next) : v.where_->line->strip(*next)) != 0) {
      verdict = KeyPoint::none;
      return std::nullopt;
    }
    if (is_segment_site(s)) ++next;
  }
  if (rational)
    v.where_->radius2_rational = rational->to_site(sites, key.front());
  else
    v.where_->line->radius2 = v.where_->line->to_site(sites, key.front());
  for (SiteId s : key.subspan(1))
    if (v.compare(sites, s) != 0) {
      verdict = KeyPoint::none;
      return std::nullopt;
    }
  verdict = KeyPoint::one;
  return v;
}

namespace {

// The fast path, for the degenerate vertices of axis-aligned scenes (half the
// vertices of a grid of squares have four sites): the same conditions and
// tests in 128-bit integers, taken only where every value provably fits
// (coordinates below 2^30) and the point is a grid point; anything else goes
// to GMP.
using I128 = Int128;
__extension__ using U128 = unsigned __int128;
constexpr std::int64_t kFastLimit = std::int64_t{1} << 30;

struct FastRow {
  I128 a, b, c;  // a x + b y = c
  bool necessary;
};

int sgn64(std::int64_t v) { return (v > 0) - (v < 0); }

/// The key's conditions in 128 bits (axis-aligned segments only for the
/// bisectors of lines), or false where a value could overflow.
bool fast_rows(const Sites& sites, std::span<const SiteId> key, const Vec2& hint, std::vector<FastRow>& rows) {
  const auto small = [](const IPoint& p) {
    return p.x > -kFastLimit && p.x < kFastLimit && p.y > -kFastLimit && p.y < kFastLimit;
  };
  const IPoint* first_point = nullptr;
  for (SiteId s : key) {
    if (is_segment_site(s)) {
      const SiteSegment& g = sites.segments[site_index(s)];
      const IPoint &a = sites.points[g.a], &b = sites.points[g.b];
      if (!small(a) || !small(b)) return false;
      for (SiteId t : key)
        if (!is_segment_site(t) && (site_index(t) == g.a || site_index(t) == g.b)) {
          const IPoint& e = sites.points[site_index(t)];
          const I128 dx = b.x - a.x, dy = b.y - a.y;
          rows.push_back({dx, dy, dx * e.x + dy * e.y, true});
        }
    } else {
      const IPoint& q = sites.points[site_index(s)];
      if (!small(q)) return false;
      if (!first_point) {
        first_point = &q;
        continue;
      }
      const IPoint& p = *first_point;
      rows.push_back({2 * I128{q.x - p.x}, 2 * I128{q.y - p.y},
                      I128{q.x} * q.x + I128{q.y} * q.y - I128{p.x} * p.x - I128{p.y} * p.y, true});
    }
  }
  // Bisectors of two axis-aligned segments' lines, on the hint's sides: the
  // signed distance to one is sx x + sy y + k, with sx, sy in {-1, 0, 1}.
  struct Axis {
    int sx, sy;
    I128 k;
  };
  std::vector<Axis> axes;
  for (SiteId s : key) {
    if (!is_segment_site(s)) continue;
    const SiteSegment& g = sites.segments[site_index(s)];
    const IPoint &a = sites.points[g.a], &b = sites.points[g.b];
    if (a.x != b.x && a.y != b.y) continue;
    const int ux = sgn64(b.x - a.x), uy = sgn64(b.y - a.y);
    Axis ax{-uy, ux, I128{uy} * a.x - I128{ux} * a.y};
    const long double f = ax.sx * static_cast<long double>(hint.x) + ax.sy * static_cast<long double>(hint.y) +
                          static_cast<long double>(ax.k);
    if (std::fabs(f) < 1e-6L) continue;
    if (f < 0) ax = {-ax.sx, -ax.sy, -ax.k};
    axes.push_back(ax);
  }
  for (std::size_t i = 0; i < axes.size(); ++i)
    for (std::size_t j = i + 1; j < axes.size(); ++j)
      rows.push_back({axes[i].sx - axes[j].sx, axes[i].sy - axes[j].sy, axes[j].k - axes[i].k, false});
  return true;
}

/// The squared distance from a grid point to a site: `integer` where it is
/// one (a point, an axis-aligned segment's line), else f^2 / |s|^2 as `num`
/// and `scale`.
struct FastDistance {
  U128 integer = 0, num = 0, scale = 0;  // scale 0: integer
};
FastDistance fast_distance(const IPoint& p, const IPoint& x) {  // to a point
  const I128 ex = x.x - p.x, ey = x.y - p.y;
  return {static_cast<U128>(ex * ex + ey * ey), 0, 0};
}

}  // namespace

std::optional<KeyPoint> one_point_fast(const Sites& sites, std::span<const SiteId> key, const Vec2& hint) {
  std::vector<FastRow> rows;
  if (!fast_rows(sites, key, hint, rows)) return std::nullopt;
  std::optional<IPoint> x;
  for (std::size_t i = 0; i < rows.size() && !x; ++i)
    for (std::size_t j = i + 1; j < rows.size() && !x; ++j) {
      const FastRow &p = rows[i], &q = rows[j];
      const I128 det = p.a * q.b - p.b * q.a;
      if (det == 0) {
        if (p.necessary && q.necessary && (p.a * q.c != q.a * p.c || p.b * q.c != q.b * p.c)) return KeyPoint::none;
        continue;
      }
      const I128 nx = p.c * q.b - p.b * q.c, ny = p.a * q.c - p.c * q.a;
      if (nx % det != 0 || ny % det != 0) return std::nullopt;  // not a grid point: GMP decides
      const I128 gx = nx / det, gy = ny / det;
      if (gx <= -kFastLimit || gx >= kFastLimit || gy <= -kFastLimit || gy >= kFastLimit) return std::nullopt;
      x = IPoint{static_cast<std::int64_t>(gx), static_cast<std::int64_t>(gy)};
    }
  if (!x) return std::nullopt;
  // Every site as near, exactly: integers where they are, f^2 = r^2 |s|^2
  // for slanted segments (f below 2^63, r^2 and |s|^2 below 2^63).
  std::vector<FastDistance> d;
  for (SiteId s : key) {
    if (!is_segment_site(s)) {
      d.push_back(fast_distance(sites.points[site_index(s)], *x));
      continue;
    }
    const SiteSegment& g = sites.segments[site_index(s)];
    const IPoint &a = sites.points[g.a], &b = sites.points[g.b];
    const I128 dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
    const I128 lambda = (x->x - a.x) * dx + (x->y - a.y) * dy;
    if (lambda < 0 || lambda > len2) return KeyPoint::none;  // the segment's cell cannot reach it
    const I128 f = dx * (x->y - a.y) - dy * (x->x - a.x);
    if (dx == 0 || dy == 0) {
      const I128 q = f / (dx + dy);  // exact: f is a multiple of the nonzero one
      d.push_back({static_cast<U128>(q * q), 0, 0});
    } else {
      d.push_back({0, static_cast<U128>(f * f), static_cast<U128>(len2)});
    }
  }
  std::optional<U128> r2;
  for (const FastDistance& e : d)
    if (e.scale == 0) {
      r2 = e.integer;
      break;
    }
  if (!r2) return std::nullopt;
  for (const FastDistance& e : d)
    if (e.scale == 0 ? e.integer != *r2 : e.num != *r2 * e.scale) return KeyPoint::none;
  return KeyPoint::one;
}

KeyPoint one_point_of_key(const Sites& sites, std::span<const SiteId> key, const Vec2& hint) {
  if (const std::optional<KeyPoint> fast = one_point_fast(sites, key, hint)) return *fast;
  KeyPoint verdict;
  (void)ExactVertex::of(sites, key, hint, verdict);
  return verdict;
}

bool meet_at_one_point(const Sites& sites, std::span<const SiteId> key, const Vec2& hint) {
  return one_point_of_key(sites, key, hint) == KeyPoint::one;
}

}  // namespace tecm
