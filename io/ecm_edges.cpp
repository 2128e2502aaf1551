// The whole edges of a .ecm.h5 file one at a time (io/ecm_edges.h).  A
// format_version 1 file is read by rows; a tile-major file is walked through
// its portals, tile by tile, as the joined ECM's chains run (medial_axis.cpp:
// walk_chains, canonical_chain_order), without the global node order: the
// order of two nodes is (key, position) and needs nothing else.
#include "tiled_ecm/io/ecm_edges.h"

#include <fmt/format.h>

#include <algorithm>
#include <list>
#include <span>
#include <unordered_map>
#include <utility>

#include "tiled_ecm/io/ecm_tiles.h"
#include "tiled_ecm/src/kernel/node_geometry.h"
#include "tiled_ecm/src/medial_axis.h"

namespace tecm {
namespace {

/// The cache keeps at least a tile and its neighbours, whatever its bytes:
/// with fewer, each chain across a seam would read its tiles again.
constexpr std::size_t kLeastTiles = 9;

long double join(double hi, double lo) { return static_cast<long double>(hi) + static_cast<long double>(lo); }

/// End `side` of fragment `frag` of tile `tile`.
struct FragEnd {
  std::uint32_t tile = 0, frag = 0;
  std::uint8_t side = 0;
  friend bool operator==(const FragEnd&, const FragEnd&) = default;
};

/// One tile as the walk uses it: its rows, each node's position, and each
/// node's fragment ends, its own and those of its neighbours' portals linked
/// to it.
struct EdgeTile {
  TileMajorReader::Tile rows;
  std::vector<LPoint> q;
  std::vector<std::uint32_t> ends_begin;
  std::vector<FragEnd> ends;
  std::uint64_t bytes = 0;
};

/// A node of a chain, with a copy of its key (the tile may be evicted).
struct ChainNode {
  std::uint32_t tile = 0, node = 0;
  LPoint q;
  std::uint32_t key_first = 0, key_count = 0;  ///< in Chain::keys
};

struct Chain {
  std::vector<ChainNode> nodes;
  std::vector<std::pair<SiteId, SiteId>> pieces;  ///< piece k: nodes k to k + 1
  std::vector<SiteId> keys;
  void clear() {
    nodes.clear();
    pieces.clear();
    keys.clear();
  }
};

bool same_node(const ChainNode& x, const ChainNode& y) { return x.tile == y.tile && x.node == y.node; }

}  // namespace

struct EcmEdgeStream::Impl {
  const EcmReader* reader = nullptr;
  bool by_tiles = false;
  // By rows.
  std::uint64_t next_edge = 0, edge_rows = 0, vertex_rows = 0;
  std::vector<EcmEdge> edge_chunk;
  std::vector<EcmNode> node_chunk;
  std::uint64_t chunk_first = 0, chunk_nodes_first = 0;
  // By tiles.
  TileMajorReader tiles;
  Sites sites;
  std::uint64_t cache_bytes = 0;
  std::unordered_map<std::uint32_t, std::pair<std::shared_ptr<const EdgeTile>, std::list<std::uint32_t>::iterator>>
      cache;
  std::list<std::uint32_t> lru;  ///< most recent first
  std::uint64_t held_bytes = 0;
  EdgeStreamStats stats;
  std::vector<std::uint64_t> walked;  ///< a bit per /ecm/fragments row
  enum class Phase { vertices, loops, done } phase = Phase::vertices;
  std::uint32_t at_tile = 0, at_node = 0, at_end = 0;  ///< where the scan resumes
  Chain chain;

  Status bad(std::uint32_t t, const std::string& what) const {
    const TileMajorLayout& L = tiles.layout();
    return Status::bad_input(fmt::format("tile {} ({}, {}): {}", t, t % L.nx, t / L.nx, what),
                             SourceLocation{reader->path()});
  }
  bool site_ok(SiteId s) const {
    return is_segment_site(s) ? site_index(s) < sites.segments.size() : site_index(s) < sites.points.size();
  }
  std::uint64_t row_of(const FragEnd& e) const { return tiles.index(e.tile).fragment_first + e.frag; }
  bool is_walked(const FragEnd& e) const {
    const std::uint64_t r = row_of(e);
    return (walked[r / 64] >> (r % 64)) & 1;
  }
  void set_walked(const FragEnd& e) {
    const std::uint64_t r = row_of(e);
    walked[r / 64] |= std::uint64_t{1} << (r % 64);
  }

