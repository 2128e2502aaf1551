// The whole build: scene -> normalized sites -> diagram(s) -> ECM.
//
//  - tile == 0: the single-tile reference (DESIGN.md §2): one diagram of all
//    sites, then build_ecm.
//  - tile > 0: the tiled parallel build (DESIGN.md §3): tiles run in parallel
//    in one TBB arena (tiler/tile_build.h), merge/ joins them, form_ecm makes
//    the ECM.  The result equals the single-tile one.
// Each stage's seconds are reported.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "tiled_ecm/backends/backend.h"
#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/build_context.h"
#include "tiled_ecm/src/ecm.h"
#include "tiled_ecm/src/medial_axis.h"
#include "tiled_ecm/src/normalize.h"
#include "tiled_ecm/src/pipeline/distributed.h"

namespace tecm {

struct BuildOptions {
  double grid = 0;                ///< world units per grid step; 0 automatic
  bool strict = false;            ///< refuse rings that need repair (NormalizeOptions::strict)
  std::string backend = "boost";  ///< backend name (backends/backend.h)
  int gpu_resolution = 4096;      ///< --gpu-resolution
  std::string source;             ///< scene file name, for messages
  int threads = 0;                ///< worker threads (one TBB arena); 0 = all cores
  /// Run in the arena of the calling thread instead of one of `threads`
  /// (the batch command: every level shares one arena); `threads` is not read.
  bool caller_arena = false;
  /// The threads --tile auto plans for; 0: the arena's.  The batch command
  /// gives 1: its levels run side by side, so a small level is one tile and a
  /// large one is cut into tiles of the size that pays on one thread.
  int auto_tile_threads = 0;
  double tile = 0;  ///< core side in world units; 0: one tile (the single-tile reference)
  /// Choose the tile from the scene and the threads (tiler/auto_tile.h):
  /// `tile` is then not read.  One tile is the single-tile reference.
  bool tile_auto = false;
  /// Halo of every tile's first window, world units.  < 0 (the default): each
  /// tile's first halo is learned from the tiles done before it (a quarter
  /// more than the farthest their clearance disks reached past their cores),
  /// at most tile / 8; the first tiles use tile / 8.
  double overlap = -1;
  /// Where the build's timers and counters go and whom it tells of its
  /// stages and tiles (src/build_context.h); null: a context of its own.
  /// Either way BuildResult::measures holds the totals.
  BuildContext* context = nullptr;
  /// The ranks of a distributed build (src/pipeline/distributed.h), or null:
  /// this process alone.  Only the tile-major build spreads over ranks; every
  /// rank calls it with the same scene and options, and rank 0 writes the
  /// file.  `threads` are each rank's.
  Comm* comm = nullptr;
  /// With `comm`: each rank reads and normalizes the scene itself (false, the
  /// default), or rank 0 alone does and broadcasts the sites (true; the other
  /// ranks' scenes are not read).  DESIGN.md §14 compares the two.
  bool broadcast_sites = false;
};

/// Per tile, in grid units (see io/ecm_h5.h for the file's world units).
struct TileSummary {
  IBox core, window;  ///< the core and the final window
  std::uint64_t sites = 0, nodes = 0, fragments = 0;
  std::uint32_t iterations = 0;  ///< windows tried; 0: skipped (no site meets the core, which is not free)
  bool fallback = false;         ///< the final window's diagram came from the backend's fallback
  double seconds = 0;
};

struct BuildResult {
  Sites sites;
  NormalizeReport normalize;
  MedialAxisStats medial_axis;
  Ecm ecm;
  int threads = 0;  ///< worker threads the arena had
  /// Diagrams the backend could not prove and took from its fallback (gpu:
  /// Boost): the tiles whose final window did (the single tile: 0 or 1), and
  /// the first such tile's reason ("tile (i, j): ...").
  std::uint64_t fallback_tiles = 0;
  std::string fallback_reason;
  /// Backend calls (one per tile window tried) whose diagram was validated,
  /// and those that failed validation and were recomputed by CGAL
  /// (backends/validate.h).
  std::uint64_t diagrams_validated = 0, diagrams_recomputed = 0;
  /// Exact diagrams (CGAL's) kept although the long double test could not
  /// confirm them (near ties it cannot decide).
  std::uint64_t diagrams_undecided = 0;
  /// The backend's own report over every call (each tile window tried):
  /// named fields and seconds, empty for Boost and CGAL.
  BackendReport backend_report;
  std::vector<std::string> warnings;  ///< about the build's settings, one line each
  /// Every named timer and counter (src/build_context.h says the names).
  Measures measures;
  // The tiled build: tiles in id order (row-major from the lower left).
  std::int64_t tile_size = 0, halo = 0;  ///< grid units; 0 for a single tile
  /// BuildOptions::tile_auto: what was chosen and why, in words.
  bool tile_auto = false;
  std::string tile_reason;
  std::uint64_t skipped_tiles = 0;  ///< tiles whose core is not free space and meets no site
  std::uint32_t tiles_x = 1, tiles_y = 1;
  std::vector<TileSummary> tiles;
  std::uint64_t seam_points = 0;
  /// build_tile_major: the file holds the ECM (`ecm` stays empty); what it wrote.
  bool tile_major = false;
  struct Streamed {
    std::uint64_t nodes = 0, vertices = 0, fragments = 0, portals = 0;
  } streamed;
  /// A distributed build, on rank 0: each rank's share, by rank (empty in a
  /// build of one process), and the bytes all ranks sent each other.
  std::vector<RankSummary> ranks;
  std::uint64_t exchanged_bytes = 0;
};

/// Where build_tile_major writes, and what the file records.
struct TileMajorOutput {
  std::string path;
  H5WriteOptions h5;
  std::string scene;  ///< the scene file's name
  std::string backend = "boost";
  double tile = 0;  ///< --tile as given, world units (0: one tile)
  /// Given: the file is written into its temporary and left for the caller
  /// to commit with the run's other outputs; else it is renamed into place.
  AtomicFile* file = nullptr;
  std::string scene_hash{}, build_options{};  ///< EcmFileInfo's
};

Status build(const Scene& scene, const BuildOptions& options, BuildResult& out);
/// The same, releasing the scene's memory once it is normalized.
Status build(Scene&& scene, const BuildOptions& options, BuildResult& out);

/// The tile-major build (DESIGN.md §10): a format_version 2 file written
/// tile by tile as tiles become final (io/ecm_tiles.h), holding at most two
/// tiles per thread and the portals; no stage holds the whole ECM or MA(F).
/// --tile 0 (and an automatic single tile) is one tile without portals.  The
/// file is written under a temporary name and appears only when complete.
Status build_tile_major(Scene&& scene, const BuildOptions& options, const TileMajorOutput& output, BuildResult& out);
Status build_tile_major(const Scene& scene, const BuildOptions& options, const TileMajorOutput& output,
                        BuildResult& out);

/// The single-tile reference whatever options.tile says.
Status build_single_tile(const Scene& scene, const BuildOptions& options, BuildResult& out);

}  // namespace tecm
