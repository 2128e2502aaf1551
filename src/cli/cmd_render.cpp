// `tiled_ecm render FILE.ecm.h5 -o OUT.png|OUT.svg`: the ECM and its
// obstacles drawn with Cairo (src/render/render.h).
#include <chrono>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tiled_ecm/io/atomic_file.h"
#include "tiled_ecm/src/cli/commands.h"
#include "tiled_ecm/src/render/render.h"
#include "tiled_ecm/src/text.h"

namespace tecm::cli {
namespace {

struct RenderCommand {
  std::string input;
  RenderOptions options;
  std::vector<double> view, clearance_range;
  std::string markers = "auto";
  std::string path;
  bool quiet = false;
};

/// The route of `tiled_ecm path --format json` (its first line) in `file`.
Status read_path(const std::string& file, RenderOptions::Path& out) {
  std::ifstream in(file);
  if (!in) return Status::io_error("cannot open the path", SourceLocation{file});
  std::string line;
  std::uint64_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") != std::string::npos) break;
  }
  const auto bad = [&](const std::string& what) { return Status::bad_input(what, SourceLocation{file, n}); };
  nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    return bad("expected a JSON object, as 'tiled_ecm path --format json' writes");
  if (!j.contains("outcome") || !j["outcome"].is_string()) return bad("no \"outcome\"");
  if (j["outcome"] != "found")
    return bad("the route's outcome is '" + j["outcome"].get<std::string>() + "': nothing to draw");
  const auto points = [&](const char* key, std::size_t width, auto&& put) -> Status {
    if (!j.contains(key)) return {};
    if (!j[key].is_array()) return bad(fmt::format("\"{}\" is not an array", key));
    for (std::size_t k = 0; k < j[key].size(); ++k) {
      const auto& p = j[key][k];
      if (!p.is_array() || p.size() != width) return bad(fmt::format("\"{}\"[{}]: expected {} numbers", key, k, width));
      double v[3] = {0, 0, 0};
      for (std::size_t c = 0; c < width; ++c) {
        if (!p[c].is_number() || !std::isfinite(p[c].get<double>()))
          return bad(fmt::format("\"{}\"[{}]: expected {} finite numbers", key, k, width));
        v[c] = p[c].get<double>();
      }
      put(v);
    }
    return {};
  };
  TECM_RETURN_IF_ERROR(points("points", 2, [&](const double* v) { out.route.push_back({v[0], v[1]}); }));
  TECM_RETURN_IF_ERROR(points("shortest_points", 2, [&](const double* v) { out.shortest.push_back({v[0], v[1]}); }));
  TECM_RETURN_IF_ERROR(points("corridor", 3, [&](const double* v) {
    out.corridor.push_back({v[0], v[1], std::abs(v[2])});
  }));
  if (out.route.size() < 2) return bad("\"points\": expected a route of at least 2 points");
  if (j.contains("radius")) {
    if (!j["radius"].is_number() || !(j["radius"].get<double>() >= 0) || !std::isfinite(j["radius"].get<double>()))
      return bad("\"radius\": expected a finite number >= 0");
    out.radius = j["radius"].get<double>();
  }
  return {};
}

Status run_render(RenderCommand& o) {
  if (o.options.output == "-" && ::isatty(STDOUT_FILENO))
    return Status::usage("-o -: standard output is a terminal; send the PNG to a file or a pipe");
  {
    const std::string inputs[] = {o.input}, outputs[] = {o.options.output};
    TECM_RETURN_IF_ERROR(check_outputs(inputs, outputs));
  }
  if (!o.view.empty()) {
    o.options.has_view = true;
    std::copy(o.view.begin(), o.view.end(), o.options.view);
  }
  if (!o.clearance_range.empty()) {
    o.options.clearance = true;
    o.options.has_clearance_range = true;
    o.options.clearance_range[0] = o.clearance_range[0];
    o.options.clearance_range[1] = o.clearance_range[1];
  }
  if (!o.path.empty()) {
    RenderOptions::Path p;
    TECM_RETURN_IF_ERROR(read_path(o.path, p));
    o.options.path = std::move(p);
  }
  o.options.markers = o.markers == "on"    ? RenderOptions::Markers::on
                      : o.markers == "off" ? RenderOptions::Markers::off
                                           : RenderOptions::Markers::automatic;
  if (!o.quiet)
    o.options.on_stage = [](std::string_view stage, double seconds) {
      fmt::print(stderr, "tiled_ecm: render: {} done in {:.3f} s\n", stage, seconds);
    };
  const auto start = std::chrono::steady_clock::now();
  RenderReport r;
  TECM_RETURN_IF_ERROR(render_ecm(o.input, o.options, &r));
  if (!o.quiet) {
    std::FILE* say = o.options.output == "-" ? stderr : stdout;  // "-": the PNG is on stdout
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    fmt::print(say, "{}: {} x {} pixels of the view {} {} {} {} ({} pixels per unit)\n", o.options.output, r.width,
               r.height, format_double(r.view[0]), format_double(r.view[1]), format_double(r.view[2]),
               format_double(r.view[3]), format_double(r.scale));
    fmt::print(say,
               "  drawn: {} obstacle loops, {} thin walls, {} point obstacles, {}, {} vertices, {} event points{}\n",
               r.obstacle_loops, r.walls, r.points,
               r.tiles > 0 ? fmt::format("{} fragments from {} of {} tiles", r.edges, r.tiles_read, r.tiles)
                           : fmt::format("{} ECM edges", r.edges),
               r.vertices, r.event_points,
               r.markers ? "" : " (vertices and event points not marked: too dense at this scale; --markers on)");
    if (o.options.clearance)
      fmt::print(say, "  clearance colours from {:.6g} to {:.6g}{}\n", r.clearance_min, r.clearance_max,
                 r.clearance_clamped ? " (wider clearances clamped to the top colour)" : "");
    fmt::print(say, "  {:.3f} s\n", seconds);
  }
  return {};
}

}  // namespace

