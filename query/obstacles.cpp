#include "tiled_ecm/query/obstacles.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tiled_ecm/io/ecm_tiles.h"
#include "tiled_ecm/src/medial_axis.h"

namespace tecm::query_detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

Vec2 closest_on_segment(Vec2 a, Vec2 b, Vec2 p, double& t) {
  const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
  return {a.x + t * dx, a.y + t * dy};
}

std::int64_t SiteGrid::col(double x) const {
  return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((x - x0) / cell)), 0, nx - 1);
}

std::int64_t SiteGrid::row(double y) const {
  return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((y - y0) / cell)), 0, ny - 1);
}

Status Obstacles::build(const EcmFile& f) {
  f_ = &f;
  TECM_RETURN_IF_ERROR(sites_from_file(f, sites_));
  const std::size_t nseg = f.segment_sides.size(), npts = f.site_points.size();
  if (npts == 0) return Status::bad_input("the file has no obstacles to query against");
  // The grid: about two segments per cell.
  double xmin = kInf, ymin = kInf, xmax = -kInf, ymax = -kInf;
  for (const Vec2& p : f.site_points) {
    xmin = std::min(xmin, p.x), ymin = std::min(ymin, p.y);
    xmax = std::max(xmax, p.x), ymax = std::max(ymax, p.y);
  }
  SiteGrid& grid = grid_;
  const double w = std::max(xmax - xmin, 1e-9), h = std::max(ymax - ymin, 1e-9);
  grid.cell = std::max(std::sqrt(w * h / static_cast<double>(std::max<std::size_t>(1, nseg + f.isolated.size()))) * 1.5,
                       std::max(w, h) / 4096);
  grid.x0 = xmin, grid.y0 = ymin;
  grid.nx = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(w / grid.cell)));
  grid.ny = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(h / grid.cell)));
  const std::size_t cells = static_cast<std::size_t>(grid.nx * grid.ny);
  grid.begin.assign(cells + 1, 0);
  auto for_cells = [&](Vec2 a, Vec2 b, auto&& fn) {
    for (std::int64_t r = grid.row(std::min(a.y, b.y)); r <= grid.row(std::max(a.y, b.y)); ++r)
      for (std::int64_t c = grid.col(std::min(a.x, b.x)); c <= grid.col(std::max(a.x, b.x)); ++c)
        fn(static_cast<std::size_t>(r * grid.nx + c));
  };
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::uint64_t> fill;
    if (pass == 1) {
      for (std::size_t c = 0; c < cells; ++c) grid.begin[c + 1] += grid.begin[c];
      grid.items.resize(grid.begin[cells]);
      fill.assign(grid.begin.begin(), grid.begin.end() - 1);
    }
    auto put = [&](std::size_t cell, SiteId s) {
      if (pass == 0)
        ++grid.begin[cell + 1];
      else
        grid.items[fill[cell]++] = s;
    };
    for (std::uint32_t k = 0; k < nseg; ++k) {
      const Vec2 a = point(f.segment_ends[2 * k]), b = point(f.segment_ends[2 * k + 1]);
      for_cells(a, b, [&](std::size_t cell) { put(cell, segment_site(k)); });
    }
    for (const std::uint32_t v : f.isolated)
      for_cells(point(v), point(v), [&](std::size_t cell) { put(cell, point_site(v)); });
  }
  return {};
}

Vec2 Obstacles::closest(SiteId s, Vec2 p, SiteId& exact_site) const {
  exact_site = s;
  if (!is_segment_site(s)) return point(site_index(s));
  const std::uint32_t k = site_index(s);
  const std::uint32_t a = f_->segment_ends[2 * k], b = f_->segment_ends[2 * k + 1];
  double t = 0;
  const Vec2 c = closest_on_segment(point(a), point(b), p, t);
  if (t <= 0) exact_site = point_site(a);
  if (t >= 1) exact_site = point_site(b);
  return c;
}

