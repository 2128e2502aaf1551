// "Is this point inside an obstacle?" for millions of points (DESIGN.md §5).
//
// Embree holds every obstacle edge as a vertical wall (a quad from z = 0 to 1
// over the edge, in float coordinates local to the scene's centre, each
// lengthened at both ends by a pad far above float error).  A query shoots a
// ray along +x at z = 0.5 from a little left of the point; an intersection
// filter sees every wall the ray meets and rejects it so traversal goes on.
// Embree only proposes candidates: each is decided exactly in double/long
// double (a crossing rule half-open in y, on the original coordinates), once
// per edge, counting each ring's winding number.  An obstacle holds q when its
// outer ring winds around q a nonzero number of times and none of its holes
// does (holes subtract, overlapping or nested: the rule of normalization,
// src/normalize.h).  The pads make
// the candidates a superset of the crossings, so float rounding near a vertex
// or an edge cannot change an answer.  Closed obstacles: a point on an edge is
// inside.  Safe to query from several threads.
#pragma once

#include <memory>
#include <vector>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

/// One areal obstacle: its outer ring, then its holes (world units).
using ObstacleRings = std::vector<std::vector<Vec2>>;

class InsideIndex {
 public:
  ~InsideIndex();
  InsideIndex(const InsideIndex&) = delete;
  InsideIndex& operator=(const InsideIndex&) = delete;

  /// Builds the index; `threads` sizes Embree's own pool (0: all cores).
  static Status build(const std::vector<ObstacleRings>& obstacles, int threads, std::unique_ptr<InsideIndex>& out);

  /// Whether q lies in an obstacle or on its boundary.
  bool inside(const Vec2& q) const;
  /// The same by testing every edge (no Embree), for tests and small scenes.
  bool inside_brute_force(const Vec2& q) const;

 private:
  bool on_horizontal_edge(const Vec2& q) const;
  struct Impl;
  explicit InsideIndex(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace tecm
