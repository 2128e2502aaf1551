// Tile by tile (DESIGN.md §11): the graph A* walks is MA(F) as the tiles
// store it.  A tile's local ids are its nodes (ECM vertices and event
// points) and then its portals; a fragment joins two of them, and a portal
// hops, at no cost, to the neighbour's matching portal or to the node
// another tile owns (and such a node hops back to every portal linked to
// it, found in the neighbours' portal rows when its tile is read).  Each
// fragment's length and least clearance are the exact ones
// (node_geometry.h's piece_measure), so that the routes are those of the
// joined ECM: the same nodes passed, the same corridor, the same length
// but for the rounding of a sum in another order.
#include "tiled_ecm/query/tiled_query.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <list>
#include <mutex>
#include <queue>
#include <unordered_map>
#include <utility>

#include "tiled_ecm/io/ecm_tiles.h"
#include "tiled_ecm/query/obstacles.h"

namespace tecm::query_detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kStart = ~std::uint64_t{0}, kGoal = kStart - 1;

double dist(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

std::uint64_t key(std::uint32_t tile, std::uint32_t local) { return (std::uint64_t{tile} << 32) | local; }
std::uint32_t tile_of(std::uint64_t k) { return static_cast<std::uint32_t>(k >> 32); }
std::uint32_t local_of(std::uint64_t k) { return static_cast<std::uint32_t>(k); }

long double join(double hi, double lo) { return static_cast<long double>(hi) + static_cast<long double>(lo); }

/// One tile as A* walks it.
struct TileGraph {
  std::uint32_t id = 0, nodes = 0;  ///< local ids: [0, nodes) its nodes, then its portals
  std::vector<Vec2> pos;            ///< per local id, world units
  std::vector<LPoint> q;            ///< per local id, grid units
  std::vector<std::uint32_t> degree;
  struct Frag {
    std::uint32_t end[2];
    SiteId a, b;
    double length, min_clearance;  ///< world units
    bool a_left;                   ///< site a on the left travelling from end 0 to end 1
    Vec2 ca[2], cb[2];             ///< the closest points on a and on b at each end
  };
  std::vector<Frag> frags;
  std::vector<std::uint32_t> adj_begin, adj;  ///< per local id: 2 * fragment + the fragment's end there
  std::vector<std::uint32_t> hop_begin;
  std::vector<std::uint64_t> hops;  ///< per local id: the keys it is the same point as, in other tiles
  std::uint64_t bytes = 0;

  bool is_node(std::uint32_t local) const { return local < nodes; }
};

}  // namespace

struct TiledEngine::Impl {
  std::string path;
  EcmFile file;  ///< attributes and obstacles
  Obstacles obstacles;
  TileMajorReader reader;
  mutable std::mutex io;  ///< HDF5 is not thread-safe

  mutable std::mutex m;
  mutable std::unordered_map<std::uint32_t,
                             std::pair<std::shared_ptr<const TileGraph>, std::list<std::uint32_t>::iterator>>
      cache;
  mutable std::list<std::uint32_t> lru;  ///< most recent first
  mutable TileCacheStats stats;

