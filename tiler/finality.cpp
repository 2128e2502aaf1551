#include "tiled_ecm/tiler/finality.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tiled_ecm/src/kernel/kernel.h"

namespace tecm {
namespace {

using LD = long double;

class Checker {
 public:
  Checker(const IBox& core, const IBox& window) : core_(core), w_(window) {}

  void disk(const LPoint& q, LD r) {
    ++report.checked;
    report.reach = std::max({report.reach, core_.x0 - (q.x - r), (q.x + r) - core_.x1, core_.y0 - (q.y - r),
                             (q.y + r) - core_.y1});
    if (q.x - r > w_.x0 && q.x + r < w_.x1 && q.y - r > w_.y0 && q.y + r < w_.y1) return;
    fail(q, r);
  }
  /// W must grow over this disk, whether or not it is inside W (not counted
  /// in the reach that teaches later tiles their halo).
  void fail(const LPoint& q, LD r) {
    if (report.failed++ == 0) {
      report.need_x0 = q.x - r;
      report.need_y0 = q.y - r;
      report.need_x1 = q.x + r;
      report.need_y1 = q.y + r;
    } else {
      report.need_x0 = std::min(report.need_x0, q.x - r);
      report.need_y0 = std::min(report.need_y0, q.y - r);
      report.need_x1 = std::max(report.need_x1, q.x + r);
      report.need_y1 = std::max(report.need_y1, q.y + r);
    }
    report.final = false;
  }
  bool away_from_lines(const LPoint& q0, LD r0, const LPoint& q1, LD r1) const {
    const LD bx0 = std::min(q0.x - r0, q1.x - r1), bx1 = std::max(q0.x + r0, q1.x + r1);
    const LD by0 = std::min(q0.y - r0, q1.y - r1), by1 = std::max(q0.y + r0, q1.y + r1);
    const bool inside = bx0 > core_.x0 && bx1 < core_.x1 && by0 > core_.y0 && by1 < core_.y1;
    const bool apart = bx1 < core_.x0 || bx0 > core_.x1 || by1 < core_.y0 || by0 > core_.y1;
    return inside || apart;
  }
  bool near_core(const LPoint& q) const {
    return q.x >= core_.x0 - 1 && q.x <= core_.x1 + 1 && q.y >= core_.y0 - 1 && q.y <= core_.y1 + 1;
  }
  /// Disks at the crossings of curve c, for t in [t0, t1], with the closed core's boundary.
  void crossings(const Bisector& c, const SiteShape& site, LD t0, LD t1) {
    const std::int64_t lines[4] = {core_.x0, core_.x1, core_.y0, core_.y1};
    for (int l = 0; l < 4; ++l) {
      const int axis = l / 2;
      Crossing x[2];
      const int n = bisector_crossings(c, axis, lines[l], x);
      for (int i = 0; i < n; ++i) {
        if (x[i].t < t0 || x[i].t > t1) continue;
        const LD along = axis == 0 ? x[i].q.y : x[i].q.x;
        const LD lo = axis == 0 ? core_.y0 : core_.x0, hi = axis == 0 ? core_.y1 : core_.x1;
        if (along < lo || along > hi) continue;
        disk(x[i].q, site_distance(site, x[i].q));
      }
    }
  }

  FinalityReport report;

