#include "tiled_ecm/merge/merge.h"

#include "tiled_ecm/src/memory.h"

#include <fmt/format.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_reduce.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <unordered_map>

namespace tecm {
namespace {

using LD = long double;
/// Nodes per parallel work item (tiles are one each: they differ in size).
constexpr std::size_t kNodeGrain = 4096;

/// An open seam end: its key, data, and where it is (tile, fragment end).
struct OpenEnd {
  SeamKey key;
  LPoint q;
  std::uint32_t tile;
  std::uint64_t end;  ///< 2 * global fragment + side
};

struct Partial {
  std::vector<OpenEnd> open;  ///< sorted by key
  std::vector<std::pair<std::uint64_t, std::uint64_t>> matched;
  std::string error;
};

std::string describe(const TileGrid& g, const OpenEnd& e) {
  return fmt::format("the seam point of sites {} and {} on {} = {} (crossing {}, near {:.3f}, {:.3f}) from {}", e.key.a,
                     e.key.b, e.key.axis == 0 ? 'x' : 'y', static_cast<long long>(e.key.coord), e.key.ordinal, e.q.x,
                     e.q.y, tile_name(g, e.tile));
}

/// Records two ends of one seam key as matched, or the disagreement.
bool match(const TileGrid& g, const OpenEnd& x, const OpenEnd& y, Partial& into) {
  if (x.q.x != y.q.x || x.q.y != y.q.y) {
    into.error = fmt::format("{} and {} disagree on its position ({:f}, {:f})", describe(g, x), tile_name(g, y.tile),
                             static_cast<double>(y.q.x), static_cast<double>(y.q.y));
    return false;
  }
  into.matched.push_back({x.end, y.end});
  return true;
}

/// Matches equal keys of two sorted lists: the merge step of the tree.
void join_into(const TileGrid& g, Partial& left, Partial&& right) {
  if (!left.error.empty()) return;
  if (!right.error.empty()) {
    left.error = std::move(right.error);
    return;
  }
  std::vector<OpenEnd> merged;
  merged.reserve(left.open.size() + right.open.size());
  std::size_t i = 0, j = 0;
  while (i < left.open.size() || j < right.open.size()) {
    if (j == right.open.size() || (i < left.open.size() && left.open[i].key < right.open[j].key)) {
      merged.push_back(left.open[i++]);
    } else if (i == left.open.size() || right.open[j].key < left.open[i].key) {
      merged.push_back(right.open[j++]);
    } else if (!match(g, left.open[i++], right.open[j++], left)) {
      return;
    }
  }
  left.open = std::move(merged);
  left.matched.insert(left.matched.end(), right.matched.begin(), right.matched.end());
}

constexpr std::uint32_t kSeam = 0xffffffffu;

/// 1. The nodes: every tile's owned nodes, one after another (form_ecm
/// orders them canonically and refuses duplicates); the tiles' copies are
/// freed.  Returns where each tile's nodes begin.
std::vector<std::uint32_t> gather_nodes(std::vector<TileOutput>& tiles, MaGraph& g) {
  std::vector<std::uint32_t> node_base(tiles.size() + 1, 0);
  std::vector<std::size_t> key_base(tiles.size() + 1, 0);
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    node_base[t + 1] = node_base[t] + static_cast<std::uint32_t>(tiles[t].owned.nodes.size());
    key_base[t + 1] = key_base[t] + tiles[t].owned.key_sites.size();
  }
  g.nodes.resize(node_base.back());
  g.key_sites.resize(key_base.back());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tiles.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      MaGraph& own = tiles[t].owned;
      std::copy(own.key_sites.begin(), own.key_sites.end(),
                g.key_sites.begin() + static_cast<std::ptrdiff_t>(key_base[t]));
      for (std::size_t i = 0; i < own.nodes.size(); ++i) {
        MaNode n = own.nodes[i];
        n.key_offset += static_cast<std::uint32_t>(key_base[t]);
        g.nodes[node_base[t] + i] = n;
      }
      own = {};
    }
  });
  release_free_memory();  // the tiles' copies of the nodes
  return node_base;
}

/// Every tile's fragments, numbered globally tile by tile, and the node each
/// fragment end is at (kSeam for a seam point).  End e of global fragment f
/// is 2 f + e.
struct Fragments {
  const std::vector<TileOutput>& tiles;
  std::vector<std::uint64_t> first;   ///< per tile, its first global fragment
  std::vector<std::uint32_t> node_at;

