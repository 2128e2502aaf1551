#include "tiled_ecm/query/ecm_query.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <thread>
#include <utility>

namespace tecm {

const char* to_string(Nearest::Where w) {
  switch (w) {
    case Nearest::Where::free:
      return "free";
    case Nearest::Where::obstacle:
      return "inside an obstacle or outside the boundary";
    case Nearest::Where::boundary:
      return "on an obstacle's boundary";
  }
  return "?";
}

const char* to_string(Route::Outcome o) {
  switch (o) {
    case Route::Outcome::found:
      return "found";
    case Route::Outcome::start_not_free:
      return "the start is not in free space";
    case Route::Outcome::goal_not_free:
      return "the goal is not in free space";
    case Route::Outcome::start_too_close:
      return "the disk does not fit at the start";
    case Route::Outcome::goal_too_close:
      return "the disk does not fit at the goal";
    case Route::Outcome::no_path:
      return "no path: different components, or every way has a passage narrower than the disk";
  }
  return "?";
}

const char* key(Nearest::Where w) {
  switch (w) {
    case Nearest::Where::free:
      return "free";
    case Nearest::Where::obstacle:
      return "obstacle";
    case Nearest::Where::boundary:
      return "boundary";
  }
  return "?";
}

const char* key(Route::Outcome o) {
  switch (o) {
    case Route::Outcome::found:
      return "found";
    case Route::Outcome::start_not_free:
      return "start_not_free";
    case Route::Outcome::goal_not_free:
      return "goal_not_free";
    case Route::Outcome::start_too_close:
      return "start_too_close";
    case Route::Outcome::goal_too_close:
      return "goal_too_close";
    case Route::Outcome::no_path:
      return "no_path";
  }
  return "?";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double dist(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

/// The closest point of segment ab to p and its parameter.
Vec2 closest_on_segment(Vec2 a, Vec2 b, Vec2 p, double& t) {
  const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
  return {a.x + t * dx, a.y + t * dy};
}

/// A uniform grid over the obstacles' box: each cell lists the obstacle
/// segments and point obstacles whose boxes meet it.
struct SiteGrid {
  double x0 = 0, y0 = 0, cell = 1;
  std::int64_t nx = 1, ny = 1;
  std::vector<std::uint64_t> begin;
  std::vector<std::uint32_t> items;  ///< segment i as 2i + 1, point obstacle vertex v as 2v (SiteIds)

  std::int64_t col(double x) const {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((x - x0) / cell)), 0, nx - 1);
  }
  std::int64_t row(double y) const {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((y - y0) / cell)), 0, ny - 1);
  }
};

}  // namespace

struct EcmQuery::Impl {
  EcmFile f;
  SiteGrid grid;
  // Site -> the other sites it shares ECM nodes with (its Voronoi neighbours
  // along the ECM), and site -> the pieces (node k to k + 1) it bounds.
  std::vector<std::uint64_t> nb_begin, piece_begin;
  std::vector<SiteId> nb;
  std::vector<std::uint32_t> pieces;     ///< node k of the piece k -> k + 1
  std::vector<std::uint32_t> node_edge;  ///< the edge of each node
  std::vector<double> node_at;           ///< each node's offset along its edge, world units
  /// Vertex -> its edges as A* walks them: one entry per end (a loop has
  /// two), packed so that an expansion reads one run of memory.
  struct Adj {
    std::uint32_t to, edge;
    double length, min_clearance;
    bool forward;  ///< leaving by the edge's v0 (toward v1)
  };
  std::vector<std::uint64_t> adj_begin;
  std::vector<Adj> adj;
  /// Landmarks (prepare_landmarks): lm[v * lm_count + i] is vertex v's
  /// distance along the ECM from landmark i, infinity off its component;
  /// every bound made of them is lowered by lm_slack (float rounding).
  unsigned lm_count = 0;
  std::vector<float> lm;
  double lm_slack = 0;

  Vec2 point(std::uint32_t v) const { return f.site_points[v]; }

  /// The closest point of site s to p.
  Vec2 closest(SiteId s, Vec2 p, SiteId& exact_site) const {
    exact_site = s;
    if (!is_segment_site(s)) return point(site_index(s));
    const std::uint32_t k = site_index(s);
    const std::uint32_t a = f.segment_ends[2 * k], b = f.segment_ends[2 * k + 1];
    double t = 0;
    const Vec2 c = closest_on_segment(point(a), point(b), p, t);
    if (t <= 0) exact_site = point_site(a);
    if (t >= 1) exact_site = point_site(b);
    return c;
  }

