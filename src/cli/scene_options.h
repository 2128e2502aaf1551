// Options shared by the commands that read a scene (build, check, import,
// batch): how an OBJ mesh or a GIS file becomes a scene (import/scene_input.h),
// and the build's own settings, which batch also takes per level.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "tiled_ecm/import/scene_input.h"
#include "tiled_ecm/src/build_context.h"
#include "tiled_ecm/src/pipeline/pipeline.h"

namespace tecm::cli {

/// Adds --up, --max-slope, --floor, --two-sided (OBJ) and --layer, --where,
/// --scale, --free-space (GIS) to `cmd`, in a group of their own.
void add_import_options(CLI::App* cmd, ImportOptions& o);

/// What changes the file a build writes.
struct BuildSettings {
  double grid = 0;
  std::string tile = "auto";  ///< "auto" or a size in world units (0: one tile)
  double overlap = -1;
  std::string backend = "boost";
  int gpu_resolution = 4096;
  int deflate = 0;
  int format = 1;  ///< 1: the ECM in canonical order; 2: tile-major, streamed
  bool strict = false;
  ImportOptions import;
};

/// Adds --tile, --overlap, --backend, --gpu-resolution, --grid, --strict,
/// --deflate and --format, and the import options.
void add_build_settings(CLI::App* cmd, BuildSettings& s);

/// The import options with the build's grid (areas an importer computes are
/// exact on the grid the build snaps to).
ImportOptions import_options(const BuildSettings& s);

/// The pipeline's options for `scene` (threads and context left to the caller).
BuildOptions build_options(const BuildSettings& s, const std::string& scene);

/// The settings that change the output for `scene`, as canonical text: the
/// file's build_options attribute (docs/FORMAT.md), which batch compares.
std::string settings_text(const BuildSettings& s, const std::string& scene);

/// The .ecm.h5 name for a scene: its name with .ecm.h5 for its extension.
std::string default_output(const std::string& scene);

}  // namespace tecm::cli
