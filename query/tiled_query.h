// Queries on a tile-major file read tile by tile (DESIGN.md §11): the
// obstacles are resident, the ECM's tiles are read as a search reaches them
// and kept in a cache of bounded size.  Internal to query/; EcmQuery is the
// interface.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "tiled_ecm/query/ecm_query.h"
#include "tiled_ecm/src/status.h"

namespace tecm::query_detail {

class TiledEngine {
 public:
  static Status open(const std::string& path, std::uint64_t cache_bytes, std::unique_ptr<TiledEngine>& out);
  ~TiledEngine();

  const EcmFile& file() const;
  Nearest nearest(Vec2 p) const;
  Route route(Vec2 start, Vec2 goal, double radius) const;
  TileCacheStats cache_stats() const;

 private:
  TiledEngine();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tecm::query_detail
