// The site index: a uniform grid of cells, each listing the segments that pass
// through it and the isolated points in it, to gather every site that meets a
// tile's window, unclipped (DESIGN.md §3).  Built once, read by all tiles.
//
// It also answers what sparse tiles ask (docs/TILING.md "Sparse tiles"): the
// distance to the nearest site, by a best-first search over a pyramid of
// occupied blocks (a few steps however far the nearest site is), and whether
// a point is in free space, exactly, from the first segment a ray meets.
#pragma once

#include <cstdint>
#include <vector>

#include "tiled_ecm/src/diagram.h"
#include "tiled_ecm/src/kernel/node_geometry.h"
#include "tiled_ecm/src/sites.h"
#include "tiled_ecm/tiler/tile_grid.h"

namespace tecm {

class SiteIndex {
 public:
  /// Cells of side `cell` grid units over the sites' bounding box.
  SiteIndex(const Sites& sites, std::int64_t cell);

  /// The sites meeting the closed box w: segments that intersect it (an exact
  /// test) and isolated points in it, each once, in increasing index order.
  TileInput gather(const IBox& w) const;

  /// Whether some site meets the closed box w (the exact test of gather).
  bool meets(const IBox& w) const;

  /// The distance from q to the nearest site, grid units (long double: within
  /// rounding of the exact value); infinity without sites.
  long double nearest_distance(const LPoint& q) const;

  /// Whether the point (x, y + 1/2) lies in free space, exactly.  A ray from
  /// it along +x meets the segments in an order that integer arithmetic
  /// decides (no vertex lies on it: vertices have integer y); the first one
  /// says: free on both sides (a thin wall), or free on its left when it runs
  /// upwards.  No segment at all: outside every ring, not free.
  bool free_at(std::int64_t x, std::int64_t y) const;

  /// The bounding box of every site.
  const IBox& bounds() const { return bounds_; }

 private:
  std::int64_t cell_x(std::int64_t x) const;
  std::int64_t cell_y(std::int64_t y) const;
  bool cell_empty(std::size_t c) const {
    return seg_offset_[c] == seg_offset_[c + 1] && pt_offset_[c] == pt_offset_[c + 1];
  }
  void build_pyramid();
  /// Calls visit(cell) for the cells meeting w's cell range that list a
  /// site, until one returns true; whether one did.
  template <typename Visit>
  bool for_cells_in(const IBox& w, Visit&& visit) const;

  const Sites& sites_;
  IBox bounds_;
  std::int64_t cell_;
  std::int64_t nx_ = 1, ny_ = 1;
  std::vector<std::uint64_t> seg_offset_, pt_offset_;
  std::vector<std::uint32_t> seg_cells_, pt_cells_;
  /// Level L holds a block of 2^L x 2^L cells per entry: whether any cell in
  /// it lists a site.  Level 0 is the cells; the last level has one block.
  struct Level {
    std::int64_t nx = 1, ny = 1;
    std::vector<std::uint8_t> occupied;
  };
  std::vector<Level> pyramid_;
};

/// The bounding box of every site (a zero box for no sites).
IBox site_bounds(const Sites& sites);

/// Whether the closed segment a-b meets the closed box (exact).
bool segment_meets_box(const IPoint& a, const IPoint& b, const IBox& box);

}  // namespace tecm
