// Scenes from the files levels and maps come in (docs/IMPORT.md): .pri, OBJ
// level meshes and the GIS vector formats GDAL/OGR reads, chosen by the
// file's extension.  Every command that reads a scene reads it through
// read_scene_file, so `tiled_ecm level.obj` builds a mesh as it is.
//
// The importers send the same primitives a .pri file would (src/scene.h), so
// normalization, the build and the checker see no difference: a scene written
// with `tiled_ecm import` and read back is the scene read directly.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tiled_ecm/src/scene.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

enum class SceneFormat : std::uint8_t { pri, obj, ogr };

/// The format of a scene file by its extension (case-insensitive); "-" is
/// .pri on standard input.  Unknown extensions are .pri, whose reader then
/// says what it found.
SceneFormat scene_format(const std::string& path);
/// Whether a directory listing should take this file as a level: .pri, .obj,
/// or an extension of a vector format GDAL reads (.geojson, .shp, .gpkg, ...).
bool is_scene_file(const std::string& path);
/// "pri", "obj" or "ogr".
const char* format_name(SceneFormat format);

struct ImportOptions {
  /// The build's --grid (0: automatic): the importers that compute areas snap
  /// to the grid the build will use.
  double grid = 0;
  // OBJ meshes.
  char up = 'y';          ///< the up axis: x, y or z
  double max_slope = 45;  ///< degrees from up that a walkable face may tilt
  bool band = false;      ///< only faces that reach into [floor0, floor1] along up
  double floor0 = 0, floor1 = 0;
  bool two_sided = false;  ///< a face facing down within the slope is walkable too
  // GIS vector data.
  std::vector<std::string> layers;  ///< empty: every layer
  std::string where;                ///< an OGR attribute filter
  double scale = 1;                 ///< world units per data unit
  bool free_space = false;          ///< polygons are the free space, not obstacles
};

/// What an importer read, and what it dropped and why.
struct ImportReport {
  SceneFormat format = SceneFormat::pri;
  // OBJ.
  std::uint64_t vertices = 0, faces = 0, triangles = 0;  ///< triangles: faces as triangles (an n-gon n-2)
  std::uint64_t walkable = 0, steep = 0, outside_band = 0, degenerate = 0, inverted = 0;
  std::uint64_t ignored_lines = 0;  ///< lines, points, curves and other statements that hold no face
  // OGR.
  std::uint64_t features = 0, polygons = 0, lines = 0, points = 0, empty = 0, skipped = 0;
  // Free-space scenes.
  std::uint64_t free_components = 0, islands = 0, walls = 0;
  std::vector<std::string> warnings;
  /// One line: what was read and what became of it.
  std::string summary() const;
};

/// Reads a scene of any known format into `sink`.  Errors name the file and
/// the element (the line of an OBJ file, the feature id of a GIS layer).
Status read_scene_file(const std::string& path, SceneSink& sink, const ImportOptions& options,
                       ImportReport* report = nullptr);

/// The options that change the scene read from `path` (none for .pri), as
/// canonical text: part of the key the batch command compares.
std::string import_options_text(const std::string& path, const ImportOptions& options);

/// "xxh3-128:" and the hex XXH3 128-bit hash of the scene's bytes and, for a
/// Shapefile, of its sidecars (.shx, .dbf, .prj, .cpg): what the batch command
/// compares to know a level unchanged.  Fails when a file cannot be read.
Status scene_hash(const std::string& path, std::string& out);

}  // namespace tecm
