// Exact Boolean operations on integer regions (normalization, DESIGN.md §4).
//
// A region is given by directed edges on the integer grid, each in one of two
// channels; an edge adds one to its channel's winding number on its left.
// The result is the boundary of {p : keep(w0(p), w1(p))}: free space is
// "inside the boundary (w0 != 0) and in no obstacle (w1 == 0)", an obstacle
// with holes is "inside its polygon and in no hole", a ring that crosses
// itself is "wound around a nonzero number of times".
//
// How: the edges are snap rounded (src/snap_round.h), so that the pieces meet
// only at shared endpoints; identical pieces are merged, their windings
// added.  A sweep over x then gives every piece the winding numbers on both
// sides (the piece just below a piece, in the order of the sweep line, says
// what lies below it).  Every predicate is exact (128-bit integers); the only
// change to the geometry is snap rounding's, which moves no point by more than
// one grid step and keeps every input vertex.  Boost.Polygon's Boolean
// operations, used before, could drop a vertex of a thin polygon that met no
// other (issue 24).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

struct ChannelEdge {
  IPoint a, b;
  /// 0 or 1: adds to that channel's winding; kWall: a wall, which winds
  /// nothing but is rounded with the rest and classified.
  std::uint8_t channel = 0;
};
constexpr std::uint8_t kWall = 2;

/// A piece of a region's boundary, the region on its left.
struct DirectedEdge {
  IPoint a, b;
  friend bool operator==(const DirectedEdge&, const DirectedEdge&) = default;
  friend auto operator<=>(const DirectedEdge&, const DirectedEdge&) = default;
};

using KeepRule = std::function<bool(std::int64_t w0, std::int64_t w1)>;

struct RegionResult {
  std::vector<DirectedEdge> boundary;  ///< sorted
  /// Pieces with the region on both sides that a wall covers, or edges whose
  /// windings cancel: for free space, the walls in F and the zero-width parts
  /// of obstacles (a spike, a sliver that rounding closed), which are walls
  /// too; for a union, the edges two pieces share.  Sorted, each once,
  /// directed from the smaller end.
  std::vector<DirectedEdge> inside;
  /// Per `inside` piece: 1 where a wall covers it, 0 where the windings cancel.
  std::vector<std::uint8_t> inside_wall;
  /// The same with the region on neither side (a wall inside an obstacle, a
  /// spike outside a ring).
  std::vector<DirectedEdge> outside;
  /// The winding numbers on both sides of each `outside` piece (equal on both).
  std::vector<std::array<std::int64_t, 2>> outside_windings;
  int snap_rounds = 0;
};

/// The boundary of {p : keep(w0(p), w1(p))} for the edges given (|coordinate|
/// < 2^31), and the walls and zero-width parts inside and outside it, all
/// pieces of one snap-rounded arrangement: they meet only at shared
/// endpoints.  `keep(0, 0)` must be false: the region is bounded.
Status region_boundary(std::span<const ChannelEdge> edges, const KeepRule& keep, RegionResult& out);

/// The same for several rules over one arrangement (rounded and swept once):
/// results[k] for rules[k].
Status region_boundaries(std::span<const ChannelEdge> edges, std::span<const KeepRule> rules,
                         std::vector<RegionResult>& results);

/// Twice the area of the region bounded by `edges` (the region on their left), exact.
Int128 twice_area(std::span<const DirectedEdge> edges);

/// Edges around a ring, in its order, in one channel; a ring of negative area
/// is reversed first when `ccw` is set, so that it winds +1 around its inside.
void add_ring_edges(std::span<const IPoint> ring, std::uint8_t channel, bool ccw, std::vector<ChannelEdge>& out);

}  // namespace tecm
