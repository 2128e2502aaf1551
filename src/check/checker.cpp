#include "tiled_ecm/src/check/checker.h"
#include "tiled_ecm/src/check/floor.h"

#include <fmt/format.h>
#include <gmpxx.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "tiled_ecm/src/diagram.h"
#include "tiled_ecm/src/grid.h"
#include "tiled_ecm/src/normalize.h"
#include "tiled_ecm/src/text.h"
#include "tiled_ecm/tiler/inside_index.h"

namespace tecm {
namespace {

using LD = long double;

struct Seg {
  Vec2 a, b;
};

LD dist_to(const Seg& s, const Vec2& q) {
  const LD dx = static_cast<LD>(s.b.x) - s.a.x, dy = static_cast<LD>(s.b.y) - s.a.y;
  const LD len2 = dx * dx + dy * dy;
  LD t = len2 > 0 ? ((q.x - static_cast<LD>(s.a.x)) * dx + (q.y - static_cast<LD>(s.a.y)) * dy) / len2 : 0;
  t = std::clamp<LD>(t, 0, 1);
  const LD fx = s.a.x + t * dx - q.x, fy = s.a.y + t * dy - q.y;
  return std::sqrt(fx * fx + fy * fy);
}

/// The point of s nearest to q.
Vec2 closest_on(const Seg& s, const Vec2& q) {
  const LD dx = static_cast<LD>(s.b.x) - s.a.x, dy = static_cast<LD>(s.b.y) - s.a.y;
  const LD len2 = dx * dx + dy * dy;
  LD t = len2 > 0 ? ((q.x - static_cast<LD>(s.a.x)) * dx + (q.y - static_cast<LD>(s.a.y)) * dy) / len2 : 0;
  t = std::clamp<LD>(t, 0, 1);
  return {static_cast<double>(s.a.x + t * dx), static_cast<double>(s.a.y + t * dy)};
}

/// The sites of the file, with a uniform grid for nearest-site queries.
class SiteIndex {
 public:
  explicit SiteIndex(const EcmFile& f) {
    for (std::size_t j = 0; j * 2 + 1 < f.segment_ends.size(); ++j)
      segs_.push_back({f.site_points[f.segment_ends[2 * j]], f.site_points[f.segment_ends[2 * j + 1]]});
    points_ = f.isolated;
    for (const Vec2& p : f.site_points) box_.add(p.x, p.y);
    const std::size_t n = segs_.size() + points_.size();
    cells_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::sqrt(static_cast<double>(n))));
    cell_ = std::max(box_.width(), box_.height()) / static_cast<double>(cells_) * (1 + 1e-9) + 1e-300;
    grid_.resize(static_cast<std::size_t>(cells_ * cells_));
    for (std::size_t j = 0; j < segs_.size(); ++j) insert(segments_id(j), segs_[j]);
    for (std::size_t k = 0; k < points_.size(); ++k) {
      const Vec2 p = f.site_points[points_[k]];
      insert(point_id(k), {p, p});
    }
    site_points_ = &f.site_points;
  }

  /// The point of site `id` nearest to q.
  Vec2 closest(SiteId id, const Vec2& q) const {
    return is_segment_site(id) ? closest_on(segs_[site_index(id)], q) : (*site_points_)[site_index(id)];
  }

  /// Distance from q to site `id` (a file SiteId).
  LD distance(SiteId id, const Vec2& q) const {
    if (is_segment_site(id)) return dist_to(segs_[site_index(id)], q);
    const Vec2 p = (*site_points_)[site_index(id)];
    return std::hypot(static_cast<LD>(q.x) - p.x, static_cast<LD>(q.y) - p.y);
  }

  /// The least distance from q to any site, looking within radius r (returns
  /// r if nothing is closer).
  LD nearest(const Vec2& q, LD r, SiteId* which = nullptr) const {
    LD best = r;
    const auto [x0, y0] = cell_of(q.x - static_cast<double>(r), q.y - static_cast<double>(r));
    const auto [x1, y1] = cell_of(q.x + static_cast<double>(r), q.y + static_cast<double>(r));
    for (std::int64_t gy = y0; gy <= y1; ++gy)
      for (std::int64_t gx = x0; gx <= x1; ++gx)
        for (std::uint32_t k : grid_[static_cast<std::size_t>(gy * cells_ + gx)]) {
          const Seg& s =
              k & 1u ? segs_[k >> 1] : Seg{(*site_points_)[points_[k >> 1]], (*site_points_)[points_[k >> 1]]};
          const LD d = dist_to(s, q);
          if (d < best) {
            best = d;
            if (which) *which = k & 1u ? segment_site(k >> 1) : point_site(points_[k >> 1]);
          }
        }
    return best;
  }

  const std::vector<Seg>& segments() const { return segs_; }
  const Bbox& box() const { return box_; }