double Obstacles::nearest_site(Vec2 p, SiteId& best, Vec2& best_point) const {
  const SiteGrid& grid = grid_;
  double bd = kInf;
  const std::int64_t c0 = grid.col(p.x), r0 = grid.row(p.y);
  const std::int64_t rings = std::max(grid.nx, grid.ny);
  for (std::int64_t k = 0; k <= rings; ++k) {
    for (std::int64_t r = r0 - k; r <= r0 + k; ++r) {
      if (r < 0 || r >= grid.ny) continue;
      const bool edge_row = r == r0 - k || r == r0 + k;
      for (std::int64_t c = c0 - k; c <= c0 + k; c += edge_row ? 1 : 2 * k) {
        if (c >= 0 && c < grid.nx) {
          const std::size_t cell = static_cast<std::size_t>(r * grid.nx + c);
          for (std::uint64_t i = grid.begin[cell]; i < grid.begin[cell + 1]; ++i) {
            SiteId exact = 0;
            const Vec2 q = closest(grid.items[i], p, exact);
            const double d = dist(p, q);
            if (d < bd || (d == bd && exact < best)) bd = d, best = exact, best_point = q;
          }
        }
        if (k == 0) break;
      }
    }
    // Every cell beyond ring k is at least k - 1 cells away (p may lie outside the grid).
    if (bd <= static_cast<double>(k - 1) * grid.cell && k > 0) break;
  }
  return bd;
}

int Obstacles::winding(Vec2 p) const {
  const SiteGrid& grid = grid_;
  if (p.y < grid.y0 || p.y > grid.y0 + static_cast<double>(grid.ny) * grid.cell) return 0;
  const std::int64_t r = grid.row(p.y);
  std::vector<std::uint32_t> segs;
  for (std::int64_t c = grid.col(p.x); c < grid.nx; ++c) {
    const std::size_t cell = static_cast<std::size_t>(r * grid.nx + c);
    for (std::uint64_t i = grid.begin[cell]; i < grid.begin[cell + 1]; ++i)
      if (is_segment_site(grid.items[i])) segs.push_back(site_index(grid.items[i]));
  }
  std::sort(segs.begin(), segs.end());
  segs.erase(std::unique(segs.begin(), segs.end()), segs.end());
  int w = 0;
  for (const std::uint32_t k : segs) {
    if (f_->segment_sides[k] != 1) continue;
    const Vec2 a = point(f_->segment_ends[2 * k]), b = point(f_->segment_ends[2 * k + 1]);
    const double cross = (b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y);
    if (a.y <= p.y && b.y > p.y && cross > 0) ++w;
    if (b.y <= p.y && a.y > p.y && cross < 0) --w;
  }
  return w;
}

double Obstacles::retract(SiteId s, Vec2 c, Vec2 u, double lo, SiteId& hit) const {
  double best = kInf;
  auto try_point = [&](Vec2 q, SiteId id) {
    const double den = 2 * (u.x * (q.x - c.x) + u.y * (q.y - c.y));
    if (den <= 0) return;
    const double t = ((q.x - c.x) * (q.x - c.x) + (q.y - c.y) * (q.y - c.y)) / den;
    if (t >= lo * (1 - 1e-12) && (t < best || (t == best && id < hit))) best = t, hit = id;
  };
  auto try_site = [&](SiteId o) {
    if (o == s) return;
    if (!is_segment_site(o)) return try_point(point(site_index(o)), o);
    const std::uint32_t k = site_index(o);
    const Vec2 a = point(f_->segment_ends[2 * k]), b = point(f_->segment_ends[2 * k + 1]);
    const double len = dist(a, b);
    if (len <= 0) return;
    const double nx = -(b.y - a.y) / len, ny = (b.x - a.x) / len;
    const double g0 = nx * (c.x - a.x) + ny * (c.y - a.y), gu = nx * u.x + ny * u.y;
    for (const double sign : {1.0, -1.0}) {  // g0 + t gu = sign t
      const double den = sign - gu;
      if (std::abs(den) < 1e-15) continue;
      const double t = g0 / den;
      if (!(t >= lo * (1 - 1e-12)) || t > best || (t == best && o > hit)) continue;
      double along = 0;
      closest_on_segment(a, b, {c.x + t * u.x, c.y + t * u.y}, along);
      if (along > 0 && along < 1) best = t, hit = o;
    }
    try_point(a, point_site(f_->segment_ends[2 * k]));
    try_point(b, point_site(f_->segment_ends[2 * k + 1]));
  };
  // The disk of radius t tangent at c lies within 2t of c: a site outside
  // the box of half-width 2T around c is touched only past T.
  const SiteGrid& grid = grid_;
  for (double T = std::max(lo, grid.cell);; T *= 2) {
    const std::int64_t c0 = grid.col(c.x - 2 * T), c1 = grid.col(c.x + 2 * T), r0 = grid.row(c.y - 2 * T),
                       r1 = grid.row(c.y + 2 * T);
    for (std::int64_t r = r0; r <= r1; ++r)
      for (std::int64_t col = c0; col <= c1; ++col) {
        const std::size_t cell = static_cast<std::size_t>(r * grid.nx + col);
        for (std::uint64_t i = grid.begin[cell]; i < grid.begin[cell + 1]; ++i) try_site(grid.items[i]);
      }
    const bool everything = c0 == 0 && r0 == 0 && c1 == grid.nx - 1 && r1 == grid.ny - 1 && c.x - 2 * T <= grid.x0 &&
                            c.y - 2 * T <= grid.y0 &&
                            c.x + 2 * T >= grid.x0 + static_cast<double>(grid.nx) * grid.cell &&
                            c.y + 2 * T >= grid.y0 + static_cast<double>(grid.ny) * grid.cell;
    if (best <= T || everything || !std::isfinite(T)) return best;
  }
}

