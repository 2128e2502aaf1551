#include "tiled_ecm/import/scene_input.h"

#include <fmt/format.h>
#include <xxhash.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "tiled_ecm/import/importers.h"
#include "tiled_ecm/io/pri_reader.h"
#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {

std::string extension(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

/// Vector formats GDAL reads whose files a directory of levels may hold.
constexpr const char* kOgrExtensions[] = {"geojson", "shp",    "gpkg", "kml", "gml", "fgb",
                                          "gpx",     "sqlite", "tab",  "mif", "dxf", "csv"};

bool is_ogr_extension(const std::string& e) {
  return std::find_if(std::begin(kOgrExtensions), std::end(kOgrExtensions), [&](const char* x) { return e == x; }) !=
         std::end(kOgrExtensions);
}

Status hash_file(XXH3_state_t* state, const std::string& path, bool required) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    if (!required && errno == ENOENT) return {};
    return Status::io_error(fmt::format("cannot open: {}", std::strerror(errno)), SourceLocation{path});
  }
  std::unique_ptr<char[]> buf(new char[1 << 16]);
  std::size_t got = 0;
  while ((got = std::fread(buf.get(), 1, 1 << 16, f)) > 0) XXH3_128bits_update(state, buf.get(), got);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) return Status::io_error("cannot read the file", SourceLocation{path});
  return {};
}

}  // namespace

SceneFormat scene_format(const std::string& path) {
  const std::string e = extension(path);
  if (e == "obj") return SceneFormat::obj;
  if (e == "json" || is_ogr_extension(e)) return SceneFormat::ogr;
  return SceneFormat::pri;
}

bool is_scene_file(const std::string& path) {
  const std::string e = extension(path);
  return e == "pri" || e == "obj" || (is_ogr_extension(e) && e != "csv");
}

const char* format_name(SceneFormat format) {
  switch (format) {
    case SceneFormat::obj:
      return "obj";
    case SceneFormat::ogr:
      return "ogr";
    default:
      return "pri";
  }
}

Status read_scene_file(const std::string& path, SceneSink& sink, const ImportOptions& options, ImportReport* report) {
  ImportReport own;
  ImportReport& r = report ? *report : own;
  r = {};
  switch (scene_format(path)) {
    case SceneFormat::obj:
      return read_obj_file(path, sink, options, r);
    case SceneFormat::ogr:
      return read_ogr_file(path, sink, options, r);
    default: {
      PriReadOptions read;
      read.grid = options.grid;
      return read_pri_file(path, sink, read);
    }
  }
}

std::string import_options_text(const std::string& path, const ImportOptions& o) {
  switch (scene_format(path)) {
    case SceneFormat::obj:
      return fmt::format("up={} max_slope={} floor={} two_sided={}", o.up, format_double(o.max_slope),
                         o.band ? format_double(o.floor0) + "," + format_double(o.floor1) : std::string("all"),
                         o.two_sided ? 1 : 0);
    case SceneFormat::ogr: {
      std::string layers;
      for (const std::string& l : o.layers) layers += (layers.empty() ? "" : ",") + l;
      return fmt::format("layers={} where={} scale={} free_space={}", layers.empty() ? "all" : layers, o.where,
                         format_double(o.scale), o.free_space ? 1 : 0);
    }
    default:
      return {};
  }
}

Status scene_hash(const std::string& path, std::string& out) {
  std::unique_ptr<XXH3_state_t, decltype(&XXH3_freeState)> state(XXH3_createState(), &XXH3_freeState);
  if (!state || XXH3_128bits_reset(state.get()) != XXH_OK) return Status::internal("cannot start an XXH3 hash");
  TECM_RETURN_IF_ERROR(hash_file(state.get(), path, true));
  if (extension(path) == "shp") {  // a Shapefile is several files: the sidecars count too
    const std::string stem = path.substr(0, path.size() - 4);
    for (const char* side : {".shx", ".dbf", ".prj", ".cpg"}) {
      // A separator, so that moving bytes between files changes the hash.
      XXH3_128bits_update(state.get(), side, std::strlen(side));
      TECM_RETURN_IF_ERROR(hash_file(state.get(), stem + side, false));
    }
  }
  XXH128_canonical_t canonical;
  XXH128_canonicalFromHash(&canonical, XXH3_128bits_digest(state.get()));
  out = "xxh3-128:";
  for (unsigned char b : canonical.digest) out += fmt::format("{:02x}", b);
  return {};
}

std::string ImportReport::summary() const {
  switch (format) {
    case SceneFormat::obj:
      return fmt::format(
          "OBJ: {} vertices, {} faces ({} triangles): {} walkable, {} too steep (blocking or walls), {} outside "
          "--floor, {} degenerate{}; free space: {} area(s), {} island(s), {} wall piece(s)",
          vertices, faces, triangles, walkable, steep, outside_band, degenerate,
          inverted ? fmt::format(", {} wound against their normals", inverted) : std::string(), free_components,
          islands, walls);
    case SceneFormat::ogr:
      return fmt::format("GIS: {} features: {} polygons, {} lines, {} points; {} empty, {} skipped{}", features,
                         polygons, lines, points, empty, skipped,
                         free_components || islands
                             ? fmt::format("; free space: {} area(s), {} island(s)", free_components, islands)
                             : std::string());
    default:
      return {};
  }
}

}  // namespace tecm
