// `tiled_ecm [build] SCENE.pri`: the whole pipeline (normalize, tiles of
// Voronoi and medial axis in parallel, merge, ECM), written to SCENE.ecm.h5.
// --tile 0 builds the single-tile reference.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sys/resource.h>

#include "io/ecm_h5.h"
#include "io/pri_reader.h"
#include "src/cli/commands.h"
#include "src/cli/memory.h"
#include "src/pipeline.h"
#include "src/text.h"

namespace tecm::cli {
namespace {

struct BuildCommand {
  std::string scene;
  std::string output;
  double grid = 0;
  double tile = 4096;
  double overlap = -1;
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

/// Tiles done / total, rate and ETA on stderr: one line redrawn on a
/// terminal, else a plain line every 10% (or 10 s).
class TileProgress {
 public:
  TileProgress() : tty_(::isatty(2) != 0), start_(std::chrono::steady_clock::now()), last_(start_) {}
  void update(std::uint64_t done, std::uint64_t total) {
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double since_last = std::chrono::duration<double>(now - last_).count();
    const bool end = done == total;
    if (tty_) {
      if (!end && since_last < 0.1) return;
    } else {
      const std::uint64_t decile = total ? done * 10 / total : 10;
      if (!end && decile == last_decile_ && since_last < 10) return;
      last_decile_ = decile;
    }
    last_ = now;
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0;
    std::fprintf(stderr, "%stiled_ecm: tiles %llu/%llu (%.1f%%), %.1f tiles/s, ETA %.0f s%s", tty_ ? "\r" : "",
                 static_cast<unsigned long long>(done), static_cast<unsigned long long>(total),
                 total ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0, rate, eta,
                 tty_ ? (end ? "\n" : "\x1b[K") : "\n");
  }