 private:
  static std::uint32_t segments_id(std::size_t j) { return static_cast<std::uint32_t>(j << 1 | 1u); }
  static std::uint32_t point_id(std::size_t k) { return static_cast<std::uint32_t>(k << 1); }
  std::pair<std::int64_t, std::int64_t> cell_of(double x, double y) const {
    auto c = [&](double v, double lo) {
      const double i = std::floor((v - lo) / cell_);
      return static_cast<std::int64_t>(std::clamp(i, 0.0, static_cast<double>(cells_ - 1)));
    };
    return {c(x, box_.xmin), c(y, box_.ymin)};
  }
  void insert(std::uint32_t id, const Seg& s) {
    const auto [x0, y0] = cell_of(std::min(s.a.x, s.b.x), std::min(s.a.y, s.b.y));
    const auto [x1, y1] = cell_of(std::max(s.a.x, s.b.x), std::max(s.a.y, s.b.y));
    for (std::int64_t gy = y0; gy <= y1; ++gy)
      for (std::int64_t gx = x0; gx <= x1; ++gx) grid_[static_cast<std::size_t>(gy * cells_ + gx)].push_back(id);
  }

  std::vector<Seg> segs_;
  std::vector<std::uint32_t> points_;
  const std::vector<Vec2>* site_points_ = nullptr;
  Bbox box_;
  std::int64_t cells_ = 1;
  double cell_ = 1;
  std::vector<std::vector<std::uint32_t>> grid_;
};

/// Free space of the scene as written: inside the boundary, outside every
/// areal obstacle (a polygon minus its holes, a rect, a circle's polygon),
/// asked of the Embree inside-obstacle index (exact, tiler/inside_index.h).
class SceneSpace {
 public:
  explicit SceneSpace(const Scene& scene) {
    SceneRings rings = scene_rings(scene);
    boundary_ = std::move(rings.boundary);
    status_ = InsideIndex::build(rings.obstacles, 1, index_);
  }

  const Status& status() const { return status_; }
  /// Inside the boundary by its nonzero winding (a boundary that crosses
  /// itself is the area it winds around), in no obstacle.
  bool free_at(const Vec2& q) const { return boundary_winding(q) != 0 && !index_->inside(q); }

 private:
  int boundary_winding(const Vec2& q) const {
    int w = 0;
    const std::size_t n = boundary_.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 a = boundary_[i], b = boundary_[(i + 1) % n];
      const LD cross = (static_cast<LD>(b.x) - a.x) * (static_cast<LD>(q.y) - a.y) -
                       (static_cast<LD>(b.y) - a.y) * (static_cast<LD>(q.x) - a.x);
      if (a.y <= q.y) {
        if (b.y > q.y && cross > 0) ++w;
      } else if (b.y <= q.y && cross < 0) {
        --w;
      }
    }
    return w;
  }

  std::vector<Vec2> boundary_;
  std::unique_ptr<InsideIndex> index_;
  Status status_;
};

/// Free-space components: bounded faces of the site graph whose boundary
/// cycle runs counter-clockwise with free space on its left.
std::uint64_t free_faces(const EcmFile& f) {
  const std::size_t ns = f.segment_sides.size();
  // Coordinates on the grid, exactly (every site point is a grid point).
  const double g = f.info.grid;
  std::vector<std::int64_t> gx(f.site_points.size()), gy(f.site_points.size());
  for (std::size_t i = 0; i < f.site_points.size(); ++i) {
    gx[i] = std::llround((f.site_points[i].x - f.info.origin[0]) / g);
    gy[i] = std::llround((f.site_points[i].y - f.info.origin[1]) / g);
  }
  struct Half {
    std::uint32_t from, to;
    bool free_left;
    std::int64_t dx, dy;  // its direction in grid steps
  };
  std::vector<Half> half;
  half.reserve(2 * ns);
  for (std::size_t j = 0; j < ns; ++j) {
    const std::uint32_t a = f.segment_ends[2 * j], b = f.segment_ends[2 * j + 1];
    const bool both = f.segment_sides[j] == static_cast<std::uint8_t>(SegmentSide::both);
    half.push_back({a, b, true, gx[b] - gx[a], gy[b] - gy[a]});
    half.push_back({b, a, both, gx[a] - gx[b], gy[a] - gy[b]});
  }
  // Outgoing half-edges of each vertex, counter-clockwise from +x, ordered
  // exactly: two walls from one point 4e8 steps long can differ by 6e-18
  // rad, below what atan2 of doubles resolves (a placed fuzz scene counted a
  // free face too many that way).
  auto lower = [](const Half& h) { return h.dy < 0 || (h.dy == 0 && h.dx < 0); };
  auto ccw_before = [&](const Half& x, const Half& y) {
    if (lower(x) != lower(y)) return !lower(x);
    return static_cast<Int128>(x.dx) * y.dy - static_cast<Int128>(x.dy) * y.dx > 0;
  };
  std::vector<std::vector<std::uint32_t>> out(f.site_points.size());
  for (std::uint32_t h = 0; h < half.size(); ++h) out[half[h].from].push_back(h);
  std::vector<std::uint32_t> position(half.size());
  for (auto& list : out) {
    std::sort(list.begin(), list.end(), [&](std::uint32_t x, std::uint32_t y) { return ccw_before(half[x], half[y]); });
    for (std::uint32_t i = 0; i < list.size(); ++i) position[list[i]] = i;
  }
  // next(h): at h's head, the outgoing half-edge just clockwise of h's twin
  // keeps the face on the left.
  auto next = [&](std::uint32_t h) {
    const std::uint32_t twin = h ^ 1u;
    const auto& list = out[half[h].to];
    const std::uint32_t p = position[twin];
    return list[p == 0 ? list.size() - 1 : p - 1];
  };
  std::vector<char> seen(half.size(), 0);
  std::uint64_t faces = 0;
  for (std::uint32_t h0 = 0; h0 < half.size(); ++h0) {
    if (seen[h0]) continue;
    Int128 area = 0;  // twice the face's area in grid steps, exactly
    bool free_left = true;
    for (std::uint32_t h = h0; !seen[h]; h = next(h)) {
      seen[h] = 1;
      free_left = free_left && half[h].free_left;
      const std::uint32_t a = half[h].from, b = half[h].to;
      area += static_cast<Int128>(gx[a]) * gy[b] - static_cast<Int128>(gx[b]) * gy[a];
    }
    if (area > 0 && free_left) ++faces;
  }
  return faces;
}

