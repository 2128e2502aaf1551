#include "tiled_ecm/tiler/auto_tile.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <unordered_set>

#include "tiled_ecm/tiler/site_index.h"

namespace tecm {

std::uint64_t occupied_tiles(const Sites& sites, std::int64_t steps) {
  const IBox b = site_bounds(sites);
  std::unordered_set<std::uint64_t> cells;
  std::uint64_t last = ~std::uint64_t{0};
  for (const IPoint& p : sites.points) {  // sorted by x: neighbours mostly share a tile
    const std::uint64_t key =
        static_cast<std::uint64_t>((p.x - b.x0) / steps) << 32 | static_cast<std::uint64_t>((p.y - b.y0) / steps);
    if (key != last) cells.insert(key);
    last = key;
  }
  return std::max<std::uint64_t>(1, cells.size());
}

std::uint64_t auto_tile_aim(std::uint64_t sites, int threads) {
  const std::uint64_t t = static_cast<std::uint64_t>(std::max(threads, 1));
  // Enough tiles for every thread, but no smaller than kLeastSites each; and
  // for the largest scenes no more than about kMostTiles.
  const std::uint64_t aim =
      std::clamp<std::uint64_t>(sites / (AutoTile::kTilesPerThread * t), AutoTile::kLeastSites, AutoTile::kTargetSites);
  return std::max(aim, sites / AutoTile::kMostTiles);
}

AutoTile choose_auto_tile(const Sites& sites, int threads) {
  AutoTile a;
  a.sites = sites.points.size() + sites.segments.size();
  const std::uint64_t t = static_cast<std::uint64_t>(std::max(threads, 1));
  const std::uint64_t single_below = t == 1 ? AutoTile::kSingleBelowOneThread : AutoTile::kSingleBelow;
  if (a.sites < single_below) {
    a.reason = fmt::format("one tile: {} sites, below the {} at which tiling pays with {} thread{}", a.sites,
                           single_below, t, t == 1 ? "" : "s");
    return a;
  }
  a.wanted = auto_tile_aim(a.sites, threads);
  const IBox b = site_bounds(sites);
  const std::int64_t span = std::max<std::int64_t>({b.x1 - b.x0, b.y1 - b.y0, 1});
  // From the bounding box's density, then down or up a power of two at a
  // time on the occupied tiles (their sites per tile grow with the side) to
  // the side whose sites per occupied tile are nearest the aim (in log).
  const double area = static_cast<double>(b.x1 - b.x0 + 1) * static_cast<double>(b.y1 - b.y0 + 1);
  const double guess = std::sqrt(area * static_cast<double>(a.wanted) / static_cast<double>(a.sites));
  const int top = static_cast<int>(std::ceil(std::log2(static_cast<double>(span)))) + 1;  // one tile holds all
  int k = std::clamp(static_cast<int>(std::lround(std::log2(std::max(guess, 1.0)))), 0, top);
  std::map<int, double> seen;
  auto per_tile = [&](int level) {
    auto [it, fresh] = seen.try_emplace(level, 0.0);
    if (fresh)
      it->second = static_cast<double>(a.sites) / static_cast<double>(occupied_tiles(sites, std::int64_t{1} << level));
    return it->second;
  };
  const double aim = static_cast<double>(a.wanted);
  while (k > 0 && per_tile(k) > aim) --k;
  while (k < top && per_tile(k + 1) <= aim) ++k;
  if (k < top && per_tile(k) < aim && std::log(per_tile(k + 1) / aim) < std::log(aim / per_tile(k))) ++k;
  // Sites far apart leave most of the box's tiles empty: never so many that
  // the empty ones are the work (a few per occupied tile at most).
  auto box_tiles = [&](int level) {
    const std::int64_t side = std::int64_t{1} << level;
    return static_cast<double>((b.x1 - b.x0) / side + 1) * static_cast<double>((b.y1 - b.y0) / side + 1);
  };
  while (k < top && box_tiles(k) > static_cast<double>(AutoTile::kBoxTilesPerOccupied) *
                                       (static_cast<double>(a.sites) / per_tile(k)))
    ++k;
  a.steps = std::int64_t{1} << k;
  a.occupied = occupied_tiles(sites, a.steps);
  if (a.steps > span || a.occupied < 2) {
    a.steps = 0;
    a.occupied = 1;
    a.reason =
        fmt::format("one tile: {} sites fill one tile of the size that gives about {} a tile", a.sites, a.wanted);
    return a;
  }
  a.reason = fmt::format(
      "2^{} grid steps, about {:.0f} sites in each of {} occupied tile{} (aiming at {} with {} "
      "thread{})",
      k, static_cast<double>(a.sites) / static_cast<double>(a.occupied), a.occupied, a.occupied == 1 ? "" : "s",
      a.wanted, t, t == 1 ? "" : "s");
  return a;
}

}  // namespace tecm
