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
  };
  std::vector<Frag> frags;
  /// Chains: fragments joined through the tile's event points (nodes of
  /// degree 2 with two fragments here and no link elsewhere), between two
  /// junctions (the other nodes, and the portals), as A* walks them.
  struct Chain {
    std::uint32_t end[2];
    std::uint32_t first, count;  ///< its entries in chain_frags, from end 0
    double length, min_clearance;
  };
  std::vector<Chain> chains;
  std::vector<std::uint32_t> chain_frags;     ///< a fragment, with kReversed when travelled end 1 to end 0
  std::vector<double> chain_at;               ///< per entry: the chain's length before it
  std::vector<double> pre_min, suf_min;       ///< per entry: the least clearance of the entries before it, after it
  std::vector<std::uint32_t> frag_entry;      ///< per fragment: its entry
  std::vector<std::uint32_t> entry_chain;     ///< per entry: its chain
  std::vector<std::uint32_t> adj_begin, adj;  ///< per local id: 2 * chain + the chain's end there
  static constexpr std::uint32_t kReversed = 1u << 31;
  std::vector<std::uint32_t> hop_begin;
  std::vector<std::uint64_t> hops;  ///< per local id: the keys it is the same point as, in other tiles
  std::uint64_t bytes = 0;

  bool is_node(std::uint32_t local) const { return local < nodes; }
};

