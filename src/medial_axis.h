// From a tile's Voronoi diagram to the ECM (DESIGN.md §1).
//
//   1. Keep the edges of MA(F): drop secondary edges (a segment and its own
//      endpoint), edges to infinity, and edges outside F.  F-membership of an
//      edge is decided exactly and locally at a point m inside it: m's nearest
//      sites are the edge's two sites, so the segment from m to its closest
//      point on site a crosses nothing, and m is in F iff the free side of a
//      faces m (the left of a boundary segment, either side of a wall, the free
//      sectors around a corner point).
//   2. Compute every node with the canonical routine (src/kernel/node_geometry.h).
//   3. Collapse zero-length edges, so that co-circular sites give one vertex.
//   4. ECM vertices are nodes of degree 1 or >= 3; chains of degree-2 nodes
//      (event points) between them are ECM edges; closed chains without a vertex
//      get one at their canonically smallest node.
//   5. Canonical order: vertices by defining-site keys, edges by their ends
//      and sites; components numbered in vertex order.
//
// Steps 1-3 (extract_ma) work on one diagram: the whole scene's, or a tile's
// (the tiler then clips the graph to the tile's core, merge/ joins the tiles).
// Steps 4-5 (form_ecm) work on the MA graph of the whole scene.  build_ecm is
// both, for a single tile.
//
// The loops over vertices, edges and chains run with tbb::parallel_for in the
// caller's arena and write by index.  MedialAxisStats reports each phase's
// seconds (for profiling).
#pragma once

#include <algorithm>
#include <span>
#include <utility>

#include "tiled_ecm/src/diagram.h"
#include "tiled_ecm/src/ecm.h"
#include "tiled_ecm/src/kernel/kernel.h"
#include "tiled_ecm/src/sites.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

struct MedialAxisStats {
  std::uint64_t diagram_vertices = 0, diagram_edges = 0;
  std::uint64_t kept_edges = 0;       ///< edges of MA(F)
  std::uint64_t collapsed_edges = 0;  ///< zero-length edges collapsed
  /// Seconds of: place and keep, corners, collapse and keys, order and
  /// pieces, chains, output.
  static constexpr std::size_t kPhases = 6;
  static constexpr const char* kPhaseNames[kPhases] = {"place and keep",   "corners", "collapse and keys",
                                                       "order and pieces", "chains",  "output"};
  double phase_seconds[kPhases] = {};
};

/// The F test's decision for one finite, non-secondary diagram edge: the
/// sample point m (world units), its clearance, and whether m is in F.
struct EdgeSample {
  Vec2 m;
  double clearance = 0;
  bool in_free_space = false;
};

/// A node of MA(F) after collapsing: its defining sites (sorted, unique, in
/// the graph's key_sites) and position in grid units.  Its identity is
/// (key, q): two Voronoi vertices of the same sites (the two circles through
/// them) are two nodes.  48 bytes: whole scenes hold tens of millions.
struct MaNode {
  std::uint32_t key_offset = 0, key_count = 0;
  LPoint q;
};

/// A bisector piece of MA(F) between two nodes (indices), of sites a < b.
struct MaPiece {
  std::uint32_t n0 = 0, n1 = 0;
  SiteId a = 0, b = 0;
};

/// MA(F) as a graph: nodes, their keys, and the pieces between them.
struct MaGraph {
  std::vector<MaNode> nodes;
  std::vector<SiteId> key_sites;
  std::vector<MaPiece> pieces;

  std::span<const SiteId> key(const MaNode& n) const { return {key_sites.data() + n.key_offset, n.key_count}; }
  /// Appends a node with `key` (sorted, unique) at q; returns its index.
  std::uint32_t add_node(std::span<const SiteId> key, const LPoint& q);
};

/// extract_ma's decision whether a diagram edge lies in F.
enum class InFree : std::uint8_t {
  unjudged,   ///< secondary, or infinite and not judged
  yes,
  no,
  undecided,  ///< its two sites disagree (a tile whose window is not yet large enough)
};

/// What extract_ma decided about every diagram element, for the tiler's
/// finality rule: every vertex's placement and each edge's F decision.