/// Exact squared distance from a point (doubles are exact rationals) to a site.
mpq_class exact_d2(const EcmFile& f, SiteId id, double x, double y) {
  const mpq_class qx(x), qy(y);
  if (!is_segment_site(id)) {
    const Vec2 p = f.site_points[site_index(id)];
    const mpq_class dx = qx - p.x, dy = qy - p.y;
    return dx * dx + dy * dy;
  }
  const Vec2 a = f.site_points[f.segment_ends[2 * site_index(id)]],
             b = f.site_points[f.segment_ends[2 * site_index(id) + 1]];
  const mpq_class ax(a.x), ay(a.y), dx = mpq_class(b.x) - ax, dy = mpq_class(b.y) - ay;
  mpq_class t = ((qx - ax) * dx + (qy - ay) * dy) / (dx * dx + dy * dy);
  if (t < 0) t = 0;
  if (t > 1) t = 1;
  const mpq_class fx = ax + t * dx - qx, fy = ay + t * dy - qy;
  return fx * fx + fy * fy;
}

double held(const EcmFile& f, const std::vector<SiteId>& ids, double x, double y) {
  mpq_class lo, hi;
  bool first = true;
  for (SiteId id : ids) {
    const mpq_class d2 = exact_d2(f, id, x, y);
    if (first || d2 < lo) lo = d2;
    if (first || d2 > hi) hi = d2;
    first = false;
  }
  if (hi == 0) return 0;
  const mpq_class ratio = lo / hi;
  return 1.0 - std::sqrt(ratio.get_d());
}

/// Whether the distance from q to a site is below `limit`, decided exactly
/// (GMP) when long double cannot: d^2 < limit^2 with every input an exact
/// rational.  For limits at or below zero nothing is below.
bool below_exactly(const EcmFile& f, SiteId id, const Vec2& q, LD d_approx, LD limit) {
  const LD band = 1e-12L * (std::fabs(limit) + 1);
  if (std::fabs(d_approx - limit) > band) return d_approx < limit;
  if (limit <= 0) return false;
  const mpq_class l(static_cast<double>(limit));
  return exact_d2(f, id, q.x, q.y) < l * l;
}

class Checker {
 public:
  Checker(const Scene& scene, const EcmFile& f, const CheckOptions& o, CheckReport& r)
      : f_(f), e_(f.ecm), o_(o), r_(r), sites_(f), space_(scene) {
    const Bbox& b = sites_.box();
    extent_ = std::max(b.width(), b.height());
    tol_ = o.tolerance * extent_;
    r_.tolerance_world = tol_;
  }

  Status run() {
    TECM_RETURN_IF_ERROR(space_.status());
    check_nodes();
    check_samples();
    check_edge_measures();
    check_vertex_branches();
    r_.free_components = free_faces(f_);
    r_.ecm_components = e_.components.size();
    if (r_.free_components != r_.ecm_components)
      fail(fmt::format("the ECM has {} components but free space has {}", r_.ecm_components, r_.free_components));
    return {};
  }

 private:
  void fail(const std::string& what) {
    if (r_.failures.size() < o_.max_failures) r_.failures.push_back(what);
    ++r_.failure_count;
  }
  static std::string at(double x, double y) { return fmt::format("({}, {})", format_double(x), format_double(y)); }

  void check_point(const std::string& name, double x, double y, double clearance, SiteId left, SiteId right, double lx,
                   double ly, double rx, double ry) {
    const Vec2 q{x, y};
    const LD tol = point_tol(q);
    const LD dl = sites_.distance(left, q), dr = sites_.distance(right, q);
    if (std::fabs(dl - clearance) > tol || std::fabs(dr - clearance) > tol)
      return fail(fmt::format("{} at {}: clearance {} but its sites are at {} and {}", name, at(x, y),
                              format_double(clearance), format_double(static_cast<double>(dl)),
                              format_double(static_cast<double>(dr))));
    // The stored points must be the sites' nearest points to q (which puts
    // them on the sites at the clearance), not merely points of the sites at
    // the right distance: a point slid along its site, or a node moved along
    // its edge, keeps the distances.
    const Vec2 cl = sites_.closest(left, q), cr = sites_.closest(right, q);
    if (std::hypot(cl.x - lx, cl.y - ly) > tol || std::hypot(cr.x - rx, cr.y - ry) > tol)
      return fail(name + " at " + at(x, y) + ": its closest points " + at(lx, ly) + " and " + at(rx, ry) +
                  " are not its sites' nearest points " + at(cl.x, cl.y) + " and " + at(cr.x, cr.y));
    SiteId near_site = left;
    const LD nearest = sites_.nearest(q, static_cast<LD>(clearance), &near_site);
    if (below_exactly(f_, near_site, q, nearest, static_cast<LD>(clearance) - tol))
      fail(fmt::format("{} at {}: a site is nearer ({}) than its clearance {}", name, at(x, y),
                       format_double(static_cast<double>(nearest)), format_double(clearance)));
  }

