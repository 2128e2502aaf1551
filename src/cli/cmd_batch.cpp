// `tiled_ecm batch INPUTS... -o OUTDIR`: the ECMs of a folder of levels, as a
// studio's build pipeline wants them (docs/BATCH.md).  Levels whose output
// already records the same scene hash and options are skipped; a level that
// fails is reported and leaves no output while the others go on; levels run
// side by side in one TBB arena, largest first, each tiled inside it.
#include <fmt/format.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <new>
#include <nlohmann/json.hpp>

#include "tiled_ecm/import/scene_input.h"
#include "tiled_ecm/io/atomic_file.h"
#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/check/checker.h"
#include "tiled_ecm/src/cli/commands.h"
#include "tiled_ecm/src/cli/progress.h"
#include "tiled_ecm/src/cli/scene_options.h"
#include "tiled_ecm/src/pipeline/ecm_file.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tiled_ecm/src/memory.h"
#include "tiled_ecm/src/text.h"

namespace tecm::cli {
namespace {

namespace fs = std::filesystem;

struct BatchCommand {
  std::vector<std::string> inputs;
  std::string manifest;
  std::string outdir;
  int threads = 0;
  BuildSettings settings;
  bool force = false, fail_fast = false, check = false, quiet = false, dry_run = false;
  std::string report;
};

enum class Outcome { pending, built, skipped, failed, not_run, to_build };

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::built:
      return "built";
    case Outcome::skipped:
      return "skipped";
    case Outcome::failed:
      return "failed";
    case Outcome::not_run:
      return "not run";
    case Outcome::to_build:
      return "to build";
    default:
      return "pending";
  }
}

struct Level {
  std::string input;   ///< the scene file
  std::string name;    ///< its name under its input folder (or the manifest's): the table's "level"
  std::string output;  ///< OUTDIR/name with .ecm.h5
  BuildSettings settings;
  std::uint64_t bytes = 0;
  Outcome outcome = Outcome::pending;
  std::string message;  ///< why it failed
  std::string hash;
  std::uint64_t sites = 0, vertices = 0;
  double seconds = 0, peak_mib = 0;
  bool checked = false;
};

/// The name of a level under OUTDIR: `name` with .ecm.h5 for its extension.
std::string output_for(const std::string& outdir, const std::string& name) {
  return (fs::path(outdir) / default_output(name)).string();
}

/// A relative path that stays below its folder (no "..", not absolute).
bool stays_below(const fs::path& p) {
  if (p.is_absolute() || p.empty()) return false;
  for (const fs::path& part : p)
    if (part == "..") return false;
  return true;
}

Status add_input(const std::string& input, const BatchCommand& o, std::vector<Level>& levels) {
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    std::vector<fs::path> found;
    fs::recursive_directory_iterator it(input, fs::directory_options::skip_permission_denied, ec), end;
    if (ec) return Status::io_error(fmt::format("cannot list the folder: {}", ec.message()), SourceLocation{input});
    for (; it != end; it.increment(ec)) {
      if (ec) return Status::io_error(fmt::format("cannot list the folder: {}", ec.message()), SourceLocation{input});
      const std::string leaf = it->path().filename().string();
      if (!leaf.empty() && leaf[0] == '.') {  // hidden files and folders (.git) are no levels
        if (it->is_directory(ec)) it.disable_recursion_pending();
        continue;
      }
      if (!it->is_directory(ec) && is_scene_file(it->path().string())) found.push_back(it->path());
    }
    std::sort(found.begin(), found.end());
    for (const fs::path& p : found) {
      Level l;
      l.input = p.string();
      l.name = p.lexically_relative(input).string();
      l.settings = o.settings;
      levels.push_back(std::move(l));
    }
    return {};
  }
  // A file, or a name that is not there: a level that will fail, reported.
  Level l;
  l.input = input;
  l.name = fs::path(input).filename().string();
  l.settings = o.settings;
  levels.push_back(std::move(l));
  return {};
}

