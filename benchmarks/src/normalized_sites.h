// The benchmarks' input: a .pri scene read and normalized as a build does.
#pragma once

#include <cstdio>

#include "tiled_ecm/io/pri_reader.h"
#include "tiled_ecm/src/normalize.h"

namespace tecm::bench {

/// Reads `path` and normalizes it into `sites`; false (the reason on stderr)
/// where either fails.  The scene is freed before it returns.
inline bool normalized_sites(const char* path, Sites& sites) {
  Scene scene;
  Status s = read_pri_file(path, scene);
  NormalizeReport report;
  if (s.ok()) s = normalize(scene, {}, sites, report);
  if (!s.ok()) std::fprintf(stderr, "%s\n", s.to_string().c_str());
  return s.ok();
}

}  // namespace tecm::bench
