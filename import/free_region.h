// Free space given as a region, written as .pri primitives (docs/IMPORT.md).
//
// The importers meet scenes whose walkable area is drawn, not their
// obstacles: an OBJ level's floor triangles, a GIS layer of free-space
// polygons.  FreeRegion collects that area as rings on the scene's integer
// grid (the grid the build will snap to, src/grid.h), minus areas that block
// it, plus thin walls, and emits the scene the .pri format says it is: a
// boundary (the free area's box), one obstacle filling that box with a hole
// for every outer ring of the free area, an obstacle for every hole of it, and
// the walls that lie in it.  The union and differences are exact
// (src/region.h); built from those primitives, the ECM is that of the region.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/grid.h"
#include "tiled_ecm/src/region.h"
#include "tiled_ecm/src/scene.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

struct FreeRegionCounts {
  std::uint64_t outer_rings = 0;  ///< free area's components (holes of the box obstacle)
  std::uint64_t inner_rings = 0;  ///< obstacles inside the free area
  std::uint64_t walls = 0;        ///< wall pieces in the free area
};

class FreeRegion {
 public:
  /// `grid` is the build's grid for a scene whose box is `free_box`, the box
  /// of every free ring to come.
  FreeRegion(const GridSpec& grid, const Bbox& free_box);

  /// Adds a ring (world coordinates) to the free area; `hole` winds it the
  /// other way: a hole of the polygon that the previous rings drew.
  void add_free_ring(std::span<const Vec2> ring, bool hole = false);
  /// Takes what a ring covers out of the free area; a ring that covers
  /// nothing on the grid (a vertical face seen from above) is walls along
  /// its edges instead.  Clipped to a margin around the free box first, so
  /// that a far corner never leaves the grid's integers.
  void add_blocking_ring(std::span<const Vec2> ring);
  /// A wall: kept where it lies in the free area (clipped as above).
  void add_wall(Vec2 a, Vec2 b);
  /// Computes the region and sends its primitives to `sink` (lines 0).
  /// Fails when nothing is free.
  Status emit(SceneSink& sink, const std::string& source, FreeRegionCounts& counts) const;

 private:
  /// Snaps a ring into scratch_ (repeats dropped); its twice signed area.
  Int128 snapped(std::span<const Vec2> ring);
  void add_snapped(std::uint8_t channel, bool clockwise);

  Snapper snap_;
  Bbox clip_;  ///< the free box and a margin: what blocks or walls beyond it cannot matter
  std::vector<ChannelEdge> edges_;
  std::vector<IPoint> scratch_;
  std::vector<Vec2> clipped_;
};

/// The boundary of a region (its pieces, the region on their left) chained
/// into closed rings.  Where several pieces leave one vertex, a ring goes on
/// by the first one clockwise from the piece it came in by, so that rings
/// touching at a vertex stay apart.  Exposed for tests.
std::vector<std::vector<IPoint>> chain_rings(std::span<const DirectedEdge> boundary);

}  // namespace tecm
