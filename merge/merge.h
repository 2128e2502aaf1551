// The divide-and-conquer merge (DESIGN.md §3): tiles' clipped outputs are
// joined pairwise up a tree (a TBB parallel reduction over the tiles in
// Morton order, so that neighbours meet low in the tree).  At each join the
// seam points the two halves share are matched and disappear; equal keys
// must carry bitwise equal data, else the run fails naming the tile pair and
// the key.  After the root no seam point may be left.  Then fragments chained
// through their seam points become the pieces of the whole scene's MA graph,
// whose nodes are the tiles' owned nodes; form_ecm (src/medial_axis.h) makes
// the ECM from it, exactly as for a single tile.
#pragma once

#include <cstdint>
#include <vector>

#include "tiled_ecm/src/medial_axis.h"
#include "tiled_ecm/src/status.h"
#include "tiled_ecm/tiler/tile_build.h"

namespace tecm {

struct MergeStats {
  std::uint64_t seam_points = 0;  ///< matched pairs
  std::uint64_t fragments = 0;
  std::uint64_t foreign_ends = 0;  ///< fragment ends at a node another tile owns
  std::uint64_t pieces = 0;
  double seconds = 0;
};

/// Consumes the tiles' outputs (in tile id order).
Status merge_tiles(const TileGrid& grid, std::vector<TileOutput>& tiles, MaGraph& out, MergeStats* stats = nullptr);

}  // namespace tecm