/// One level per line: its path (relative to the manifest's folder), then
/// options of its own, as on the command line.  '#' starts a comment.
Status read_manifest(const BatchCommand& o, std::vector<Level>& levels) {
  std::ifstream in(o.manifest);
  if (!in) return Status::io_error("cannot open the manifest", SourceLocation{o.manifest});
  const fs::path base = fs::path(o.manifest).parent_path();
  std::string line;
  std::uint64_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (const std::size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const std::size_t stop = line.find_first_of(" \t\r", first);
    const std::string path = line.substr(first, stop == std::string::npos ? std::string::npos : stop - first);
    const std::string rest = stop == std::string::npos ? std::string() : line.substr(stop);
    Level l;
    l.settings = o.settings;
    CLI::App parser("a manifest line", "batch");
    add_build_settings(&parser, l.settings);
    try {
      parser.parse(rest, false);
    } catch (const CLI::ParseError& e) {
      return Status::bad_input(fmt::format("options of {}: {} (expected the options build takes for one level, "
                                           "such as --tile 256)",
                                           path, e.what()),
                               SourceLocation{o.manifest, n});
    }
    const fs::path p(path);
    l.input = (p.is_absolute() ? p : base / p).lexically_normal().string();
    l.name = stays_below(p) ? p.lexically_normal().string() : p.filename().string();
    levels.push_back(std::move(l));
  }
  if (in.bad()) return Status::io_error("cannot read the manifest", SourceLocation{o.manifest});
  return {};
}

/// Whether `level`'s output records this scene and these options already.
bool up_to_date(const Level& level, const std::string& options) {
  std::error_code ec;
  if (!fs::exists(level.output, ec)) return false;
  EcmStamp stamp;
  if (!read_ecm_stamp(level.output, stamp).ok()) return false;  // damaged or foreign: rebuilt
  return !stamp.scene_hash.empty() && stamp.scene_hash == level.hash && stamp.build_options == options &&
         stamp.format_version == level.settings.format;
}

Status build_level(Level& level, const BatchCommand& o) {
  const BuildSettings& s = level.settings;
  std::error_code ec;
  if (!fs::exists(level.input, ec))
    return Status::bad_input("no such file (expected a scene: .pri, .obj or GIS vector data)",
                             SourceLocation{level.input});
  TECM_RETURN_IF_ERROR(scene_hash(level.input, level.hash));
  const std::string options_text = settings_text(s, level.input);
  if (!o.force && up_to_date(level, options_text)) {
    level.outcome = Outcome::skipped;
    return {};
  }
  if (o.dry_run) {  // it would be built; its scene is not read
    level.outcome = Outcome::to_build;
    return {};
  }
  fs::create_directories(fs::path(level.output).parent_path(), ec);
  if (ec)
    return Status::io_error(fmt::format("cannot create the output folder: {}", ec.message()),
                            SourceLocation{fs::path(level.output).parent_path().string()});
  {
    const std::string inputs[] = {level.input}, outputs[] = {level.output};
    TECM_RETURN_IF_ERROR(check_outputs(inputs, outputs));
  }
  Scene scene;
  TECM_RETURN_IF_ERROR(read_scene_file(level.input, scene, import_options(s)));
  BuildOptions options = build_options(s, level.input);
  options.caller_arena = true;    // the batch's arena, shared by every level
  options.auto_tile_threads = 1;  // levels side by side: each needs no tiles to keep the workers busy
  BuildContext context;
  options.context = &context;
  H5WriteOptions h5;
  h5.deflate = s.deflate;
  EcmFileSource source{level.input, s.backend, 0, level.hash, options_text};
  BuildResult result;
  EcmFile file;
  AtomicFile out(level.output);
  if (s.format == 2) {
    const TileMajorOutput stream{level.output, h5,   level.input,       s.backend,
                                 options.tile, &out, source.scene_hash, source.build_options};
    TECM_RETURN_IF_ERROR(o.check ? build_tile_major(scene, options, stream, result)
                                 : build_tile_major(std::move(scene), options, stream, result));
    level.vertices = result.streamed.vertices;
  } else {
    TECM_RETURN_IF_ERROR(o.check ? build(scene, options, result) : build(std::move(scene), options, result));
    source.tile = result.tile_auto ? static_cast<double>(result.tile_size) * result.sites.grid.step : options.tile;
    level.vertices = result.ecm.vertices.size();
    file = ecm_file(std::move(result), source);
    TECM_RETURN_IF_ERROR(write_ecm_h5(out, file, h5));
  }
  level.sites = result.sites.points.size() + result.sites.segments.size();
  if (o.check) {
    if (s.format == 2) TECM_RETURN_IF_ERROR(read_ecm_h5(out.temp_path(), file, /*validate=*/false));
    CheckReport report;
    TECM_RETURN_IF_ERROR(check_ecm(scene, file, CheckOptions{}, report));
    if (!report.ok())
      return Status::internal(fmt::format("check: {} failed{}{}", counted(report.failure_count, "check"),
                                          report.failures.empty() ? "" : "; first: ",
                                          report.failures.empty() ? std::string() : report.failures.front()));
    level.checked = true;
  }
  TECM_RETURN_IF_ERROR(out.commit());
  level.outcome = Outcome::built;
  return {};
}

