// Iterated snap rounding of integer segments (normalization, DESIGN.md §4).
//
// Splitting crossing segments at their intersection points and rounding those
// points to the grid moves the pieces: a piece rounded by half a step can cross
// a neighbour it did not cross before, or pass through a vertex without ending
// there.  That is how a star of walls through one point used to reach the
// Voronoi backends as crossing segments (a contract they do not check).
//
// Snap rounding (Greene & Yao; Hobby; Guibas & Marimont) removes the problem:
// every endpoint and every rounded crossing is a *hot pixel* (the half-open unit
// square around a grid point), and every segment is rerouted through the
// centre of each hot pixel it meets, in order along it.  The fragments can
// then only meet at shared endpoints or coincide.  The result is checked
// exactly, and where a fragment still passes through a vertex or overlaps
// another (rare; Halperin & Packer's iterated variant), the fragments are
// rounded again with their own endpoints as hot pixels, until the
// arrangement is clean.  Every predicate is exact (128-bit integers).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

struct SnapSegment {
  IPoint a, b;
  std::uint32_t tag = 0;  ///< the caller's: which input segment a fragment comes from
};

struct SnapRoundStats {
  std::uint64_t crossings = 0;  ///< proper crossings found (every round)
  std::uint64_t rerouted = 0;   ///< segments that passed through a hot pixel and were bent there
  int rounds = 0;               ///< rounding passes until the arrangement was clean
};

/// Replaces `segments` (integer endpoints, |coordinate| < 2^31) by fragments
/// that pairwise meet at most in one shared endpoint or are identical (same
/// endpoints; the caller removes duplicates).  Each fragment keeps its
/// source's tag and runs the same way along it.  Zero-length fragments are
/// dropped.  Fails (internal) only if the rounds do not converge.
Status snap_round(std::vector<SnapSegment>& segments, SnapRoundStats* stats = nullptr);

/// The first pair (i < j, in index order of i) of segments that meet other
/// than in one shared endpoint and are not identical, if any.  Exact; about
/// O(n log n) for segments spread over their box.
std::optional<std::pair<std::size_t, std::size_t>> find_improper_pair(std::span<const SnapSegment> segments);

/// Whether two segments meet other than in one shared endpoint (identical
/// segments count as meeting properly: false).  Exact.
bool improper_pair(const SnapSegment& s, const SnapSegment& t);

}  // namespace tecm