void add_render_command(CLI::App& app, std::function<Status()>& run) {
  auto o = std::make_shared<RenderCommand>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Draw an ECM file: obstacles filled, free space white, ECM edges exact (parabolic pieces sampled, not chords), "
      "vertices (red) and event points (orange) marked.  The file is streamed, so huge worlds render in bounded "
      "memory");
  cmd->add_option("file", o->input, "The ECM, a .ecm.h5 file written by 'tiled_ecm build'")
      ->required()
      ->type_name("FILE.ecm.h5");
  cmd->add_option("-o,--output", o->options.output,
                  "The image to write: .png (raster) or .svg (vector); '-' writes a PNG to standard output")
      ->required()
      ->type_name("OUT.png|OUT.svg");
  cmd->add_option("--width", o->options.width, "Image width in pixels; the height follows the view's aspect")
      ->check(CLI::Range(16, 32767))
      ->capture_default_str();
  cmd->add_option("--view", o->view, "The part of the world to draw, x0 y0 x1 y1 in world units.  Default: the "
                                     "obstacles' bounding box with a 2% margin")
      ->expected(4)
      ->type_name("X0 Y0 X1 Y1");
  cmd->add_flag("--tiles", o->options.tiles, "Draw the tile cores (dashed green): the tile grid and its seams");
  cmd->add_flag("--clearance", o->options.clearance,
                "Colour the edges by clearance (dark violet = narrow to yellow = wide), with a legend");
  cmd->add_option("--clearance-range", o->clearance_range,
                  "The clearance scale's range in world units (implies --clearance).  Default: the least clearance "
                  "in view to the 98th percentile of the nodes in view; wider clearances take the top colour")
      ->expected(2)
      ->type_name("LO HI");
  cmd->add_option("--markers", o->markers,
                  "Mark vertices and event points: on, off, or auto (unless the view holds more than one vertex "
                  "per 16 x 16 pixels)")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  cmd->add_option("--path", o->path,
                  "Draw a route over the ECM: the first line of 'tiled_ecm path --format json' (its corridor's "
                  "clearance disks, the route, the shortest path when there is one, the disk at both ends)")
      ->type_name("ROUTE.json");
  cmd->add_flag("-q,--quiet", o->quiet, "Print nothing but errors");
  cmd->callback([o, &run] { run = [o] { return run_render(*o); }; });
}

}  // namespace tecm::cli
