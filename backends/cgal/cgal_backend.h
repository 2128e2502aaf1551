// The exact-paradigm reference backend: CGAL's Segment_Delaunay_graph_2 with
// filtered traits (exact predicates; the _without_intersections variant, as
// normalization guarantees segments that meet only at endpoints), sites
// inserted in bulk with spatial sorting.  CGAL headers stay in
// cgal_backend.cpp.  CGAL splits a co-circular Voronoi vertex into coincident
// ones joined by zero-length edges; the medial axis collapses those.
#pragma once

#include <memory>

#include "tiled_ecm/backends/backend.h"

namespace tecm {
std::unique_ptr<Backend> make_cgal_backend();
}