bool Obstacles::locate(Vec2 p, Nearest& out) const {
  out = {};
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return false;  // not in free space
  out.clearance = nearest_site(p, out.site, out.obstacle_point);
  // So near an obstacle that the way from it (p minus its nearest point) is
  // rounding, not a direction: on the boundary.
  if (out.clearance <= std::max(1e-6 * sites_.grid.step, 1e-10 * (std::abs(p.x) + std::abs(p.y)))) {
    out.where = Nearest::Where::boundary;
    return false;
  }
  if (winding(p) <= 0) {
    out.where = Nearest::Where::obstacle;
    return false;
  }
  out.where = Nearest::Where::free;
  const Vec2 u{(p.x - out.obstacle_point.x) / out.clearance, (p.y - out.obstacle_point.y) / out.clearance};
  SiteId hit = out.site;
  double t = retract(out.site, out.obstacle_point, u, out.clearance, hit);
  if (!(t < kInf)) t = out.clearance;  // nothing bounds the ray: p stays (cannot happen inside a boundary)
  t = std::max(t, out.clearance);
  out.retracted = {out.obstacle_point.x + t * u.x, out.obstacle_point.y + t * u.y};
  out.retracted_clearance = t;
  out.other_point = closest(hit, out.retracted, out.other_site);
  return true;
}

bool Obstacles::corner(SiteId s, Vec2 foot) const {
  if (!is_segment_site(s)) return true;
  const std::uint32_t k = site_index(s);
  if (k >= f_->segment_sides.size()) return false;
  const Vec2 a = point(f_->segment_ends[2 * k]), b = point(f_->segment_ends[2 * k + 1]);
  const double near = 1e-9 * dist(a, b);
  return dist(foot, a) <= near || dist(foot, b) <= near;
}

Route::Portal Obstacles::retraction_portal(const Nearest& n, Vec2 d) const {
  const Vec2 a = n.obstacle_point, b = n.other_point, r = n.retracted;
  // By the point more to one side (the other may lie straight behind).
  const double sa = d.x * (a.y - r.y) - d.y * (a.x - r.x), sb = d.x * (b.y - r.y) - d.y * (b.x - r.x);
  const bool a_left = std::abs(sa) >= std::abs(sb) ? sa > 0 : sb < 0;
  const bool ac = corner(n.site, a), bc = corner(n.other_site, b);
  return a_left ? Route::Portal{r, a, b, ac, bc} : Route::Portal{r, b, a, bc, ac};
}

Route::Portal Obstacles::start_portal(const Nearest& s, const std::vector<Vec2>& points, Vec2 goal) const {
  const Vec2 r = s.retracted;
  Vec2 next = goal;
  for (std::size_t k = 2; k < points.size(); ++k)
    if (!(points[k].x == r.x && points[k].y == r.y)) {
      next = points[k];
      break;
    }
  return retraction_portal(s, {next.x - r.x, next.y - r.y});
}

Route::Portal Obstacles::goal_portal(const Nearest& g, const std::vector<Vec2>& points, Vec2 start) const {
  const Vec2 r = g.retracted;
  Vec2 prev = start;
  for (std::size_t k = points.size() - 1; k-- > 0;)
    if (!(points[k].x == r.x && points[k].y == r.y)) {
      prev = points[k];
      break;
    }
  return retraction_portal(g, {r.x - prev.x, r.y - prev.y});
}

LPoint Obstacles::grid_point(Vec2 w) const {
  const GridSpec& g = sites_.grid;
  return {(static_cast<long double>(w.x) - g.origin.x) / g.step, (static_cast<long double>(w.y) - g.origin.y) / g.step};
}

Vec2 Obstacles::world(const LPoint& q) const {
  const GridSpec& g = sites_.grid;
  return {to_world(q.x, g.origin.x, g.step), to_world(q.y, g.origin.y, g.step)};
}

}  // namespace tecm::query_detail
