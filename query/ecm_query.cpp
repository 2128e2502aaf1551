#include "tiled_ecm/query/ecm_query.h"

#include "tiled_ecm/io/ecm_tiles.h"
#include "tiled_ecm/query/obstacles.h"
#include "tiled_ecm/query/tiled_query.h"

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
    case Nearest::Where::unreadable:
      return "a tile of the file could not be read";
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
    case Route::Outcome::unreadable:
      return "a tile the search reached could not be read";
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
    case Nearest::Where::unreadable:
      return "unreadable";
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
    case Route::Outcome::unreadable:
      return "unreadable";
  }
  return "?";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using query_detail::closest_on_segment;
using query_detail::dist;

}  // namespace

struct EcmQuery::Impl {
  EcmFile f;
  query_detail::Obstacles obstacles;
  // Site -> the pieces (node k to k + 1) it bounds.
  std::vector<std::uint64_t> piece_begin;
  std::vector<std::uint32_t> pieces;     ///< node k of the piece k -> k + 1
  std::vector<std::uint32_t> node_edge;  ///< the edge of each node
  /// Each node's offset along its edge: the exact arc length from the
  /// edge's v0 (node_geometry.h's piece_measure, scaled so that the last is
  /// the edge's length), and the least clearance of the piece it starts.
  std::vector<double> node_at, piece_clear;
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

  LPoint node_q(std::uint32_t n) const { return obstacles.grid_point({f.ecm.nodes[n].x, f.ecm.nodes[n].y}); }
  /// The piece from node n to n + 1 between grid points P and Q on it: arc
  /// length and least clearance, world units.
  void measure(std::uint32_t n, const LPoint& P, const LPoint& Q, double& length, double& clear) const {
    long double l = 0, c = 0;
    obstacles.measure(f.ecm.nodes[n].left_site, f.ecm.nodes[n].right_site, P, Q, l, c);
    length = static_cast<double>(l * obstacles.step());
    clear = static_cast<double>(c * obstacles.step());
  }

