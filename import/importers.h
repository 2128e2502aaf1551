// The importers behind read_scene_file (import/scene_input.h), one per format.
#pragma once

#include <string>
#include <string_view>

#include "tiled_ecm/import/scene_input.h"

namespace tecm {

/// An OBJ level mesh: its walkable floor as free space (docs/IMPORT.md "OBJ").
Status read_obj_file(const std::string& path, SceneSink& sink, const ImportOptions& options, ImportReport& report);
/// The same from text in memory; `name` is used in messages (the fuzz target).
Status read_obj_text(std::string_view text, const std::string& name, SceneSink& sink, const ImportOptions& options,
                     ImportReport& report);
/// GIS vector data through GDAL/OGR (docs/IMPORT.md "GIS vector data").
Status read_ogr_file(const std::string& path, SceneSink& sink, const ImportOptions& options, ImportReport& report);

}  // namespace tecm
