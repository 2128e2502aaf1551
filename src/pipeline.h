// The whole build on one tile (the single-tile reference of DESIGN.md §2):
// scene -> normalized sites -> diagram (a backend) -> ECM.  Each stage's
// seconds are reported; the tiled build (issue 4) replaces the middle.
#pragma once

#include <functional>
#include <string>
#include <string_view>

#include "src/ecm.h"
#include "src/medial_axis.h"
#include "src/normalize.h"

namespace tecm {

struct BuildOptions {
  double grid = 0;                ///< world units per grid step; 0 automatic
  std::string backend = "boost";  ///< backend name (backends/backend.h)
  std::string source;             ///< scene file name, for messages
  int threads = 0;                ///< worker threads (one TBB arena); 0 = all cores
  /// Called as each stage ends, with its name and seconds (progress for long builds).
  std::function<void(std::string_view stage, double seconds)> on_stage;
};

struct BuildResult {
  Sites sites;
  NormalizeReport normalize;
  MedialAxisStats medial_axis;
  Ecm ecm;
  double seconds_normalize = 0, seconds_voronoi = 0, seconds_medial_axis = 0;
};

Status build_single_tile(const Scene& scene, const BuildOptions& options, BuildResult& out);

}  // namespace tecm
