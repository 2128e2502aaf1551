// The default backend: Boost.Polygon's construct_voronoi on integer sites.
// Its contract (integer input, segments meeting only at endpoints) is what
// normalization guarantees.  No Boost type leaves boost_backend.cpp.
#pragma once

#include <memory>

#include "tiled_ecm/backends/backend.h"

namespace tecm {
std::unique_ptr<Backend> make_boost_backend();

/// The same diagram through Boost's own voronoi_diagram, as the backend built
/// it before it wrote Boost's output compactly: the reference the backend's
/// compact output is tested against (tests/backends), and nothing else.
Status boost_reference_diagram(const TileInput& in, Diagram& out);
}