/// Per-thread search state keyed by (tile, local id): open addressing,
/// cleared between searches by a generation stamp rather than by memory.
template <typename V>
class FlatStates {
 public:
  void reset() {
    if (++generation_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0);
      generation_ = 1;
    }
    size_ = 0;
  }
  /// The value of k, default-constructed when new.
  V& operator[](std::uint64_t k) {
    if (2 * (size_ + 1) > keys_.size()) grow();
    std::size_t i = slot(k);
    if (stamp_[i] != generation_) {
      stamp_[i] = generation_;
      keys_[i] = k;
      values_[i] = V{};
      ++size_;
    }
    return values_[i];
  }
  const V* find(std::uint64_t k) const {
    if (keys_.empty()) return nullptr;
    const std::size_t i = slot(k);
    return stamp_[i] == generation_ ? &values_[i] : nullptr;
  }

 private:
  std::size_t slot(std::uint64_t k) const {
    const std::size_t mask = keys_.size() - 1;
    std::size_t i = static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 20) & mask;
    while (stamp_[i] == generation_ && keys_[i] != k) i = (i + 1) & mask;
    return i;
  }
  void grow() {
    std::vector<std::uint64_t> keys;
    std::vector<V> values;
    std::vector<std::uint32_t> stamp;
    keys.swap(keys_), values.swap(values_), stamp.swap(stamp_);
    const std::size_t n = std::max<std::size_t>(1024, 2 * keys.size());
    keys_.assign(n, 0);
    values_.assign(n, V{});
    stamp_.assign(n, 0);
    const std::uint32_t old = generation_;
    generation_ = 1;
    size_ = 0;
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (stamp[i] == old) (*this)[keys[i]] = values[i];
  }
  std::vector<std::uint64_t> keys_;
  std::vector<V> values_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t generation_ = 1;
  std::size_t size_ = 0;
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
  mutable std::vector<bool> ever_read;

  Status load(std::uint32_t id, std::shared_ptr<TileGraph>& out) const {
    const TileMajorLayout& L = reader.layout();
    auto site_ok = [&](SiteId s) {
      return is_segment_site(s) ? site_index(s) < file.segment_sides.size() : site_index(s) < file.site_points.size();
    };
    TileMajorReader::Tile rows;
    std::vector<TileMajorReader::NodeLink> links;
    {
      std::lock_guard<std::mutex> lock(io);
      TECM_RETURN_IF_ERROR(reader.read_tile(id, rows));
      TECM_RETURN_IF_ERROR(reader.read_node_links(id, links));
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
    for (const TileMajorReader::NodeLink& l : links)
      hop_list.push_back(
          {l.row.link_index, key(l.tile, static_cast<std::uint32_t>(reader.index(l.tile).node_count) + l.portal)});
    std::sort(hop_list.begin(), hop_list.end());
    g->hop_begin.assign(total + 1, 0);
    for (const auto& [l, k] : hop_list) ++g->hop_begin[l + 1];
    for (std::uint32_t l = 0; l < total; ++l) g->hop_begin[l + 1] += g->hop_begin[l];
    for (const auto& [l, k] : hop_list) g->hops.push_back(k);
    // Fragment ends per local id, then the chains between junctions.
    std::vector<std::uint32_t> fb(total + 1, 0), fa;
    for (const TileGraph::Frag& f : g->frags) ++fb[f.end[0] + 1], ++fb[f.end[1] + 1];
    for (std::uint32_t l = 0; l < total; ++l) fb[l + 1] += fb[l];
    fa.resize(fb[total]);
    {
      std::vector<std::uint32_t> fill(fb.begin(), fb.end() - 1);
      for (std::uint32_t i = 0; i < g->frags.size(); ++i)
        for (std::uint32_t e = 0; e < 2; ++e) fa[fill[g->frags[i].end[e]]++] = 2 * i + e;
    }
    std::vector<char> junction(total, 1), used(g->frags.size(), 0);
    for (std::uint32_t l = 0; l < g->nodes; ++l)
      junction[l] = !(g->degree[l] == 2 && fb[l + 1] - fb[l] == 2 && g->hop_begin[l + 1] == g->hop_begin[l]);
    g->frag_entry.assign(g->frags.size(), 0);
    auto walk = [&](std::uint32_t from, std::uint32_t fe) {
      TileGraph::Chain c{};
      c.end[0] = from;
      c.first = static_cast<std::uint32_t>(g->chain_frags.size());
      std::uint32_t at = from;
      for (;;) {
        const std::uint32_t fi = fe / 2, side = fe % 2;
        const TileGraph::Frag& f = g->frags[fi];
        used[fi] = 1;
        g->frag_entry[fi] = static_cast<std::uint32_t>(g->chain_frags.size());
        g->chain_frags.push_back(fi | (side == 1 ? TileGraph::kReversed : 0));
        g->entry_chain.push_back(static_cast<std::uint32_t>(g->chains.size()));
        at = f.end[1 - side];
        if (junction[at]) break;
        // An event point: on by its other fragment.
        const std::uint32_t a = fa[fb[at]], b = fa[fb[at] + 1];
        fe = a / 2 != fi ? a : b;
        if (fe / 2 == fi || used[fe / 2]) break;  // cannot happen: junctions end every chain
      }
      c.end[1] = at;
      c.count = static_cast<std::uint32_t>(g->chain_frags.size()) - c.first;
      g->chains.push_back(c);
    };
    for (std::uint32_t l = 0; l < total; ++l)
      if (junction[l])
        for (std::uint32_t i = fb[l]; i < fb[l + 1]; ++i)
          if (!used[fa[i] / 2] && g->frags[fa[i] / 2].end[fa[i] % 2] == l) walk(l, fa[i]);
    for (std::uint32_t fi = 0; fi < g->frags.size(); ++fi)  // loops of event points alone: one becomes a junction
      if (!used[fi]) {
        const std::uint32_t l = g->frags[fi].end[0];
        junction[l] = 1;
        walk(l, 2 * fi);
      }
    const std::size_t entries = g->chain_frags.size();
    g->chain_at.assign(entries, 0);
    g->pre_min.assign(entries, kInf);
    g->suf_min.assign(entries, kInf);
    for (TileGraph::Chain& c : g->chains) {
      double run = 0, least = kInf;
      for (std::uint32_t k = 0; k < c.count; ++k) {
        const TileGraph::Frag& f = g->frags[g->chain_frags[c.first + k] & ~TileGraph::kReversed];
        g->chain_at[c.first + k] = run;
        g->pre_min[c.first + k] = least;
        run += f.length;
        least = std::min(least, f.min_clearance);
      }
      c.length = run;
      c.min_clearance = least;
      least = kInf;
      for (std::uint32_t k = c.count; k-- > 0;) {
        g->suf_min[c.first + k] = least;
        least = std::min(least, g->frags[g->chain_frags[c.first + k] & ~TileGraph::kReversed].min_clearance);
      }
    }
    g->adj_begin.assign(total + 1, 0);
    for (const TileGraph::Chain& c : g->chains) ++g->adj_begin[c.end[0] + 1], ++g->adj_begin[c.end[1] + 1];
    for (std::uint32_t l = 0; l < total; ++l) g->adj_begin[l + 1] += g->adj_begin[l];
    g->adj.resize(g->adj_begin[total]);
    {
      std::vector<std::uint32_t> fill(g->adj_begin.begin(), g->adj_begin.end() - 1);
      for (std::uint32_t i = 0; i < g->chains.size(); ++i)
        for (std::uint32_t e = 0; e < 2; ++e) g->adj[fill[g->chains[i].end[e]]++] = 2 * i + e;
    }
    g->bytes = sizeof(TileGraph) + g->pos.capacity() * sizeof(Vec2) + g->q.capacity() * sizeof(LPoint) +
               g->degree.capacity() * 4 + g->frags.capacity() * sizeof(TileGraph::Frag) +
               g->chains.capacity() * sizeof(TileGraph::Chain) +
               (g->chain_frags.capacity() + g->frag_entry.capacity() + g->entry_chain.capacity() +
                g->adj_begin.capacity() + g->adj.capacity() + g->hop_begin.capacity()) *
                   4 +
               (g->chain_at.capacity() + g->pre_min.capacity() + g->suf_min.capacity() + g->hops.capacity()) * 8;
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
    if (!ever_read[id]) ever_read[id] = true, ++stats.tiles_read;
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
        double u = 0;
        const double d = dist(r, closest_on_segment(g->pos[f.end[0]], g->pos[f.end[1]], r, u));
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

  /// A fragment's portal at end e, travelled forward (end 0 to end 1) or
  /// back: its sites' closest points there, each on the side the joined ECM
  /// puts it for the piece (medial_axis.cpp).
  Route::Portal portal(const TileGraph& g, const TileGraph::Frag& f, int e, bool forward, Vec2 at) const {
    const Sites& sites = obstacles.sites();
    const SiteShape sa = site_shape(sites, f.a), sb = site_shape(sites, f.b);
    const LPoint u = g.q[f.end[0]], w = g.q[f.end[1]];
    const LPoint mid = piece_midpoint(sa, sb, u, w), cm = closest_point(sa, mid);
    const bool a_left = ((w.x - u.x) * (cm.y - mid.y) - (w.y - u.y) * (cm.x - mid.x) > 0) == forward;
    const Vec2 ca = obstacles.world(closest_point(sa, g.q[f.end[e]])),
               cb = obstacles.world(closest_point(sb, g.q[f.end[e]]));
    const Vec2 l = a_left ? ca : cb, r = a_left ? cb : ca;
    const SiteId ls = a_left ? f.a : f.b, rs = a_left ? f.b : f.a;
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
  // The tiles this search has reached, held until it returns: a search
  // whose frontier spans more tiles than the cache keeps reads each once
  // (letting them go would read them again and again as the frontier
  // moves between them).
  std::unordered_map<std::uint32_t, std::shared_ptr<const TileGraph>> held;
  auto reach = [&](std::uint32_t t, std::shared_ptr<const TileGraph>& into) -> Status {
    if (auto it = held.find(t); it != held.end()) {
      into = it->second;
      return {};
    }
    std::shared_ptr<const TileGraph> p;
    TECM_RETURN_IF_ERROR(tile(t, p));
    held.emplace(t, p);
    into = std::move(p);
    return {};
  };
  std::shared_ptr<const TileGraph> ts, tg;
  if (Status st = reach(s.tile, ts); !st.ok()) return fail(st);
  if (Status st = reach(g.tile, tg); !st.ok()) return fail(st);
  const LPoint qs = obstacles.grid_point(s.retracted), qg = obstacles.grid_point(g.retracted);
  // Whether the disk fits along fragment f between grid points P and Q on it.
  auto fits = [&](const TileGraph::Frag& f, const LPoint& P, const LPoint& Q) {
    if (f.min_clearance >= radius) return true;
    long double l = 0, c = 0;
    obstacles.measure(f.a, f.b, P, Q, l, c);
    return static_cast<double>(c * step) >= radius;
  };
  // A point on a chain: its entry, and how far along the chain from end 0.
  struct OnChain {
    std::uint32_t chain, entry;
    bool reversed;
    double at;
  };
  auto on_chain = [&](const TileGraph& t, const Nearest& n) {
    const std::uint32_t e = t.frag_entry[n.edge];
    const bool rv = (t.chain_frags[e] & TileGraph::kReversed) != 0;
    return OnChain{t.entry_chain[e], e, rv, t.chain_at[e] + (rv ? t.frags[n.edge].length - n.offset : n.offset)};
  };
  const OnChain cs = on_chain(*ts, s), cg = on_chain(*tg, g);
  // The fragment end an entry is entered by, travelling its chain from end 0 (or left by).
  auto entered = [&](const TileGraph& t, std::uint32_t e, bool from_end0) {
    const TileGraph::Frag& f = t.frags[t.chain_frags[e] & ~TileGraph::kReversed];
    const bool rv = (t.chain_frags[e] & TileGraph::kReversed) != 0;
    return t.q[f.end[rv == from_end0 ? 1 : 0]];
  };
  // Whether the disk fits along a chain from its end `end` to a point on it,
  // and between two points on one chain.
  auto fits_to_end = [&](const TileGraph& t, const OnChain& p, const LPoint& q, int end) {
    const TileGraph::Frag& f = t.frags[t.chain_frags[p.entry] & ~TileGraph::kReversed];
    if ((end == 0 ? t.pre_min[p.entry] : t.suf_min[p.entry]) < radius) return false;
    return fits(f, entered(t, p.entry, end == 0), q);
  };
  auto fits_between = [&](const TileGraph& t, OnChain a, LPoint qa, OnChain b, LPoint qb) {
    if (a.entry == b.entry) return fits(t.frags[t.chain_frags[a.entry] & ~TileGraph::kReversed], qa, qb);
    if (a.entry > b.entry) std::swap(a, b), std::swap(qa, qb);
    for (std::uint32_t e = a.entry + 1; e < b.entry; ++e)
      if (t.frags[t.chain_frags[e] & ~TileGraph::kReversed].min_clearance < radius) return false;
    return fits(t.frags[t.chain_frags[a.entry] & ~TileGraph::kReversed], qa, entered(t, a.entry, false)) &&
           fits(t.frags[t.chain_frags[b.entry] & ~TileGraph::kReversed], entered(t, b.entry, true), qb);
  };
  // How each key was reached: a hop, a whole chain, or part of one from the
  // start or to the goal (`forward`: from the chain's end 0 toward end 1).
  enum class Step : std::uint8_t { hop, chain, from_start, to_goal, start_to_goal };
  struct State {
    double best = kInf;
    std::uint64_t from = 0;
    std::uint32_t tile = 0, chain = 0;
    Step step = Step::hop;
    bool forward = true;
  };
  thread_local FlatStates<State> state;
  state.reset();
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
  {
    const TileGraph::Chain& c = ts->chains[cs.chain];
    if (fits_to_end(*ts, cs, qs, 0))
      relax(key(s.tile, c.end[0]), ts->pos[c.end[0]], cs.at, {0, kStart, s.tile, cs.chain, Step::from_start, false});
    if (fits_to_end(*ts, cs, qs, 1))
      relax(key(s.tile, c.end[1]), ts->pos[c.end[1]], c.length - cs.at,
            {0, kStart, s.tile, cs.chain, Step::from_start, true});
    if (s.tile == g.tile && cs.chain == cg.chain && fits_between(*ts, cs, qs, cg, qg))
      relax(kGoal, target, std::abs(cg.at - cs.at), {0, kStart, s.tile, cs.chain, Step::start_to_goal, cg.at >= cs.at});
  }
  std::shared_ptr<const TileGraph> here;  // the tile of the last expansion
  while (!open.empty()) {
    const Item top = open.top();
    open.pop();
    if (top.k == kGoal) break;
    const State how = *state.find(top.k);
    if (top.g > how.best) continue;  // stale
    ++out.searched;
    const std::uint32_t t = tile_of(top.k), l = local_of(top.k);
    if (!here || here->id != t)
      if (Status st = reach(t, here); !st.ok()) return fail(st);
    const TileGraph& G = *here;
    if (l >= G.pos.size())
      return fail(
          Status::bad_input(fmt::format("tile {}: a link to its id {}, which it has not", t, l), SourceLocation{path}));
    if (how.step == Step::hop) {  // a link: both ends at one point
      std::shared_ptr<const TileGraph> from;
      if (Status st = reach(tile_of(how.from), from); !st.ok()) return fail(st);
      const LPoint &a = from->q[local_of(how.from)], &b = G.q[l];
      if (a.x != b.x || a.y != b.y)
        return fail(Status::bad_input(
            fmt::format("tile {}: a portal at ({}, {}) is linked to tile {} at ({}, {}); expected the same point",
                        tile_of(how.from), from->pos[local_of(how.from)].x, from->pos[local_of(how.from)].y, t,
                        G.pos[l].x, G.pos[l].y),
            SourceLocation{path}));
    }
    const double c = top.g;
    for (std::uint32_t i = G.adj_begin[l]; i < G.adj_begin[l + 1]; ++i) {
      const std::uint32_t ci = G.adj[i] / 2, end = G.adj[i] % 2;
      const TileGraph::Chain& ch = G.chains[ci];
      const std::uint32_t other = ch.end[1 - end];
      if (ch.min_clearance >= radius)
        relax(key(t, other), G.pos[other], c + ch.length, {0, top.k, t, ci, Step::chain, end == 0});
      if (t == g.tile && ci == cg.chain && fits_to_end(G, cg, qg, static_cast<int>(end)))  // into the goal's retraction
        relax(kGoal, target, c + (end == 0 ? cg.at : ch.length - cg.at), {0, top.k, t, ci, Step::to_goal, end == 0});
    }
    for (std::uint32_t i = G.hop_begin[l]; i < G.hop_begin[l + 1]; ++i)
      relax(G.hops[i], G.pos[l], c, {0, top.k, t, 0, Step::hop, true});
  }
  const State* reached = state.find(kGoal);
  if (!reached || !(reached->best < kInf)) return out.outcome = Route::Outcome::no_path, out;
  const double total = reached->best;
  // The fragments travelled, from the start; between two of them the keys
  // they meet at (a node, or a seam's two portals).
  struct Travel {
    std::uint32_t tile, frag;
    bool forward;
    std::uint64_t to;
  };
  std::vector<Travel> travels;
  std::vector<std::vector<std::uint64_t>> junction;  // junction[i]: the keys between travel i and i + 1
  {
    std::vector<std::pair<std::uint64_t, State>> chain;
    for (std::uint64_t k = kGoal; k != kStart; k = state.find(k)->from) chain.push_back({k, *state.find(k)});
    std::reverse(chain.begin(), chain.end());
    for (const auto& [k, st] : chain) {
      if (st.step == Step::hop) {
        junction.back().push_back(k);
        continue;
      }
      std::shared_ptr<const TileGraph> t;
      if (Status e = reach(st.tile, t); !e.ok()) return fail(e);
      const TileGraph::Chain& ch = t->chains[st.chain];
      // The chain's entries travelled, in order.
      std::int64_t from = st.forward ? 0 : ch.count - 1, to = st.forward ? ch.count - 1 : 0;
      if (st.step == Step::from_start || st.step == Step::start_to_goal) from = cs.entry - ch.first;
      if (st.step == Step::to_goal || st.step == Step::start_to_goal) to = cg.entry - ch.first;
      const std::int64_t dir = st.forward ? 1 : -1;
      for (std::int64_t e = from;; e += dir) {
        const std::uint32_t cf = t->chain_frags[ch.first + e];
        const std::uint32_t fi = cf & ~TileGraph::kReversed;
        const bool fwd = ((cf & TileGraph::kReversed) == 0) == st.forward;
        const bool last = e == to;
        const std::uint64_t arrive = last && (st.step == Step::to_goal || st.step == Step::start_to_goal)
                                         ? kGoal
                                         : key(st.tile, t->frags[fi].end[fwd ? 1 : 0]);
        travels.push_back({st.tile, fi, fwd, arrive});
        junction.push_back({});
        if (arrive != kGoal) junction.back().push_back(arrive);
        if (last) break;
      }
    }
  }
  out.points = {start, s.retracted};
  out.corridor.push_back({});  // the start's portal, once the direction is known
  // The node among a junction's keys, or none: a seam.
  std::shared_ptr<const TileGraph> tt;
  auto node_at = [&](const std::vector<std::uint64_t>& keys, std::uint64_t& node) -> Status {
    node = kStart;
    for (const std::uint64_t k : keys) {
      std::shared_ptr<const TileGraph> t;
      TECM_RETURN_IF_ERROR(reach(tile_of(k), t));
      if (t->is_node(local_of(k))) {
        node = k;
        tt = std::move(t);
        return {};
      }
    }
    return {};
  };
  for (std::size_t i = 0; i < travels.size(); ++i) {
    const Travel& tr = travels[i];
    std::shared_ptr<const TileGraph> t;
    if (Status st = reach(tr.tile, t); !st.ok()) return fail(st);
    const TileGraph::Frag& f = t->frags[tr.frag];
    const int from_end = tr.forward ? 0 : 1, to_end = 1 - from_end;
    if (i > 0) {  // leaving a vertex: its portal again, for this fragment
      std::uint64_t node = kStart;
      if (Status st = node_at(junction[i - 1], node); !st.ok()) return fail(st);
      if (node != kStart && tt->degree[local_of(node)] != 2)
        out.corridor.push_back(portal(*t, f, from_end, tr.forward, tt->pos[local_of(node)]));
    }
    if (tr.to == kGoal) {  // arriving at the goal's retraction
      out.points.push_back(g.retracted);
      out.corridor.push_back(obstacles.goal_portal(g, out.points, start));
      continue;
    }
    std::uint64_t node = kStart;
    if (Status st = node_at(junction[i], node); !st.ok()) return fail(st);
    if (node == kStart) continue;  // a seam: no node of the ECM
    const Vec2 at = tt->pos[local_of(node)];
    out.points.push_back(at);
    out.corridor.push_back(portal(*t, f, to_end, tr.forward, at));
  }
  out.corridor.front() = obstacles.start_portal(s, out.points, goal);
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
  m.ever_read.assign(m.reader.tile_count(), false);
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
