// Normalization (DESIGN.md §4): from the scene as written to the sites of the
// boundary of free space.
//
//   1. Snap every coordinate to the integer grid (src/grid.h).
//   2. Areal obstacles (polygons with their holes, rects, circles) are unioned,
//      and free space F = boundary minus that union is computed with
//      Boost.Polygon's Boolean operations on the integer grid.  A polygon's
//      holes subtract their union: nested and overlapping holes merge, a hole
//      reaching outside its polygon is clipped (both reported).  So touching and
//      overlapping obstacles become one, obstacles outside the boundary vanish,
//      and those crossing it are clipped.  Polygons that snap to zero area are
//      kept as thin walls; self-intersecting ones are refused (their line named).
//   3. The edges of F, oriented with F on their left, and the thin walls
//      (polylines, segments) are split at every crossing and touching point
//      by iterated snap rounding (src/snap_round.h), so that rounding the
//      split points to the grid cannot make new crossings.
//   4. Thin-wall pieces and point obstacles inside obstacles or outside the
//      boundary are dropped; duplicates, zero-length pieces and vertices between
//      collinear pieces are removed (exact integer tests).
//
// Contract of the output: segments meet only at shared endpoints, no point
// site lies on a segment, and every coordinate fits in int32 (|c| <= 2^30 plus
// the snapping of a user grid).
#pragma once

#include <functional>

#include "tiled_ecm/src/scene.h"
#include "tiled_ecm/src/sites.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

struct NormalizeOptions {
  /// World units per grid step; 0 = automatic (src/grid.h).
  double grid = 0;
  /// The scene's file name, for messages.
  std::string source;
  /// Always run the Boolean operations, even where obstacles are provably
  /// disjoint and inside a rectangular boundary (tests compare both paths).
  bool force_boolean = false;
  /// The ends of pieces in each slab of the collinear merge's table (0: 4M,
  /// 64 MB); tests make it small to compare many slabs with one.
  std::size_t collinear_slab_ends = 0;
  /// Refuse every ring that needs a repair (crosses or touches itself)
  /// instead of taking the region it winds around (--strict).
  bool strict = false;
  /// Called once the scene has been snapped to the grid, when normalization
  /// no longer reads it: a caller that owns the scene frees it here (a large
  /// scene's coordinates are a fair part of normalization's peak memory).
  std::function<void()> release_scene;
  /// Called as snapping goes, with the index of the first primitive it still
  /// needs: such a caller frees what came before (Scene::release_before), so
  /// that the scene and its snapped form are not resident at once.
  std::function<void(std::size_t first)> release_scene_before;
};

Status normalize(const Scene& scene, const NormalizeOptions& options, Sites& out, NormalizeReport& report);

/// One line per kind of change, for the build's report.
std::string describe(const NormalizeReport& report);

}  // namespace tecm
