#include "tiled_ecm/merge/portals.h"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

#include "tiled_ecm/src/bytes.h"

namespace tecm {

void PortalMerge::add(std::uint32_t id, const IBox& core, const TilePart& part) {
  std::vector<Portal> portals = portals_of(part);
  for (std::uint32_t k = 0; k < portals.size(); ++k) {
    const Fragment& f = part.fragments[portals[k].fragment];
    const FragmentEnd& e = f.end[portals[k].side];
    if (portals[k].kind == Portal::seam) {
      seam_ends_.push_back({part.seams[e.index].key, id, k});
    } else {
      const MaNode& n = part.refs.nodes[e.index];
      ref_nodes_.add_node(part.refs.key(n), n.q);
      refs_.push_back({id, k});
    }
  }
  portals_[id] = std::move(portals);
  // A node another tile can end a fragment at lies on that tile's closed
  // core boundary, so on this core's lower or left line (where that is a seam).
  const std::uint32_t ix = id % grid_.nx, iy = id / grid_.nx;
  for (std::uint32_t i = 0; i < part.owned.nodes.size(); ++i) {
    const MaNode& n = part.owned.nodes[i];
    if ((ix > 0 && n.q.x == static_cast<long double>(core.x0)) ||
        (iy > 0 && n.q.y == static_cast<long double>(core.y0))) {
      seam_nodes_.add_node(part.owned.key(n), n.q);
      owners_.push_back({id, i});
    }
  }
}

std::string PortalMerge::pack() const {
  ByteWriter w;
  w.put<std::uint64_t>(grid_.count());
  std::uint64_t tiles = 0;
  for (const std::vector<Portal>& p : portals_) tiles += !p.empty();
  w.put(tiles);
  for (std::uint32_t id = 0; id < portals_.size(); ++id) {
    if (portals_[id].empty()) continue;
    w.put(id);
    w.put_vector(portals_[id]);
  }
  w.put_vector(seam_ends_);
  put_nodes(w, ref_nodes_);
  w.put_vector(refs_);
  put_nodes(w, seam_nodes_);
  w.put_vector(owners_);
  return std::move(w.bytes());
}

Status PortalMerge::unpack(std::string_view bytes) {
  ByteReader r(bytes);
  std::uint64_t count = 0, tiles = 0;
  if (!r.get(count) || count != grid_.count() || !r.get(tiles) || tiles > count)
    return Status::internal("merge: packed portals of another tile grid");
  for (std::uint64_t k = 0; k < tiles; ++k) {
    std::uint32_t id = 0;
    std::vector<Portal> portals;
    if (!r.get(id) || id >= count || !r.get_vector(portals)) return Status::internal("merge: damaged packed portals");
    if (!portals_[id].empty()) return Status::internal(fmt::format("merge: {} packed twice", tile_name(grid_, id)));
    portals_[id] = std::move(portals);
  }
  std::vector<SeamEnd> seam_ends;
  std::vector<NodeEnd> refs, owners;
  const std::size_t ref_nodes = ref_nodes_.nodes.size(), seam_nodes = seam_nodes_.nodes.size();
  if (!r.get_vector(seam_ends) || !append_nodes(r, ref_nodes_) || !r.get_vector(refs) ||
      !append_nodes(r, seam_nodes_) || !r.get_vector(owners) || !r.done() ||
      refs.size() != ref_nodes_.nodes.size() - ref_nodes || owners.size() != seam_nodes_.nodes.size() - seam_nodes)
    return Status::internal("merge: damaged packed portals");
  // Every record must name a portal (or owned node) of a tile it came with.
  for (const SeamEnd& e : seam_ends)
    if (e.tile >= count || e.portal >= portals_[e.tile].size())
      return Status::internal("merge: packed seam end of no portal");
  for (const NodeEnd& e : refs)
    if (e.tile >= count || e.index >= portals_[e.tile].size())
      return Status::internal("merge: packed node end of no portal");
  for (const NodeEnd& e : owners)
    if (e.tile >= count) return Status::internal("merge: packed seam node of no tile");
  seam_ends_.insert(seam_ends_.end(), seam_ends.begin(), seam_ends.end());
  refs_.insert(refs_.end(), refs.begin(), refs.end());
  owners_.insert(owners_.end(), owners.begin(), owners.end());
  return {};
}

Status PortalMerge::finish() {
  // Seam points: every key twice, at the same position.
  std::sort(seam_ends_.begin(), seam_ends_.end(), [](const SeamEnd& x, const SeamEnd& y) {
    return std::tie(x.key, x.tile, x.portal) < std::tie(y.key, y.tile, y.portal);
  });
  auto describe = [&](const SeamEnd& e) {
    const Portal& p = portals_[e.tile][e.portal];
    return fmt::format("the seam point of sites {} and {} on {} = {} (crossing {}, near {:.3f}, {:.3f}) from {}",
                       e.key.a, e.key.b, e.key.axis == 0 ? 'x' : 'y', static_cast<long long>(e.key.coord),
                       e.key.ordinal, static_cast<double>(p.q.x), static_cast<double>(p.q.y), tile_name(grid_, e.tile));
  };
  for (std::size_t i = 0; i < seam_ends_.size(); i += 2) {
    const SeamEnd& x = seam_ends_[i];
    if (i + 1 == seam_ends_.size() || !(seam_ends_[i + 1].key == x.key))
      return Status::internal("merge: " + describe(x) + " has no partner");
    if (i + 2 < seam_ends_.size() && seam_ends_[i + 2].key == x.key)
      return Status::internal("merge: " + describe(x) + " has more than one partner");
    const SeamEnd& y = seam_ends_[i + 1];
    Portal &px = portals_[x.tile][x.portal], &py = portals_[y.tile][y.portal];
    if (px.q.x != py.q.x || px.q.y != py.q.y)
      return Status::internal(fmt::format("merge: {} and {} disagree on its position ({:f}, {:f})", describe(x),
                                          tile_name(grid_, y.tile), static_cast<double>(py.q.x),
                                          static_cast<double>(py.q.y)));
    px.link_tile = y.tile;
    px.link_index = y.portal;
    py.link_tile = x.tile;
    py.link_index = x.portal;
    ++seam_points_;
  }
  seam_ends_ = {};
  // Node portals: the node of the same key and position another tile owns.
  std::vector<std::uint32_t> owners(owners_.size());
  std::iota(owners.begin(), owners.end(), 0u);
  auto less = [&](const MaGraph& ga, std::uint32_t a, const MaGraph& gb, std::uint32_t b) {
    return node_less(ga, ga.nodes[a], gb, gb.nodes[b]);
  };
  std::sort(owners.begin(), owners.end(),
            [&](std::uint32_t a, std::uint32_t b) { return less(seam_nodes_, a, seam_nodes_, b); });
  for (std::uint32_t r = 0; r < refs_.size(); ++r) {
    const auto it = std::lower_bound(owners.begin(), owners.end(), r, [&](std::uint32_t o, std::uint32_t ref) {
      return less(seam_nodes_, o, ref_nodes_, ref);
    });
    Portal& p = portals_[refs_[r].tile][refs_[r].index];
    if (it == owners.end() || less(ref_nodes_, r, seam_nodes_, *it)) {
      const MaNode& n = ref_nodes_.nodes[r];
      return Status::internal(fmt::format(
          "merge: {} has a piece ending at a node at ({:f}, {:f}) of {} sites that no tile owns",
          tile_name(grid_, refs_[r].tile), static_cast<double>(n.q.x), static_cast<double>(n.q.y), n.key_count));
    }
    p.link_tile = owners_[*it].tile;
    p.link_index = owners_[*it].index;
    ++node_links_;
  }
  ref_nodes_ = {};
  seam_nodes_ = {};
  refs_ = {};
  owners_ = {};
  return {};
}

}  // namespace tecm