  Status build() {
    const Ecm& e = f.ecm;
    const std::size_t nseg = f.segment_sides.size(), npts = f.site_points.size();
    // The grid: about two segments per cell.
    double xmin = kInf, ymin = kInf, xmax = -kInf, ymax = -kInf;
    for (const Vec2& p : f.site_points) {
      xmin = std::min(xmin, p.x), ymin = std::min(ymin, p.y);
      xmax = std::max(xmax, p.x), ymax = std::max(ymax, p.y);
    }
    if (npts == 0) return Status::bad_input("the file has no obstacles to query against");
    const double w = std::max(xmax - xmin, 1e-9), h = std::max(ymax - ymin, 1e-9);
    grid.cell =
        std::max(std::sqrt(w * h / static_cast<double>(std::max<std::size_t>(1, nseg + f.isolated.size()))) * 1.5,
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

    // Nodes: their edge and offset along it (chords, scaled to the edge's exact length).
    node_edge.assign(e.nodes.size(), 0);
    node_at.assign(e.nodes.size(), 0);
    for (std::uint32_t k = 0; k < e.edges.size(); ++k) {
      const EcmEdge& ed = e.edges[k];
      double run = 0;
      for (std::uint32_t i = 0; i < ed.node_count; ++i) {
        const std::uint32_t n = ed.node_offset + i;
        node_edge[n] = k;
        if (i > 0) run += dist({e.nodes[n - 1].x, e.nodes[n - 1].y}, {e.nodes[n].x, e.nodes[n].y});
        node_at[n] = run;
      }
      for (std::uint32_t i = 0; i < ed.node_count; ++i)
        node_at[ed.node_offset + i] = run > 0 ? node_at[ed.node_offset + i] / run * ed.length : 0;
    }
    // Site -> neighbour sites and pieces.
    const std::size_t nsites = 2 * std::max(npts, nseg) + 2;
    std::vector<std::pair<SiteId, SiteId>> pairs;
    std::vector<std::pair<SiteId, std::uint32_t>> site_piece;
    for (const EcmEdge& ed : e.edges) {
      for (std::uint32_t i = 0; i < ed.node_count; ++i) {
        const EcmNode& n = e.nodes[ed.node_offset + i];
        pairs.push_back({n.left_site, n.right_site});
        pairs.push_back({n.right_site, n.left_site});
        if (i + 1 == ed.node_count) continue;
        const EcmNode& m = e.nodes[ed.node_offset + i + 1];
        for (const SiteId s : {n.left_site, n.right_site, m.left_site, m.right_site})
          site_piece.push_back({s, ed.node_offset + i});
      }
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    std::sort(site_piece.begin(), site_piece.end());
    site_piece.erase(std::unique(site_piece.begin(), site_piece.end()), site_piece.end());
    nb_begin.assign(nsites + 1, 0);
    piece_begin.assign(nsites + 1, 0);
    for (const auto& [s, o] : pairs) ++nb_begin[s + 1];
    for (const auto& [s, k] : site_piece) ++piece_begin[s + 1];
    for (std::size_t s = 0; s < nsites; ++s) nb_begin[s + 1] += nb_begin[s], piece_begin[s + 1] += piece_begin[s];
    nb.reserve(pairs.size());
    for (const auto& [s, o] : pairs) nb.push_back(o);
    pieces.reserve(site_piece.size());
    for (const auto& [s, k] : site_piece) pieces.push_back(k);
    // Vertex -> edges.
    adj_begin.assign(e.vertices.size() + 1, 0);
    for (const EcmEdge& ed : e.edges) ++adj_begin[ed.v0 + 1], ++adj_begin[ed.v1 + 1];
    for (std::size_t v = 0; v < e.vertices.size(); ++v) adj_begin[v + 1] += adj_begin[v];
    adj.resize(adj_begin.back());
    std::vector<std::uint64_t> fill(adj_begin.begin(), adj_begin.end() - 1);
    for (std::uint32_t k = 0; k < e.edges.size(); ++k) {
      const EcmEdge& ed = e.edges[k];
      adj[fill[ed.v0]++] = {ed.v1, k, ed.length, ed.min_clearance, true};
      adj[fill[ed.v1]++] = {ed.v0, k, ed.length, ed.min_clearance, false};
    }
    return {};
  }

  /// Every vertex's distance along the ECM (every edge, whatever its
  /// clearance) from vertex `from` (Dijkstra); infinity off its component.
  void distances_from(std::uint32_t from, std::vector<double>& d) const {
    d.assign(f.ecm.vertices.size(), kInf);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
    d[from] = 0;
    open.push({0.0, from});
    while (!open.empty()) {
      const auto [c, u] = open.top();
      open.pop();
      if (c > d[u]) continue;
      for (std::uint64_t i = adj_begin[u]; i < adj_begin[u + 1]; ++i)
        if (c + adj[i].length < d[adj[i].to]) {
          d[adj[i].to] = c + adj[i].length;
          open.push({d[adj[i].to], adj[i].to});
        }
    }
  }

  /// The nearest site to p (ring search over the grid).
  double nearest_site(Vec2 p, SiteId& best, Vec2& best_point) const {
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

  /// The winding number of the one-sided obstacle boundaries around p (free
  /// on the left of each segment's first-to-second end): 1 in free space.
  int winding(Vec2 p) const {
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
      if (f.segment_sides[k] != 1) continue;
      const Vec2 a = point(f.segment_ends[2 * k]), b = point(f.segment_ends[2 * k + 1]);
      const double cross = (b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y);
      if (a.y <= p.y && b.y > p.y && cross > 0) ++w;
      if (b.y <= p.y && a.y > p.y && cross < 0) --w;
    }
    return w;
  }

  /// Smallest t >= lo with |c + t u - site| = t, over the neighbours of s.
  double retract(SiteId s, Vec2 c, Vec2 u, double lo, SiteId& hit) const {
    double best = kInf;
    auto try_point = [&](Vec2 q, SiteId id) {
      const double den = 2 * (u.x * (q.x - c.x) + u.y * (q.y - c.y));
      if (den <= 0) return;
      const double t = ((q.x - c.x) * (q.x - c.x) + (q.y - c.y) * (q.y - c.y)) / den;
      if (t >= lo * (1 - 1e-12) && t < best) best = t, hit = id;
    };
    auto try_site = [&](SiteId o) {
      if (o == s) return;
      if (!is_segment_site(o)) return try_point(point(site_index(o)), o);
      const std::uint32_t k = site_index(o);
      const Vec2 a = point(f.segment_ends[2 * k]), b = point(f.segment_ends[2 * k + 1]);
      const double len = dist(a, b);
      if (len <= 0) return;
      const double nx = -(b.y - a.y) / len, ny = (b.x - a.x) / len;
      const double g0 = nx * (c.x - a.x) + ny * (c.y - a.y), gu = nx * u.x + ny * u.y;
      for (const double sign : {1.0, -1.0}) {  // g0 + t gu = sign t
        const double den = sign - gu;
        if (std::abs(den) < 1e-15) continue;
        const double t = g0 / den;
        if (!(t >= lo * (1 - 1e-12)) || t >= best) continue;
        double along = 0;
        closest_on_segment(a, b, {c.x + t * u.x, c.y + t * u.y}, along);
        if (along > 0 && along < 1) best = t, hit = o;
      }
      try_point(a, point_site(f.segment_ends[2 * k]));
      try_point(b, point_site(f.segment_ends[2 * k + 1]));
    };
    if (s < nb_begin.size() - 1)
      for (std::uint64_t i = nb_begin[s]; i < nb_begin[s + 1]; ++i) try_site(nb[i]);
    if (best == kInf) {  // not bounded by the ECM's neighbours (a damaged file): every site
      for (std::uint32_t k = 0; k < f.segment_sides.size(); ++k) try_site(segment_site(k));
      for (const std::uint32_t v : f.isolated) try_site(point_site(v));
    }
    return best;
  }

  /// The piece of site s nearest to r: its edge and the offset of r along it.
  bool land(SiteId s, Vec2 r, std::uint32_t& edge, double& offset) const {
    const Ecm& e = f.ecm;
    double bd = kInf;
    if (s >= piece_begin.size() - 1) return false;
    for (std::uint64_t i = piece_begin[s]; i < piece_begin[s + 1]; ++i) {
      const std::uint32_t k = pieces[i];
      const Vec2 a{e.nodes[k].x, e.nodes[k].y}, b{e.nodes[k + 1].x, e.nodes[k + 1].y};
      double t = 0;
      const double d = dist(r, closest_on_segment(a, b, r, t));
      if (d < bd) {
        bd = d;
        edge = node_edge[k];
        offset = node_at[k] + t * (node_at[k + 1] - node_at[k]);
      }
    }
    return bd < kInf;
  }

  /// The least clearance along the medial axis between nodes n and n + 1
  /// of one edge, from P to Q on it (clearances cP and cQ there).  Between
  /// two nodes the sites stay the same: two segments (the clearance is
  /// linear: least at an end), two points (the axis is their bisector, the
  /// clearance the distance to either: least at the point of PQ nearest
  /// it), or a point and a segment (a parabola, least at its vertex, where
  /// the point's foot on the segment's line lies between P's and Q's).
  double piece_clearance(std::uint32_t n, Vec2 P, Vec2 Q, double cP, double cQ) const {
    const EcmNode &a = f.ecm.nodes[n], &b = f.ecm.nodes[n + 1];
    const Vec2 la{a.left_x, a.left_y}, lb{b.left_x, b.left_y}, ra{a.right_x, a.right_y}, rb{b.right_x, b.right_y};
    const bool lp = la.x == lb.x && la.y == lb.y, rp = ra.x == rb.x && ra.y == rb.y;
    double m = std::min(cP, cQ);
    if (lp && rp) {
      double t = 0;
      m = std::min(m, dist(la, closest_on_segment(P, Q, la, t)));
    } else if (lp || rp) {
      const Vec2 A = lp ? la : ra, s0 = lp ? ra : la, s1 = lp ? rb : lb;
      const double len = dist(s0, s1);
      if (len > 0) {
        const Vec2 d{(s1.x - s0.x) / len, (s1.y - s0.y) / len};
        auto along = [&](Vec2 x) { return (x.x - s0.x) * d.x + (x.y - s0.y) * d.y; };
        const double tA = along(A), tP = along(P), tQ = along(Q);
        if (tA >= std::min(tP, tQ) && tA <= std::max(tP, tQ))
          m = std::min(m, std::abs(d.x * (A.y - s0.y) - d.y * (A.x - s0.x)) / 2);
      }
    }
    return m;
  }

  /// The least clearance along edge k between offsets lo and hi (the
  /// clearances at those ends given): its nodes there, and the least of
  /// each piece between them (an edge's least clearance may lie between two
  /// nodes).
  double part_clearance(std::uint32_t k, double lo, double hi, double end_lo, double end_hi) const {
    const EcmEdge& ed = f.ecm.edges[k];
    if (lo > hi) std::swap(lo, hi), std::swap(end_lo, end_hi);
    double m = std::min(end_lo, end_hi);
    auto pos = [&](std::uint32_t n) { return Vec2{f.ecm.nodes[n].x, f.ecm.nodes[n].y}; };
    for (std::uint32_t i = 0; i + 1 < ed.node_count; ++i) {
      const std::uint32_t n = ed.node_offset + i;
      const double a = node_at[n], b = node_at[n + 1];
      if (b < lo || a > hi) continue;
      // The piece's part in [lo, hi], its ends placed along the chord.
      auto at = [&](double t) {
        const double w = b > a ? std::clamp((t - a) / (b - a), 0.0, 1.0) : 0.0;
        const Vec2 p0 = pos(n), p1 = pos(n + 1);
        return Vec2{p0.x + w * (p1.x - p0.x), p0.y + w * (p1.y - p0.y)};
      };
      const double c0 = a >= lo ? f.ecm.nodes[n].clearance : end_lo,
                   c1 = b <= hi ? f.ecm.nodes[n + 1].clearance : end_hi;
      m = std::min(m, piece_clearance(n, at(std::max(a, lo)), at(std::min(b, hi)), c0, c1));
    }
    return m;
  }

  /// Whether `foot`, a closest point on site s, is an obstacle corner or a
  /// point obstacle: s is a point, or `foot` is one end of segment s.
  bool corner(SiteId s, Vec2 foot) const {
    if (!is_segment_site(s)) return true;
    const std::uint32_t k = site_index(s);
    if (k >= f.segment_sides.size()) return false;
    const Vec2 a = point(f.segment_ends[2 * k]), b = point(f.segment_ends[2 * k + 1]);
    const double near = 1e-9 * dist(a, b);
    return dist(foot, a) <= near || dist(foot, b) <= near;
  }

  /// Node n's portal, travelling its edge forward (v0 to v1) or backward.
  Route::Portal portal(std::uint32_t n, bool forward) const {
    const EcmNode& e = f.ecm.nodes[n];
    const Vec2 l{e.left_x, e.left_y}, r{e.right_x, e.right_y};
    const bool lc = corner(e.left_site, l), rc = corner(e.right_site, r);
    return forward ? Route::Portal{{e.x, e.y}, l, r, lc, rc} : Route::Portal{{e.x, e.y}, r, l, rc, lc};
  }

  /// The nodes of edge k from offset `from` to offset `to` (either way),
  /// exclusive: their positions, and their portals.
  void nodes_between(std::uint32_t k, double from, double to, Route& out) const {
    const EcmEdge& ed = f.ecm.edges[k];
    auto add = [&](std::uint32_t n, bool forward) {
      out.points.push_back({f.ecm.nodes[n].x, f.ecm.nodes[n].y});
      out.corridor.push_back(portal(n, forward));
    };
    if (from <= to) {
      for (std::uint32_t i = 0; i < ed.node_count; ++i) {
        const std::uint32_t n = ed.node_offset + i;
        if (node_at[n] > from && node_at[n] < to) add(n, true);
      }
    } else {
      for (std::uint32_t i = ed.node_count; i-- > 0;) {
        const std::uint32_t n = ed.node_offset + i;
        if (node_at[n] < from && node_at[n] > to) add(n, false);
      }
    }
  }

  /// A retraction's portal: its two closest points, left and right of the
  /// direction `d` of travel there.
  Route::Portal retraction_portal(const Nearest& n, Vec2 d) const {
    const Vec2 a = n.obstacle_point, b = n.other_point, r = n.retracted;
    // By the point more to one side (the other may lie straight behind).
    const double sa = d.x * (a.y - r.y) - d.y * (a.x - r.x), sb = d.x * (b.y - r.y) - d.y * (b.x - r.x);
    const bool a_left = std::abs(sa) >= std::abs(sb) ? sa > 0 : sb < 0;
    const bool ac = corner(n.site, a), bc = corner(n.other_site, b);
    return a_left ? Route::Portal{r, a, b, ac, bc} : Route::Portal{r, b, a, bc, ac};
  }
};

EcmQuery::EcmQuery() = default;
EcmQuery::~EcmQuery() = default;
EcmQuery::EcmQuery(EcmQuery&&) noexcept = default;
EcmQuery& EcmQuery::operator=(EcmQuery&&) noexcept = default;

Status EcmQuery::open(const std::string& path) {
  EcmFile file;
  TECM_RETURN_IF_ERROR(read_ecm_h5(path, file));
  return open(std::move(file));
}

Status EcmQuery::open(EcmFile file) {
  auto impl = std::make_unique<Impl>();
  impl->f = std::move(file);
  TECM_RETURN_IF_ERROR(impl->build());
  impl_ = std::move(impl);
  return {};
}

const EcmFile& EcmQuery::file() const { return impl_->f; }

unsigned EcmQuery::landmarks() const { return impl_ ? impl_->lm_count : 0; }

void EcmQuery::prepare_landmarks(unsigned count, unsigned threads) {
  if (!impl_) return;  // not open
  Impl& m = *impl_;
  const Ecm& e = m.f.ecm;
  const std::uint32_t nv = static_cast<std::uint32_t>(e.vertices.size());
  m.lm_count = 0;
  m.lm.clear();
  m.lm.shrink_to_fit();
  m.lm_slack = 0;
  count = std::min(count, kMaxLandmarks);
  if (count == 0 || nv == 0) return;
  // The largest component (union-find over the edges).
  std::vector<std::uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const EcmEdge& ed : e.edges) parent[find(ed.v0)] = find(ed.v1);
  std::vector<std::uint32_t> size(nv, 0);
  std::uint32_t root = 0;
  for (std::uint32_t v = 0; v < nv; ++v)
    if (++size[find(v)] > size[root]) root = find(v);
  // Landmarks on its rim: the vertices nearest to `count` points around the
  // edge of its box (for 8: the corners and the middles of the sides),
  // where shortest ways end, so that the bound is tight for most pairs.
  double x0 = kInf, y0 = kInf, x1 = -kInf, y1 = -kInf;
  for (std::uint32_t v = 0; v < nv; ++v)
    if (find(v) == root)
      x0 = std::min(x0, e.vertices[v].x), y0 = std::min(y0, e.vertices[v].y), x1 = std::max(x1, e.vertices[v].x),
      y1 = std::max(y1, e.vertices[v].y);
  std::vector<std::uint32_t> chosen;
  for (unsigned i = 0; i < count; ++i) {
    const double a = 2 * M_PI * i / count, cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    const Vec2 target{std::clamp(cx + (x1 - x0) * std::cos(a), x0, x1),
                      std::clamp(cy + (y1 - y0) * std::sin(a), y0, y1)};
    std::uint32_t best = root;
    double bd = kInf;
    for (std::uint32_t v = 0; v < nv; ++v) {
      const double d = dist(target, {e.vertices[v].x, e.vertices[v].y});
      if (d < bd && find(v) == root) bd = d, best = v;
    }
    if (std::find(chosen.begin(), chosen.end(), best) == chosen.end()) chosen.push_back(best);
  }
  // One Dijkstra per landmark, on the threads.
  const unsigned k = static_cast<unsigned>(chosen.size());
  m.lm.assign(static_cast<std::size_t>(nv) * k, std::numeric_limits<float>::infinity());
  std::atomic<unsigned> next{0};
  auto work = [&] {
    std::vector<double> d;
    for (unsigned i; (i = next++) < k;) {
      m.distances_from(chosen[i], d);
      for (std::uint32_t v = 0; v < nv; ++v) m.lm[static_cast<std::size_t>(v) * k + i] = static_cast<float>(d[v]);
    }
  };
  const unsigned n = std::clamp(threads > 0 ? threads : std::thread::hardware_concurrency(), 1u, k);
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  // A float is within 2^-24 of the distance it stores, so the difference of
  // two is within 2^-23 of the largest: the bounds are lowered by more.
  double most = 0;
  for (const float d : m.lm)
    if (std::isfinite(d)) most = std::max(most, static_cast<double>(d));
  m.lm_slack = std::ldexp(most, -21);
  m.lm_count = k;
}

Nearest EcmQuery::nearest(Vec2 p) const {
  const Impl& m = *impl_;
  Nearest out;
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return out;  // not in free space
  out.clearance = m.nearest_site(p, out.site, out.obstacle_point);
  if (out.clearance == 0) {
    out.where = Nearest::Where::boundary;
    return out;
  }
  if (m.winding(p) <= 0) {
    out.where = Nearest::Where::obstacle;
    return out;
  }
  out.where = Nearest::Where::free;
  const Vec2 u{(p.x - out.obstacle_point.x) / out.clearance, (p.y - out.obstacle_point.y) / out.clearance};
  SiteId hit = out.site;
  double t = m.retract(out.site, out.obstacle_point, u, out.clearance, hit);
  if (!(t < kInf)) t = out.clearance;  // nothing bounds the ray: p stays (cannot happen inside a boundary)
  t = std::max(t, out.clearance);
  out.retracted = {out.obstacle_point.x + t * u.x, out.obstacle_point.y + t * u.y};
  out.retracted_clearance = t;
  out.other_point = m.closest(hit, out.retracted, out.other_site);
  if (!m.land(out.site, out.retracted, out.edge, out.offset)) m.land(hit, out.retracted, out.edge, out.offset);
  return out;
}

Route EcmQuery::route(Vec2 start, Vec2 goal, double radius) const {
  const Impl& m = *impl_;
  const Ecm& e = m.f.ecm;
  Route out;
  out.radius = radius;
  out.start = nearest(start);
  out.goal = nearest(goal);
  if (out.start.where != Nearest::Where::free) return out.outcome = Route::Outcome::start_not_free, out;
  if (out.goal.where != Nearest::Where::free) return out.outcome = Route::Outcome::goal_not_free, out;
  if (out.start.clearance < radius) return out.outcome = Route::Outcome::start_too_close, out;
  if (out.goal.clearance < radius) return out.outcome = Route::Outcome::goal_too_close, out;
  const Nearest &s = out.start, &g = out.goal;
  const std::uint32_t nv = static_cast<std::uint32_t>(e.vertices.size()), S = nv, G = nv + 1;
  auto vertex_pos = [&](std::uint32_t v) -> Vec2 {
    if (v == S) return s.retracted;
    if (v == G) return g.retracted;
    return {e.vertices[v].x, e.vertices[v].y};
  };
  auto fits = [&](std::uint32_t k, double lo, double hi, double c_lo, double c_hi) {
    return e.edges[k].min_clearance >= radius || m.part_clearance(k, lo, hi, c_lo, c_hi) >= radius;
  };
  // Arcs from the start's retraction: (to, cost, edge, from offset, to offset).
  struct Arc {
    std::uint32_t to;
    double cost;
    std::uint32_t edge;
    double from_at, to_at;
  };
  auto start_arcs = [&](std::vector<Arc>& out_arcs) {
    out_arcs.clear();
    auto ends_of = [&](const Nearest& n) {
      const EcmEdge& ed = e.edges[n.edge];
      if (fits(n.edge, 0, n.offset, e.vertices[ed.v0].clearance, n.retracted_clearance))
        out_arcs.push_back({ed.v0, n.offset, n.edge, n.offset, 0});
      if (fits(n.edge, n.offset, ed.length, n.retracted_clearance, e.vertices[ed.v1].clearance))
        out_arcs.push_back({ed.v1, ed.length - n.offset, n.edge, n.offset, ed.length});
    };
    ends_of(s);
    if (s.edge == g.edge && fits(s.edge, s.offset, g.offset, s.retracted_clearance, g.retracted_clearance))
      out_arcs.push_back({G, std::abs(g.offset - s.offset), s.edge, s.offset, g.offset});
  };
  // A*.
  // Per-thread scratch, reset by generation stamps, not per query.
  struct Back {
    std::uint32_t from = ~0u, edge = 0;
    double from_at = 0, to_at = 0;
  };
  struct Scratch {
    std::vector<double> best;
    std::vector<Back> back;
    std::vector<std::uint32_t> stamp;
    std::uint32_t generation = 0;
  };
  thread_local Scratch scratch;
  if (scratch.stamp.size() < nv + 2) {
    scratch.best.resize(nv + 2);
    scratch.back.resize(nv + 2);
    scratch.stamp.assign(nv + 2, 0);
    scratch.generation = 0;
  }
  if (++scratch.generation == 0) {
    std::fill(scratch.stamp.begin(), scratch.stamp.end(), 0);
    scratch.generation = 1;
  }
  const std::uint32_t gen = scratch.generation;
  auto best_of = [&](std::uint32_t v) { return scratch.stamp[v] == gen ? scratch.best[v] : kInf; };
  auto set_best = [&](std::uint32_t v, double c, const Back& b) {
    scratch.stamp[v] = gen;
    scratch.best[v] = c;
    scratch.back[v] = b;
  };
  // The queue holds (estimate, cost so far, node); an entry whose cost is
  // above the node's best is stale.
  struct Item {
    double f, g;
    std::uint32_t v;
    bool operator>(const Item& o) const { return f > o.f; }
  };
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const Vec2 target = g.retracted;
  // With landmarks, the bound through either end of the goal's edge: the
  // distance from v to an end is at least |d(L, v) - d(L, end)| for every
  // landmark L (triangle inequality), and a disk only lengthens it.
  const unsigned K = m.lm_count;
  const EcmEdge& goal_edge = e.edges[g.edge];
  const float* ta = K ? &m.lm[static_cast<std::size_t>(goal_edge.v0) * K] : nullptr;
  const float* tb = K ? &m.lm[static_cast<std::size_t>(goal_edge.v1) * K] : nullptr;
  const bool alt = K > 0 && std::isfinite(ta[0]);  // the goal's edge in the landmarks' component
  const double oa = g.offset, ob = goal_edge.length - g.offset;
  auto h = [&](std::uint32_t v) {
    const Vec2 p = vertex_pos(v);
    const double dx = p.x - target.x, dy = p.y - target.y, straight = std::sqrt(dx * dx + dy * dy);
    if (!alt || v >= nv) return straight;
    const float* d = &m.lm[static_cast<std::size_t>(v) * K];
    if (!std::isfinite(d[0])) return kInf;  // another component than the goal's
    double la = 0, lb = 0;
    for (unsigned i = 0; i < K; ++i) {
      la = std::max(la, std::abs(static_cast<double>(d[i]) - static_cast<double>(ta[i])));
      lb = std::max(lb, std::abs(static_cast<double>(d[i]) - static_cast<double>(tb[i])));
    }
    return std::max(straight, std::min(la + oa, lb + ob) - m.lm_slack);
  };
  auto relax = [&](double c, std::uint32_t to, const Back& b) {
    if (c < best_of(to)) {
      set_best(to, c, b);
      const double rest = h(to);
      if (rest < kInf) open.push({c + rest, c, to});  // else it cannot reach the goal
    }
  };
  set_best(S, 0, {});
  {
    std::vector<Arc> list;
    start_arcs(list);
    for (const Arc& a : list) relax(a.cost, a.to, {S, a.edge, a.from_at, a.to_at});
  }
  while (!open.empty()) {
    const Item top = open.top();
    open.pop();
    const std::uint32_t u = top.v;
    if (u == G) break;
    if (top.g > best_of(u)) continue;  // stale
    ++out.searched;
    const double bu = top.g;
    for (std::uint64_t i = m.adj_begin[u]; i < m.adj_begin[u + 1]; ++i) {
      const Impl::Adj& a = m.adj[i];
      if (a.min_clearance >= radius)
        relax(bu + a.length, a.to, {u, a.edge, a.forward ? 0.0 : a.length, a.forward ? a.length : 0.0});
      if (a.edge == g.edge) {  // into the goal's retraction
        if (a.forward && fits(a.edge, 0, g.offset, e.vertices[u].clearance, g.retracted_clearance))
          relax(bu + g.offset, G, {u, a.edge, 0, g.offset});
        if (!a.forward && fits(a.edge, g.offset, goal_edge.length, g.retracted_clearance, e.vertices[u].clearance))
          relax(bu + goal_edge.length - g.offset, G, {u, a.edge, goal_edge.length, g.offset});
      }
    }
  }
  const double total = best_of(G);
  if (!(total < kInf)) return out.outcome = Route::Outcome::no_path, out;
  // The way back, then forward.
  std::vector<std::uint32_t> chain;
  for (std::uint32_t v = G; v != S; v = scratch.back[v].from) chain.push_back(v);
  std::reverse(chain.begin(), chain.end());
  out.points = {start, s.retracted};
  out.corridor.push_back({});  // the start's portal, once the direction is known
  for (const std::uint32_t v : chain) {
    const Back& b = scratch.back[v];
    const EcmEdge& ed = e.edges[b.edge];
    const bool forward = b.from_at <= b.to_at;
    const std::uint32_t first = ed.node_offset, last = ed.node_offset + ed.node_count - 1;
    if (b.from != S) out.corridor.push_back(m.portal(forward ? first : last, forward));  // leaving a vertex
    m.nodes_between(b.edge, b.from_at, b.to_at, out);
    out.points.push_back(vertex_pos(v));
    if (v == G) {  // the direction of arrival: from the last point before the goal's retraction
      Vec2 prev = start;
      for (std::size_t k = out.points.size() - 1; k-- > 0;)
        if (!(out.points[k].x == g.retracted.x && out.points[k].y == g.retracted.y)) {
          prev = out.points[k];
          break;
        }
      out.corridor.push_back(m.retraction_portal(g, {g.retracted.x - prev.x, g.retracted.y - prev.y}));
    } else {  // arriving at a vertex
      out.corridor.push_back(m.portal(forward ? last : first, forward));
    }
    out.edges.push_back(b.edge);
  }
  {
    Vec2 next = goal;  // the direction of departure: to the first point past the start's retraction
    for (std::size_t k = 2; k < out.points.size(); ++k)
      if (!(out.points[k].x == s.retracted.x && out.points[k].y == s.retracted.y)) {
        next = out.points[k];
        break;
      }
    out.corridor.front() = m.retraction_portal(s, {next.x - s.retracted.x, next.y - s.retracted.y});
  }
  out.points.push_back(goal);
  out.ecm_length = total;
  out.length = dist(start, s.retracted) + total + dist(g.retracted, goal);
  out.outcome = Route::Outcome::found;
  return out;
}

}  // namespace tecm
