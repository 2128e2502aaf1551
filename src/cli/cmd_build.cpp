// `tiled_ecm [build] SCENE.pri`: the whole pipeline (normalize, tiles of
// Voronoi and medial axis in parallel, merge, ECM), written to SCENE.ecm.h5.
// --tile 0 builds the single-tile reference.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <type_traits>
#include <variant>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sched.h>
#include <sys/resource.h>

#include <nlohmann/json.hpp>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/import/scene_input.h"
#include "tiled_ecm/io/atomic_file.h"
#include "tiled_ecm/src/cli/commands.h"
#include "tiled_ecm/src/cli/memory.h"
#include "tiled_ecm/src/cli/progress.h"
#include "tiled_ecm/src/cli/scene_options.h"
#include "tiled_ecm/src/memory.h"
#include "tiled_ecm/src/pipeline/ecm_file.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tiled_ecm/src/text.h"

namespace tecm::cli {
namespace {

struct BuildCommand {
  std::string scene;
  std::string output;
  int threads = 0;
  BuildSettings settings;
  std::string stats;
  bool quiet = false;
  bool broadcast_sites = false;  ///< tiled_ecm_mpi --rank-input broadcast
};

std::string grid_text(const GridSpec& g) {
  std::string s = g.automatic ? fmt::format("2^{} = {}", g.step_log2, format_double(g.step)) : format_double(g.step);
  return fmt::format("{} world units per step ({}), the scene spans {} steps", s,
                     (g.automatic ? "automatic" : "--grid"), format_double(std::round(g.span_steps)));
}

using Json = nlohmann::ordered_json;

/// A double for JSON: NaN and infinities, which JSON lacks, as null.
Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

/// min, median and max of one per-tile quantity.
template <typename T>
Json spread(std::vector<T> values) {
  Json j = Json::object();
  if (values.empty()) return j;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  j["min"] = values.front();
  if constexpr (std::is_floating_point_v<T>) {
    j["median"] = number(n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2);
  } else {
    j["median"] = values[n / 2];  // the upper median: a value some tile has
  }
  j["max"] = values.back();
  return j;
}

/// What the CLI measures around the pipeline.
struct RunTotals {
  double read_seconds = 0, write_seconds = 0, total_seconds = 0, peak_rss_mib = 0;
};

Json scene_json(const BuildCommand& o, const SceneCounts& counts) {
  Json primitives = Json::object();
  for (int i = 0; i < kKindCount; ++i) primitives[std::string(kind_name(static_cast<Kind>(i)))] = counts.by_kind[i];
  return {{"file", o.scene},
          {"primitives", primitives},
          {"vertices", counts.vertices},
          {"segments", counts.segments},
          {"points", counts.points}};
}

Json normalization_json(const NormalizeReport& n) {
  return {{"obstacles_in", n.obstacles_in},
          {"degenerate_polygons", n.degenerate_polygons},
          {"duplicate_points", n.duplicate_points},
          {"zero_length_segments", n.zero_length_segments},
          {"collinear_vertices", n.collinear_vertices},
          {"split_pieces", n.split_pieces},
          {"outside_boundary", n.outside_boundary},
          {"clipped", n.clipped},
          {"hidden_walls", n.hidden_walls},
          {"hidden_points", n.hidden_points},
          {"rings_repaired", n.rings_repaired},
          {"self_crossing_rings", n.self_crossing_rings},
          {"self_touching_rings", n.self_touching_rings},
          {"repeated_rings", n.repeated_rings},
          {"duplicate_rings", n.duplicate_rings},
          {"zero_width_parts", n.zero_width_parts},
          {"holes_merged", n.holes_merged},
          {"holes_clipped", n.holes_clipped},
          {"repaired_lines", n.repaired_lines},
          {"warnings", n.warnings}};
}

Json build_json(const BuildCommand& o, const std::string& output, const BuildResult& r, const EcmFile& file) {
  const std::string& backend = o.settings.backend;
  Json j = {{"backend", backend},
            {"threads", r.threads},
            {"tile", number(file.info.tile)},
            {"tile_auto", r.tile_auto},
            {"tile_reason", r.tile_reason},
            {"fallback_tiles", r.fallback_tiles},
            {"diagrams_validated", r.diagrams_validated},
            {"diagrams_recomputed", r.diagrams_recomputed},
            {"diagrams_undecided", r.diagrams_undecided}};
  if (const BackendReport& b = r.backend_report; !b.empty()) {  // under the backend's name
    Json own = Json::object();
    for (const auto& [key, value] : b.fields) std::visit([&own, &key](const auto& v) { own[key] = v; }, value);
    Json seconds = Json::object();
    for (const auto& [key, value] : b.seconds) seconds[key] = number(value);
    own["seconds"] = seconds;
    j[backend] = own;
  }
  j["halo"] = number(file.info.overlap);
  j["tiles_x"] = r.tiles_x;
  j["tiles_y"] = r.tiles_y;
  j["output"] = output;
  j["warnings"] = r.warnings;
  return j;
}

Json tiles_json(const BuildResult& r, const EcmFile& file) {
  std::vector<std::uint64_t> sites, nodes;
  std::vector<std::uint32_t> iterations;
  std::vector<double> tile_seconds;
  std::uint64_t grown = 0;
  for (const TileStats& t : file.tiles) {
    sites.push_back(t.sites);
    nodes.push_back(t.nodes);
    iterations.push_back(t.iterations);
    tile_seconds.push_back(t.seconds);
    grown += t.iterations > 1;
  }
  Json phases = Json::object();
  for (const char* name : kTilePhaseNames) phases[name] = number(r.measures.time(std::string("tile/") + name));
  return {{"count", file.tiles.size()},       {"grown", grown},
          {"skipped", r.skipped_tiles},       {"seam_points", r.seam_points},
          {"sites", spread(sites)},           {"nodes", spread(nodes)},
          {"iterations", spread(iterations)}, {"seconds", spread(tile_seconds)},
          {"phase_seconds", phases}};
}

/// Everything the summary lines say, as JSON with stable keys (docs/FORMAT.md
/// "Build statistics").
std::string stats_json(const BuildCommand& o, const std::string& output, const SceneCounts& counts,
                       const BuildResult& r, const EcmFile& file, const RunTotals& run) {
  const GridSpec& g = r.sites.grid;
  std::uint64_t wall_segments = 0;
  for (const SiteSegment& seg : r.sites.segments) wall_segments += seg.side == SegmentSide::both;
  const bool single = r.tiles.empty();
  const Measures& m = r.measures;
  const Ecm& e = file.ecm;
  Json j = {
      {"format", "tiled_ecm build stats"},
      {"version", 1},
      {"scene", scene_json(o, counts)},
      {"normalization", normalization_json(r.normalize)},
      {"grid",
       {{"step", number(g.step)}, {"automatic", g.automatic}, {"origin", {number(g.origin.x), number(g.origin.y)}}}},
      {"sites",
       {{"points", r.sites.points.size()},
        {"segments", r.sites.segments.size()},
        {"thin_wall_segments", wall_segments},
        {"point_obstacles", r.sites.isolated.size()}}},
      {"build", build_json(o, output, r, file)},
      {"tiles", tiles_json(r, file)},
      {"seconds",
       {{"read", number(run.read_seconds)},
        {"normalize", number(m.time("normalize"))},
        {"voronoi", number(single ? m.time("voronoi") : 0.0)},
        {"tiles", number(single ? 0.0 : m.time("tiles"))},
        {"merge", number(single ? 0.0 : m.time("merge"))},
        {"ecm", number(m.time("medial axis") + m.time("ECM"))},
        {"write", number(run.write_seconds)},
        {"total", number(run.total_seconds)}}},
      {"memory", {{"peak_rss_mib", number(run.peak_rss_mib)}}},
      {"ecm",
       {{"vertices", e.vertices.size()},
        {"edges", e.edges.size()},
        {"nodes", e.nodes.size()},
        {"event_points", e.event_points},
        {"components", e.components.size()},
        {"vertex_sites", e.vertex_sites.size()}}}};
  if (r.tile_major) {  // the ECM is in the file, by tiles: what was written instead
    j.erase("ecm");
    j["tile_major"] = {{"nodes", r.streamed.nodes},
                       {"vertices", r.streamed.vertices},
                       {"fragments", r.streamed.fragments},
                       {"portals", r.streamed.portals}};
  }
  j["build"]["format"] = r.tile_major ? 2 : 1;
  if (!r.ranks.empty()) {  // a distributed build: each rank's share
    j["build"]["ranks"] = r.ranks.size();
    j["build"]["exchanged_bytes"] = r.exchanged_bytes;
    // Rank 0's copy of the parts from the spools into the file, beside its tiles.
    j["seconds"]["write_parts"] = number(m.time("write/spool") + m.time("write/file"));
    j["seconds"]["write_parts_read"] = number(m.time("write/spool"));
    j["seconds"]["write_parts_file"] = number(m.time("write/file"));
    Json rows = Json::array();
    for (std::size_t k = 0; k < r.ranks.size(); ++k) {
      const RankSummary& q = r.ranks[k];
      rows.push_back({{"rank", k},
                      {"tiles", q.tiles},
                      {"sites", q.sites},
                      {"tile_seconds", number(q.tile_seconds)},
                      {"peak_rss_mib", number(q.peak_rss_mib)},
                      {"bytes_sent", q.bytes_sent},
                      {"spool_bytes", q.spool_bytes}});
    }
    j["ranks"] = rows;
  }
  // A file name need not be UTF-8: invalid bytes become U+FFFD, never an exception.
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

/// Writes `text` into `out`'s temporary file and closes it, for the caller to
/// commit.  TECM_TEST_FAIL_STATS set makes it fail as a full disk would (the
/// tests' only way to fail the second output of a run after the first).
Status write_text_file(AtomicFile& out, const std::string& text) {
  TECM_RETURN_IF_ERROR(out.open());
  if (std::fwrite(text.data(), 1, text.size(), out.file()) != text.size() || std::getenv("TECM_TEST_FAIL_STATS"))
    return Status::io_error("cannot write the statistics", SourceLocation{out.path()});
  return out.close();
}

/// Progress on stderr (stdout keeps the report): tiles done, and each stage
/// with its seconds and memory.
void report_progress(BuildContext& context) {
  auto progress = std::make_shared<ProgressLine>();
  context.on_progress = [progress](std::uint64_t done, std::uint64_t total) {
    const double share = total ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0;
    progress->update(done, total, fmt::format("tiled_ecm: tiles {}/{} ({:.1f}%)", done, total, share), "tiles");
  };
  context.on_warning = [](std::string_view warning) { fmt::print(stderr, "tiled_ecm: warning: {}\n", warning); };
  context.on_stage = [](std::string_view stage, double seconds) {
    fmt::print(stderr, "tiled_ecm: {} done in {:.3f} s (memory {:.0f} MiB, peak so far {:.0f} MiB)\n", stage, seconds,
               current_rss_mib(), peak_rss_mib());
  };
}

/// The summary on stdout: the scene, normalization, validation, the tiles
/// and the seconds of each stage, then one line about the file.
void print_summary(std::FILE* out, const BuildCommand& o, const std::string& output, const std::string& counts,
                   const BuildResult& result, const EcmFile& file, const RunTotals& run) {
  fmt::print(out, "{}: {}\n", o.scene, counts);
  fmt::print(out, "  grid {}\n", grid_text(result.sites.grid));
  fmt::print(out, "  normalized: {}\n", describe(result.normalize));
  for (const std::string& w : result.normalize.warnings) fmt::print(out, "  warning: {}\n", w);
  for (const std::string& w : result.warnings) fmt::print(out, "  warning: {}\n", w);
  if (const BackendReport& b = result.backend_report; !b.headline.empty() && !b.fallback.empty()) {
    const std::size_t tiles = std::max<std::size_t>(1, result.tiles.size());
    fmt::print(out, "  {}: {} of {} tiles fell back to {}{}{}\n", b.headline, result.fallback_tiles, tiles, b.fallback,
               result.fallback_tiles ? "; first: " : "", result.fallback_reason);
  }
  if (result.diagrams_recomputed == 0)
    fmt::print(out, "  validated {}: all passed\n", counted(result.diagrams_validated, "diagram"));
  else
    fmt::print(out, "  validated {}: {} failed and were recomputed by cgal; first: {}\n",
               counted(result.diagrams_validated, "diagram"), result.diagrams_recomputed, result.fallback_reason);
  if (result.diagrams_undecided > 0)
    fmt::print(out, "  validation: {} kept that the long double test could not confirm\n",
               counted(result.diagrams_undecided, "exact (cgal) diagram"));
  const Measures& m = result.measures;
  if (result.tile_auto) fmt::print(out, "  --tile auto: {}\n", result.tile_reason);
  if (result.tiles.empty()) {
    fmt::print(out, "  one tile{}\n", result.tile_auto ? "" : " (--tile 0)");
    fmt::print(out, "  seconds: read {:.3f}, normalize {:.3f}, voronoi {:.3f}, medial axis {:.3f}, write {:.3f}\n",
               run.read_seconds, m.time("normalize"), m.time("voronoi"), m.time("medial axis"), run.write_seconds);
  } else {
    std::uint64_t grown = 0;
    std::uint32_t max_iterations = 1;
    for (const TileSummary& t : result.tiles) {
      grown += t.iterations > 1;
      max_iterations = std::max(max_iterations, t.iterations);
    }
    const double step = result.sites.grid.step;
    fmt::print(out,
               "  {} x {} tiles of {} world units, halo {}; {} skipped (no site, not free space); {} grew their window "
               "(at most {}); {} joined\n",
               result.tiles_x, result.tiles_y, format_length(file.info.tile, step),
               format_length(file.info.overlap, step), result.skipped_tiles, grown, counted(max_iterations, "window"),
               counted(result.seam_points, "seam point"));
    if (result.tile_major)
      fmt::print(out,
                 "  seconds: read {:.3f}, normalize {:.3f}, tiles (each written once final) {:.3f}, links {:.3f}\n",
                 run.read_seconds, m.time("normalize"), m.time("tiles"), m.time("merge"));
    else
      fmt::print(
          out, "  seconds: read {:.3f}, normalize {:.3f}, tiles {:.3f}, merge {:.3f}, ECM {:.3f}, write {:.3f}\n",
          run.read_seconds, m.time("normalize"), m.time("tiles"), m.time("merge"), m.time("ECM"), run.write_seconds);
    std::string phases;
    for (const char* name : kTilePhaseNames) {
      std::string shown(name);
      std::replace(shown.begin(), shown.end(), '_', ' ');
      phases += fmt::format("{}{} {:.3f}", phases.empty() ? "" : ", ", shown, m.time(std::string("tile/") + name));
    }
    fmt::print(out, "  tile seconds, summed over tiles: {}\n", phases);
    if (!result.ranks.empty()) {
      std::string shares;
      for (const RankSummary& q : result.ranks)
        shares += fmt::format("{}{} ({} sites, {:.1f} s, {:.0f} MiB)", shares.empty() ? "" : ", ", q.tiles, q.sites,
                              q.tile_seconds, q.peak_rss_mib);
      fmt::print(out, "  {} ranks: tiles {}; {} bytes exchanged; rank 0 copied the parts into the file in {:.3f} s\n",
                 result.ranks.size(), shares, result.exchanged_bytes, m.time("write/spool") + m.time("write/file"));
    }
    if (!result.tile_major)
      fmt::print(out, "  ECM seconds: order and pieces {:.3f}, chains {:.3f}, output {:.3f}\n",
                 m.time("ecm/order and pieces"), m.time("ecm/chains"), m.time("ecm/output"));
  }
  if (result.tile_major) {
    const BuildResult::Streamed& t = result.streamed;
    fmt::print(out,
               "{}: {} sites ({} points, {} segments), tile-major (format 2): {} of which {}, {}, {}, {:.3f} s, "
               "peak memory {:.1f} MiB\n",
               output, result.sites.points.size() + result.sites.segments.size(), result.sites.points.size(),
               result.sites.segments.size(), counted(t.nodes, "node"),
               counted(t.vertices, "ECM vertex", "ECM vertices"), counted(t.fragments, "fragment"),
               counted(t.portals, "portal"), run.total_seconds, run.peak_rss_mib);
    return;
  }
  const Ecm& e = file.ecm;
  fmt::print(out, "{}: {} sites ({} points, {} segments), {}, {}, {}, {}, {:.3f} s, peak memory {:.1f} MiB\n", output,
             result.sites.points.size() + result.sites.segments.size(), result.sites.points.size(),
             result.sites.segments.size(), counted(e.vertices.size(), "ECM vertex", "ECM vertices"),
             counted(e.edges.size(), "edge"), counted(e.event_points, "event point"),
             counted(e.components.size(), "component"), run.total_seconds, run.peak_rss_mib);
}

/// The outputs, written and renamed into place together (the file is in
/// ecm_out's temporary already), and the summary.
Status finish_outputs(const BuildCommand& o, const std::string& output, const SceneCounts& scene_counts,
                      const std::string& counts, const BuildResult& result, const EcmFile& file, const RunTotals& run,
                      AtomicFile& ecm_out) {
  AtomicFile stats_out(o.stats);
  const bool stats_file = !o.stats.empty() && o.stats != "-";
  if (stats_file)
    TECM_RETURN_IF_ERROR(write_text_file(stats_out, stats_json(o, output, scene_counts, result, file, run)));
  TECM_RETURN_IF_ERROR(ecm_out.commit());
  if (stats_file) TECM_RETURN_IF_ERROR(stats_out.commit());
  if (o.stats == "-") {
    const std::string text = stats_json(o, output, scene_counts, result, file, run);
    if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0)
      return Status::io_error("cannot write the statistics to standard output");
  }
  // With --stats -, standard output is the JSON and the summary goes to stderr.
  if (!o.quiet) print_summary(o.stats == "-" ? stderr : stdout, o, output, counts, result, file, run);
  return {};
}

/// A rank that mpirun bound to fewer CPUs than its threads (OpenMPI binds
/// each rank to one core by default with two ranks, to a socket with more):
/// the threads share them.  Says so on this rank's stderr, naming the fix.
void warn_if_bound(const Comm& comm, int threads) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return;
  const long bound = CPU_COUNT(&set), online = ::sysconf(_SC_NPROCESSORS_ONLN);
  if (bound >= online || (threads > 0 && bound >= threads)) return;
  fmt::print(stderr,
             "tiled_ecm_mpi: warning: rank {} is bound to {} of this machine's {} CPUs, and {} share them; run "
             "mpirun with --bind-to none (or --map-by ppr:1:node:pe=N for N cores a rank)\n",
             comm.rank(), bound, online,
             threads > 0 ? fmt::format("its --threads {}", threads) : std::string("its threads (--threads 0)"));
}

/// `comm`: the ranks of a distributed build (tiled_ecm_mpi), or null.  Every
/// rank runs this; each step that can fail on one rank alone is agreed, so
/// all go on or all stop with the same error.  Rank 0 writes and prints.
Status run_build(BuildCommand o, Comm* comm) {
  const auto start = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  Comm* const ranks = comm && comm->size() > 1 ? comm : nullptr;
  const bool lead = !ranks || ranks->rank() == 0;
  auto agreed = [ranks](Status s) { return ranks ? agree(*ranks, s) : s; };
  if (ranks && !o.quiet) warn_if_bound(*ranks, o.threads);
  if (!lead) o.quiet = true;
  const std::string output = o.output.empty() ? default_output(o.scene) : o.output;
  if (output == "-")
    return Status::usage("-o -: an .ecm.h5 file cannot go to standard output (HDF5 needs a file); name a file");
  if (ranks && o.scene == "-")
    return Status::usage("the scene '-': every rank reads the scene, and only rank 0 has standard input; name a file");
  {
    std::vector<std::string> outputs{output};
    if (!o.stats.empty()) outputs.push_back(o.stats);
    const std::string inputs[] = {o.scene};
    TECM_RETURN_IF_ERROR(agreed(check_outputs(inputs, outputs)));
  }
  const BuildSettings& settings = o.settings;
  Scene scene;
  ImportReport imported;
  EcmFileSource source{o.scene, settings.backend, 0, {}, settings_text(settings, o.scene)};
  if (lead || !o.broadcast_sites) {  // with --rank-input broadcast, rank 0 alone reads
    Status read = read_scene_file(o.scene, scene, import_options(settings), &imported);
    if (read.ok() && o.scene != "-" && lead) read = scene_hash(o.scene, source.scene_hash);
    TECM_RETURN_IF_ERROR(agreed(read));
  } else {
    TECM_RETURN_IF_ERROR(agreed({}));
  }
  RunTotals run;
  run.read_seconds = since(start);
  if (!o.quiet) {
    if (imported.format != SceneFormat::pri) fmt::print(stderr, "tiled_ecm: {}: {}\n", o.scene, imported.summary());
    for (const std::string& w : imported.warnings) fmt::print(stderr, "tiled_ecm: warning: {}\n", w);
  }
  BuildResult result;
  const SceneCounts scene_counts = scene.counts();
  const std::string counts = describe_counts(scene_counts);
  BuildContext context;
  if (!o.quiet) report_progress(context);
  BuildOptions options = build_options(settings, o.scene);
  options.threads = o.threads;
  options.context = &context;
  options.comm = ranks;
  options.broadcast_sites = o.broadcast_sites;
  H5WriteOptions h5;
  h5.deflate = settings.deflate;
  EcmFile file;
  // The run's outputs are renamed into place together, once all are written:
  // a failure leaves neither.
  AtomicFile ecm_out(output);
  if (settings.format == 2) {  // the file is written tile by tile during the build
    TileMajorOutput stream{output,       h5,       o.scene,           settings.backend,
                           options.tile, &ecm_out, source.scene_hash, source.build_options};
    TECM_RETURN_IF_ERROR(build_tile_major(std::move(scene), options, stream, result));  // frees the scene
    if (!lead) return agreed({});  // rank 0 has the file and every rank's rows; it tells how its commit went
    source.tile = result.tile_auto ? static_cast<double>(result.tile_size) * result.sites.grid.step : options.tile;
    file = streamed_file_summary(result, source);
  } else {
    TECM_RETURN_IF_ERROR(build(std::move(scene), options, result));  // frees the scene once normalized
    const auto write_start = std::chrono::steady_clock::now();
    // --tile as given, or the size --tile auto chose (0: one tile).
    source.tile = result.tile_auto ? static_cast<double>(result.tile_size) * result.sites.grid.step : options.tile;
    file = ecm_file(std::move(result), source);
    TECM_RETURN_IF_ERROR(write_ecm_h5(ecm_out, file, h5));
    run.write_seconds = since(write_start);
  }
  run.total_seconds = since(start);
  run.peak_rss_mib = peak_rss_mib();
  return agreed(finish_outputs(o, output, scene_counts, counts, result, file, run, ecm_out));
}

}  // namespace

