// The finality rule (DESIGN.md §3): a tile's diagram equals the whole scene's
// in F ∩ core when the clearance disk D(q) lies strictly inside the window W
// for every Voronoi vertex in F ∩ core, every crossing of a diagram edge in F
// with the core's boundary, and every core corner in F.
//
// Nodes are checked in the core grown by one grid step, so that the nodes a
// neighbour refers to across a seam are final too.  Infinite edges are rays
// of a line bisector; the direction away from their finite vertex is the one
// along which that vertex's other sites are farther.
#pragma once

#include <cstdint>

#include "tiled_ecm/src/diagram.h"
#include "tiled_ecm/src/kernel/kernel.h"
#include "tiled_ecm/src/medial_axis.h"
#include "tiled_ecm/tiler/tile_grid.h"

namespace tecm {

struct FinalityReport {
  bool final = true;
  std::uint64_t checked = 0;   ///< disks looked at
  std::uint64_t failed = 0;    ///< disks that reach W's boundary or beyond
  bool unbounded = false;      ///< a core corner with no site at all in the window
  /// How far the checked disks reach past the core (grid units): the least
  /// halo this tile needed.
  long double reach = 0;
  /// The bounding box of the failed disks (grid units), to grow W over.
  long double need_x0 = 0, need_y0 = 0, need_x1 = 0, need_y1 = 0;
};

FinalityReport check_finality(const FreeSides& free_sides, const TileInput& input, const Diagram& diagram,
                              const DiagramPlacement& placement, const IBox& core, const IBox& window);

}  // namespace tecm
