// --tile auto (docs/TILING.md "Choosing the tile size"): the tile side, a
// power of two in grid steps, from the scene's sites and the thread count.
//
//  - Below a scene size where tiling does not pay (measured: the curve of
//    time per site against sites per tile in docs/TILING.md), one tile.
//  - Otherwise about kTargetSites sites per occupied tile, the flat bottom of
//    that curve; a smaller scene gets just enough tiles to keep every thread
//    busy (kTilesPerThread each), never fewer than kLeastSites sites a tile;
//    and never so small that the bounding box has more than
//    kBoxTilesPerOccupied tiles per occupied one.
//  - Past kTargetSites x kMostTiles sites (about 6M), about kMostTiles
//    occupied tiles: the aim grows with the scene.  At 20M sites (gen huge
//    10M, 2 threads) tiles of about 12,800 sites took 18% more CPU than tiles
//    of about 50,000 (the Voronoi phase 295 s against 249 s, the merge of
//    twice the seam points 15.6 s against 10.5 s), while at 2M sites the two
//    sizes cost the same.
//
// Occupied tiles are counted, not assumed: a star spanning millions of units
// with a few hundred vertices, or a city beside a sea, puts its sites in few
// of its bounding box's tiles.
#pragma once

#include <cstdint>
#include <string>

#include "tiled_ecm/src/sites.h"

namespace tecm {

struct AutoTile {
  static constexpr std::uint64_t kTargetSites = 12000;
  static constexpr std::uint64_t kLeastSites = 2000;
  static constexpr std::uint64_t kTilesPerThread = 4;
  /// At most this many tiles of the bounding box per occupied tile.
  static constexpr std::uint64_t kBoxTilesPerOccupied = 64;
  /// One tile below this many sites with one thread, and with more.
  static constexpr std::uint64_t kSingleBelowOneThread = 100000;
  static constexpr std::uint64_t kSingleBelow = 10000;
  /// Past kTargetSites times this many sites, the aim is sites / kMostTiles.
  static constexpr std::uint64_t kMostTiles = 512;

  std::int64_t steps = 0;      ///< the tile side in grid steps; 0: one tile
  std::uint64_t sites = 0;     ///< the scene's sites
  std::uint64_t occupied = 1;  ///< tiles holding a site end or point
  std::uint64_t wanted = 1;    ///< sites per occupied tile aimed at
  std::string reason;          ///< why, in words (the summary's line)
};

/// The sites per occupied tile aimed at for a scene of `sites` sites on
/// `threads` threads (above the one-tile threshold).
std::uint64_t auto_tile_aim(std::uint64_t sites, int threads);

/// The automatic tile size of `sites` built with `threads` worker threads.
AutoTile choose_auto_tile(const Sites& sites, int threads);

/// Tiles of side `steps` (grid steps) that hold a site's point, over the
/// sites' bounding box.
std::uint64_t occupied_tiles(const Sites& sites, std::int64_t steps);

}  // namespace tecm
