// `tiled_ecm import IN -o OUT.pri`: an OBJ level mesh or GIS vector data as a
// .pri scene (docs/IMPORT.md).  Every command reads those formats directly;
// import writes the scene they become, to look at, edit or keep.
#include <fmt/format.h>

#include "tiled_ecm/import/scene_input.h"
#include "tiled_ecm/io/atomic_file.h"
#include "tiled_ecm/io/pri_writer.h"
#include "tiled_ecm/src/cli/commands.h"
#include "tiled_ecm/src/cli/scene_options.h"

namespace tecm::cli {
namespace {

struct ImportCommand {
  std::string input, output;
  ImportOptions import;
  bool quiet = false;
};

Status run_import(const ImportCommand& o) {
  std::string output = o.output;
  if (output.empty()) {
    if (scene_format(o.input) == SceneFormat::pri)
      return Status::usage(fmt::format("{} is a .pri scene already; name the copy with -o", o.input));
    const std::string ecm = default_output(o.input);
    output = ecm.substr(0, ecm.size() - 7) + ".pri";  // the name with .pri for its extension
  }
  if (output != "-") {
    const std::string inputs[] = {o.input}, outputs[] = {output};
    TECM_RETURN_IF_ERROR(check_outputs(inputs, outputs));
  }
  ImportReport report;
  const std::string comment = fmt::format("imported by tiled_ecm import from {} ({} {})", o.input,
                                          format_name(scene_format(o.input)), import_options_text(o.input, o.import));
  // Each primitive is checked as the .pri reader would check it, so that
  // what is written reads back.
  TECM_RETURN_IF_ERROR(write_pri_file(
      output,
      [&](SceneSink& writer) {
        ValidatingSink checked(writer);
        return read_scene_file(o.input, checked, o.import, &report);
      },
      comment));
  if (!o.quiet) {
    for (const std::string& w : report.warnings) fmt::print(stderr, "tiled_ecm: warning: {}\n", w);
    if (report.format != SceneFormat::pri) fmt::print(stderr, "{}: {}\n", o.input, report.summary());
    if (output != "-") fmt::print(stderr, "wrote {}\n", output);
  }
  return {};
}

}  // namespace

void add_import_command(CLI::App& app, std::function<Status()>& run) {
  auto o = std::make_shared<ImportCommand>();
  CLI::App* cmd = app.add_subcommand(
      "import",
      "Write the .pri scene that an OBJ level mesh or a GIS vector file becomes (docs/IMPORT.md).  build, check "
      "and batch read those formats directly; import shows what they read.  Reports what was read and dropped; "
      "bad input is an error naming the file and its line (OBJ) or feature (GIS), exit 2, and writes nothing");
  cmd->add_option("input", o->input,
                  "The mesh (.obj) or GIS file (.geojson, .shp, .gpkg, ... : any vector format "
                  "GDAL reads, by extension)")
      ->required()
      ->type_name("IN");
  cmd->add_option("-o,--output", o->output, "The .pri to write ('-': standard output).  Default: IN with .pri")
      ->type_name("OUT.pri");
  cmd->add_option("--grid", o->import.grid,
                  "World units per grid step, as build's --grid: areas an importer computes (an OBJ floor, "
                  "--free-space) are exact on that grid.  Default 0: the grid build chooses")
      ->check(CLI::NonNegativeNumber)
      ->type_name("UNITS");
  add_import_options(cmd, o->import);
  cmd->add_flag("-q,--quiet", o->quiet, "Print nothing but errors");
  cmd->callback([o, &run] { run = [o] { return run_import(*o); }; });
}

}  // namespace tecm::cli