  Status load(std::uint32_t id, std::shared_ptr<TileGraph>& out) const {
    const TileMajorLayout& L = reader.layout();
    auto site_ok = [&](SiteId s) {
      return is_segment_site(s) ? site_index(s) < file.segment_sides.size() : site_index(s) < file.site_points.size();
    };
    TileMajorReader::Tile rows;
    std::vector<std::pair<std::uint32_t, std::vector<TilePortalRow>>> around;
    {
      std::lock_guard<std::mutex> lock(io);
      TECM_RETURN_IF_ERROR(reader.read_tile(id, rows));
      const std::int64_t ix = id % L.nx, iy = id / L.nx;
      for (std::int64_t y = std::max<std::int64_t>(0, iy - 1); y <= std::min<std::int64_t>(L.ny - 1, iy + 1); ++y)
        for (std::int64_t x = std::max<std::int64_t>(0, ix - 1); x <= std::min<std::int64_t>(L.nx - 1, ix + 1); ++x) {
          const std::uint32_t n = static_cast<std::uint32_t>(y * L.nx + x);
          if (n == id || reader.index(n).portal_count == 0) continue;
          around.emplace_back(n, std::vector<TilePortalRow>{});
          TECM_RETURN_IF_ERROR(reader.read_portals(n, around.back().second));
        }
    }
    auto bad = [&](const std::string& what) {
      return Status::bad_input(fmt::format("tile {} ({}, {}): {}", id, id % L.nx, id / L.nx, what),
                               SourceLocation{path});
    };
    auto g = std::make_shared<TileGraph>();
    g->id = id;
    g->nodes = static_cast<std::uint32_t>(rows.nodes.size());
    const std::uint32_t total = g->nodes + static_cast<std::uint32_t>(rows.portals.size());
    g->pos.reserve(total);
    g->q.reserve(total);
    for (const TileNodeRow& n : rows.nodes) {
      g->pos.push_back({n.x, n.y});
      g->q.push_back({join(n.qx, n.qx_lo), join(n.qy, n.qy_lo)});
      g->degree.push_back(n.degree);
    }
    for (const TilePortalRow& p : rows.portals) {
      g->pos.push_back({p.x, p.y});
      g->q.push_back({join(p.qx, p.qx_lo), join(p.qy, p.qy_lo)});
    }
    const Sites& sites = obstacles.sites();
    const double step = obstacles.step();
    g->frags.reserve(rows.fragments.size());
    for (std::size_t i = 0; i < rows.fragments.size(); ++i) {
      const TileFragmentRow& fr = rows.fragments[i];
      if (!site_ok(fr.a) || !site_ok(fr.b) || fr.a >= fr.b)
        return bad(
            fmt::format("/ecm/fragments row {}: sites {} and {}; expected two sites of /obstacles, the "
                        "smaller first",
                        rows.index.fragment_first + i, fr.a, fr.b));
      TileGraph::Frag f{};
      f.end[0] = fr.kind0 == 0 ? fr.end0 : g->nodes + fr.end0;
      f.end[1] = fr.kind1 == 0 ? fr.end1 : g->nodes + fr.end1;
      f.a = fr.a;
      f.b = fr.b;
      const SiteShape sa = site_shape(sites, fr.a), sb = site_shape(sites, fr.b);
      const LPoint u = g->q[f.end[0]], w = g->q[f.end[1]];
      long double len = 0, mc = 0;
      piece_measure(sa, sb, u, w, len, mc);
      f.length = static_cast<double>(len * step);
      f.min_clearance = static_cast<double>(mc * step);
      // The side of each site, as the joined ECM decides it for the piece (medial_axis.cpp).
      const LPoint mid = piece_midpoint(sa, sb, u, w), ca = closest_point(sa, mid);
      f.a_left = (w.x - u.x) * (ca.y - mid.y) - (w.y - u.y) * (ca.x - mid.x) > 0;
      for (int e = 0; e < 2; ++e) {
        f.ca[e] = obstacles.world(closest_point(sa, g->q[f.end[e]]));
        f.cb[e] = obstacles.world(closest_point(sb, g->q[f.end[e]]));
      }
      if (!std::isfinite(f.length) || !std::isfinite(f.min_clearance))
        return bad(
            fmt::format("/ecm/fragments row {}: its ends do not give a finite length", rows.index.fragment_first + i));
      g->frags.push_back(f);
    }
    // Fragment ends and hops, per local id.
    std::vector<std::pair<std::uint32_t, std::uint64_t>> hop_list;
    for (std::size_t k = 0; k < rows.portals.size(); ++k) {
      const TilePortalRow& p = rows.portals[k];
      const std::uint32_t far_local =
          p.kind == Portal::seam ? static_cast<std::uint32_t>(reader.index(p.link_tile).node_count) + p.link_index
                                 : p.link_index;
      hop_list.push_back({g->nodes + static_cast<std::uint32_t>(k), key(p.link_tile, far_local)});
    }
    for (const auto& [n, portals] : around) {
      const std::uint32_t base = static_cast<std::uint32_t>(reader.index(n).node_count);
      for (std::size_t k = 0; k < portals.size(); ++k)
        if (portals[k].kind == Portal::node && portals[k].link_tile == id) {
          if (portals[k].link_index >= g->nodes)
            return bad(fmt::format("a portal of tile {} is linked to node {}; the tile has {}", n,
                                   portals[k].link_index, g->nodes));
          hop_list.push_back({portals[k].link_index, key(n, base + static_cast<std::uint32_t>(k))});
        }
    }
    std::sort(hop_list.begin(), hop_list.end());
    g->hop_begin.assign(total + 1, 0);
    for (const auto& [l, k] : hop_list) ++g->hop_begin[l + 1];
    for (std::uint32_t l = 0; l < total; ++l) g->hop_begin[l + 1] += g->hop_begin[l];
    for (const auto& [l, k] : hop_list) g->hops.push_back(k);
    g->adj_begin.assign(total + 1, 0);
    for (const TileGraph::Frag& f : g->frags) ++g->adj_begin[f.end[0] + 1], ++g->adj_begin[f.end[1] + 1];
    for (std::uint32_t l = 0; l < total; ++l) g->adj_begin[l + 1] += g->adj_begin[l];
    g->adj.resize(g->adj_begin[total]);
    std::vector<std::uint32_t> fill(g->adj_begin.begin(), g->adj_begin.end() - 1);
    for (std::uint32_t i = 0; i < g->frags.size(); ++i)
      for (std::uint32_t e = 0; e < 2; ++e) g->adj[fill[g->frags[i].end[e]]++] = 2 * i + e;
    g->bytes = sizeof(TileGraph) + g->pos.capacity() * sizeof(Vec2) + g->q.capacity() * sizeof(LPoint) +
               g->degree.capacity() * 4 + g->frags.capacity() * sizeof(TileGraph::Frag) +
               (g->adj_begin.capacity() + g->adj.capacity() + g->hop_begin.capacity()) * 4 + g->hops.capacity() * 8;
    out = std::move(g);
    return {};
  }