  Status build() {
    const Ecm& e = f.ecm;
    TECM_RETURN_IF_ERROR(obstacles.build(f));
    // Nodes: their edge, exact offset along it and the least clearance of each piece.
    node_edge.assign(e.nodes.size(), 0);
    node_at.assign(e.nodes.size(), 0);
    piece_clear.assign(e.nodes.size(), kInf);
    for (std::uint32_t k = 0; k < e.edges.size(); ++k) {
      const EcmEdge& ed = e.edges[k];
      long double run = 0;
      std::vector<long double> at(ed.node_count, 0);
      for (std::uint32_t i = 0; i < ed.node_count; ++i) {
        const std::uint32_t n = ed.node_offset + i;
        node_edge[n] = k;
        if (i + 1 < ed.node_count) {
          long double l = 0, c = 0;
          obstacles.measure(e.nodes[n].left_site, e.nodes[n].right_site, node_q(n), node_q(n + 1), l, c);
          piece_clear[n] = static_cast<double>(c * obstacles.step());
          at[i + 1] = run += l;
        }
      }
      for (std::uint32_t i = 0; i < ed.node_count; ++i)
        node_at[ed.node_offset + i] = run > 0 ? static_cast<double>(at[i] / run * ed.length) : 0;
    }
    // Site -> pieces.
    const std::size_t nsites = 2 * std::max(f.site_points.size(), f.segment_sides.size()) + 2;
    std::vector<std::pair<SiteId, std::uint32_t>> site_piece;
    for (const EcmEdge& ed : e.edges) {
      for (std::uint32_t i = 0; i + 1 < ed.node_count; ++i) {
        const EcmNode &n = e.nodes[ed.node_offset + i], &m = e.nodes[ed.node_offset + i + 1];
        for (const SiteId s : {n.left_site, n.right_site, m.left_site, m.right_site})
          site_piece.push_back({s, ed.node_offset + i});
      }
    }
    std::sort(site_piece.begin(), site_piece.end());
    site_piece.erase(std::unique(site_piece.begin(), site_piece.end()), site_piece.end());
    piece_begin.assign(nsites + 1, 0);
    for (const auto& [s, k] : site_piece) ++piece_begin[s + 1];
    for (std::size_t s = 0; s < nsites; ++s) piece_begin[s + 1] += piece_begin[s];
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

  /// The piece of site s nearest to r (by its chord): it, its edge and the
  /// exact offset of r along the edge.
  bool land(SiteId s, Vec2 r, Nearest& out) const {
    const Ecm& e = f.ecm;
    double bd = kInf;
    if (s >= piece_begin.size() - 1) return false;
    for (std::uint64_t i = piece_begin[s]; i < piece_begin[s + 1]; ++i) {
      const std::uint32_t k = pieces[i];
      const Vec2 a{e.nodes[k].x, e.nodes[k].y}, b{e.nodes[k + 1].x, e.nodes[k + 1].y};
      double t = 0;
      const double d = dist(r, closest_on_segment(a, b, r, t));
      if (d < bd) bd = d, out.piece = k;
    }
    if (!(bd < kInf)) return false;
    const std::uint32_t k = out.piece;
    out.edge = node_edge[k];
    double l = 0, c = 0;
    measure(k, node_q(k), obstacles.grid_point(r), l, c);
    out.offset = std::clamp(node_at[k] + l, node_at[k], node_at[k + 1]);
    out.piece = k - e.edges[out.edge].node_offset;
    return true;
  }

  /// A point on edge k: on its piece `piece` (from the edge's first node), at q.
  struct At {
    std::uint32_t piece;
    LPoint q;
  };
  At start_of(std::uint32_t k) const { return {0, node_q(f.ecm.edges[k].node_offset)}; }
  At end_of(std::uint32_t k) const {
    const EcmEdge& ed = f.ecm.edges[k];
    return {ed.node_count - 2, node_q(ed.node_offset + ed.node_count - 1)};
  }
  At at(const Nearest& n) const { return {n.piece, obstacles.grid_point(n.retracted)}; }

  /// The least clearance along edge k between two points on it, `a` no
  /// further along than `b`: the parts of their pieces between them, and
  /// the whole pieces in between (an edge's least clearance may lie between
  /// two nodes; two segments: at an end; two points: the point of the chord
  /// nearest to them; a point and a segment: the parabola's vertex).
  double part_clearance(std::uint32_t k, At a, At b) const {
    const std::uint32_t first = f.ecm.edges[k].node_offset;
    double l = 0, m = 0;
    if (a.piece == b.piece) {
      measure(first + a.piece, a.q, b.q, l, m);
      return m;
    }
    if (a.piece > b.piece) std::swap(a, b);
    double c = 0;
    measure(first + a.piece, a.q, node_q(first + a.piece + 1), l, m);
    measure(first + b.piece, node_q(first + b.piece), b.q, l, c);
    m = std::min(m, c);
    for (std::uint32_t i = a.piece + 1; i < b.piece; ++i) m = std::min(m, piece_clear[first + i]);
    return m;
  }

  /// Node n's portal, travelling its edge forward (v0 to v1) or backward.
  Route::Portal portal(std::uint32_t n, bool forward) const {
    const EcmNode& e = f.ecm.nodes[n];
    const Vec2 l{e.left_x, e.left_y}, r{e.right_x, e.right_y};
    const bool lc = obstacles.corner(e.left_site, l), rc = obstacles.corner(e.right_site, r);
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
};

EcmQuery::EcmQuery() = default;
EcmQuery::~EcmQuery() = default;
EcmQuery::EcmQuery(EcmQuery&&) noexcept = default;
EcmQuery& EcmQuery::operator=(EcmQuery&&) noexcept = default;

Status EcmQuery::open(const std::string& path, const QueryOptions& options) {
  if (options.tile_cache_bytes > 0) {
    EcmStamp stamp;
    TECM_RETURN_IF_ERROR(read_ecm_stamp(path, stamp));
    if (stamp.format_version == kTileMajorVersion) {
      std::unique_ptr<query_detail::TiledEngine> engine;
      TECM_RETURN_IF_ERROR(query_detail::TiledEngine::open(path, options.tile_cache_bytes, engine));
      impl_.reset();
      tiled_ = std::move(engine);
      return {};
    }
  }
  EcmFile file;
  TECM_RETURN_IF_ERROR(read_ecm_h5(path, file));
  return open(std::move(file));
}

Status EcmQuery::open(EcmFile file) {
  auto impl = std::make_unique<Impl>();
  impl->f = std::move(file);
  TECM_RETURN_IF_ERROR(impl->build());
  impl_ = std::move(impl);
  tiled_.reset();
  return {};
}

const EcmFile& EcmQuery::file() const { return tiled_ ? tiled_->file() : impl_->f; }

bool EcmQuery::tile_by_tile() const { return tiled_ != nullptr; }

TileCacheStats EcmQuery::tile_cache() const { return tiled_ ? tiled_->cache_stats() : TileCacheStats{}; }

unsigned EcmQuery::landmarks() const { return impl_ ? impl_->lm_count : 0; }

void EcmQuery::prepare_landmarks(unsigned count, unsigned threads) {
  if (!impl_) return;  // not open, or read tile by tile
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
  if (tiled_) return tiled_->nearest(p);
  const Impl& m = *impl_;
  Nearest out;
  if (!m.obstacles.locate(p, out)) return out;
  if (!m.land(out.site, out.retracted, out)) m.land(out.other_site, out.retracted, out);
  return out;
}

Route EcmQuery::route(Vec2 start, Vec2 goal, double radius) const {
  if (tiled_) return tiled_->route(start, goal, radius);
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
  // Whether the disk fits along edge k between two points on it.
  auto fits = [&](std::uint32_t k, Impl::At a, Impl::At b) {
    return e.edges[k].min_clearance >= radius || m.part_clearance(k, a, b) >= radius;
  };
  const Impl::At s_at = m.at(s), g_at = m.at(g);
  // Arcs from the start's retraction: (to, cost, edge, from offset, to offset).
  struct Arc {
    std::uint32_t to;
    double cost;
    std::uint32_t edge;
    double from_at, to_at;
  };
  auto start_arcs = [&](std::vector<Arc>& out_arcs) {
    out_arcs.clear();
    const EcmEdge& ed = e.edges[s.edge];
    if (fits(s.edge, m.start_of(s.edge), s_at)) out_arcs.push_back({ed.v0, s.offset, s.edge, s.offset, 0});
    if (fits(s.edge, s_at, m.end_of(s.edge)))
      out_arcs.push_back({ed.v1, ed.length - s.offset, s.edge, s.offset, ed.length});
    if (s.edge == g.edge && fits(s.edge, s.offset <= g.offset ? s_at : g_at, s.offset <= g.offset ? g_at : s_at))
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
        if (a.forward && fits(a.edge, m.start_of(a.edge), g_at)) relax(bu + g.offset, G, {u, a.edge, 0, g.offset});
        if (!a.forward && fits(a.edge, g_at, m.end_of(a.edge)))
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
    if (v == G) {  // arriving at the goal's retraction
      out.corridor.push_back(m.obstacles.goal_portal(g, out.points, start));
    } else {  // arriving at a vertex
      out.corridor.push_back(m.portal(forward ? last : first, forward));
    }
    out.edges.push_back(b.edge);
  }
  out.corridor.front() = m.obstacles.start_portal(s, out.points, goal);
  out.points.push_back(goal);
  out.ecm_length = total;
  out.length = dist(start, s.retracted) + total + dist(g.retracted, goal);
  out.outcome = Route::Outcome::found;
  return out;
}

}  // namespace tecm
