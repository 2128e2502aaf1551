// The options every scene-reading command shares (src/cli/scene_options.h).
#include "tiled_ecm/src/cli/scene_options.h"

#include <fmt/format.h>

#include <cmath>

#include "tiled_ecm/src/text.h"

namespace tecm::cli {

void add_import_options(CLI::App* cmd, ImportOptions& o) {
  const std::string obj = "OBJ meshes";
  cmd->add_option("--up", o.up, "OBJ: the up axis, x, y or z; the floor is seen from above along it")
      ->check(CLI::IsMember({'x', 'y', 'z'}))
      ->group(obj)
      ->capture_default_str();
  cmd->add_option("--max-slope", o.max_slope,
                  "OBJ: a face is walkable floor when its normal (by its winding) is within this many degrees of up; "
                  "steeper faces block what they cover seen from above, and vertical ones are thin walls")
      ->check(CLI::Range(0.0, 89.999))
      ->group(obj)
      ->capture_default_str();
  cmd->add_option_function<std::vector<double>>(
         "--floor",
         [&o](const std::vector<double>& v) {
           o.band = true;
           o.floor0 = v[0];
           o.floor1 = v[1];
         },
         "OBJ: only faces reaching into this band of heights along up count (one floor of a multi-storey level); "
         "default: every height")
      ->expected(2)
      ->type_name("Y0 Y1")
      ->group(obj);
  cmd->add_flag("--two-sided", o.two_sided,
                "OBJ: a face wound the other way (facing down) within the slope is floor too, for meshes whose "
                "winding is reversed")
      ->group(obj);
  const std::string gis = "GIS vector data (GDAL/OGR)";
  cmd->add_option("--layer", o.layers, "GIS: read only this layer (repeatable); default: every layer")
      ->type_name("NAME")
      ->group(gis);
  cmd->add_option("--where", o.where, "GIS: an OGR attribute filter (SQL WHERE syntax) on every layer read")
      ->type_name("SQL")
      ->group(gis);
  cmd->add_option("--scale", o.scale, "GIS: world units per coordinate unit of the data")
      ->check(CLI::PositiveNumber)
      ->group(gis)
      ->capture_default_str();
  cmd->add_flag("--free-space", o.free_space,
                "GIS: polygons are the free space (their box is the boundary, the rest of it obstacle) instead of "
                "obstacles")
      ->group(gis);
}

void add_build_settings(CLI::App* cmd, BuildSettings& s) {
  cmd->add_option("--tile", s.tile,
                  "Tile side in world units: the scene is cut into square cores of this side, built in parallel "
                  "and merged; the result equals the single-tile build.  auto (the default) chooses a power of two "
                  "in grid steps from the scene and the threads: about 12000 sites per occupied tile, enough tiles "
                  "for every thread, one tile for small scenes (docs/TILING.md); the summary says what it chose.  "
                  "0 builds the whole scene as one tile (the single-tile reference)")
      ->check(CLI::Validator(
          [](const std::string& v) -> std::string {
            if (v == "auto") return {};
            std::size_t used = 0;
            double d = 0;
            try {
              d = std::stod(v, &used);
            } catch (const std::exception&) {
              used = 0;
            }
            if (used != v.size() || !std::isfinite(d) || d < 0)
              return fmt::format("--tile {}: expected auto, 0 (one tile) or a size in world units greater than 0", v);
            return {};
          },
          "", "tile"))
      ->type_name("auto|UNITS")
      ->capture_default_str();
  cmd->add_option("--overlap", s.overlap,
                  "Halo of every tile's first window around its core, world units.  Default: learned from the "
                  "tiles already done (a quarter more than the farthest their clearance disks reached past their "
                  "cores), at most tile / 8, which the first tiles use.  A window too small for the finality rule "
                  "grows by itself, so this trades first-try success against work, never correctness")
      ->check(CLI::PositiveNumber)
      ->type_name("UNITS");
  cmd->add_option("--backend", s.backend,
                  "Voronoi backend: boost (Boost.Polygon, the default), cgal (CGAL Segment_Delaunay_graph_2, the "
                  "exact reference) or gpu (distance functions rendered through headless EGL/OpenGL 4.5 give the "
                  "topology; every vertex and edge is proven against the sites, and a tile that cannot be proven "
                  "is computed by boost and counted: the summary line and /tiles fallback)")
      ->check(CLI::IsMember({"boost", "cgal", "gpu"}))
      ->capture_default_str();
  cmd->add_option(
         "--gpu-resolution", s.gpu_resolution,
         "gpu: pixels on the longer side of each tile's rendered box (16 .. the device's largest "
         "renderbuffer, 16384 on Mesa's llvmpipe).  The ECM is the same at any resolution: vertices finer than a "
         "pixel are found by search, and a tile with too many of them falls back to boost")
      ->capture_default_str();
  cmd->add_option("--grid", s.grid,
                  "World units per integer grid step that coordinates snap to.  Default 0: automatic, the power "
                  "of two for which the scene spans at most 2^30 steps.  With a step, every coordinate x needs "
                  "|x / step| <= 2^31 - 1")
      ->check(CLI::NonNegativeNumber)
      ->type_name("UNITS")
      ->capture_default_str();
  cmd->add_flag("--strict", s.strict,
                "Refuse, instead of repairing, a ring that crosses or touches itself (after snapping): the first "
                "one is an error naming its line (exit 2, no output).  Without it such a ring is the region it winds "
                "around a nonzero number of times, its zero-width parts are kept as walls, and the summary names "
                "the lines repaired");
  cmd->add_option("--deflate", s.deflate, "zlib compression level of the HDF5 datasets, 0 (none) to 9")
      ->check(CLI::Range(0, 9))
      ->capture_default_str();
  cmd->add_option("--format", s.format,
                  "File layout.  1 (the default): the ECM in canonical order, built in memory.  2: tile-major "
                  "(docs/FORMAT.md \"format_version 2\"): each tile's part of the ECM is written as soon as the "
                  "tile is final and freed, so memory holds the sites, the tiles in flight (two per thread) and the "
                  "portals, never the whole ECM; the same ECM as 1 when joined (check, diff and render read both)")
      ->check(CLI::Range(1, 2))
      ->capture_default_str();
  add_import_options(cmd, s.import);
}

ImportOptions import_options(const BuildSettings& s) {
  ImportOptions o = s.import;
  o.grid = s.grid;
  return o;
}

BuildOptions build_options(const BuildSettings& s, const std::string& scene) {
  BuildOptions options;
  options.grid = s.grid;
  options.strict = s.strict;
  options.backend = s.backend;
  options.gpu_resolution = s.gpu_resolution;
  options.source = scene;
  options.tile_auto = s.tile == "auto";
  options.tile = options.tile_auto ? 0 : std::stod(s.tile);  // checked by the option's validator
  options.overlap = s.overlap;
  return options;
}

std::string settings_text(const BuildSettings& s, const std::string& scene) {
  std::string text = fmt::format("format={} tile={} grid={} overlap={} backend={} strict={} deflate={}", s.format,
                                 s.tile, format_double(s.grid), s.overlap < 0 ? "learned" : format_double(s.overlap),
                                 s.backend, s.strict ? 1 : 0, s.deflate);
  if (s.backend == "gpu") text += fmt::format(" gpu_resolution={}", s.gpu_resolution);
  const std::string import = import_options_text(scene, s.import);
  if (!import.empty()) text += fmt::format(" import={} {}", format_name(scene_format(scene)), import);
  return text;
}

std::string default_output(const std::string& scene) {
  if (scene == "-") return "stdin.ecm.h5";
  const std::size_t slash = scene.find_last_of('/');
  const std::size_t dot = scene.find_last_of('.');
  const std::string stem =
      dot != std::string::npos && (slash == std::string::npos || dot > slash) ? scene.substr(0, dot) : scene;
  return stem + ".ecm.h5";
}

}  // namespace tecm::cli