  /// Tile `id`, from the cache or read (and the least recently used evicted past the limit).
  Status tile(std::uint32_t id, std::shared_ptr<const TileGraph>& out) const {
    {
      std::lock_guard<std::mutex> lock(m);
      if (auto it = cache.find(id); it != cache.end()) {
        lru.splice(lru.begin(), lru, it->second.second);
        ++stats.hits;
        out = it->second.first;
        return {};
      }
    }
    std::shared_ptr<TileGraph> g;
    TECM_RETURN_IF_ERROR(load(id, g));
    std::lock_guard<std::mutex> lock(m);
    ++stats.loads;
    if (auto it = cache.find(id); it != cache.end()) {  // another thread read it meanwhile
      out = it->second.first;
      return {};
    }
    lru.push_front(id);
    cache.emplace(id, std::make_pair(std::shared_ptr<const TileGraph>(g), lru.begin()));
    stats.bytes += g->bytes;
    while (stats.bytes > stats.limit && lru.size() > 1) {
      const std::uint32_t old = lru.back();
      lru.pop_back();
      auto it = cache.find(old);
      stats.bytes -= it->second.first->bytes;
      cache.erase(it);
    }
    stats.resident = cache.size();
    stats.most_bytes = std::max(stats.most_bytes, stats.bytes);
    out = std::move(g);
    return {};
  }