  void check_nodes() {
    double held_sum = 0;
    std::uint64_t held_n = 0;
    for (std::size_t i = 0; i < e_.edges.size(); ++i) {
      const EcmEdge& edge = e_.edges[i];
      for (std::uint32_t k = 0; k < edge.node_count; ++k) {
        const EcmNode& n = e_.nodes[edge.node_offset + k];
        ++r_.nodes;
        check_point(fmt::format("edge {} node {}", i, k), n.x, n.y, n.clearance, n.left_site, n.right_site, n.left_x,
                    n.left_y, n.right_x, n.right_y);
        if (k > 0 && k + 1 < edge.node_count) {  // an event point: its sites before and after
          const EcmNode& prev = e_.nodes[edge.node_offset + k - 1];
          std::vector<SiteId> ids{n.left_site, n.right_site, prev.left_site, prev.right_site};
          std::sort(ids.begin(), ids.end());
          ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
          const double h = held(f_, ids, n.x, n.y);
          held_sum += h;
          r_.held_max = std::max(r_.held_max, h);
          ++held_n;
          add_floor(ids, n.x, n.y, h);
        }
      }
    }
    for (std::size_t v = 0; v < e_.vertices.size(); ++v) {
      const EcmVertex& x = e_.vertices[v];
      std::vector<SiteId> ids(e_.vertex_sites.begin() + x.site_offset,
                              e_.vertex_sites.begin() + x.site_offset + x.site_count);
      const double h = held(f_, ids, x.x, x.y);
      held_sum += h;
      r_.held_max = std::max(r_.held_max, h);
      ++held_n;
      add_floor(ids, x.x, x.y, h);
      for (SiteId id : ids) {
        const LD d = sites_.distance(id, {x.x, x.y});
        if (std::fabs(d - x.clearance) > point_tol({x.x, x.y})) {
          fail(fmt::format("vertex {} at {}: clearance {} but a defining site is at {}", v, at(x.x, x.y),
                           format_double(x.clearance), format_double(static_cast<double>(d))));
          break;
        }
      }
    }
    r_.held_mean = held_n ? held_sum / static_cast<double>(held_n) : 0;
    r_.floor_mean = floor_n_ ? floor_sum_ / static_cast<double>(floor_n_) : 0;
    r_.floor_nodes = floor_n_;
    r_.floor_held_mean = floor_n_ ? floor_held_sum_ / static_cast<double>(floor_n_) : 0;
  }

  /// The floor of a node (exactly placed, rounded to doubles), where the
  /// sites determine it, with the stored node's measure beside it.
  void add_floor(const std::vector<SiteId>& ids, double x, double y, double stored) {
    bool unmet = false;
    const auto exact = exact_node_rounded(f_, ids, x, y, &unmet);
    r_.floor_unmet += unmet;
    if (!exact) return;
    const double h = held(f_, ids, exact->x, exact->y);
    floor_sum_ += h;
    floor_held_sum_ += stored;
    r_.floor_max = std::max(r_.floor_max, h);
    ++floor_n_;
    if (exact->x == x && exact->y == y) ++r_.floor_same;
  }
  double floor_sum_ = 0, floor_held_sum_ = 0;
  std::uint64_t floor_n_ = 0;

