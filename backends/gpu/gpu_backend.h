// The GPU backend (DESIGN.md §6): the topology of a tile's segment Voronoi
// diagram from rendered distance functions, the geometry from the core, and
// the answer only where it is proven; otherwise the Boost backend's.
//
//  1. Render.  Every site (point, segment endpoint, segment interior) draws
//     its distance function with id = SiteId + 1 into an R32UI colour and
//     32-bit float depth framebuffer of --gpu-resolution pixels on the longer
//     side of the tile's focus box (its window, where it holds sites); the
//     depth test keeps the nearest site.  The distance is evaluated per pixel
//     in the fragment shader (the cone and the tent exactly, not facets),
//     over a quad as far as the site's reach, in passes of growing reach
//     (render_ids in the .cpp says why each pixel then holds its nearest).
//  2. Topology from pixels.  Every 2x2 block with three or more ids is a
//     vertex candidate; each triple of its sites is solved by the canonical
//     routine (every circle: src/kernel/node_geometry.h solve_node_all) near it.
//  3. Validation.  A candidate is a Voronoi vertex when no site of the tile
//     is nearer than its radius (site-grid query); its key is every site at
//     that distance.  A near tie (between about 1e-12 and 1e-10 of the
//     radius) is beyond what long double decides: the tile falls back.  Each
//     vertex's star (its edges, from the angular order of its sites' touch
//     points; a corner's from its segments' directions) is paired along the
//     bisector curves with the next vertex of the same two sites.  Every edge
//     is proven: two points, or a segment and its endpoint, by the disk
//     pencil (the end disks are empty, so are those between); a parabola or a
//     line of two segments by showing that no site near it has a circle
//     with the two on the piece, and that each is farther at its middle.  An
//     end with no partner, or an edge a site comes nearer to, is either a
//     proven ray (no site beyond its line: exact integer tests) or is
//     completed by searching the sites of a growing box for the first circle
//     along the curve (vertices outside the rendered box, or missed in
//     pixels), at most max(1024, vertices) times per tile.  A graph whose
//     vertices are true vertices with their whole stars and whose edges are
//     all proven is the whole (connected) diagram.
//  4. Whatever fails, the tile is computed by the Boost backend, and the
//     diagram says so (Diagram::fallback, with the reason).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "tiled_ecm/backends/backend.h"

namespace tecm {

struct GpuOptions {
  int resolution = 4096;  ///< pixels on the longer side of a tile's rendered box
};

/// The GPU backend, or nullptr and Status::unavailable when no EGL display
/// with OpenGL 4.5 core can be created, or a usage error for a resolution
/// outside 16 .. the device's largest renderbuffer.
std::unique_ptr<Backend> make_gpu_backend(const GpuOptions& options, Status& error);

/// Its report (Backend::report): device ("llvmpipe (LLVM 15.0.6, 256 bits),
/// OpenGL 4.5 (Core Profile) Mesa 22.3.6, surfaceless"), resolution; the
/// counters calls, fallbacks (to Boost), completions (edges walked to find
/// missing vertices), candidates (vertex candidates from pixels), pixels read
/// back; seconds of draw, readback, extraction (pixels to candidates),
/// validation (vertices, stars, edges, completion) and fallback.

}  // namespace tecm