 private:
  IBox core_, w_;
};

}  // namespace

namespace {

/// Core corners in F: the disk of each to its nearest site among the tile's
/// input must stay inside the window.
void check_core_corners(const FreeSides& free_sides, const TileInput& input, const IBox& core, Checker& check) {
  const Sites& sites = free_sides.sites();
  const LPoint corners[4] = {{static_cast<LD>(core.x0), static_cast<LD>(core.y0)},
                             {static_cast<LD>(core.x1), static_cast<LD>(core.y0)},
                             {static_cast<LD>(core.x1), static_cast<LD>(core.y1)},
                             {static_cast<LD>(core.x0), static_cast<LD>(core.y1)}};
  for (const LPoint& q : corners) {
    LD best = std::numeric_limits<LD>::infinity();
    SiteId best_id = 0;
    auto consider = [&](SiteId id, LD dist) {
      if (dist < best) {
        best = dist;
        best_id = id;
      }
    };
    for (std::uint32_t i : input.points) consider(point_site(i), site_distance(site_shape(sites, point_site(i)), q));
    for (std::uint32_t j : input.segments) {
      const SiteSegment& s = sites.segments[j];
      const SiteShape sh = site_shape(sites, segment_site(j));
      const LPoint cp = closest_point(sh, q);
      const LD dist = std::hypot(cp.x - q.x, cp.y - q.y);
      SiteId id = segment_site(j);
      if (cp.x == sites.points[s.a].x && cp.y == sites.points[s.a].y)
        id = point_site(s.a);
      else if (cp.x == sites.points[s.b].x && cp.y == sites.points[s.b].y)
        id = point_site(s.b);
      consider(id, dist);
    }
    if (best == std::numeric_limits<LD>::infinity()) {
      check.report.final = false;
      check.report.unbounded = true;
      continue;
    }
    if (best == 0 || !free_sides.free_at(best_id, q)) continue;
    check.disk(q, best);
  }
}

}  // namespace

/// Whether the nodes q0 and q1 of a piece of two segments' bisector lie
/// strictly on opposite sides of one of their lines.  A piece of the diagram
/// keeps to one side of each (one angle bisector); a window that lacks sites
/// can have an edge whose far end the canonical routine places on another
/// circle of the same sites (fuzz seed 1001 scene 697: a vertex 5.4e12 steps
/// beyond the box, of two walls 1e-5 rad apart and a point), and no curve
/// then carries the piece.
bool crosses_a_line(const SiteShape& sa, const SiteShape& sb, const NodeSolution& n0, const NodeSolution& n1) {
  for (const SiteShape* s : {&sa, &sb}) {
    const LD dx = static_cast<LD>(s->q.x - s->p.x), dy = static_cast<LD>(s->q.y - s->p.y);
    const LD len = std::sqrt(dx * dx + dy * dy);
    auto side = [&](const NodeSolution& n) {
      const LD d = (dx * (n.q.y - s->p.y) - dy * (n.q.x - s->p.x)) / len;
      const LD tol = 1e-6L * (n.r + 1);
      return d > tol ? 1 : (d < -tol ? -1 : 0);
    };
    if (side(n0) * side(n1) < 0) return true;
  }
  return false;
}

FinalityReport check_finality(const FreeSides& free_sides, const TileInput& input, const Diagram& d,
                              const DiagramPlacement& pl, const IBox& core, const IBox& window) {
  const Sites& sites = free_sides.sites();
  Checker check(core, window);
  // An edge counts as in F unless it is out of F by both its sites.  Each
  // site's judgement is the same all along the edge (a segment's bisectors
  // keep to one side of it, a point's to one sector), so when the two
  // disagree the window lacks a site there, and every disk on the edge
  // reaches past W: its vertices and crossings near the core fail below.
  std::vector<char> in_f(d.vertex_count(), 0);
  auto mark = [&](std::uint32_t v) {
    if (v != Diagram::kNone) in_f[v] = 1;
  };
  for (std::size_t i = 0; i < d.edges.size(); ++i) {
    const Diagram::Edge& e = d.edges[i];
    if (pl.in_free[i] == InFree::no) continue;
    const SiteShape sa = site_shape(sites, e.a), sb = site_shape(sites, e.b);
    const SiteId seg_site = is_segment_site(e.a) ? e.a : e.b;
    const bool finite = e.v0 != Diagram::kNone && e.v1 != Diagram::kNone;
    if (finite) {
      const LPoint q0 = pl.place[e.v0].q, q1 = pl.place[e.v1].q;
      LPoint mid = piece_midpoint(sa, sb, q0, q1);
      if (e.secondary) {  // in F on the free side of its segment
        mid = {(q0.x + q1.x) / 2, (q0.y + q1.y) / 2};
        if (!free_sides.free_at(seg_site, mid)) continue;
      }
      mark(e.v0);
      mark(e.v1);
      if (sa.segment && sb.segment && crosses_a_line(sa, sb, pl.place[e.v0], pl.place[e.v1])) {
        check.fail(q0, pl.place[e.v0].r);
        check.fail(q1, pl.place[e.v1].r);
        continue;
      }
      // The edge lies in the hull of its end disks: it crosses no core line
      // when their box is strictly inside the core or misses it.
      if (check.away_from_lines(q0, pl.place[e.v0].r, q1, pl.place[e.v1].r)) continue;
      const Bisector c = make_bisector(sites, e.a, e.b, mid);
      if (c.kind == Bisector::Kind::none) continue;
      const LD t0 = bisector_param(c, q0), t1 = bisector_param(c, q1);
      check.crossings(c, sa, std::min(t0, t1), std::max(t0, t1));
      continue;
    }
    // Infinite: a ray (or a whole line) of a line bisector.
    Bisector c;
    EdgeRay rays[2];
    const int nrays = infinite_edge_rays(sites, d, pl.place, e, c, rays);
    if (nrays == 0) {  // not expected: be safe, grow
      check.report.final = false;
      check.report.unbounded = true;
      continue;
    }
    const LD inf = std::numeric_limits<LD>::infinity();
    for (int k = 0; k < nrays; ++k) {
      const LPoint x = ray_point(c, rays[k], 1);
      const bool in =
          e.secondary ? free_sides.free_at(seg_site, x) : free_sides.free_at(e.a, x) || free_sides.free_at(e.b, x);
      if (!in) continue;
      mark(e.v0);
      mark(e.v1);
      const LD tr = bisector_param(c, rays[k].from);
      check.crossings(c, sa, rays[k].sign > 0 ? tr : -inf, rays[k].sign > 0 ? inf : tr);
    }
  }
  // Vertices of MA(F) near the core: the ends of every edge counted in F.
  for (std::size_t v = 0; v < d.vertex_count(); ++v)
    if (in_f[v] && check.near_core(pl.place[v].q)) check.disk(pl.place[v].q, pl.place[v].r);

  check_core_corners(free_sides, input, core, check);
  return check.report;
}

}  // namespace tecm