  explicit Fragments(const std::vector<TileOutput>& all) : tiles(all), first(all.size() + 1, 0) {
    for (std::size_t t = 0; t < tiles.size(); ++t) first[t + 1] = first[t] + tiles[t].fragments.size();
    node_at.assign(2 * count(), kSeam);
  }
  std::uint64_t count() const { return first.back(); }
  /// A global fragment's sites, read from its tile (fragments stay there until the end).
  std::pair<SiteId, SiteId> sites_of(std::uint64_t gf) const {
    const std::size_t t =
        static_cast<std::size_t>(std::upper_bound(first.begin(), first.end(), gf) - first.begin()) - 1;
    const Fragment& fr = tiles[t].fragments[gf - first[t]];
    return {fr.a, fr.b};
  }
  bool direct(std::uint64_t f) const {
    return node_at[2 * f] != kSeam && node_at[2 * f + 1] != kSeam && node_at[2 * f] != node_at[2 * f + 1];
  }
};

/// 2. Fragment ends at nodes.  Ends at a node another tile owns (on the
/// closed boundary of the core) are looked up among all nodes; returns how
/// many there were in `foreign_ends`.
Status resolve_ends(const TileGrid& grid, const MaGraph& g, const std::vector<std::uint32_t>& node_base,
                    Fragments& fr, std::uint64_t& foreign_ends) {
  const std::vector<TileOutput>& tiles = fr.tiles;
  struct Foreign {
    std::uint32_t tile, ref;
    std::uint64_t end;
  };
  std::vector<Foreign> foreign;
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    const TileOutput& tile = tiles[t];
    for (std::size_t f = 0; f < tile.fragments.size(); ++f) {
      const Fragment& frag = tile.fragments[f];
      const std::uint64_t gf = fr.first[t] + f;
      for (int side = 0; side < 2; ++side) {
        if (frag.end[side].kind == FragmentEnd::owned) fr.node_at[2 * gf + side] = node_base[t] + frag.end[side].index;
        else if (frag.end[side].kind == FragmentEnd::ref)
          foreign.push_back({static_cast<std::uint32_t>(t), frag.end[side].index, 2 * gf + side});
      }
    }
  }
  foreign_ends = foreign.size();
  if (foreign.empty()) return {};
  auto key_less = [](const MaNode& x, const MaGraph& gx, const MaNode& y, const MaGraph& gy) {
    const auto kx = gx.key(x), ky = gy.key(y);
    if (!std::equal(kx.begin(), kx.end(), ky.begin(), ky.end()))
      return std::lexicographical_compare(kx.begin(), kx.end(), ky.begin(), ky.end());
    if (x.q.x != y.q.x) return x.q.x < y.q.x;
    return x.q.y < y.q.y;
  };
  // Few ends point at another tile's node: hash them by position, then
  // look every owned node up among them (in parallel).
  struct PosHash {
    std::size_t operator()(const std::pair<double, double>& p) const {
      return std::hash<double>()(p.first) * 0x9E3779B97F4A7C15ULL ^ std::hash<double>()(p.second);
    }
  };
  std::unordered_multimap<std::pair<double, double>, std::uint32_t, PosHash> by_position;
  by_position.reserve(foreign.size());
  for (std::uint32_t i = 0; i < foreign.size(); ++i) {
    const MaNode& ref = tiles[foreign[i].tile].refs.nodes[foreign[i].ref];
    by_position.emplace(std::make_pair(static_cast<double>(ref.q.x), static_cast<double>(ref.q.y)), i);
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, g.nodes.size(), kNodeGrain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t n = r.begin(); n != r.end(); ++n) {
                        const MaNode& node = g.nodes[n];
                        const auto [lo, hi] =
                            by_position.equal_range({static_cast<double>(node.q.x), static_cast<double>(node.q.y)});
                        for (auto it = lo; it != hi; ++it) {
                          const Foreign& fe = foreign[it->second];
                          const MaGraph& refs = tiles[fe.tile].refs;
                          const MaNode& ref = refs.nodes[fe.ref];
                          if (!key_less(ref, refs, node, g) && !key_less(node, g, ref, refs))
                            fr.node_at[fe.end] = static_cast<std::uint32_t>(n);
                        }
                      }
                    });
  for (const Foreign& fe : foreign)
    if (fr.node_at[fe.end] == kSeam) {
      const MaNode& ref = tiles[fe.tile].refs.nodes[fe.ref];
      return Status::internal(fmt::format(
          "merge: {} has a piece of sites {} and {} ending at a node at ({:f}, {:f}) of {} sites that no tile owns",
          tile_name(grid, tiles[fe.tile].id), fr.sites_of(fe.end / 2).first, fr.sites_of(fe.end / 2).second,
          static_cast<double>(ref.q.x), static_cast<double>(ref.q.y), ref.key_count));
    }
  return {};
}