  /// The point of the bisector of sites a and b nearest to q along the line
  /// q + s n, |s| <= reach (a parabola meets that line twice; take the root
  /// nearest q).  q itself if the bisector does not cross there.
  Vec2 onto_bisector(SiteId a, SiteId b, Vec2 q, Vec2 n, double reach) const {
    auto g = [&](double s) {
      const Vec2 p{q.x + s * n.x, q.y + s * n.y};
      return sites_.distance(a, p) - sites_.distance(b, p);
    };
    constexpr int kSteps = 64;
    double best_lo = 0, best_hi = 0;
    bool found = false;
    LD prev[2] = {g(0), g(0)};
    for (int k = 1; k <= kSteps && !found; ++k)  // outward on both sides at once: the nearest crossing
      for (int side = 0; side < 2 && !found; ++side) {
        const double sign = side == 0 ? 1.0 : -1.0;
        const double s = sign * reach * k / kSteps;
        const LD cur = g(s);
        if ((prev[side] > 0) != (cur > 0) || cur == 0) {
          best_lo = sign * reach * (k - 1) / kSteps;
          best_hi = s;
          found = true;
        }
        prev[side] = cur;
      }
    if (!found) return q;
    double lo = best_lo, hi = best_hi;
    const bool lo_positive = g(lo) > 0;
    for (int it = 0; it < 200 && std::fabs(hi - lo) > 1e-15 * reach; ++it) {
      const double mid = 0.5 * (lo + hi);
      if ((g(mid) > 0) == lo_positive) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    const double s = 0.5 * (lo + hi);
    return {q.x + s * n.x, q.y + s * n.y};
  }

  /// A point of the piece from node u to node w: on a parabola (a point and a
  /// segment) the point over the fraction t of the feet on the segment's line,
  /// which follows even a long thin arc around its apex; elsewhere the chord
  /// point pulled onto the bisector.
  Vec2 sample(const EcmNode& u, const EcmNode& w, double t, const Vec2& n, double len) const {
    const bool ls = is_segment_site(u.left_site), rs = is_segment_site(u.right_site);
    if (ls != rs) {
      const SiteId seg = ls ? u.left_site : u.right_site, pt = ls ? u.right_site : u.left_site;
      const Seg& s = sites_.segments()[site_index(seg)];
      const Vec2 f = f_.site_points[site_index(pt)];
      const LD dx = static_cast<LD>(s.b.x) - s.a.x, dy = static_cast<LD>(s.b.y) - s.a.y;
      const LD l = std::sqrt(dx * dx + dy * dy);
      const LD ux = dx / l, uy = dy / l;
      auto along = [&](double x, double y) {
        return (x - static_cast<LD>(s.a.x)) * ux + (y - static_cast<LD>(s.a.y)) * uy;
      };
      const LD ef = along(f.x, f.y);
      LD nx = -uy, ny = ux;
      LD h = (f.x - static_cast<LD>(s.a.x)) * nx + (f.y - static_cast<LD>(s.a.y)) * ny;
      if (h < 0) {
        h = -h;
        nx = -nx;
        ny = -ny;
      }
      if (h > 0) {
        const LD e = (1 - t) * (along(u.x, u.y) - ef) + t * (along(w.x, w.y) - ef);
        const LD y = (e * e + h * h) / (2 * h);
        const LD fx = s.a.x + (ef + e) * ux, fy = s.a.y + (ef + e) * uy;
        return {static_cast<double>(fx + y * nx), static_cast<double>(fy + y * ny)};
      }
    }
    return onto_bisector(u.left_site, u.right_site, {u.x + t * (w.x - u.x), u.y + t * (w.y - u.y)}, n, len);
  }

  void check_samples() {
    const double margin = 4 * f_.info.grid;  // nearer than this to an obstacle, snapping decides
    for (std::size_t i = 0; i < e_.edges.size(); ++i) {
      const EcmEdge& edge = e_.edges[i];
      for (std::uint32_t k = 0; k + 1 < edge.node_count; ++k) {
        const EcmNode &u = e_.nodes[edge.node_offset + k], &w = e_.nodes[edge.node_offset + k + 1];
        const double len = std::hypot(w.x - u.x, w.y - u.y);
        if (!(len > tol_)) continue;
        const Vec2 n{-(w.y - u.y) / len, (w.x - u.x) / len};
        for (double t : {0.25, 0.5, 0.75}) {
          const Vec2 q = sample(u, w, t, n, len);
          ++r_.samples;
          if (t == 0.5) check_sides(i, k, u, w, q);
          const LD d = sites_.distance(u.left_site, q);
          SiteId near_site = u.left_site;
          const LD nearest = sites_.nearest(q, d, &near_site);
          const std::string name = fmt::format("edge {} between nodes {} and {} at {}", i, k, k + 1, at(q.x, q.y));
          if (below_exactly(f_, near_site, q, nearest, d - point_tol(q))) {
            fail(fmt::format("{}: a site is nearer ({}) than the edge's own ({}): not on the medial axis", name,
                             format_double(static_cast<double>(nearest)), format_double(static_cast<double>(d))));
          } else if (d > margin && !space_.free_at(q)) {
            fail(name + ": inside an obstacle or outside the boundary of the scene");
          }
        }
      }
    }
  }

  /// The length of the piece from node u to node w; `slack` grows by how much
  /// it can move when the nodes move by a rounding of their coordinates (a
  /// parabola of tiny focal distance h is long for its feet: its length
  /// changes |e| / h times faster than its ends).
  LD piece_length(const EcmNode& u, const EcmNode& w, LD& slack) const {
    // The nodes' rounding is of their coordinates' size, not the scene's:
    // 6.7e6 world units from the origin an ulp is 1e-9, a scene 960 wide
    // would say 2e-13 (a fuzzed scene moved there failed a parabola piece's
    // length by 4.7e-6, 2e-7 of its rounding times its e / h of 4e7).
    const LD rounding = world_noise({u.x, u.y}) / 2 + world_noise({w.x, w.y}) / 2;
    const bool ls = is_segment_site(u.left_site), rs = is_segment_site(u.right_site);
    if (ls != rs) {
      const Seg& s = sites_.segments()[site_index(ls ? u.left_site : u.right_site)];
      const Vec2 f = f_.site_points[site_index(ls ? u.right_site : u.left_site)];
      const LD dx = static_cast<LD>(s.b.x) - s.a.x, dy = static_cast<LD>(s.b.y) - s.a.y;
      const LD l = std::sqrt(dx * dx + dy * dy);
      const LD ux = dx / l, uy = dy / l;
      const LD h = std::fabs((f.x - static_cast<LD>(s.a.x)) * -uy + (f.y - static_cast<LD>(s.a.y)) * ux);
      if (h > 0) {
        // Along the segment's line, from the focus's foot.
        auto e = [&](const EcmNode& q) {
          return (q.x - static_cast<LD>(f.x)) * ux + (q.y - static_cast<LD>(f.y)) * uy;
        };
        auto arc = [&](LD x) { return 0.5L * (x * std::sqrt(1 + (x / h) * (x / h)) + h * std::asinh(x / h)); };
        const LD e0 = e(u), e1 = e(w);
        slack += rounding * (std::sqrt(1 + (e0 / h) * (e0 / h)) + std::sqrt(1 + (e1 / h) * (e1 / h)));
        return std::fabs(arc(e1) - arc(e0));
      }
    }
    slack += 2 * rounding;
    return std::hypot(static_cast<LD>(w.x) - u.x, static_cast<LD>(w.y) - u.y);
  }

  /// How far a point computed in world doubles near p can be from where it
  /// is: a few units in the last place of its coordinates.  Below it a side
  /// or a direction is not decided by world coordinates (a grid step can be
  /// below the last place: 2^-21 at 73 is a third of an ulp).
  LD world_noise(const Vec2& p) const {
    const LD magnitude =
        std::max({static_cast<LD>(std::fabs(p.x)), static_cast<LD>(std::fabs(p.y)), static_cast<LD>(extent_)});
    return 8 * std::numeric_limits<double>::epsilon() * magnitude;
  }

  /// The tolerance of a distance measured from a point stored in world
  /// doubles at p: the relative tolerance of the scene's extent, plus that
  /// point's own rounding.  The latter is below the former unless the scene
  /// lies far from the origin for its size (0.1 units wide at 6e5, a node's
  /// ulp is 1.2e-10, the tolerance 1e-10, and a correctly rounded node of
  /// clearance 3.3e-8 was 1.2e-10 nearer one of its sites).
  LD point_tol(const Vec2& p) const { return tol_ + world_noise(p); }

  /// Left is left: at the middle of a piece (where the chord from node to
  /// node is parallel to the curve), the left site's nearest point lies left
  /// of the direction of travel, the right one's right.  A line (two points,
  /// or two segments) is its chord: there the side is taken of the chord
  /// itself, not of the line through the sample, whose place is
  /// ill-conditioned between two nearly collinear segments (0.05 grid steps
  /// off for walls that bend by 1e-8).  A nearest point within world_noise
  /// of the line of travel is on neither side.
  void check_sides(std::size_t i, std::uint32_t k, const EcmNode& u, const EcmNode& w, const Vec2& m) {
    const double dx = w.x - u.x, dy = w.y - u.y;
    const LD noise = world_noise(m);
    const bool straight = is_segment_site(u.left_site) == is_segment_site(u.right_site);
    const Vec2 from = straight ? Vec2{u.x, u.y} : m;
    if (thin_parabola(u, noise)) return;
    auto side = [&](SiteId id) {
      const Vec2 c = sites_.closest(id, m);
      const LD cx = static_cast<LD>(c.x) - from.x, cy = static_cast<LD>(c.y) - from.y;
      const LD cross = static_cast<LD>(dx) * cy - static_cast<LD>(dy) * cx;
      const LD d = std::hypot(static_cast<LD>(dx), static_cast<LD>(dy));
      // The nodes' own rounding turns the direction of travel by up to
      // 2 noise / d, which moves the cross product by 2 noise |c - from|
      // (a scene whose doubles are as coarse as its steps).
      const LD slack = std::max(1e-9L * d * std::hypot(cx, cy), noise * (d + 2 * std::hypot(cx, cy)));
      return cross > slack ? 1 : (cross < -slack ? -1 : 0);
    };
    if (side(u.left_site) < 0 || side(u.right_site) > 0)
      fail(
          fmt::format("edge {} between nodes {} and {} at {}: its left site lies right of the direction of travel, or "
                      "its right site left",
                      i, k, k + 1, at(m.x, m.y)));
  }

  /// The focus height of a point-and-wall piece (the point's distance to
  /// the wall), or -1 for a straight piece.
  LD focus_height(const EcmNode& u) const {
    if (is_segment_site(u.left_site) == is_segment_site(u.right_site)) return -1;
    const bool point_left = !is_segment_site(u.left_site);
    const SiteId point = point_left ? u.left_site : u.right_site, wall = point_left ? u.right_site : u.left_site;
    const Vec2 p = sites_.closest(point, {u.x, u.y}), foot = sites_.closest(wall, p);
    return std::hypot(static_cast<LD>(p.x) - foot.x, static_cast<LD>(p.y) - foot.y);
  }

  /// A parabola whose focus is within 64 world noise of its line (a point
  /// 7e-11 from a wall, where coordinates near 8.8e6 have an ulp of 1.9e-9)
  /// is thinner than the doubles resolve: its samples, and the sides and
  /// clearances read there, are not decided by them.
  bool thin_parabola(const EcmNode& u, LD noise) const {
    const LD h = focus_height(u);
    return h >= 0 && h <= 64 * noise;
  }

  /// Each edge's length and least clearance, measured here along its pieces:
  /// a parabola's length in closed form (its arc from the feet of its ends on
  /// the segment's line, in the checker's own frame), a line's as the chord;
  /// the least clearance by a ternary search (clearance is convex along a
  /// bisector piece).
  void check_edge_measures() {
    for (std::size_t i = 0; i < e_.edges.size(); ++i) {
      const EcmEdge& edge = e_.edges[i];
      // least: the least clearance measured; floor: a lower bound of it,
      // below least only where a thin parabola's vertex may lie on a piece
      // (its clearance there is half its focus height).
      LD length = 0, slack = 0, least = std::numeric_limits<LD>::infinity(), noise = 0;
      for (std::uint32_t k = 0; k < edge.node_count; ++k) {
        const EcmNode& n = e_.nodes[edge.node_offset + k];
        least = std::min<LD>(least, n.clearance);
        noise = std::max(noise, world_noise({n.x, n.y}));
      }
      LD floor = least;
      for (std::uint32_t k = 0; k + 1 < edge.node_count; ++k) {
        const EcmNode &u = e_.nodes[edge.node_offset + k], &w = e_.nodes[edge.node_offset + k + 1];
        length += piece_length(u, w, slack);
        const double chord = std::hypot(w.x - u.x, w.y - u.y);
        if (!(chord > tol_)) continue;
        const Vec2 n{-(w.y - u.y) / chord, (w.x - u.x) / chord};
        // Between two points or two segments the piece is its chord; a point
        // and a segment give the parabola sample() follows in closed form.
        const bool straight = is_segment_site(u.left_site) == is_segment_site(u.right_site);
        if (!straight && thin_parabola(u, noise)) {
          floor = std::min(floor, focus_height(u) / 2);
          continue;
        }
        auto clearance = [&](double t) {
          const Vec2 q = straight ? Vec2{u.x + t * (w.x - u.x), u.y + t * (w.y - u.y)}
                                  : (t <= 0 ? Vec2{u.x, u.y} : (t >= 1 ? Vec2{w.x, w.y} : sample(u, w, t, n, chord)));
          return sites_.distance(u.left_site, q);
        };
        double lo = 0, hi = 1;
        for (int it = 0; it < 80; ++it) {
          const double a = lo + (hi - lo) / 3, b = hi - (hi - lo) / 3;
          if (clearance(a) < clearance(b))
            hi = b;
          else
            lo = a;
        }
        least = std::min(least, clearance(0.5 * (lo + hi)));
        floor = std::min(floor, least);
      }
      const std::string name = fmt::format("edge {}", i);
      if (std::fabs(length - edge.length) > 1e-9L * length + tol_ + slack)
        fail(fmt::format("{}: length {} but it measures {}", name, format_double(edge.length),
                         format_double(static_cast<double>(length))));
      if (edge.min_clearance > least + tol_ + noise || edge.min_clearance < floor - tol_ - noise)
        fail(fmt::format("{}: least clearance {} but it measures {}", name, format_double(edge.min_clearance),
                         format_double(static_cast<double>(least))));
    }
  }

  void check_vertex_branches() {
    std::vector<std::uint32_t> degree(e_.vertices.size(), 0);
    std::vector<char> opens_loop(e_.vertices.size(), 0);
    for (const EcmEdge& edge : e_.edges) {
      ++degree[edge.v0];
      ++degree[edge.v1];
      if (edge.v0 == edge.v1) opens_loop[edge.v0] = 1;
    }
    for (std::size_t v = 0; v < e_.vertices.size(); ++v) {
      const EcmVertex& x = e_.vertices[v];
      ++r_.vertices;
      if (degree[v] != x.degree)
        fail(fmt::format("vertex {}: degree {} but {} edges end there", v, x.degree, degree[v]));
      if (x.clearance <= tol_ || (x.degree == 2 && opens_loop[v]))
        continue;  // a dead end at a corner, a loop's opening
      // Directions of the closest points; a branch leaves through each gap
      // between them.  Directions nearer than `same` are one; where world
      // doubles cannot tell directions apart (closest points within
      // world_noise, seen from the clearance), a gap below the noise may be
      // one or two: the degree must lie between the two counts.
      std::vector<double> dirs;
      for (std::uint32_t k = 0; k < x.site_count; ++k) {
        const SiteId id = e_.vertex_sites[x.site_offset + k];
        const Vec2 c = sites_.closest(id, {x.x, x.y});
        dirs.push_back(std::atan2(c.y - x.y, c.x - x.x));
      }
      std::sort(dirs.begin(), dirs.end());
      const double same = 1e-9;
      const double noise = static_cast<double>(world_noise({x.x, x.y}) / x.clearance);
      auto gaps = [&](double merge) {
        std::size_t n = 0;
        for (std::size_t k = 0; k < dirs.size(); ++k)
          if (k == 0 || dirs[k] - dirs[k - 1] > merge) ++n;
        if (n > 1 && dirs.back() - dirs.front() > 2 * std::acos(-1.0) - merge) --n;  // wrapped around
        return n;
      };
      // The most: only what lies within the noise is one direction (two
      // walls crossing at 1e-7 rad put closest points 1e-7 world units
      // apart 115 units away, 8.7e-10 rad: below `same`, yet two branches;
      // fuzz seed 4416 scene 2749).
      const std::size_t fewest = gaps(std::max(same, noise)), most = gaps(std::min(same - noise, noise));
      if (x.degree < fewest || x.degree > most)
        fail(fmt::format("vertex {} at {}: degree {} but {} branches leave between its closest points", v, at(x.x, x.y),
                         x.degree, fewest == most ? fmt::format("{}", fewest) : fmt::format("{} to {}", fewest, most)));
    }
  }

  const EcmFile& f_;
  const Ecm& e_;
  const CheckOptions& o_;
  CheckReport& r_;
  SiteIndex sites_;
  SceneSpace space_;
  double tol_ = 0;
  double extent_ = 0;
};

}  // namespace