/// Levels done / total, skipped and failed, on the one progress line.
class BatchProgress {
 public:
  explicit BatchProgress(std::size_t total) : total_(total) {}
  void done(Outcome outcome) {
    const std::lock_guard lock(mutex_);
    ++done_;
    skipped_ += outcome == Outcome::skipped;
    failed_ += outcome == Outcome::failed;
    line_.update(
        done_, total_,
        fmt::format("tiled_ecm: batch: {}/{} levels ({} skipped, {} failed)", done_, total_, skipped_, failed_),
        "levels");
  }

 private:
  std::mutex mutex_;
  std::size_t total_, done_ = 0, skipped_ = 0, failed_ = 0;
  ProgressLine line_;
};

using Json = nlohmann::ordered_json;

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

/// Sites, vertices and memory are known for the levels built in this run.
bool built(const Level& l) { return l.outcome == Outcome::built; }

/// The report's rows (docs/BATCH.md "Report"), as JSON or CSV.
std::string report_text(const std::vector<Level>& levels, bool csv, double seconds) {
  if (csv) {
    std::string t = "level,input,output,status,sites,vertices,seconds,peak_rss_mib,checked,scene_hash,message\n";
    for (const Level& l : levels)
      t += fmt::format("{},{},{},{},{},{},{:.6f},{},{},{},{}\n", csv_field(l.name), csv_field(l.input),
                       csv_field(l.output), outcome_name(l.outcome), built(l) ? std::to_string(l.sites) : "",
                       built(l) ? std::to_string(l.vertices) : "", l.seconds,
                       built(l) ? fmt::format("{:.1f}", l.peak_mib) : "", l.checked ? 1 : 0, l.hash,
                       csv_field(l.message));
    return t;
  }
  Json rows = Json::array();
  std::size_t counts[6] = {};
  for (const Level& l : levels) {
    ++counts[static_cast<int>(l.outcome)];
    rows.push_back({{"level", l.name},
                    {"input", l.input},
                    {"output", l.output},
                    {"status", outcome_name(l.outcome)},
                    {"sites", built(l) ? Json(l.sites) : Json(nullptr)},
                    {"vertices", built(l) ? Json(l.vertices) : Json(nullptr)},
                    {"seconds", l.seconds},
                    {"peak_rss_mib", built(l) ? Json(l.peak_mib) : Json(nullptr)},
                    {"checked", l.checked},
                    {"scene_hash", l.hash},
                    {"message", l.message}});
  }
  const Json j = {{"format", "tiled_ecm batch report"},
                  {"version", 1},
                  {"levels", rows},
                  {"totals",
                   {{"levels", levels.size()},
                    {"built", counts[static_cast<int>(Outcome::built)]},
                    {"skipped", counts[static_cast<int>(Outcome::skipped)]},
                    {"failed", counts[static_cast<int>(Outcome::failed)]},
                    {"not_run", counts[static_cast<int>(Outcome::not_run)]},
                    {"to_build", counts[static_cast<int>(Outcome::to_build)]},
                    {"seconds", seconds}}}};
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

void print_table(const std::vector<Level>& levels) {
  std::size_t width = 5;
  for (const Level& l : levels) width = std::max(width, l.name.size());
  width = std::min<std::size_t>(width, 60);
  fmt::print("{:<{}}  {:<8}  {:>10}  {:>10}  {:>9}  {:>8}\n", "level", width, "status", "sites", "vertices", "seconds",
             "peak MiB");
  for (const Level& l : levels) {
    if (l.outcome == Outcome::built)
      fmt::print("{:<{}}  {:<8}  {:>10}  {:>10}  {:>9.3f}  {:>8.0f}\n", l.name, width, outcome_name(l.outcome), l.sites,
                 l.vertices, l.seconds, l.peak_mib);
    else
      fmt::print("{:<{}}  {:<8}  {:>10}  {:>10}  {:>9.3f}  {:>8}\n", l.name, width, outcome_name(l.outcome), "-", "-",
                 l.seconds, "-");
    if (!l.message.empty()) fmt::print("  {}\n", l.message);
  }
}

Status run_batch(const BatchCommand& o) {
  const auto start = std::chrono::steady_clock::now();
  if (o.inputs.empty() && o.manifest.empty())
    return Status::usage("no levels: give scene files or folders, or --manifest FILE");
  bool csv = false;
  if (!o.report.empty()) {
    const std::string ext = fs::path(o.report).extension().string();
    if (ext != ".json" && ext != ".csv")
      return Status::usage(fmt::format("--report {}: expected a name ending in .json or .csv", o.report));
    csv = ext == ".csv";
  }
  std::vector<Level> levels;
  for (const std::string& input : o.inputs) TECM_RETURN_IF_ERROR(add_input(input, o, levels));
  if (!o.manifest.empty()) TECM_RETURN_IF_ERROR(read_manifest(o, levels));
  if (levels.empty())
    return Status::bad_input(
        "no levels found: the folders given hold no .pri, .obj or GIS vector file (.geojson, .shp, .gpkg, ...)");
  std::error_code ec;
  if (fs::exists(o.outdir, ec) && !fs::is_directory(o.outdir, ec))
    return Status::usage(fmt::format("-o {}: not a folder (batch writes one .ecm.h5 per level into it)", o.outdir));
  fs::create_directories(o.outdir, ec);
  if (ec) return Status::io_error(fmt::format("cannot create the folder: {}", ec.message()), SourceLocation{o.outdir});
  // Each level's output once: two inputs with one output name are refused.
  {
    std::vector<std::pair<std::string, std::size_t>> outs;
    for (std::size_t i = 0; i < levels.size(); ++i) {
      levels[i].output = output_for(o.outdir, levels[i].name);
      outs.emplace_back(fs::path(levels[i].output).lexically_normal().string(), i);
    }
    std::sort(outs.begin(), outs.end());
    for (std::size_t i = 1; i < outs.size(); ++i)
      if (outs[i].first == outs[i - 1].first)
        return Status::usage(fmt::format("{} and {} would both be written to {}", levels[outs[i - 1].second].input,
                                         levels[outs[i].second].input, outs[i].first));
    for (Level& l : levels) {
      const std::uintmax_t size = fs::file_size(l.input, ec);
      l.bytes = ec ? 0 : static_cast<std::uint64_t>(size);
    }
  }
  // Largest first: a big level started last would run alone at the end.
  std::vector<std::size_t> order(levels.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return levels[a].bytes > levels[b].bytes; });
  std::unique_ptr<BatchProgress> progress;
  if (!o.quiet) progress = std::make_unique<BatchProgress>(levels.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  // Levels reuse each other's freed memory: trimming the heap at a level's
  // checkpoints (src/memory.h) would hand back pages the level beside it is
  // about to fault in again (measured: a quarter of the batch's time).
  set_release_hook(nullptr);
  tbb::task_arena arena(o.threads == 0 ? tbb::task_arena::automatic : o.threads);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, levels.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t r = range.begin(); r != range.end(); ++r) {
            Level& level = levels[order[next++]];
            if (stop.load()) {
              level.outcome = Outcome::not_run;
              continue;
            }
            const auto t0 = std::chrono::steady_clock::now();
            Status s;
            // A level's tiles wait only on its own tasks, never on another level.
            tbb::this_task_arena::isolate([&] {
              try {
                s = build_level(level, o);
              } catch (const std::bad_alloc&) {
                s = Status::io_error(
                    "out of memory (an allocation failed): build it alone, in smaller tiles, or "
                    "with more memory");
              } catch (const std::exception& e) {
                s = Status::internal(std::string("a bug: an unexpected exception (") + e.what() + ")");
              }
            });
            level.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            level.peak_mib = peak_rss_mib();
            if (!s.ok()) {
              level.outcome = Outcome::failed;
              level.message = s.to_string();
              if (s.where().file.empty()) level.message = level.input + ": " + level.message;
              if (o.fail_fast) stop = true;
            }
            if (progress) progress->done(level.outcome);
          }
        },
        tbb::simple_partitioner());
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::size_t built = 0, skipped = 0, failed = 0, not_run = 0, to_build = 0;
  for (const Level& l : levels) {
    to_build += l.outcome == Outcome::to_build;
    built += l.outcome == Outcome::built;
    skipped += l.outcome == Outcome::skipped;
    failed += l.outcome == Outcome::failed;
    not_run += l.outcome == Outcome::not_run;
  }
  if (!o.report.empty()) {
    AtomicFile out(o.report);
    TECM_RETURN_IF_ERROR(out.open());
    const std::string text = report_text(levels, csv, seconds);
    if (std::fwrite(text.data(), 1, text.size(), out.file()) != text.size())
      return Status::io_error("cannot write the report", SourceLocation{o.report});
    TECM_RETURN_IF_ERROR(out.commit());
  }
  if (!o.quiet) {
    print_table(levels);
    if (o.dry_run)
      fmt::print("{}: {} to build, {} up to date, {} failed (--dry-run: nothing written)\n",
                 counted(levels.size(), "level"), to_build, skipped, failed);
    else
      fmt::print("{}: {} built, {} skipped (unchanged), {} failed{} in {:.3f} s ({:.1f} levels/s)\n",
                 counted(levels.size(), "level"), built, skipped, failed,
                 not_run ? fmt::format(", {} not run (--fail-fast)", not_run) : std::string(), seconds,
                 seconds > 0 ? static_cast<double>(levels.size()) / seconds : 0.0);
  }
  if (failed > 0)
    return Status::io_error(fmt::format("{} of {} failed (see above{})", failed, counted(levels.size(), "level"),
                                        o.report.empty() ? "" : ", and " + o.report));
  return {};
}

}  // namespace

