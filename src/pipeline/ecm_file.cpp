#include "tiled_ecm/src/pipeline/ecm_file.h"

namespace tecm {
namespace {

/// Everything but the ECM (and, with `obstacles` false, but the obstacle arrays).
EcmFile file_without_ecm(const BuildResult& r, const EcmFileSource& source, bool obstacles = true) {
  EcmFile file;
  file.info.source = source.scene;
  file.info.backend = source.backend;
  file.info.scene_hash = source.scene_hash;
  file.info.build_options = source.build_options;
  if (obstacles)
    set_obstacles(r.sites, file);
  else
    set_obstacle_info(r.sites, file);
  const GridSpec& g = r.sites.grid;
  file.info.tile = source.tile;
  file.info.overlap = static_cast<double>(r.halo) * g.step;
  if (r.tiles.empty()) {  // the single tile: the sites' box
    TileStats tile;
    for (int i = 0; i < 4; ++i) tile.core[i] = tile.window[i] = file.info.bbox[i];
    tile.sites = r.sites.points.size() + r.sites.segments.size();
    tile.nodes = r.ecm.nodes.size();
    tile.fallback = r.fallback_tiles > 0;
    tile.seconds = r.measures.time("voronoi") + r.measures.time("medial axis");
    file.tiles.push_back(tile);
  }
  for (const TileSummary& t : r.tiles) {
    TileStats tile;
    const std::int64_t c[4] = {t.core.x0, t.core.y0, t.core.x1, t.core.y1},
                       w[4] = {t.window.x0, t.window.y0, t.window.x1, t.window.y1};
    for (int i = 0; i < 4; ++i) {
      const double origin = i % 2 == 0 ? g.origin.x : g.origin.y;
      tile.core[i] = origin + static_cast<double>(c[i]) * g.step;
      tile.window[i] = origin + static_cast<double>(w[i]) * g.step;
    }
    tile.sites = t.sites;
    tile.nodes = t.nodes;
    tile.iterations = t.iterations;
    tile.fallback = t.fallback;
    tile.seconds = t.seconds;
    file.tiles.push_back(tile);
  }
  return file;
}

}  // namespace

EcmFile ecm_file(BuildResult&& result, const EcmFileSource& source) {
  EcmFile file = file_without_ecm(result, source);
  file.ecm = std::move(result.ecm);
  return file;
}

EcmFile ecm_file(const BuildResult& result, const EcmFileSource& source) {
  EcmFile file = file_without_ecm(result, source);
  file.ecm = result.ecm;
  return file;
}

EcmFile streamed_file_summary(const BuildResult& result, const EcmFileSource& source) {
  return file_without_ecm(result, source, /*obstacles=*/false);
}

}  // namespace tecm
