// From a build's result to what its .ecm.h5 file holds (docs/FORMAT.md): the
// obstacles (the normalized sites, in world units), the ECM, and one /tiles
// row per tile (a single-tile build: one row, the sites' box).  The CLI,
// the tests and the benchmarks all write files through this one function.
#pragma once

#include <string>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/pipeline/pipeline.h"

namespace tecm {

/// What the file records about how it was built (its root attributes).
struct EcmFileSource {
  std::string scene;  ///< the scene file's name
  std::string backend = "boost";
  double tile = 0;              ///< --tile as given, world units (0: one tile)
  std::string scene_hash{};     ///< EcmFileInfo::scene_hash
  std::string build_options{};  ///< EcmFileInfo::build_options
};

/// The file of `result`; the ECM is moved out of it.
EcmFile ecm_file(BuildResult&& result, const EcmFileSource& source = {});
/// The same, copying the ECM.
EcmFile ecm_file(const BuildResult& result, const EcmFileSource& source = {});
/// What the summary and --stats of a streamed build read (its file is
/// written already): the file's attributes and tile rows, without the
/// obstacle arrays, which would be a copy of every site in world units
/// (35 bytes a segment, 3.5 GB at 100M segments).
EcmFile streamed_file_summary(const BuildResult& result, const EcmFileSource& source = {});

}  // namespace tecm