  /// The tiles whose core is within a thousandth of a grid step of p (a
  /// point on a seam is in both tiles' fragments).
  std::vector<std::uint32_t> tiles_at(Vec2 p) const {
    const TileMajorLayout& L = reader.layout();
    const LPoint q = obstacles.grid_point(p);
    const long double eps = 1e-3L;
    auto range = [&](long double v, std::int64_t origin, std::uint32_t n, std::int64_t& lo, std::int64_t& hi) {
      const long double t0 = (v - eps - static_cast<long double>(origin)) / static_cast<long double>(L.size),
                        t1 = (v + eps - static_cast<long double>(origin)) / static_cast<long double>(L.size);
      lo = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(std::clamp(t0, -1.0L, 1e12L))), 0, n - 1);
      hi = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(std::clamp(t1, -1.0L, 1e12L))), 0, n - 1);
    };
    std::int64_t x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    range(q.x, L.ox, L.nx, x0, x1);
    range(q.y, L.oy, L.ny, y0, y1);
    std::vector<std::uint32_t> out;
    for (std::int64_t y = y0; y <= y1; ++y)
      for (std::int64_t x = x0; x <= x1; ++x) out.push_back(static_cast<std::uint32_t>(y * L.nx + x));
    return out;
  }

  /// The fragment of site s nearest to r (by its chord) in the tiles at r.
  Status land(SiteId s, Vec2 r, Nearest& out, bool& found) const {
    found = false;
    double bd = kInf;
    for (const std::uint32_t t : tiles_at(r)) {
      if (reader.index(t).fragment_count == 0) continue;
      std::shared_ptr<const TileGraph> g;
      TECM_RETURN_IF_ERROR(tile(t, g));
      for (std::uint32_t i = 0; i < g->frags.size(); ++i) {
        const TileGraph::Frag& f = g->frags[i];
        if (f.a != s && f.b != s) continue;
        const Vec2 a = g->pos[f.end[0]], b = g->pos[f.end[1]];
        const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
        const double u = l2 > 0 ? std::clamp(((r.x - a.x) * dx + (r.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
        const double d = dist(r, {a.x + u * dx, a.y + u * dy});
        if (d < bd) {
          bd = d;
          found = true;
          out.tile = t;
          out.edge = i;
          long double l = 0, c = 0;
          obstacles.measure(f.a, f.b, g->q[f.end[0]], obstacles.grid_point(r), l, c);
          out.offset = std::clamp(static_cast<double>(l * obstacles.step()), 0.0, f.length);
        }
      }
    }
    return {};
  }

  Nearest nearest(Vec2 p) const {
    Nearest out;
    if (!obstacles.locate(p, out)) return out;
    bool found = false;
    Status s = land(out.site, out.retracted, out, found);
    if (s.ok() && !found) s = land(out.other_site, out.retracted, out, found);
    if (!s.ok()) {
      out.where = Nearest::Where::unreadable;
      out.error = s.to_string();
    } else if (!found) {
      out.where = Nearest::Where::unreadable;
      out.error = fmt::format("{}: no fragment of the ECM at ({}, {}), where the point retracts", path, out.retracted.x,
                              out.retracted.y);
    }
    return out;
  }

  /// A fragment's portal at end e, travelled forward (end 0 to end 1) or back.
  Route::Portal portal(const TileGraph& g, const TileGraph::Frag& f, int e, bool forward, Vec2 at) const {
    const bool a_left = f.a_left == forward;
    const Vec2 l = a_left ? f.ca[e] : f.cb[e], r = a_left ? f.cb[e] : f.ca[e];
    const SiteId ls = a_left ? f.a : f.b, rs = a_left ? f.b : f.a;
    (void)g;
    return {at, l, r, obstacles.corner(ls, l), obstacles.corner(rs, r)};
  }

  Route route(Vec2 start, Vec2 goal, double radius) const;
};

Route TiledEngine::Impl::route(Vec2 start, Vec2 goal, double radius) const {
  Route out;
  out.radius = radius;
  out.start = nearest(start);
  out.goal = nearest(goal);
  for (const Nearest* n : {&out.start, &out.goal})
    if (n->where == Nearest::Where::unreadable) {
      out.error = n->error;
      return out.outcome = Route::Outcome::unreadable, out;
    }
  if (out.start.where != Nearest::Where::free) return out.outcome = Route::Outcome::start_not_free, out;
  if (out.goal.where != Nearest::Where::free) return out.outcome = Route::Outcome::goal_not_free, out;
  if (out.start.clearance < radius) return out.outcome = Route::Outcome::start_too_close, out;
  if (out.goal.clearance < radius) return out.outcome = Route::Outcome::goal_too_close, out;
  const Nearest &s = out.start, &g = out.goal;
  const double step = obstacles.step();
  auto fail = [&](const Status& st) {
    out.error = st.to_string();
    out.outcome = Route::Outcome::unreadable;
    out.points.clear();
    out.corridor.clear();
    return out;
  };
  std::shared_ptr<const TileGraph> ts, tg;
  if (Status st = tile(s.tile, ts); !st.ok()) return fail(st);
  if (Status st = tile(g.tile, tg); !st.ok()) return fail(st);
  const TileGraph::Frag& fs = ts->frags[s.edge];
  const LPoint qs = obstacles.grid_point(s.retracted), qg = obstacles.grid_point(g.retracted);
  // The least clearance of fragment f of tile t between grid points P and Q.
  auto fits = [&](const TileGraph::Frag& f, const LPoint& P, const LPoint& Q) {
    if (f.min_clearance >= radius) return true;
    long double l = 0, c = 0;
    obstacles.measure(f.a, f.b, P, Q, l, c);
    return static_cast<double>(c * step) >= radius;
  };
  // How each key was reached.
  enum class Step : std::uint8_t { hop, fragment, from_start, to_goal, start_to_goal };
  struct State {
    double best = kInf;
    std::uint64_t from = 0;
    std::uint32_t tile = 0, frag = 0;
    Step step = Step::hop;
    bool forward = true;
  };
  std::unordered_map<std::uint64_t, State> state;
  struct Item {
    double f, g;
    std::uint64_t k;
    bool operator>(const Item& o) const { return f > o.f; }
  };
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const Vec2 target = g.retracted;
  auto relax = [&](std::uint64_t k, Vec2 at, double c, const State& how) {
    State& st = state[k];
    if (c < st.best) {
      st = how;
      st.best = c;
      open.push({c + dist(at, target), c, k});
    }
  };
  state[kStart].best = 0;
  if (fits(fs, ts->q[fs.end[0]], qs))
    relax(key(s.tile, fs.end[0]), ts->pos[fs.end[0]], s.offset, {0, kStart, s.tile, s.edge, Step::from_start, false});
  if (fits(fs, qs, ts->q[fs.end[1]]))
    relax(key(s.tile, fs.end[1]), ts->pos[fs.end[1]], fs.length - s.offset,
          {0, kStart, s.tile, s.edge, Step::from_start, true});
  if (s.tile == g.tile && s.edge == g.edge && fits(fs, qs, qg))
    relax(kGoal, target, std::abs(g.offset - s.offset),
          {0, kStart, s.tile, s.edge, Step::start_to_goal, g.offset >= s.offset});
  std::shared_ptr<const TileGraph> here;  // the tile of the last expansion
  while (!open.empty()) {
    const Item top = open.top();
    open.pop();
    if (top.k == kGoal) break;
    if (top.g > state[top.k].best) continue;  // stale
    ++out.searched;
    const std::uint32_t t = tile_of(top.k), l = local_of(top.k);
    if (!here || here->id != t) {
      here.reset();
      if (Status st = tile(t, here); !st.ok()) return fail(st);
    }
    const TileGraph& G = *here;
    if (l >= G.pos.size())
      return fail(
          Status::bad_input(fmt::format("tile {}: a link to its id {}, which it has not", t, l), SourceLocation{path}));
    const double c = top.g;
    for (std::uint32_t i = G.adj_begin[l]; i < G.adj_begin[l + 1]; ++i) {
      const std::uint32_t fi = G.adj[i] / 2, side = G.adj[i] % 2;
      const TileGraph::Frag& f = G.frags[fi];
      const std::uint32_t other = f.end[1 - side];
      if (f.min_clearance >= radius)
        relax(key(t, other), G.pos[other], c + f.length, {0, top.k, t, fi, Step::fragment, side == 0});
      if (t == g.tile && fi == g.edge) {  // into the goal's retraction
        if (side == 0 && fits(f, G.q[f.end[0]], qg))
          relax(kGoal, target, c + g.offset, {0, top.k, t, fi, Step::to_goal, true});
        if (side == 1 && fits(f, qg, G.q[f.end[1]]))
          relax(kGoal, target, c + f.length - g.offset, {0, top.k, t, fi, Step::to_goal, false});
      }
    }
    for (std::uint32_t i = G.hop_begin[l]; i < G.hop_begin[l + 1]; ++i)
      relax(G.hops[i], G.pos[l], c, {0, top.k, t, 0, Step::hop, true});
  }
  here.reset();
  auto it = state.find(kGoal);
  if (it == state.end() || !(it->second.best < kInf)) return out.outcome = Route::Outcome::no_path, out;
  const double total = it->second.best;
  // The fragments travelled, from the start; between two of them the ids
  // they meet at (a node, or a seam's two portals).
  struct Travel {
    std::uint32_t tile, frag;
    bool forward;
    Step step;
    std::uint64_t to;
  };
  std::vector<Travel> travels;
  std::vector<std::vector<std::uint64_t>> junction;  // junction[i]: the keys between travel i and i + 1
  {
    std::vector<std::pair<std::uint64_t, State>> chain;
    for (std::uint64_t k = kGoal; k != kStart; k = state[k].from) chain.push_back({k, state[k]});
    std::reverse(chain.begin(), chain.end());
    for (const auto& [k, st] : chain) {
      if (st.step == Step::hop) {
        junction.back().push_back(k);
        continue;
      }
      travels.push_back({st.tile, st.frag, st.forward, st.step, k});
      junction.push_back({});
      if (k != kGoal) junction.back().push_back(k);
    }
  }
  out.points = {start, s.retracted};
  out.corridor.push_back({});  // the start's portal, once the direction is known
  std::shared_ptr<const TileGraph> tt;
  // The node among a junction's keys (its tile read), or none: a seam.
  auto node_at = [&](const std::vector<std::uint64_t>& keys, std::uint64_t& node) -> Status {
    node = kStart;
    for (const std::uint64_t k : keys) {
      if (k == kGoal) continue;
      std::shared_ptr<const TileGraph> t;
      TECM_RETURN_IF_ERROR(tile(tile_of(k), t));
      if (t->is_node(local_of(k))) {
        node = k;
        tt = t;
        return {};
      }
    }
    return {};
  };
  for (std::size_t i = 0; i < travels.size(); ++i) {
    const Travel& tr = travels[i];
    std::shared_ptr<const TileGraph> t;
    if (Status st = tile(tr.tile, t); !st.ok()) return fail(st);
    const TileGraph::Frag& f = t->frags[tr.frag];
    const int from_end = tr.forward ? 0 : 1, to_end = 1 - from_end;
    if (i > 0) {  // leaving a vertex: its portal again, for this fragment
      std::uint64_t node = kStart;
      if (Status st = node_at(junction[i - 1], node); !st.ok()) return fail(st);
      if (node != kStart && tt->degree[local_of(node)] != 2)
        out.corridor.push_back(portal(*t, f, from_end, tr.forward, tt->pos[local_of(node)]));
    }
    if (tr.to == kGoal) {  // the direction of arrival: from the last point before the goal's retraction
      out.points.push_back(g.retracted);
      Vec2 prev = start;
      for (std::size_t k = out.points.size() - 1; k-- > 0;)
        if (!(out.points[k].x == g.retracted.x && out.points[k].y == g.retracted.y)) {
          prev = out.points[k];
          break;
        }
      out.corridor.push_back(obstacles.retraction_portal(g, {g.retracted.x - prev.x, g.retracted.y - prev.y}));
      continue;
    }
    std::uint64_t node = kStart;
    if (Status st = node_at(junction[i], node); !st.ok()) return fail(st);
    if (node == kStart) continue;  // a seam: no node of the ECM
    const Vec2 at = tt->pos[local_of(node)];
    out.points.push_back(at);
    out.corridor.push_back(portal(*t, f, to_end, tr.forward, at));
  }
  {
    Vec2 next = goal;  // the direction of departure: to the first point past the start's retraction
    for (std::size_t k = 2; k < out.points.size(); ++k)
      if (!(out.points[k].x == s.retracted.x && out.points[k].y == s.retracted.y)) {
        next = out.points[k];
        break;
      }
    out.corridor.front() = obstacles.retraction_portal(s, {next.x - s.retracted.x, next.y - s.retracted.y});
  }
  out.points.push_back(goal);
  out.ecm_length = total;
  out.length = dist(start, s.retracted) + total + dist(g.retracted, goal);
  out.outcome = Route::Outcome::found;
  return out;
}

TiledEngine::TiledEngine() = default;
TiledEngine::~TiledEngine() = default;

Status TiledEngine::open(const std::string& path, std::uint64_t cache_bytes, std::unique_ptr<TiledEngine>& out) {
  std::unique_ptr<TiledEngine> e(new TiledEngine);
  e->impl_ = std::make_unique<Impl>();
  Impl& m = *e->impl_;
  m.path = path;
  {
    EcmReader r;
    TECM_RETURN_IF_ERROR(r.open(path, /*join_tiles=*/false));
    m.file.info = r.info();
    using D = EcmReader::Dataset;
    TECM_RETURN_IF_ERROR(r.read_site_points(0, r.rows(D::vertices), m.file.site_points));
    TECM_RETURN_IF_ERROR(r.read_segments(0, r.rows(D::segments), m.file.segment_ends, m.file.segment_sides));
    TECM_RETURN_IF_ERROR(r.read_isolated(0, r.rows(D::points), m.file.isolated));
  }
  if (std::string problem = file_problem(m.file); !problem.empty())
    return Status::bad_input(problem, SourceLocation{path});
  TECM_RETURN_IF_ERROR(m.obstacles.build(m.file));
  TECM_RETURN_IF_ERROR(m.reader.open(path));
  m.stats.tiles = m.reader.tile_count();
  m.stats.limit = cache_bytes;
  out = std::move(e);
  return {};
}

const EcmFile& TiledEngine::file() const { return impl_->file; }
Nearest TiledEngine::nearest(Vec2 p) const { return impl_->nearest(p); }
Route TiledEngine::route(Vec2 start, Vec2 goal, double radius) const { return impl_->route(start, goal, radius); }

TileCacheStats TiledEngine::cache_stats() const {
  std::lock_guard<std::mutex> lock(impl_->m);
  return impl_->stats;
}

}  // namespace tecm::query_detail
