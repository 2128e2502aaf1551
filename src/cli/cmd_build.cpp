// `tiled_ecm [build] SCENE.pri`: for now the scene stage only — read, check,
// and choose the integer grid — and a report of what was found.  The ECM
// stages (normalization, Voronoi, medial axis, HDF5 output) come with issue 3;
// until then no .ecm.h5 file is written, and the command says so.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sys/resource.h>

#include "io/pri_reader.h"
#include "src/cli/commands.h"
#include "src/grid.h"
#include "src/scene.h"
#include "src/text.h"

namespace tecm::cli {
namespace {

struct BuildOptions {
  std::string scene;
  double grid = 0;
  bool quiet = false;
};

std::string grid_text(const GridSpec& g) {
  std::string s = g.automatic ? "2^" + std::to_string(g.step_log2) + " = " + format_double(g.step)
                              : format_double(g.step);
  s += " world units per step (" + std::string(g.automatic ? "automatic" : "--grid") + "); the scene spans " +
       format_double(std::round(g.span_steps)) + " steps";
  return s;
}

Status run_build(const BuildOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  Scene scene;
  PriReadOptions read;
  read.grid = o.grid;
  TECM_RETURN_IF_ERROR(read_pri_file(o.scene, scene, read));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  Bbox box;
  Status s = walkable_box(scene, box);
  if (!s.ok()) return Status::bad_input(s.message(), SourceLocation{o.scene});
  GridSpec grid;
  s = choose_grid(box, o.grid, grid);
  if (!s.ok()) return s.code() == StatusCode::usage ? s : Status::bad_input(s.message(), SourceLocation{o.scene});

  if (!o.quiet) {
    std::printf("%s: %s\n", o.scene.c_str(), describe_counts(scene.counts()).c_str());
    std::printf("  walkable box [%s, %s] x [%s, %s]%s\n", format_double(box.xmin).c_str(),
                format_double(box.xmax).c_str(), format_double(box.ymin).c_str(), format_double(box.ymax).c_str(),
                scene.has_boundary() ? "" : " (no boundary: the obstacles' box grown by 5%)");
    std::printf("  grid %s\n", grid_text(grid).c_str());
    std::printf("  read in %.3f s, peak memory %.1f MiB\n", seconds, peak_rss_mib());
    std::printf("tiled_ecm: this version reads and checks the scene only; the ECM stages (normalization, "
                "Voronoi, medial axis, HDF5 output) arrive with issue 3, so no .ecm.h5 is written\n");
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
  auto options = std::make_shared<BuildOptions>();
  CLI::App* cmd = app.add_subcommand(
      "build", "Build the ECM of a scene (the default command: 'tiled_ecm SCENE.pri' means 'tiled_ecm build SCENE.pri')");
  cmd->add_option("scene", options->scene, "The scene, a .pri file (docs/FORMAT.md); '-' reads standard input")
      ->required()
      ->type_name("SCENE.pri");
  cmd->add_option("--grid", options->grid,
                  "World units per integer grid step that coordinates snap to.  Default 0: automatic, the power "
                  "of two for which the scene spans at most 2^30 steps.  With a step, every coordinate x needs "
                  "|x / step| <= 2^31 - 1")
      ->check(CLI::NonNegativeNumber)
      ->type_name("UNITS")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", options->quiet, "Print nothing but errors");
  cmd->callback([options, &run] { run = [options] { return run_build(*options); }; });
}

}  // namespace tecm::cli
