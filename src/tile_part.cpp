#include "tiled_ecm/src/tile_part.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <tuple>

#include "tiled_ecm/src/bytes.h"

namespace tecm {

void put_nodes(ByteWriter& w, const MaGraph& g) {
  w.put_vector(g.nodes);
  w.put_vector(g.key_sites);
}

bool append_nodes(ByteReader& r, MaGraph& g) {
  std::vector<MaNode> nodes;
  std::vector<SiteId> keys;
  if (!r.get_vector(nodes) || !r.get_vector(keys)) return false;
  for (const MaNode& n : nodes)
    if (n.key_offset > keys.size() || n.key_count > keys.size() - n.key_offset) return false;
  const auto shift = static_cast<std::uint32_t>(g.key_sites.size());
  if (keys.size() > std::numeric_limits<std::uint32_t>::max() - shift) return false;
  g.key_sites.insert(g.key_sites.end(), keys.begin(), keys.end());
  for (MaNode n : nodes) {
    n.key_offset += shift;
    g.nodes.push_back(n);
  }
  return true;
}

namespace detail {
Status sites_change_at_seam(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  return Status::internal(
      fmt::format("a chain of fragments changes sites at a seam (sites {}, {} then {}, {})", a, b, c, d));
}
Status chain_runs_into_itself(std::uint64_t fragment) {
  return Status::internal(fmt::format("a chain of fragments runs into itself at fragment {}", fragment));
}
Status closed_seam_loop(std::uint64_t fragment) {
  return Status::internal(fmt::format("fragment {}: a closed loop of seam points without a node", fragment));
}
}  // namespace detail

bool node_less(const MaGraph& gx, const MaNode& x, const MaGraph& gy, const MaNode& y) {
  const auto kx = gx.key(x), ky = gy.key(y);
  if (!std::equal(kx.begin(), kx.end(), ky.begin(), ky.end()))
    return std::lexicographical_compare(kx.begin(), kx.end(), ky.begin(), ky.end());
  if (x.q.x != y.q.x) return x.q.x < y.q.x;
  return x.q.y < y.q.y;
}

namespace {

/// Sorts a graph's nodes by (key, position), merging equal ones; returns
/// each old node's new index.
std::vector<std::uint32_t> sort_graph_nodes(MaGraph& g) {
  std::vector<std::uint32_t> order(g.nodes.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t i, std::uint32_t j) { return node_less(g, g.nodes[i], g, g.nodes[j]); });
  MaGraph sorted;
  std::vector<std::uint32_t> rank(g.nodes.size(), 0);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const MaNode& n = g.nodes[order[k]];
    const bool same = k > 0 && !node_less(g, g.nodes[order[k - 1]], g, n);
    if (!same) sorted.add_node(g.key(n), n.q);
    rank[order[k]] = static_cast<std::uint32_t>(sorted.nodes.size() - 1);
  }
  g = std::move(sorted);
  return rank;
}

}  // namespace

std::vector<Portal> portals_of(const TilePart& part) {
  std::vector<Portal> out;
  for (std::uint32_t f = 0; f < part.fragments.size(); ++f)
    for (std::uint8_t side = 0; side < 2; ++side) {
      const FragmentEnd& e = part.fragments[f].end[side];
      if (e.kind == FragmentEnd::seam)
        out.push_back({part.seams[e.index].q, f, side, Portal::seam});
      else if (e.kind == FragmentEnd::ref)
        out.push_back({part.refs.nodes[e.index].q, f, side, Portal::node});
    }
  return out;
}

void canonicalize(TilePart& part) {
  // Owned nodes are unique already (one record per node of the tile's graph).
  std::vector<std::uint32_t> degree(part.degree.size());
  {
    std::vector<std::uint32_t> order(part.owned.nodes.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](std::uint32_t i, std::uint32_t j) {
      return node_less(part.owned, part.owned.nodes[i], part.owned, part.owned.nodes[j]);
    });
    for (std::size_t k = 0; k < order.size(); ++k) degree[k] = part.degree[order[k]];
  }
  const std::vector<std::uint32_t> owned_rank = sort_graph_nodes(part.owned);
  part.degree = std::move(degree);
  const std::vector<std::uint32_t> ref_rank = sort_graph_nodes(part.refs);
  // Seam ends compare by (key, position); node ends by their new index.
  struct End {
    FragmentEnd::Kind kind;
    std::uint32_t index;
    SeamKey key;
  };
  auto end_of = [&](const FragmentEnd& e) -> End {
    switch (e.kind) {
      case FragmentEnd::owned:
        return {e.kind, owned_rank[e.index], {}};
      case FragmentEnd::ref:
        return {e.kind, ref_rank[e.index], {}};
      case FragmentEnd::seam:
        break;
    }
    return {e.kind, 0, part.seams[e.index].key};
  };
  auto tie = [](const End& e) { return std::tie(e.kind, e.index, e.key); };
  struct Row {
    End end[2];
    SiteId a, b;
    LPoint q[2];  // seam ends' positions
  };
  std::vector<Row> rows;
  rows.reserve(part.fragments.size());
  for (const Fragment& f : part.fragments) {
    Row r{{end_of(f.end[0]), end_of(f.end[1])}, f.a, f.b, {}};
    for (int s = 0; s < 2; ++s)
      if (f.end[s].kind == FragmentEnd::seam) r.q[s] = part.seams[f.end[s].index].q;
    if (tie(r.end[1]) < tie(r.end[0])) {
      std::swap(r.end[0], r.end[1]);
      std::swap(r.q[0], r.q[1]);
    }
    rows.push_back(r);
  }
  auto row_tie = [&](const Row& r) { return std::make_tuple(tie(r.end[0]), tie(r.end[1]), r.a, r.b); };
  std::sort(rows.begin(), rows.end(), [&](const Row& x, const Row& y) { return row_tie(x) < row_tie(y); });
  rows.erase(
      std::unique(rows.begin(), rows.end(), [&](const Row& x, const Row& y) { return row_tie(x) == row_tie(y); }),
      rows.end());
  part.seams.clear();
  part.fragments.clear();
  for (const Row& r : rows) {
    Fragment f;
    f.a = r.a;
    f.b = r.b;
    for (int s = 0; s < 2; ++s) {
      if (r.end[s].kind == FragmentEnd::seam) {
        f.end[s] = {FragmentEnd::seam, static_cast<std::uint32_t>(part.seams.size())};
        part.seams.push_back({r.end[s].key, r.q[s]});
      } else {
        f.end[s] = {r.end[s].kind, r.end[s].index};
      }
    }
    part.fragments.push_back(f);
  }
}

}  // namespace tecm
