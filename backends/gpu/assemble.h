// Steps 2-4 of the GPU backend (backends/gpu/gpu_backend.h) for one tile:
// from the rendered ids to a diagram whose every vertex and edge is proven
// against the tile's sites, or the reason it could not be.
#pragma once

#include <cstdint>
#include <vector>

#include "tiled_ecm/backends/gpu/gpu_parts.h"

namespace tecm::gpu_parts {

/// True and `out` when the pixels' diagram is proven; false and `why` (the
/// caller falls back to Boost) otherwise.  Counts candidates and completions
/// and the seconds of extraction and validation into `counters`.
bool assemble_diagram(const TileInput& in, const TileSites& t, SiteGrid& grid, const Raster& r,
                      const std::vector<std::uint32_t>& ids, GpuCounters& counters, Diagram& out, Unproven& why);

}  // namespace tecm::gpu_parts
