// The streaming merge (DESIGN.md §10): what a tile-major build keeps of each
// tile once the tile is written, and the links it writes at the end.  A
// finished tile hands over its portals (src/tile_part.h) and the nodes on its
// lower and left seams (the only nodes another tile's fragments can end at);
// the tile's part itself can then be written and freed.  finish() matches
// every seam portal with the one other portal of its key (positions must be
// bitwise equal) and every node portal with the node another tile owns, and
// fills the links.  Memory: one record per portal and per seam node.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tiled_ecm/src/status.h"
#include "tiled_ecm/src/tile_part.h"
#include "tiled_ecm/tiler/tile_grid.h"

namespace tecm {

class PortalMerge {
 public:
  explicit PortalMerge(const TileGrid& grid) : grid_(grid), portals_(grid.count()) {}

  /// Takes tile `id`'s portals and seam nodes from its part (core: its core).
  void add(std::uint32_t id, const IBox& core, const TilePart& part);
  /// Matches everything added; a portal without its partner is an internal
  /// error naming the tile and the sites.
  Status finish();

  /// The records of every tile added (before finish()), as bytes: a
  /// distributed build's ranks send theirs up the merge tree (DESIGN.md §14).
  std::string pack() const;
  /// Adds what another PortalMerge of the same grid packed (tiles not added
  /// here); damaged or mismatched bytes are an internal error.
  Status unpack(std::string_view bytes);

  /// Tile `id`'s portals in order, linked after finish().
  const std::vector<Portal>& portals(std::uint32_t id) const { return portals_[id]; }
  std::uint64_t seam_points() const { return seam_points_; }
  std::uint64_t node_links() const { return node_links_; }

 private:
  struct SeamEnd {
    SeamKey key;
    std::uint32_t tile, portal;
  };
  struct NodeEnd {
    std::uint32_t tile, index;  ///< a ref: its portal; a seam node: its owned index
  };
  TileGrid grid_;
  std::vector<std::vector<Portal>> portals_;
  std::vector<SeamEnd> seam_ends_;
  MaGraph ref_nodes_, seam_nodes_;  ///< keys and positions, matched by finish()
  std::vector<NodeEnd> refs_, owners_;
  std::uint64_t seam_points_ = 0, node_links_ = 0;
};

}  // namespace tecm
