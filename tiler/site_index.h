// The site index: a uniform grid of cells, each listing the segments that pass
// through it and the isolated points in it, to gather every site that meets a
// tile's window, unclipped (DESIGN.md §3).  Built once, read by all tiles.
#pragma once

#include <cstdint>
#include <vector>

#include "src/diagram.h"
#include "src/sites.h"
#include "tiler/tile_grid.h"

namespace tecm {

class SiteIndex {
 public:
  /// Cells of side `cell` grid units over the sites' bounding box.
  SiteIndex(const Sites& sites, std::int64_t cell);

  /// The sites meeting the closed box w: segments that intersect it (an exact
  /// test) and isolated points in it, each once, in increasing index order.
  TileInput gather(const IBox& w) const;

  /// The bounding box of every site.
  const IBox& bounds() const { return bounds_; }

 private:
  std::int64_t cell_x(std::int64_t x) const;
  std::int64_t cell_y(std::int64_t y) const;

  const Sites& sites_;
  IBox bounds_;
  std::int64_t cell_;
  std::int64_t nx_ = 1, ny_ = 1;
  std::vector<std::uint64_t> seg_offset_, pt_offset_;
  std::vector<std::uint32_t> seg_cells_, pt_cells_;
};

/// The bounding box of every site (a zero box for no sites).
IBox site_bounds(const Sites& sites);

/// Whether the closed segment a-b meets the closed box (exact).
bool segment_meets_box(const IPoint& a, const IPoint& b, const IBox& box);

}  // namespace tecm
