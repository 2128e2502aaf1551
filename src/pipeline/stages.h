// The pipeline's stages that the one-process and the distributed tile-major
// builds share (pipeline.cpp, distributed.cpp); not for other callers.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "tiled_ecm/backends/backend.h"
#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/build_context.h"
#include "tiled_ecm/src/pipeline/distributed.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tiled_ecm/src/sites.h"
#include "tiled_ecm/src/kernel/free_sides.h"
#include "tiled_ecm/tiler/site_index.h"
#include "tiled_ecm/tiler/tile_build.h"
#include "tiled_ecm/tiler/tile_grid.h"

namespace tecm::stages {

/// The tile grid and halo of a tiled build with cores of `steps` grid steps,
/// or a usage error; warns, before the build, when far more tiles than sites
/// make empty tiles the work, naming the size --tile auto chooses.
Status choose_tiling(const Sites& sites, const BuildOptions& options, std::int64_t steps, BuildContext& bc,
                     BuildResult& out, TileGrid& grid, std::int64_t& halo);

/// What every tile of a tiled build reads (held for the tiles' stage).
struct TileStage {
  FreeSides free_sides;
  SiteIndex index;
  HaloHint learn;
  TileContext ctx;

  TileStage(const Sites& sites, const Backend& backend, const BuildOptions& options, const TileGrid& grid,
            std::int64_t halo);
};

/// Runs tile `id` for the tile-major file: its part in canonical order, or
/// the failure the tests planted (TECM_TEST_FAIL_TILE).
Status run_tile_for_file(const TileContext& ctx, std::uint32_t id, TileOutput& out);

/// Runs tiles `ids`, in that order, through a TBB pipeline with two tiles per
/// thread in flight: each is built in parallel (run_tile_for_file; `built`
/// is told after each), then handed, in order and one at a time, to `keep`
/// with its status.  `keep` returns false to stop: no tile starts after it,
/// and those already built are not handed over.  `threads`: the arena's.
void stream_tiles(const TileContext& ctx, std::span<const std::uint32_t> ids, int threads,
                  const std::function<void()>& built, const std::function<bool(TileOutput&, Status)>& keep);

/// A tile's row of the build result, and its share of the per-phase seconds.
void summarize_tile(const TileGrid& grid, const TileOutput& o, BuildResult& out, double phase_seconds[]);
/// Adds the per-phase seconds, summed over tiles, as "tile/<phase>".
void add_phase_times(const double phase_seconds[], BuildContext& bc);
/// Warns when most tiles that built a diagram had to grow their first window.
void warn_if_most_grew(const TileGrid& grid, double step, BuildContext& bc, BuildResult& out);

/// The root attributes of a tile-major file.
EcmFileInfo file_info(const Sites& sites, const BuildOptions& options, const TileMajorOutput& output,
                      const TileGrid& grid, std::int64_t halo, bool one_tile);

/// tiled_stream over options.comm's ranks (distributed.cpp).
Status tiled_distributed(Comm& comm, const Backend& backend, const BuildOptions& options, const TileGrid& grid,
                         std::int64_t halo, bool one_tile, BuildContext& bc, BuildResult& out,
                         const TileMajorOutput& output);

}  // namespace tecm::stages