/// 3. Seam points matched up the tree (Morton order): every seam end and
/// its partner, both ways, sorted; the count of seam points in `seam_points`.
Status match_seams(const TileGrid& grid, const Fragments& fr,
                   std::vector<std::pair<std::uint64_t, std::uint64_t>>& partner, std::uint64_t& seam_points) {
  const std::vector<TileOutput>& tiles = fr.tiles;
  std::vector<std::uint32_t> morton = grid.morton_order();
  Partial root = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, morton.size(), 1), Partial{},
      [&](const tbb::blocked_range<std::size_t>& r, Partial acc) {
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
          const TileOutput& tile = tiles[morton[k]];
          Partial leaf;
          const std::uint64_t base = fr.first[morton[k]];
          for (std::size_t f = 0; f < tile.fragments.size(); ++f)
            for (int side = 0; side < 2; ++side)
              if (tile.fragments[f].end[side].kind == FragmentEnd::seam) {
                const SeamPoint& s = tile.seams[tile.fragments[f].end[side].index];
                leaf.open.push_back({s.key, s.q, tile.id, 2 * (base + f) + side});
              }
          std::sort(leaf.open.begin(), leaf.open.end(),
                    [](const OpenEnd& x, const OpenEnd& y) { return x.key < y.key; });
          // A tile may hold both ends of a seam point (a piece touching its core's boundary).
          Partial self;
          for (std::size_t i = 0; i < leaf.open.size(); ++i) {
            if (i + 1 < leaf.open.size() && leaf.open[i].key == leaf.open[i + 1].key) {
              if (!match(grid, leaf.open[i], leaf.open[i + 1], self)) break;
              ++i;
            } else {
              self.open.push_back(leaf.open[i]);
            }
          }
          join_into(grid, acc, std::move(self));
        }
        return acc;
      },
      [&](Partial a, Partial b) {
        join_into(grid, a, std::move(b));
        return a;
      });
  if (!root.error.empty()) return Status::internal("merge: " + root.error);
  if (!root.open.empty()) return Status::internal("merge: " + describe(grid, root.open.front()) + " has no partner");
  seam_points = root.matched.size();
  partner.reserve(2 * root.matched.size());
  for (const auto& [x, y] : root.matched) {
    partner.push_back({x, y});
    partner.push_back({y, x});
  }
  root = {};
  tbb::parallel_sort(partner.begin(), partner.end());
  return {};
}

/// 4a. A fragment between two nodes is one piece (most are: in parallel, per
/// tile, in tile order).
void direct_pieces(const Fragments& fr, MaGraph& g) {
  const std::vector<TileOutput>& tiles = fr.tiles;
  std::vector<std::uint64_t> count(tiles.size() + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tiles.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t)
      for (std::uint64_t f = fr.first[t]; f < fr.first[t + 1]; ++f) count[t + 1] += fr.direct(f);
  });
  for (std::size_t t = 0; t < tiles.size(); ++t) count[t + 1] += count[t];
  g.pieces.resize(count.back());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tiles.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      std::uint64_t at = count[t];
      for (std::uint64_t f = fr.first[t]; f < fr.first[t + 1]; ++f)
        if (fr.direct(f)) {
          const Fragment& frag = tiles[t].fragments[f - fr.first[t]];
          g.pieces[at++] = {fr.node_at[2 * f], fr.node_at[2 * f + 1], frag.a, frag.b};
        }
    }
  });
}

/// 4b. Chains of fragments through seam points, from a node to a node, are
/// the other pieces (src/tile_part.h join_fragments).
Status chained_pieces(const Fragments& fr, const std::vector<std::pair<std::uint64_t, std::uint64_t>>& partner,
                      MaGraph& g) {
  auto partner_of = [&](std::uint64_t end) {
    auto it = std::lower_bound(partner.begin(), partner.end(), std::make_pair(end, std::uint64_t{0}));
    return it != partner.end() && it->first == end ? it->second : kNoEnd;
  };
  auto node_of = [&](std::uint64_t end) -> std::uint64_t {
    return fr.node_at[end] == kSeam ? kNoEnd : fr.node_at[end];
  };
  Status s = join_fragments(
      fr.count(), node_of, partner_of, [&](std::uint64_t f) { return fr.sites_of(f); },
      /*direct=*/false, g.pieces);
  if (!s.ok()) return Status::internal("merge: " + s.message());
  return {};
}

}  // namespace

Status merge_tiles(const TileGrid& grid, std::vector<TileOutput>& tiles, MaGraph& out, MergeStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  MergeStats st;
  MaGraph g;
  const std::vector<std::uint32_t> node_base = gather_nodes(tiles, g);
  Fragments fr(tiles);
  st.fragments = fr.count();
  TECM_RETURN_IF_ERROR(resolve_ends(grid, g, node_base, fr, st.foreign_ends));
  std::vector<std::pair<std::uint64_t, std::uint64_t>> partner;
  TECM_RETURN_IF_ERROR(match_seams(grid, fr, partner, st.seam_points));
  direct_pieces(fr, g);
  TECM_RETURN_IF_ERROR(chained_pieces(fr, partner, g));
  st.pieces = g.pieces.size();
  for (TileOutput& t : tiles) {
    t.refs = {};
    t.seams = {};
    t.fragments = {};
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (stats) *stats = st;
  out = std::move(g);
  return {};
}

}  // namespace tecm