void add_build_command(CLI::App& app, std::function<Status()>& run, Comm* comm) {
  auto o = std::make_shared<BuildCommand>();
  if (comm) o->settings.format = 2;  // the only format several processes write
  CLI::App* cmd = app.add_subcommand(
      "build",
      "Build the ECM of a scene (the default command: 'tiled_ecm SCENE.pri' means 'tiled_ecm build SCENE.pri')");
  cmd->add_option("scene", o->scene,
                  "The scene: a .pri file (docs/FORMAT.md; '-' reads standard input), an OBJ level mesh (.obj) or "
                  "GIS vector data GDAL reads (.geojson, .shp, .gpkg, ...), chosen by extension (docs/IMPORT.md)")
      ->required()
      ->type_name("SCENE");
  cmd->add_option("-o,--output", o->output, "The HDF5 file to write.  Default: the scene's name with .ecm.h5 for .pri")
      ->type_name("OUT.ecm.h5");
  cmd->add_option(
         "--threads", o->threads,
         "Worker threads (one TBB arena); 0 = all cores, at most 4096.  Tiles run in parallel; the output does not "
         "depend on this")
      ->check(CLI::Validator(
          [](const std::string& v) -> std::string {
            const bool digits = !v.empty() && v.size() <= 6 && v.find_first_not_of("0123456789") == std::string::npos;
            if (!digits || std::stoi(v) > 4096)
              return fmt::format("--threads {}: expected a whole number from 0 (all cores) to 4096", v);
            return {};
          },
          "", "threads"))
      ->capture_default_str();
  add_build_settings(cmd, o->settings);
  if (comm)
    cmd->get_option("--format")
        ->description(
            "File layout.  2 (the default here): tile-major (docs/FORMAT.md \"format_version 2\"), bitwise the file "
            "one tiled_ecm process writes with the same --tile.  1 only with one rank");
  cmd->add_option("--stats", o->stats,
                  "Also write the build's statistics as JSON: scene counts, normalization changes, seconds per "
                  "stage, peak memory, per-tile spread (min/median/max sites, nodes, iterations), threads, "
                  "backend and ECM counts.  Keys are stable (docs/FORMAT.md \"Build statistics\").  '-' writes "
                  "standard output (the summary then goes to standard error)")
      ->type_name("FILE.json");
  cmd->add_flag("-q,--quiet", o->quiet, "Print nothing but errors");
  if (comm)
    cmd->add_option_function<std::string>(
           "--rank-input", [o](const std::string& v) { o->broadcast_sites = v == "broadcast"; },
           "How the ranks get the sites: read (the default: every rank reads and normalizes the scene, and only "
           "portals travel) or broadcast (rank 0 alone reads and normalizes, then sends every rank the sites: "
           "about 16 bytes a segment to each; docs/MPI.md)")
        ->check(CLI::IsMember({"read", "broadcast"}))
        ->type_name("read|broadcast");
  cmd->callback([o, &run, comm] { run = [o, comm] { return run_build(*o, comm); }; });
}

}  // namespace tecm::cli