struct DiagramPlacement {
  std::vector<NodeSolution> place;
  /// Per diagram edge; infinite edges are unjudged unless undecided.
  std::vector<InFree> in_free;
  std::uint64_t undecided = 0;   ///< edges marked InFree::undecided
  std::string first_undecided;   ///< the error for the first, where the window is the whole scene
};

/// Whether the sites of a key (sorted, four or more) meet at one point,
/// decided exactly (backends/one_point.h, `meet_at_one_point`).  Step 3 asks
/// it about the two ends of an edge that are a sliver apart but farther than
/// the collapse threshold: an ill-conditioned node (the bisector of two
/// nearly parallel lines) can be placed from two of its 3-site keys a few
/// hundredths of a step apart.  Without it such an edge stays.
using OnePointTest = bool (*)(const Sites& sites, std::span<const SiteId> key, const Vec2& hint);

/// Steps 1-3 on one diagram.  `samples`, if given, receives every F decision
/// (tests cross-check them with the Embree inside-obstacle index).
Status extract_ma(const FreeSides& free_sides, const Diagram& diagram, MaGraph& out, MedialAxisStats* stats = nullptr,
                  std::vector<EdgeSample>* samples = nullptr, DiagramPlacement* placement = nullptr,
                  OnePointTest one_point = nullptr);

/// One ECM edge's nodes, from the chain of MA(F) it is, run in its canonical
/// direction: node k of `count` is node(k), a pair of its position (grid
/// units) and the site its clearance is measured to (the first of its key);
/// piece k, between nodes k and k + 1, is of the sites piece(k), a pair
/// (a, b).  Writes the nodes with the closest points on their left and right
/// sites to out[0, count), and the edge's length and least clearance (world
/// units).  form_ecm and the tile-by-tile edge stream (io/ecm_edges.h) both
/// use it, so that an edge has the same bits however it was joined.
template <typename NodeAt, typename PieceAt>
void edge_nodes(const Sites& sites, std::size_t count, NodeAt node, PieceAt piece, EcmNode* out, double& length,
                double& min_clearance) {
  const double ox = sites.grid.origin.x, oy = sites.grid.origin.y, step = sites.grid.step;
  long double run = 0, least = 1e300L;
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t piece_k = k + 1 < count ? k : k - 1;
    const auto [a, b] = piece(piece_k);
    const LPoint u = node(piece_k).first, w = node(piece_k + 1).first;
    const SiteShape sa = site_shape(sites, a), sb = site_shape(sites, b);
    const LPoint m = piece_midpoint(sa, sb, u, w);
    const LPoint ca = closest_point(sa, m);
    const bool a_left = (w.x - u.x) * (ca.y - m.y) - (w.y - u.y) * (ca.x - m.x) > 0;
    const SiteId left = a_left ? a : b, right = a_left ? b : a;
    const auto [q, clearance_site] = node(k);
    const LPoint cl = closest_point(site_shape(sites, left), q), cr = closest_point(site_shape(sites, right), q);
    const double clearance = static_cast<double>(site_distance(site_shape(sites, clearance_site), q) * step);
    out[k] = {to_world(q.x, ox, step),
              to_world(q.y, oy, step),
              clearance,
              to_world(cl.x, ox, step),
              to_world(cl.y, oy, step),
              to_world(cr.x, ox, step),
              to_world(cr.y, oy, step),
              left,
              right};
    if (k + 1 < count) {
      long double len = 0, mc = 0;
      piece_measure(sa, sb, u, w, len, mc);
      run += len;
      least = std::min(least, mc);
    }
  }
  length = static_cast<double>(run * step);
  min_clearance = static_cast<double>(least * step);
}

/// Steps 4-5 on the whole scene's MA graph (consumed).
Status form_ecm(const Sites& sites, MaGraph&& graph, Ecm& out, MedialAxisStats* stats = nullptr);

/// Both, for a single tile.
Status build_ecm(const Sites& sites, const Diagram& diagram, Ecm& out, MedialAxisStats* stats = nullptr,
                 std::vector<EdgeSample>* samples = nullptr, OnePointTest one_point = nullptr);

}  // namespace tecm
