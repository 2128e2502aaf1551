// `tiled_ecm check SCENE.pri FILE.ecm.h5` (src/check/checker.h) and
// `tiled_ecm diff A.ecm.h5 B.ecm.h5`: the ECM against its scene, and two ECMs
// against each other by their defining-site keys.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/import/scene_input.h"
#include "tiled_ecm/src/check/checker.h"
#include "tiled_ecm/src/check/diff.h"
#include "tiled_ecm/src/cli/commands.h"
#include "tiled_ecm/src/cli/scene_options.h"
#include "tiled_ecm/src/text.h"

namespace tecm::cli {
namespace {

struct CheckCommand {
  std::string scene, file;
  ImportOptions import;
  double tolerance = 1e-9;
  bool quiet = false;
};

/// Whether the file at `path` begins with HDF5's signature.
bool looks_like_hdf5(const std::string& path) {
  char head[4] = {};
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  const std::size_t n = std::fread(head, 1, sizeof head, f);
  std::fclose(f);
  return n == sizeof head && std::memcmp(head, "\x89HDF", 4) == 0;
}

Status run_check(const CheckCommand& o) {
  if (looks_like_hdf5(o.scene) && !looks_like_hdf5(o.file))
    return Status::usage(
        fmt::format("{} is an HDF5 file and {} is not: the arguments are swapped? expected "
                    "'tiled_ecm check SCENE.pri FILE.ecm.h5'",
                    o.scene, o.file));
  EcmFile file;
  TECM_RETURN_IF_ERROR(read_ecm_h5(o.file, file, /*validate=*/false));
  // An imported scene's areas are computed on the grid of the build.
  ImportOptions import = o.import;
  // A file whose origin is 0 was built on --grid (or on an automatic grid
  // centred there, which that same step gives again).
  if (scene_format(o.scene) != SceneFormat::pri && std::isfinite(file.info.grid) && file.info.grid > 0 &&
      file.info.origin[0] == 0 && file.info.origin[1] == 0)
    import.grid = file.info.grid;
  Scene scene;
  TECM_RETURN_IF_ERROR(read_scene_file(o.scene, scene, import));
  CheckOptions options;
  options.tolerance = o.tolerance;
  CheckReport r;
  TECM_RETURN_IF_ERROR(check_ecm(scene, file, options, r));
  if (o.quiet) {
    if (!r.ok()) return Status::internal(fmt::format("{} failed for {}", counted(r.failure_count, "check"), o.file));
    return {};
  }
  fmt::print("check {} against {} (tolerance {} world units):\n", o.file, o.scene, format_double(r.tolerance_world));
  fmt::print("  {} nodes and {} samples along edges, {} vertices checked\n", r.nodes, r.samples, r.vertices);
  fmt::print("  components: {} in the ECM, {} in free space\n", r.ecm_components, r.free_components);
  fmt::print("  Held imprecision (exact, GMP): mean {:.3g}, max {:.3g}\n", r.held_mean, r.held_max);
  fmt::print(
      "  floor (exact nodes rounded to doubles, MPFR): mean {:.3g}, max {:.3g} over {} nodes (the stored: mean {:.3g} "
      "there; {} of them are the exact node correctly rounded)\n",
      r.floor_mean, r.floor_max, r.floor_nodes, r.floor_held_mean, r.floor_same);
  if (r.floor_unmet > 0)
    fmt::print("  not in the floor: {} of four or more sites that meet at no one point (nearby vertices merged)\n",
               counted(r.floor_unmet, "node"));
  for (const std::string& f : r.failures) fmt::print("  FAIL {}\n", f);
  if (r.failure_count > r.failures.size())
    fmt::print("  ... and {} more failures\n", r.failure_count - r.failures.size());
  if (!r.ok()) return Status::internal(fmt::format("{} failed for {}", counted(r.failure_count, "check"), o.file));
  fmt::print("OK\n");
  return {};
}

struct DiffCommand {
  std::string a, b;
  double tolerance = 1e-9;
  bool quiet = false;
};

Status run_diff(const DiffCommand& o) {
  EcmFile a, b;
  TECM_RETURN_IF_ERROR(read_ecm_h5(o.a, a));
  TECM_RETURN_IF_ERROR(read_ecm_h5(o.b, b));
  const DiffReport r = diff_ecms(a, b, o.tolerance, o.a, o.b);
  if (r.same()) {
    if (!o.quiet)
      fmt::print("same ECM: {}, {}, {} (tolerance {} world units)\n",
                 counted(a.ecm.vertices.size(), "vertex", "vertices"), counted(a.ecm.edges.size(), "edge"),
                 counted(a.ecm.event_points, "event point"), format_double(r.tolerance_world));
    return {};
  }
  if (!o.quiet) {
    for (const std::string& d : r.first) fmt::print("{}\n", d);
    if (r.count > r.first.size()) fmt::print("... and {} more differences\n", r.count - r.first.size());
  }
  return Status::internal(fmt::format("{} between {} and {}", counted(r.count, "difference"), o.a, o.b));
}

}  // namespace

void add_check_command(CLI::App& app, std::function<Status()>& run) {
  auto o = std::make_shared<CheckCommand>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Verify an ECM against its scene without trusting the builder: the file's obstacles must be the scene's sites "
      "(normalized again here), every node and sample along every edge equidistant to its sites, nearest to them, "
      "left and right on the correct sides, in free space; lengths and least clearances measured again; branches and "
      "components counted.  Exit 0 if every check holds, 1 if the ECM is wrong for this scene (any failed check or "
      "inconsistency in the file), 2 if the scene or the file cannot be read (not a .ecm.h5 of this format, a missing "
      "dataset, a bad .pri)");
  cmd->add_option("scene", o->scene,
                  "The scene the ECM was built from, in any format build reads (with the same import options)")
      ->required()
      ->type_name("SCENE");
  cmd->add_option("file", o->file, "The ECM")->required()->type_name("FILE.ecm.h5");
  cmd->add_option("--tolerance", o->tolerance, "Distances must agree to this fraction of the scene's extent")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", o->quiet, "Print nothing but errors: the exit code says whether the ECM passed");
  add_import_options(cmd, o->import);
  cmd->callback([o, &run] { run = [o] { return run_check(*o); }; });
}

void add_diff_command(CLI::App& app, std::function<Status()>& run) {
  auto o = std::make_shared<DiffCommand>();
  CLI::App* cmd = app.add_subcommand("diff", "Compare two ECMs by their defining sites; exit 0 iff they have the same "
                                             "topology and positions within the tolerance");
  cmd->add_option("a", o->a, "The first ECM")->required()->type_name("A.ecm.h5");
  cmd->add_option("b", o->b, "The second ECM")->required()->type_name("B.ecm.h5");
  cmd->add_option("--tolerance,--tol", o->tolerance,
                  "Positions must agree to this fraction of the scene's extent (--tol: the old spelling)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", o->quiet, "Print nothing but errors: the exit code says whether the ECMs are the same");
  cmd->callback([o, &run] { run = [o] { return run_diff(*o); }; });
}

}  // namespace tecm::cli
