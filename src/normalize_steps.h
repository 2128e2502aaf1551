// The last steps of normalization (src/normalize.cpp, DESIGN.md §4): the
// pieces that free space's boundary and its walls became (int32 ends, 20
// bytes each), made into the canonical sites: duplicates removed, collinear
// pieces merged, point obstacles placed, points and segments indexed.
#pragma once

#include <cstddef>
#include <vector>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/region.h"
#include "tiled_ecm/src/sites.h"
#include "tiled_ecm/src/status.h"

namespace tecm::normalize_steps {

struct Piece {
  PackedPoint a, b;
  SegmentSide side;
};

/// Appends the piece a -> b, or says that it does not fit in int32.
Status add_piece(const IPoint& a, const IPoint& b, SegmentSide side, std::vector<Piece>& kept);

/// Removes duplicate pieces (an obstacle edge wins over a thin wall on it).
void dedupe(std::vector<Piece>& pieces);

/// Merges pairs of collinear pieces that meet at a vertex of degree two and
/// not in `keep`, visiting vertices in increasing order; `slab_ends`: the
/// ends in each slab of its table (0: 4M).
void merge_collinear(std::vector<Piece>& pieces, const std::vector<IPoint>& keep, std::size_t slab_ends,
                     NormalizeReport& report);

/// Point obstacles: only where they are in F (left of `free_edges`) and on
/// no other site.
std::vector<IPoint> point_obstacles(std::vector<IPoint>& points, const std::vector<Piece>& kept,
                                    const std::vector<DirectedEdge>& free_edges, NormalizeReport& report);

/// The canonical sites of the pieces and points: points sorted and unique,
/// segments by their endpoints' indices, checked against Sites' contract.
Status canonical_sites(const GridSpec& grid, const std::vector<Piece>& kept, const std::vector<IPoint>& isolated,
                       Sites& sites);

}  // namespace tecm::normalize_steps
