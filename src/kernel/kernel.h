// The geometry kernel (DESIGN.md §2.3): everything the medial axis, the tiler
// and the backends compute about sites, kept apart from the algorithms that
// use it, as Boost.Polygon keeps its predicates and CGAL its kernel.
//
//   node_geometry.h  the canonical node routine: circles touching three or
//                    more sites, closest points, distances, piece midpoints
//                    and measures, in long double (__float128 where
//                    ill-conditioned), from integer sites alone;
//   bisector.h       the bisector curve of two sites, its parameter, its
//                    crossings with grid lines and which side of a line a
//                    stretch is on (exact for the tiler's seams);
//   free_sides.h     which side of each site free space lies on.
#pragma once

#include "tiled_ecm/src/kernel/bisector.h"
#include "tiled_ecm/src/kernel/free_sides.h"
#include "tiled_ecm/src/kernel/node_geometry.h"
