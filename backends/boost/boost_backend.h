// The default backend: Boost.Polygon's construct_voronoi on integer sites.
// Its contract (integer input, segments meeting only at endpoints) is what
// normalization guarantees.  No Boost type leaves boost_backend.cpp.
#pragma once

#include <memory>

#include "tiled_ecm/backends/backend.h"

namespace tecm {
std::unique_ptr<Backend> make_boost_backend();
}