namespace {

/// The file's /obstacles against the scene's sites, rebuilt here from the
/// scene with the file's grid: empty if equal, else the first difference.
std::string obstacles_difference(const Scene& scene, const EcmFile& file, Status& error) {
  if (!(file.info.grid > 0) || !std::isfinite(file.info.grid))
    return fmt::format("its grid step {} is not a positive number", format_double(file.info.grid));
  // The automatic grid where the file's is it (a build without --grid), else
  // the file's step as a --grid.
  NormalizeOptions no;
  no.source = file.info.source;
  Bbox walk;
  GridSpec automatic;
  if (!walkable_box(scene, walk).ok() || !choose_grid(walk, 0, automatic).ok() || automatic.step != file.info.grid ||
      automatic.origin.x != file.info.origin[0] || automatic.origin.y != file.info.origin[1])
    no.grid = file.info.grid;
  Sites sites;
  NormalizeReport nr;
  if (Status s = normalize(scene, no, sites, nr); !s.ok()) {
    error = s;
    return {};
  }
  EcmFile own;
  set_obstacles(sites, own);
  if (own.info.origin[0] != file.info.origin[0] || own.info.origin[1] != file.info.origin[1])
    return fmt::format("its grid origin ({}, {}) is not the scene's ({}, {})", format_double(file.info.origin[0]),
                       format_double(file.info.origin[1]), format_double(own.info.origin[0]),
                       format_double(own.info.origin[1]));
  auto count = [](const char* what, std::size_t mine, std::size_t theirs) {
    return fmt::format("{}: the scene has {}, the file {}", what, mine, theirs);
  };
  if (own.site_points.size() != file.site_points.size())
    return count("site points", own.site_points.size(), file.site_points.size());
  for (std::size_t i = 0; i < own.site_points.size(); ++i)
    if (own.site_points[i].x != file.site_points[i].x || own.site_points[i].y != file.site_points[i].y)
      return fmt::format("site point {}: the scene's is ({}, {}), the file's ({}, {})", i,
                         format_double(own.site_points[i].x), format_double(own.site_points[i].y),
                         format_double(file.site_points[i].x), format_double(file.site_points[i].y));
  if (own.segment_sides.size() != file.segment_sides.size())
    return count("segments", own.segment_sides.size(), file.segment_sides.size());
  for (std::size_t j = 0; j < own.segment_sides.size(); ++j)
    if (own.segment_ends[2 * j] != file.segment_ends[2 * j] ||
        own.segment_ends[2 * j + 1] != file.segment_ends[2 * j + 1] || own.segment_sides[j] != file.segment_sides[j])
      return fmt::format("segment {} differs (its ends or its free side)", j);
  if (own.isolated != file.isolated) return count("isolated points", own.isolated.size(), file.isolated.size());
  return {};
}

}  // namespace

Status check_ecm(const Scene& scene, const EcmFile& file, const CheckOptions& options, CheckReport& report) {
  report = {};
  // A file whose content is wrong for the scene fails the check (exit 1);
  // only a scene that cannot be normalized is bad input.
  auto fail = [&](const std::string& what) {
    report.failures.push_back(what);
    ++report.failure_count;
  };
  if (const std::string problem = file_problem(file); !problem.empty()) {
    fail("the file is inconsistent: " + problem);
    return {};
  }
  Status error;
  if (const std::string diff = obstacles_difference(scene, file, error); !diff.empty()) {
    // Another scene's ECM: every later check would fail for that one reason.
    TECM_RETURN_IF_ERROR(error);
    fail(
        fmt::format("the scene does not match the file (built from '{}'): the file's /obstacles are not this "
                    "scene's sites (normalized here with the file's grid): {}; nothing else was checked",
                    file.info.source, diff));
    return {};
  }
  TECM_RETURN_IF_ERROR(error);
  return Checker(scene, file, options, report).run();
}

}  // namespace tecm