 private:
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
  std::uint64_t last_decile_ = 0;
};

Status run_build(const BuildCommand& o) {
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
  options.tile = o.tile;
  options.overlap = o.overlap;
  auto progress = std::make_shared<TileProgress>();
  if (!o.quiet) options.on_tile = [progress](std::uint64_t done, std::uint64_t total) { progress->update(done, total); };
  const bool quiet = o.quiet;  // progress on stderr, so that stdout keeps the report
  options.on_stage = [quiet](std::string_view stage, double seconds) {
    if (!quiet)
      std::fprintf(stderr, "tiled_ecm: %.*s done in %.3f s (memory %.0f MiB, peak so far %.0f MiB)\n",
                   static_cast<int>(stage.size()), stage.data(), seconds, current_rss_mib(), peak_rss_mib());
  };
  BuildResult result;
  const std::string counts = describe_counts(scene.counts());
  TECM_RETURN_IF_ERROR(build(std::move(scene), options, result));  // frees the scene after normalizing

  const auto write_start = std::chrono::steady_clock::now();
  EcmFile file;
  file.info.source = o.scene;
  file.info.backend = o.backend;
  set_obstacles(result.sites, file);
  file.ecm = std::move(result.ecm);
  const GridSpec& g = result.sites.grid;
  file.info.tile = o.tile;
  file.info.overlap = static_cast<double>(result.halo) * g.step;
  std::uint32_t max_iterations = 1;
  if (result.tiles.empty()) {  // the single tile: the sites' box
    TileStats tile;
    for (int i = 0; i < 4; ++i) tile.core[i] = tile.window[i] = file.info.bbox[i];
    tile.sites = result.sites.points.size() + result.sites.segments.size();
    tile.nodes = file.ecm.nodes.size();
    tile.seconds = result.seconds_voronoi + result.seconds_medial_axis;
    file.tiles.push_back(tile);
  }
  for (const TileSummary& t : result.tiles) {
    TileStats tile;
    for (int i = 0; i < 4; ++i) {
      const double origin = i % 2 == 0 ? g.origin.x : g.origin.y;
      tile.core[i] = origin + static_cast<double>(t.core[i]) * g.step;
      tile.window[i] = origin + static_cast<double>(t.window[i]) * g.step;
    }
    tile.sites = t.sites;
    tile.nodes = t.nodes;
    tile.iterations = t.iterations;
    tile.seconds = t.seconds;
    max_iterations = std::max(max_iterations, t.iterations);
    file.tiles.push_back(tile);
  }
  const std::string output = o.output.empty() ? default_output(o.scene) : o.output;
  H5WriteOptions h5;
  h5.deflate = o.deflate;
  TECM_RETURN_IF_ERROR(write_ecm_h5(output, file, h5));
  const double write_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!o.quiet) {
    std::printf("%s: %s\n", o.scene.c_str(), counts.c_str());
    std::printf("  grid %s\n", grid_text(result.sites.grid).c_str());
    std::printf("  normalized: %s\n", describe(result.normalize).c_str());
    for (const std::string& w : result.normalize.warnings) std::printf("  warning: %s\n", w.c_str());
    if (result.tiles.empty()) {
      std::printf("  one tile (--tile 0)\n");
      std::printf("  seconds: read %.3f, normalize %.3f, voronoi %.3f, medial axis %.3f, write %.3f\n", read_seconds,
                  result.seconds_normalize, result.seconds_voronoi, result.seconds_medial_axis, write_seconds);
    } else {
      std::uint64_t grown = 0;
      for (const TileSummary& t : result.tiles) grown += t.iterations > 1;
      std::printf("  %u x %u tiles of %s world units, halo %s; %llu grew their window (at most %u windows); %llu seam "
                  "points joined\n",
                  result.tiles_x, result.tiles_y, format_double(file.info.tile).c_str(),
                  format_double(file.info.overlap).c_str(), static_cast<unsigned long long>(grown), max_iterations,
                  static_cast<unsigned long long>(result.seam_points));
      std::printf("  seconds: read %.3f, normalize %.3f, tiles %.3f, merge %.3f, ECM %.3f, write %.3f\n", read_seconds,
                  result.seconds_normalize, result.seconds_tiles, result.seconds_merge, result.seconds_medial_axis,
                  write_seconds);
      const double* p = result.tile_phase_seconds;
      std::printf("  tile seconds, summed over tiles: sites %.3f, voronoi %.3f, medial axis %.3f, finality %.3f, clip "
                  "%.3f\n",
                  p[0], p[1], p[2], p[3], p[4]);
      const double* m = result.medial_axis.phase_seconds;
      std::printf("  ECM seconds: order and pieces %.3f, chains %.3f, output %.3f\n", m[3], m[4], m[5]);
    }
    const Ecm& e = file.ecm;
    std::printf("%s: %zu sites (%zu points, %zu segments), %zu ECM vertices, %zu edges, %llu event points, %zu "
                "components, %.3f s, peak memory %.1f MiB\n",
                output.c_str(), result.sites.points.size() + result.sites.segments.size(), result.sites.points.size(),
                result.sites.segments.size(), e.vertices.size(), e.edges.size(),
                static_cast<unsigned long long>(e.event_points), e.components.size(), total, peak_rss_mib());
  }
  return {};
}

}  // namespace

double current_rss_mib() {
  long pages = 0, resident = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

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
                  "Tile side in world units: the scene is cut into square cores of this side, built in parallel "
                  "and merged; the result equals the single-tile build.  Aim for 2k-50k sites per tile.  0 builds "
                  "the whole scene as one tile (the single-tile reference)")
      ->check(CLI::NonNegativeNumber)
      ->type_name("UNITS")
      ->capture_default_str();
  cmd->add_option("--overlap", o->overlap,
                  "Halo of every tile's first window around its core, world units.  Default: learned from the "
                  "tiles already done (a quarter more than the farthest their clearance disks reached past their "
                  "cores), at most tile / 8, which the first tiles use.  A window too small for the finality rule "
                  "grows by itself, so this trades first-try success against work, never correctness")
      ->check(CLI::PositiveNumber)
      ->type_name("UNITS");
  cmd->add_option("--threads", o->threads, "Worker threads (one TBB arena); 0 = all cores.  Tiles run in parallel; the output does not depend on this")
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
