// `tiled_ecm [build] SCENE.pri`: the whole pipeline on one tile (normalize,
// Voronoi, medial axis), written to SCENE.ecm.h5.  The tiled parallel build
// (--tile > 0) arrives with issue 4; until then --tile must be 0.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sys/resource.h>

#include "io/ecm_h5.h"
#include "io/pri_reader.h"
#include "src/cli/commands.h"
#include "src/pipeline.h"
#include "src/text.h"

namespace tecm::cli {
namespace {

struct BuildCommand {
  std::string scene;
  std::string output;
  double grid = 0;
  double tile = 0;
  int threads = 0;
  std::string backend = "boost";
  int deflate = 0;
  bool quiet = false;
};

std::string default_output(const std::string& scene) {
  if (scene == "-") return "stdin.ecm.h5";
  const std::size_t slash = scene.find_last_of('/');
  const std::size_t dot = scene.find_last_of('.');
  const std::string stem = dot != std::string::npos && (slash == std::string::npos || dot > slash) ? scene.substr(0, dot) : scene;
  return stem + ".ecm.h5";
}

std::string grid_text(const GridSpec& g) {
  std::string s = g.automatic ? "2^" + std::to_string(g.step_log2) + " = " + format_double(g.step) : format_double(g.step);
  return s + " world units per step (" + (g.automatic ? "automatic" : "--grid") + "), the scene spans " +
         format_double(std::round(g.span_steps)) + " steps";
}

Status run_build(const BuildCommand& o) {
  if (o.tile != 0)
    return Status::usage("--tile " + format_double(o.tile) +
                         ": the tiled parallel build is not in this version (issue 4); use --tile 0, the whole "
                         "scene as one tile");
  const auto start = std::chrono::steady_clock::now();
  Scene scene;
  PriReadOptions read;
  read.grid = o.grid;
  TECM_RETURN_IF_ERROR(read_pri_file(o.scene, scene, read));
  const double read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  BuildOptions options;
  options.grid = o.grid;
  options.backend = o.backend;
  options.source = o.scene;
  options.threads = o.threads;
  if (!o.quiet)  // progress on stderr, so that stdout keeps the report
    options.on_stage = [](std::string_view stage, double seconds) {
      std::fprintf(stderr, "tiled_ecm: %.*s done in %.3f s\n", static_cast<int>(stage.size()), stage.data(), seconds);
    };
  BuildResult result;
  TECM_RETURN_IF_ERROR(build_single_tile(scene, options, result));

  const auto write_start = std::chrono::steady_clock::now();
  EcmFile file;
  file.info.source = o.scene;
  file.info.backend = o.backend;
  file.info.tile = 0;
  file.info.overlap = 0;
  set_obstacles(result.sites, file);
  file.ecm = result.ecm;
  TileStats tile;
  for (int i = 0; i < 2; ++i) {
    tile.core[i] = tile.window[i] = file.info.bbox[i];
    tile.core[i + 2] = tile.window[i + 2] = file.info.bbox[i + 2];
  }
  tile.sites = result.sites.points.size() + result.sites.segments.size();
  tile.nodes = result.ecm.nodes.size();
  tile.seconds = result.seconds_voronoi + result.seconds_medial_axis;
  file.tiles.push_back(tile);
  const std::string output = o.output.empty() ? default_output(o.scene) : o.output;
  H5WriteOptions h5;
  h5.deflate = o.deflate;
  TECM_RETURN_IF_ERROR(write_ecm_h5(output, file, h5));
  const double write_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!o.quiet) {
    std::printf("%s: %s\n", o.scene.c_str(), describe_counts(scene.counts()).c_str());
    std::printf("  grid %s\n", grid_text(result.sites.grid).c_str());
    std::printf("  normalized: %s\n", describe(result.normalize).c_str());
    for (const std::string& w : result.normalize.warnings) std::printf("  warning: %s\n", w.c_str());
    std::printf("  seconds: read %.3f, normalize %.3f, voronoi %.3f, medial axis %.3f, write %.3f\n", read_seconds,
                result.seconds_normalize, result.seconds_voronoi, result.seconds_medial_axis, write_seconds);
    const Ecm& e = result.ecm;
    std::printf("%s: %zu sites (%zu points, %zu segments), %zu ECM vertices, %zu edges, %llu event points, %zu "
                "components, %.3f s, peak memory %.1f MiB\n",
                output.c_str(), result.sites.points.size() + result.sites.segments.size(), result.sites.points.size(),
                result.sites.segments.size(), e.vertices.size(), e.edges.size(),
                static_cast<unsigned long long>(e.event_points), e.components.size(), total, peak_rss_mib());
  }
  return {};
}

}  // namespace

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

void add_build_command(CLI::App& app, std::function<Status()>& run) {
  auto o = std::make_shared<BuildCommand>();
  CLI::App* cmd = app.add_subcommand(
      "build", "Build the ECM of a scene (the default command: 'tiled_ecm SCENE.pri' means 'tiled_ecm build SCENE.pri')");
  cmd->add_option("scene", o->scene, "The scene, a .pri file (docs/FORMAT.md); '-' reads standard input")
      ->required()
      ->type_name("SCENE.pri");
  cmd->add_option("-o,--output", o->output, "The HDF5 file to write.  Default: the scene's name with .ecm.h5 for .pri")
      ->type_name("OUT.ecm.h5");
  cmd->add_option("--tile", o->tile,
                  "Tile side in world units; 0 (the default for now) builds the whole scene as one tile, the "
                  "single-tile reference.  Tiles > 0 come with the tiled build (issue 4)")
      ->check(CLI::NonNegativeNumber)
      ->type_name("UNITS")
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Worker threads (one TBB arena); 0 = all cores.  On one tile they share the medial axis stage")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--backend", o->backend, "Voronoi backend: boost (Boost.Polygon, the default) or cgal (CGAL Segment_Delaunay_graph_2, the exact reference)")
      ->check(CLI::IsMember({"boost", "cgal"}))
      ->capture_default_str();
  cmd->add_option("--grid", o->grid,
                  "World units per integer grid step that coordinates snap to.  Default 0: automatic, the power "
                  "of two for which the scene spans at most 2^30 steps.  With a step, every coordinate x needs "
                  "|x / step| <= 2^31 - 1")
      ->check(CLI::NonNegativeNumber)
      ->type_name("UNITS")
      ->capture_default_str();
  cmd->add_option("--deflate", o->deflate, "zlib compression level of the HDF5 datasets, 0 (none) to 9")
      ->check(CLI::Range(0, 9))
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", o->quiet, "Print nothing but errors");
  cmd->callback([o, &run] { run = [o] { return run_build(*o); }; });
}

}  // namespace tecm::cli
