// From a tile's Voronoi diagram to the ECM (DESIGN.md §1).
//
//   1. Keep the edges of MA(F): drop secondary edges (a segment and its own
//      endpoint), edges to infinity, and edges outside F.  F-membership of an
//      edge is decided exactly and locally at a point m inside it: m's nearest
//      sites are the edge's two sites, so the segment from m to its closest
//      point on site a crosses nothing, and m is in F iff the free side of a
//      faces m (the left of a boundary segment, either side of a wall, the free
//      sectors around a corner point).
//   2. Compute every node with the canonical routine (src/node_geometry.h).
//   3. Collapse zero-length edges, so that co-circular sites give one vertex.
//   4. ECM vertices are nodes of degree 1 or >= 3; chains of degree-2 nodes
//      (event points) between them are ECM edges; closed chains without a vertex
//      get one at their canonically smallest node.
//   5. Canonical order: vertices by defining-site keys, edges by their ends
//      and sites; components numbered in vertex order.
//
// The loops over vertices, edges and chains run with tbb::parallel_for in the
// caller's arena and write by index.  MedialAxisStats reports each phase's
// seconds (for profiling).
#pragma once

#include "backends/backend.h"
#include "src/ecm.h"
#include "src/sites.h"
#include "src/status.h"

namespace tecm {

struct MedialAxisStats {
  std::uint64_t diagram_vertices = 0, diagram_edges = 0;
  std::uint64_t kept_edges = 0;       ///< edges of MA(F)
  std::uint64_t collapsed_edges = 0;  ///< zero-length edges collapsed
  /// Seconds of: place and keep, corners, collapse and keys, order and
  /// pieces, chains, output.
  static constexpr std::size_t kPhases = 6;
  double phase_seconds[kPhases] = {};
};

/// The F test's decision for one finite, non-secondary diagram edge: the
/// sample point m (world units), its clearance, and whether m is in F.
struct EdgeSample {
  Vec2 m;
  double clearance = 0;
  bool in_free_space = false;
};

/// `samples`, if given, receives every decision (tests cross-check them with
/// the Embree inside-obstacle index).
Status build_ecm(const Sites& sites, const Diagram& diagram, Ecm& out, MedialAxisStats* stats = nullptr,
                 std::vector<EdgeSample>* samples = nullptr);

}  // namespace tecm