  Status open_by_tiles(std::uint64_t bytes) {
    EcmFile obstacles;
    obstacles.info = reader->info();
    using D = EcmReader::Dataset;
    TECM_RETURN_IF_ERROR(reader->read_site_points(0, reader->rows(D::vertices), obstacles.site_points));
    TECM_RETURN_IF_ERROR(
        reader->read_segments(0, reader->rows(D::segments), obstacles.segment_ends, obstacles.segment_sides));
    TECM_RETURN_IF_ERROR(reader->read_isolated(0, reader->rows(D::points), obstacles.isolated));
    TECM_RETURN_IF_ERROR(sites_from_file(obstacles, sites));
    TECM_RETURN_IF_ERROR(tiles.open(reader->path()));
    std::uint64_t rows = 0;
    for (std::uint32_t t = 0; t < tiles.tile_count(); ++t)
      rows = std::max(rows, tiles.index(t).fragment_first + tiles.index(t).fragment_count);
    walked.assign((rows + 63) / 64, 0);
    cache_bytes = bytes;
    stats.tiles = tiles.tile_count();
    return {};
  }

  Status load(std::uint32_t id, std::shared_ptr<EdgeTile>& out) const {
    auto g = std::make_shared<EdgeTile>();
    TECM_RETURN_IF_ERROR(tiles.read_tile(id, g->rows));
    const TileMajorReader::Tile& r = g->rows;
    const std::uint64_t first = r.index.node_first;
    for (std::size_t i = 0; i < r.nodes.size(); ++i) {
      const TileNodeRow& n = r.nodes[i];
      for (std::uint32_t k = 0; k < n.site_count; ++k) {
        const SiteId s = r.node_sites[n.site_offset + k].site;
        if (!site_ok(s) || (k > 0 && s <= r.node_sites[n.site_offset + k - 1].site))
          return bad(id, fmt::format("/ecm/nodes row {}: its sites are not sorted sites of /obstacles (site {})",
                                     first + i, s));
      }
      g->q.push_back({join(n.qx, n.qx_lo), join(n.qy, n.qy_lo)});
    }
    for (std::size_t i = 0; i < r.fragments.size(); ++i) {
      const TileFragmentRow& f = r.fragments[i];
      if (!site_ok(f.a) || !site_ok(f.b) || f.a >= f.b)
        return bad(id, fmt::format("/ecm/fragments row {}: sites {} and {}; expected two sites of /obstacles, the "
                                   "smaller first",
                                   r.index.fragment_first + i, f.a, f.b));
    }
    // Each node's fragment ends: the tile's own, then the neighbours' portals linked to it.
    std::vector<std::pair<std::uint32_t, FragEnd>> ends;
    for (std::uint32_t i = 0; i < r.fragments.size(); ++i) {
      const TileFragmentRow& f = r.fragments[i];
      if (f.kind0 == 0) ends.push_back({f.end0, {id, i, 0}});
      if (f.kind1 == 0) ends.push_back({f.end1, {id, i, 1}});
    }
    std::vector<TileMajorReader::NodeLink> links;
    TECM_RETURN_IF_ERROR(tiles.read_node_links(id, links));
    for (const TileMajorReader::NodeLink& l : links) {
      const std::uint32_t j = l.row.link_index;
      if (join(l.row.qx, l.row.qx_lo) != g->q[j].x || join(l.row.qy, l.row.qy_lo) != g->q[j].y)
        return bad(l.tile, fmt::format("/ecm/portals row {}: linked to node {} of tile {} at another position",
                                       tiles.index(l.tile).portal_first + l.portal, j, id));
      ends.push_back({j, {l.tile, l.row.fragment, l.row.side}});
    }
    std::stable_sort(ends.begin(), ends.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    g->ends_begin.assign(r.nodes.size() + 1, 0);
    for (const auto& [j, e] : ends) ++g->ends_begin[j + 1];
    for (std::size_t j = 0; j < r.nodes.size(); ++j) {
      if (g->ends_begin[j + 1] != r.nodes[j].degree)
        return bad(id, fmt::format("/ecm/nodes row {}: degree {}, but {} fragment end(s) meet it", first + j,
                                   r.nodes[j].degree, g->ends_begin[j + 1]));
      g->ends_begin[j + 1] += g->ends_begin[j];
    }
    for (const auto& [j, e] : ends) g->ends.push_back(e);
    g->bytes = sizeof(EdgeTile) + r.nodes.size() * (sizeof(TileNodeRow) + sizeof(LPoint) + 4) +
               r.node_sites.size() * sizeof(TileNodeSiteRow) + r.fragments.size() * sizeof(TileFragmentRow) +
               r.portals.size() * sizeof(TilePortalRow) + g->ends.size() * sizeof(FragEnd);
    out = std::move(g);
    return {};
  }

  Status tile(std::uint32_t id, std::shared_ptr<const EdgeTile>& out) {
    if (auto it = cache.find(id); it != cache.end()) {
      lru.splice(lru.begin(), lru, it->second.second);
      out = it->second.first;
      return {};
    }
    std::shared_ptr<EdgeTile> g;
    TECM_RETURN_IF_ERROR(load(id, g));
    ++stats.loads;
    lru.push_front(id);
    held_bytes += g->bytes;
    cache.emplace(id, std::make_pair(std::shared_ptr<const EdgeTile>(g), lru.begin()));
    while (held_bytes > cache_bytes && lru.size() > kLeastTiles) {
      auto it = cache.find(lru.back());
      held_bytes -= it->second.first->bytes;
      cache.erase(it);
      lru.pop_back();
    }
    stats.most_resident = std::max<std::uint64_t>(stats.most_resident, cache.size());
    stats.most_bytes = std::max(stats.most_bytes, held_bytes);
    out = std::move(g);
    return {};
  }

  Status add_node(std::uint32_t t, std::uint32_t j) {
    std::shared_ptr<const EdgeTile> g;
    TECM_RETURN_IF_ERROR(tile(t, g));
    const TileNodeRow& n = g->rows.nodes[j];
    ChainNode c{t, j, g->q[j], static_cast<std::uint32_t>(chain.keys.size()), n.site_count};
    for (std::uint32_t k = 0; k < n.site_count; ++k) chain.keys.push_back(g->rows.node_sites[n.site_offset + k].site);
    chain.nodes.push_back(c);
    return {};
  }

  /// Walks the chain from node (t, j) through `leave` into `chain`: to the
  /// next vertex, or (`loop`) back to (t, j).
  Status walk(std::uint32_t t, std::uint32_t j, FragEnd leave, bool loop) {
    chain.clear();
    TECM_RETURN_IF_ERROR(add_node(t, j));
    FragEnd cur = leave;
    bool piece_open = false;
    std::pair<SiteId, SiteId> piece;
    for (;;) {
      std::shared_ptr<const EdgeTile> g;
      TECM_RETURN_IF_ERROR(tile(cur.tile, g));
      const TileFragmentRow& f = g->rows.fragments[cur.frag];
      const std::uint64_t row = row_of(cur);
      if (is_walked(cur))
        return bad(cur.tile, fmt::format("/ecm/fragments row {} is reached twice along one chain of event points "
                                         "(its links or the nodes' degrees are wrong)",
                                         row));
      set_walked(cur);
      if (!piece_open) {
        piece = {f.a, f.b};
        piece_open = true;
      } else if (piece != std::pair<SiteId, SiteId>{f.a, f.b}) {
        return bad(cur.tile, fmt::format("/ecm/fragments row {}: sites {} and {}, but the piece it continues "
                                         "through a seam is of sites {} and {}",
                                         row, f.a, f.b, piece.first, piece.second));
      }
      const std::uint8_t e = 1 - cur.side;
      const std::uint32_t end = e == 0 ? f.end0 : f.end1;
      std::uint32_t nt = cur.tile, nj = end;
      if ((e == 0 ? f.kind0 : f.kind1) == 1) {
        const TilePortalRow& p = g->rows.portals[end];
        if (p.kind == Portal::seam) {
          std::shared_ptr<const EdgeTile> o;
          TECM_RETURN_IF_ERROR(tile(p.link_tile, o));
          const TilePortalRow& q = o->rows.portals[p.link_index];
          if (q.kind != Portal::seam || q.link_tile != cur.tile || q.link_index != end || p.qx != q.qx ||
              p.qx_lo != q.qx_lo || p.qy != q.qy || p.qy_lo != q.qy_lo ||
              (p.link_tile == cur.tile && p.link_index == end))
            return bad(cur.tile, fmt::format("/ecm/portals row {}: its partner (portal {} of tile {}) is not "
                                             "linked back to it at the same point",
                                             tiles.index(cur.tile).portal_first + end, p.link_index, p.link_tile));
          cur = {p.link_tile, q.fragment, q.side};
          continue;
        }
        std::shared_ptr<const EdgeTile> o;
        TECM_RETURN_IF_ERROR(tile(p.link_tile, o));
        if (join(p.qx, p.qx_lo) != o->q[p.link_index].x || join(p.qy, p.qy_lo) != o->q[p.link_index].y)
          return bad(cur.tile, fmt::format("/ecm/portals row {}: linked to node {} of tile {} at another position",
                                           tiles.index(cur.tile).portal_first + end, p.link_index, p.link_tile));
        nt = p.link_tile;
        nj = p.link_index;
      }
      // Arrived at node (nt, nj) by end e of the fragment.
      chain.pieces.push_back(piece);
      piece_open = false;
      TECM_RETURN_IF_ERROR(add_node(nt, nj));
      std::shared_ptr<const EdgeTile> h;
      TECM_RETURN_IF_ERROR(tile(nt, h));
      if (loop ? (nt == t && nj == j) : h->rows.nodes[nj].degree != 2) return {};
      if (h->rows.nodes[nj].degree != 2)
        return bad(nt, fmt::format("/ecm/nodes row {}: degree {} on a closed chain of event points",
                                   tiles.index(nt).node_first + nj, h->rows.nodes[nj].degree));
      const FragEnd arrived{cur.tile, cur.frag, e};
      const FragEnd a = h->ends[h->ends_begin[nj]], b = h->ends[h->ends_begin[nj] + 1];
      if (a != arrived && b != arrived)
        return bad(nt, fmt::format("/ecm/nodes row {}: reached by a fragment that does not end there",
                                   tiles.index(nt).node_first + nj));
      cur = a == arrived ? b : a;
    }
  }

  std::span<const SiteId> key(const ChainNode& n) const { return {chain.keys.data() + n.key_first, n.key_count}; }
  /// The canonical node order (medial_axis.cpp, sort_nodes): by key, then position.
  bool less(const ChainNode& x, const ChainNode& y) const {
    const auto kx = key(x), ky = key(y);
    if (!std::equal(kx.begin(), kx.end(), ky.begin(), ky.end()))
      return std::lexicographical_compare(kx.begin(), kx.end(), ky.begin(), ky.end());
    if (x.q.x != y.q.x) return x.q.x < y.q.x;
    return x.q.y < y.q.y;
  }

  /// Turns the chain the way canonical_chain_order does (a closed one first
  /// starts at its smallest node) and fills `out`.
  void emit(bool loop, WholeEdge& out) {
    std::vector<ChainNode>& ns = chain.nodes;
    auto& ps = chain.pieces;
    if (loop) {  // ns.back() is ns.front(): rotate the cycle to its smallest node
      std::size_t least = 0;
      for (std::size_t k = 1; k + 1 < ns.size(); ++k)
        if (less(ns[k], ns[least])) least = k;
      ns.pop_back();
      std::rotate(ns.begin(), ns.begin() + static_cast<std::ptrdiff_t>(least), ns.end());
      ns.push_back(ns.front());
      std::rotate(ps.begin(), ps.begin() + static_cast<std::ptrdiff_t>(least), ps.end());
    }
    const std::size_t n = ns.size();
    const bool closed = same_node(ns.front(), ns.back());
    bool flip = (!closed && less(ns.back(), ns.front())) || (closed && n > 2 && less(ns[n - 2], ns[1]));
    if (!flip && closed) {
      bool palindrome = true;
      for (std::size_t k = 0; k < n && palindrome; ++k) palindrome = same_node(ns[k], ns[n - 1 - k]);
      if (palindrome) flip = std::lexicographical_compare(ps.rbegin(), ps.rend(), ps.begin(), ps.end());
    }
    if (flip) {
      std::reverse(ns.begin(), ns.end());
      std::reverse(ps.begin(), ps.end());
    }
    out.v0 = (std::uint64_t{ns.front().tile} << 32) | ns.front().node;
    out.v1 = (std::uint64_t{ns.back().tile} << 32) | ns.back().node;
    out.nodes.resize(n);
    edge_nodes(
        sites, n,
        [&](std::size_t k) {
          return std::pair<LPoint, SiteId>{ns[k].q, chain.keys[ns[k].key_first]};
        },
        [&](std::size_t k) { return ps[k]; }, out.nodes.data(), out.length, out.min_clearance);
  }

  Status next_by_tiles(WholeEdge& out, bool& got) {
    got = false;
    const std::uint32_t count = tiles.tile_count();
    while (phase != Phase::done) {
      if (at_tile == count) {
        if (phase == Phase::vertices) {
          phase = Phase::loops;
          at_tile = at_node = at_end = 0;
          continue;
        }
        phase = Phase::done;
        for (std::uint32_t t = 0; t < count; ++t)
          for (std::uint32_t f = 0; f < tiles.index(t).fragment_count; ++f)
            if (!is_walked({t, f, 0}))
              return bad(t, fmt::format("/ecm/fragments row {} is on no chain from an ECM vertex or of event points",
                                        tiles.index(t).fragment_first + f));
        break;
      }
      std::shared_ptr<const EdgeTile> g;
      TECM_RETURN_IF_ERROR(tile(at_tile, g));
      const bool loops = phase == Phase::loops;
      for (; at_node < g->rows.nodes.size(); ++at_node, at_end = 0) {
        if ((g->rows.nodes[at_node].degree == 2) != loops) continue;
        for (; at_end < g->ends_begin[at_node + 1] - g->ends_begin[at_node]; ++at_end) {
          const FragEnd e = g->ends[g->ends_begin[at_node] + at_end];
          if (is_walked(e)) continue;
          TECM_RETURN_IF_ERROR(walk(at_tile, at_node, e, loops));
          ++at_end;
          emit(loops, out);
          got = true;
          return {};
        }
      }
      ++at_tile;
      at_node = at_end = 0;
    }
    return {};
  }

  Status next_by_rows(WholeEdge& out, bool& got) {
    got = false;
    if (next_edge >= edge_rows) return {};
    if (next_edge >= chunk_first + edge_chunk.size()) {
      chunk_first = next_edge;
      TECM_RETURN_IF_ERROR(
          reader->read_edges(chunk_first, std::min<std::uint64_t>(4096, edge_rows - chunk_first), edge_chunk));
      // The chunk's nodes in one read where its edges' nodes are about contiguous.
      std::uint64_t lo = ~std::uint64_t{0}, hi = 0, total = 0;
      for (const EcmEdge& e : edge_chunk) {
        lo = std::min<std::uint64_t>(lo, e.node_offset);
        hi = std::max<std::uint64_t>(hi, std::uint64_t{e.node_offset} + e.node_count);
        total += e.node_count;
      }
      node_chunk.clear();
      chunk_nodes_first = lo;
      if (hi - lo <= 2 * total + 4096) TECM_RETURN_IF_ERROR(reader->read_nodes(lo, hi - lo, node_chunk));
    }
    const std::uint64_t i = next_edge - chunk_first;
    const EcmEdge& e = edge_chunk[i];
    auto bad_row = [&](const std::string& what) {
      return Status::bad_input(fmt::format("/ecm/edges row {}: {}", next_edge, what), SourceLocation{reader->path()});
    };
    if (e.v0 >= vertex_rows || e.v1 >= vertex_rows)
      return bad_row(fmt::format("vertices {} and {}; the file has {}", e.v0, e.v1, vertex_rows));
    if (e.node_count < 2) return bad_row(fmt::format("{} node(s); an edge has at least 2", e.node_count));
    if (!node_chunk.empty()) {
      const auto from = node_chunk.begin() + static_cast<std::ptrdiff_t>(e.node_offset - chunk_nodes_first);
      out.nodes.assign(from, from + e.node_count);
    } else {
      TECM_RETURN_IF_ERROR(reader->read_nodes(e.node_offset, e.node_count, out.nodes));
    }
    out.v0 = e.v0;
    out.v1 = e.v1;
    out.length = e.length;
    out.min_clearance = e.min_clearance;
    ++next_edge;
    got = true;
    return {};
  }
};

EcmEdgeStream::EcmEdgeStream() = default;
EcmEdgeStream::~EcmEdgeStream() = default;

Status EcmEdgeStream::open(const EcmReader& reader, std::uint64_t cache_bytes) {
  impl_.reset();
  auto impl = std::make_unique<Impl>();
  impl->reader = &reader;
  impl->by_tiles = reader.tile_major() && !reader.joined();
  if (impl->by_tiles) {
    TECM_RETURN_IF_ERROR(impl->open_by_tiles(cache_bytes));
  } else {
    impl->edge_rows = reader.rows(EcmReader::Dataset::edges);
    impl->vertex_rows = reader.rows(EcmReader::Dataset::ecm_vertices);
  }
  impl_ = std::move(impl);
  return {};
}

Status EcmEdgeStream::next(WholeEdge& out, bool& got) {
  got = false;
  if (!impl_) return Status::internal("EcmEdgeStream: next() before a successful open()");
  Status s = impl_->by_tiles ? impl_->next_by_tiles(out, got) : impl_->next_by_rows(out, got);
  if (!s.ok()) impl_.reset();  // a damaged file ends the stream
  return s;
}

EdgeStreamStats EcmEdgeStream::stats() const { return impl_ ? impl_->stats : EdgeStreamStats{}; }

}  // namespace tecm