void add_batch_command(CLI::App& app, std::function<Status()>& run) {
  auto o = std::make_shared<BatchCommand>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "Build the ECMs of many levels into one folder (docs/BATCH.md).  Outputs mirror the inputs' names under "
      "OUTDIR.  A level whose output records the same scene hash (XXH3 of its bytes), options and format is "
      "skipped (--force rebuilds).  A level that fails (bad input, a failed --check, out of memory) is reported "
      "with its message and leaves no output; the others go on.  Levels run side by side in one arena of --threads, "
      "largest first, large ones tiled inside it.  Prints a table of levels; exit 1 when any failed, else 0");
  cmd->add_option("inputs", o->inputs,
                  "Scene files, or folders searched recursively for .pri, .obj and GIS files (.geojson, .shp, "
                  ".gpkg, ...; hidden ones skipped)")
      ->type_name("INPUT");
  cmd->add_option("-o,--output", o->outdir, "The folder the .ecm.h5 files go to (made if missing)")
      ->required()
      ->type_name("OUTDIR");
  cmd->add_option("--manifest", o->manifest,
                  "A file of levels, one per line: its path (relative to the manifest's folder), then options of "
                  "its own as build takes them (--tile 256 --backend cgal ...); '#' starts a comment")
      ->type_name("FILE");
  cmd->add_option("--threads", o->threads, "Worker threads of the one arena every level shares; 0 = all cores")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  cmd->add_flag("--force", o->force, "Rebuild every level, also those whose output is up to date");
  cmd->add_flag("--dry-run", o->dry_run,
                "Only say which levels would be built ('to build') and which are up to date; write nothing (the "
                "report, if asked for, is written).  A level that cannot be hashed fails here too");
  cmd->add_flag("--fail-fast", o->fail_fast, "Stop at the first failed level (those not started are 'not run')");
  cmd->add_flag("--check", o->check,
                "Check every level built against its scene (as 'tiled_ecm check'); a failed check fails the level, "
                "which then leaves no output");
  cmd->add_option("--report", o->report,
                  "Also write the table as FILE.json or FILE.csv: level, input, output, status, sites, vertices, "
                  "seconds, peak memory (the process's, when the level ended), checked, scene hash, message")
      ->type_name("FILE.json|FILE.csv");
  cmd->add_flag("-q,--quiet", o->quiet, "Print nothing but errors (the exit code and --report say what failed)");
  add_build_settings(cmd, o->settings);
  cmd->callback([o, &run] { run = [o] { return run_batch(*o); }; });
}

}  // namespace tecm::cli
