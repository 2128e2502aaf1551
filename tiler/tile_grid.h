// The tile grid (DESIGN.md §3) in integer grid units: square cores of side
// `size` from the sites' lower-left corner, half-open so that every point has
// exactly one owner, and windows (closed boxes) around them.
#pragma once

#include <algorithm>
#include <cstdint>
#include <fmt/format.h>
#include <string>
#include <vector>

#include "tiled_ecm/src/geometry.h"

namespace tecm {

struct TileGrid {
  std::int64_t ox = 0, oy = 0;  ///< lower-left corner of tile (0, 0)
  std::int64_t size = 1;        ///< core side, grid units
  std::uint32_t nx = 1, ny = 1;

  /// A grid of cores of side `size` covering `sites` (x1, y1 included).
  static TileGrid covering(const IBox& sites, std::int64_t size) {
    TileGrid g;
    g.ox = sites.x0;
    g.oy = sites.y0;
    g.size = size;
    g.nx = static_cast<std::uint32_t>((sites.x1 - sites.x0) / size + 1);
    g.ny = static_cast<std::uint32_t>((sites.y1 - sites.y0) / size + 1);
    return g;
  }
  std::uint64_t count() const { return std::uint64_t{nx} * ny; }
  IBox core(std::uint32_t ix, std::uint32_t iy) const {
    return {ox + static_cast<std::int64_t>(ix) * size, oy + static_cast<std::int64_t>(iy) * size,
            ox + static_cast<std::int64_t>(ix + 1) * size, oy + static_cast<std::int64_t>(iy + 1) * size};
  }
  /// Tiles in Morton (Z) order, so that any run of them is compact: the
  /// merge tree joins neighbours first.
  std::vector<std::uint32_t> morton_order() const {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
    keyed.reserve(count());
    for (std::uint32_t iy = 0; iy < ny; ++iy)
      for (std::uint32_t ix = 0; ix < nx; ++ix) keyed.push_back({interleave(ix) | (interleave(iy) << 1), iy * nx + ix});
    std::sort(keyed.begin(), keyed.end());
    std::vector<std::uint32_t> out;
    out.reserve(keyed.size());
    for (const auto& k : keyed) out.push_back(k.second);
    return out;
  }

 private:
  static std::uint64_t interleave(std::uint32_t v) {
    std::uint64_t x = v;
    x = (x | (x << 16)) & 0x0000FFFF0000FFFFull;
    x = (x | (x << 8)) & 0x00FF00FF00FF00FFull;
    x = (x | (x << 4)) & 0x0F0F0F0F0F0F0F0Full;
    x = (x | (x << 2)) & 0x3333333333333333ull;
    x = (x | (x << 1)) & 0x5555555555555555ull;
    return x;
  }
};

/// "tile (ix, iy)" for messages.
inline std::string tile_name(const TileGrid& g, std::uint32_t id) {
  return fmt::format("tile ({}, {})", id % g.nx, id / g.nx);
}

}  // namespace tecm
