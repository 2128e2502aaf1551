#include "tiled_ecm/src/pipeline/pipeline.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <atomic>
#include <memory>
#include <numeric>
#include <optional>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include "tiled_ecm/backends/backend.h"
#include "tiled_ecm/backends/one_point.h"
#include "tiled_ecm/backends/validate.h"
#include "tiled_ecm/io/ecm_tiles.h"
#include "tiled_ecm/merge/merge.h"
#include "tiled_ecm/merge/portals.h"
#include "tiled_ecm/src/kernel/kernel.h"
#include "tiled_ecm/src/pipeline/stages.h"
#include "tiled_ecm/src/memory.h"
#include "tiled_ecm/src/text.h"
#include "tiled_ecm/tiler/auto_tile.h"
#include "tiled_ecm/tiler/site_index.h"
#include "tiled_ecm/tiler/tile_build.h"

namespace tecm {
namespace stages {
namespace {

/// Most tiles one build may have.
constexpr std::uint64_t kMaxTiles = 1u << 22;

/// Tells a warning now (before the work it is about) and keeps it.
void warn(BuildContext& bc, BuildResult& out, std::string text) {
  if (bc.on_warning) bc.on_warning(text);
  out.warnings.push_back(std::move(text));
}

}  // namespace

/// The tile grid and halo of a tiled build with cores of `steps` grid steps,
/// or a usage error; warns, before the build, when far more tiles than sites
/// make empty tiles the work, naming the size --tile auto chooses.
Status choose_tiling(const Sites& sites, const BuildOptions& options, std::int64_t steps, BuildContext& bc,
                     BuildResult& out, TileGrid& grid, std::int64_t& halo) {
  const double step = sites.grid.step;
  const IBox bounds = site_bounds(sites);
  const double span = static_cast<double>(std::max(bounds.x1 - bounds.x0, bounds.y1 - bounds.y0)) + 1;
  const double tile = static_cast<double>(steps) * step;
  const double overlap = options.overlap < 0 ? tile / 8 : options.overlap;
  halo = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::min(std::ceil(overlap / step), 4.0 * span)));
  grid = TileGrid::covering(bounds, steps);
  if (grid.count() > kMaxTiles)
    return Status::usage(
        fmt::format("--tile {} cuts the scene into {} x {} tiles; at most {} are allowed: choose a larger tile or "
                    "--tile auto",
                    format_double(tile), grid.nx, grid.ny, kMaxTiles));
  const double site_count = static_cast<double>(sites.points.size() + sites.segments.size());
  if (!options.tile_auto && grid.count() >= 256 && site_count < 64.0 * static_cast<double>(grid.count())) {
    const AutoTile a = choose_auto_tile(sites, out.threads);
    const std::string chosen =
        a.steps == 0 ? std::string("one tile")
                     : fmt::format("--tile {} ({} tiles)", format_double(static_cast<double>(a.steps) * step),
                                   TileGrid::covering(bounds, a.steps).count());
    warn(bc, out,
         fmt::format("{} tiles for {:.0f} sites ({:.2f} per tile): empty tiles dominate the work; --tile auto (the "
                     "default) would choose {}",
                     grid.count(), site_count, site_count / static_cast<double>(grid.count()), chosen));
  }
  out.tile_size = grid.size;
  out.halo = halo;
  out.tiles_x = grid.nx;
  out.tiles_y = grid.ny;
  return {};
}

/// Warns when most tiles that built a diagram had to grow their first
/// window: the halo is small against the scene's open areas.  Names the
/// halo the grown tiles ended with and the tile twice as large.
void warn_if_most_grew(const TileGrid& grid, double step, BuildContext& bc, BuildResult& out) {
  std::uint64_t built = 0, grown = 0;
  std::int64_t reach = 0;
  for (const TileSummary& o : out.tiles) {
    if (o.iterations == 0) continue;  // skipped
    ++built;
    if (o.iterations <= 1) continue;
    ++grown;
    reach = std::max(
        {reach, o.core.x0 - o.window.x0, o.window.x1 - o.core.x1, o.core.y0 - o.window.y0, o.window.y1 - o.core.y1});
  }
  if (built < 4 || 2 * grown <= built) return;
  warn(bc, out,
       fmt::format("{} of {} tiles grew their first window (halo {} world units): the open areas are wide against "
                   "the tiles; --overlap {} or --tile {} would let most first windows hold",
                   grown, built, format_length(static_cast<double>(out.halo) * step, step),
                   format_length(static_cast<double>(reach) * step, step),
                   format_length(static_cast<double>(2 * grid.size) * step, step)));
}

/// A tile's row of the build result, and its share of the totals.
void summarize_tile(const TileGrid& grid, const TileOutput& o, BuildResult& out, double phase_seconds[]) {
  TileSummary s;
  s.core = o.core;
  s.window = o.window;
  s.sites = o.sites;
  s.nodes = o.owned.nodes.size();
  s.fragments = o.fragments.size();
  s.iterations = o.iterations;
  out.skipped_tiles += o.skipped;
  s.fallback = o.fallback;
  s.seconds = o.seconds;
  if (o.fallback && out.fallback_tiles++ == 0) out.fallback_reason = tile_name(grid, o.id) + ": " + o.fallback_reason;
  out.tiles.push_back(s);
  for (int k = 0; k < TileOutput::kPhases; ++k) phase_seconds[k] += o.phase_seconds[k];
}

/// CPU seconds of each tile phase, summed over tiles.
void add_phase_times(const double phase_seconds[], BuildContext& bc) {
  for (int k = 0; k < TileOutput::kPhases; ++k)
    bc.add_time(std::string("tile/") + kTilePhaseNames[k], phase_seconds[k]);
}

TileStage::TileStage(const Sites& sites, const Backend& backend, const BuildOptions& options, const TileGrid& grid,
                     std::int64_t halo)
    : free_sides(sites), index(sites, grid.size), learn(halo) {
  ctx.free_sides = &free_sides;
  ctx.index = &index;
  ctx.backend = &backend;
  ctx.grid = grid;
  ctx.halo = halo;
  if (options.overlap < 0) ctx.learn = &learn;  // --overlap given: every first window uses it
}

Status run_tile_for_file(const TileContext& ctx, std::uint32_t id, TileOutput& out) {
  const char* const planted = std::getenv("TECM_TEST_FAIL_TILE");
  if (planted && std::to_string(id) == planted) return injected_tile_failure(id, tile_name(ctx.grid, id));
  // TECM_TEST_BUG_TILE=ID: tile ID fails as a bug would (an internal error).
  if (const char* bug = std::getenv("TECM_TEST_BUG_TILE"); bug && std::to_string(id) == bug)
    return Status::internal(tile_name(ctx.grid, id) +
                            ": an internal failure planted by TECM_TEST_BUG_TILE at (4194304, 0)");
  TECM_RETURN_IF_ERROR(run_tile(ctx, id, out));
  // The file's rows must not depend on which window computed the part.
  canonicalize(out);
  return {};
}

void stream_tiles(const TileContext& ctx, std::span<const std::uint32_t> ids, int threads,
                  const std::function<void()>& built, const std::function<bool(TileOutput&, Status)>& keep) {
  struct Done {  // a tile run, handed to `keep` in order
    TileOutput tile;
    Status status;
  };
  std::atomic<bool> stop{false};
  std::size_t next = 0;
  auto next_id = [&](tbb::flow_control& fc) -> std::uint32_t {
    if (next == ids.size() || stop.load()) {
      fc.stop();
      return 0;
    }
    return ids[next++];
  };
  auto build_tile = [&](std::uint32_t id) {
    auto d = std::make_shared<Done>();
    d->status = run_tile_for_file(ctx, id, d->tile);
    built();
    return d;
  };
  auto keep_tile = [&](const std::shared_ptr<Done>& d) {
    if (!stop.load() && !keep(d->tile, std::move(d->status))) stop = true;
  };
  using tbb::filter_mode;
  tbb::parallel_pipeline(2 * static_cast<std::size_t>(std::max(1, threads)),
                         tbb::make_filter<void, std::uint32_t>(filter_mode::serial_in_order, next_id) &
                             tbb::make_filter<std::uint32_t, std::shared_ptr<Done>>(filter_mode::parallel, build_tile) &
                             tbb::make_filter<std::shared_ptr<Done>, void>(filter_mode::serial_in_order, keep_tile));
}

EcmFileInfo file_info(const Sites& sites, const BuildOptions& options, const TileMajorOutput& output,
                      const TileGrid& grid, std::int64_t halo, bool one_tile) {
  EcmFileInfo info;
  info.source = output.scene;
  info.backend = output.backend;
  info.scene_hash = output.scene_hash;
  info.build_options = output.build_options;
  // --tile as given, the size --tile auto chose, or 0 for one tile.
  info.tile = one_tile ? 0 : options.tile_auto ? static_cast<double>(grid.size) * sites.grid.step : output.tile;
  info.overlap = static_cast<double>(halo) * sites.grid.step;
  return info;
}

}  // namespace stages

namespace {

using namespace stages;

/// `owned`: the scene when the build may free it as it goes (else null).
Status normalize_stage(const Scene& scene, const BuildOptions& options, BuildContext& bc, BuildResult& out,
                       Scene* owned) {
  const BuildContext::Stage stage(bc, "normalize");
  NormalizeOptions n;
  if (owned) {  // the scene's values go as they are snapped, and the rest after
    n.release_scene = [owned] { *owned = Scene{}; };
    n.release_scene_before = [owned, freed = std::size_t{0}](std::size_t first) mutable {
      // Given back every 128 MiB: the allocator keeps what is freed (src/cli/memory.h).
      if ((freed += owned->release_before(first)) >= (std::size_t{128} << 20)) {
        release_free_memory();
        freed = 0;
      }
    };
  }
  n.grid = options.grid;
  n.strict = options.strict;
  n.source = options.source;
  TECM_RETURN_IF_ERROR(normalize(scene, n, out.sites, out.normalize));
  release_free_memory();
  return {};
}

Status single_tile(const Backend& backend, BuildContext& bc, BuildResult& out) {
  Diagram diagram;
  {
    const BuildContext::Stage stage(bc, "voronoi");
    TECM_RETURN_IF_ERROR(backend.build(TileInput::whole(out.sites), diagram));
    if (diagram.fallback) {
      out.fallback_tiles = 1;
      out.fallback_reason = diagram.fallback_reason;
    }
    release_free_memory();
  }
  const BuildContext::Stage stage(bc, "medial axis");
  return build_ecm(out.sites, diagram, out.ecm, &out.medial_axis, nullptr, meet_at_one_point);
}

/// The tile side in grid steps that --tile asks for, or a usage error.
Status fixed_tile_steps(const Sites& sites, const BuildOptions& options, std::int64_t& steps) {
  const double step = sites.grid.step;
  const IBox bounds = site_bounds(sites);
  // A tile larger than the scene is the whole scene (one tile, its window all sites).
  const double span = static_cast<double>(std::max(bounds.x1 - bounds.x0, bounds.y1 - bounds.y0)) + 1;
  const double tile_steps = std::min(std::round(options.tile / step), span);
  if (!(tile_steps >= 1))
    return Status::usage(
        fmt::format("--tile {} is less than one grid step ({} world units); expected a tile of at least one step",
                    format_double(options.tile), format_double(step)));
  steps = static_cast<std::int64_t>(tile_steps);
  return {};
}

/// Runs every tile (in Morton order, in parallel), reporting progress; the
/// first failing tile in id order is the error.
Status run_tiles(const TileContext& ctx, BuildContext& bc, std::vector<TileOutput>& outputs) {
  const TileGrid& grid = ctx.grid;
  outputs.assign(grid.count(), TileOutput{});
  std::vector<Status> failures(grid.count());
  const std::vector<std::uint32_t> order = grid.morton_order();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, order.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const std::uint32_t id = order[k];
      failures[id] = run_tile(ctx, id, outputs[id]);
      bc.advance(grid.count());
    }
  });
  for (const Status& s : failures)
    if (!s.ok()) return s;
  return {};
}

/// The build result's tile rows and totals from the tiles' outputs.
void summarize_tiles(const TileGrid& grid, const std::vector<TileOutput>& outputs, BuildContext& bc, BuildResult& out) {
  double phase_seconds[TileOutput::kPhases] = {};
  for (const TileOutput& o : outputs) summarize_tile(grid, o, out, phase_seconds);
  add_phase_times(phase_seconds, bc);
}

Status tiled(const Backend& backend, const BuildOptions& options, std::int64_t steps, BuildContext& bc,
             BuildResult& out) {
  const Sites& sites = out.sites;
  TileGrid grid;
  std::int64_t halo = 0;
  TECM_RETURN_IF_ERROR(choose_tiling(sites, options, steps, bc, out, grid, halo));
  MaGraph graph;
  std::optional<BuildContext::Stage> merge_stage;       // ends once the tiles' memory is given back
  {                                                     // what only the tiles need is freed before the ECM stage
    TileStage ts(sites, backend, options, grid, halo);  // not const: the tiles teach its halo hint
    std::vector<TileOutput> outputs;
    {
      const BuildContext::Stage stage(bc, "tiles");
      TECM_RETURN_IF_ERROR(run_tiles(ts.ctx, bc, outputs));
      summarize_tiles(grid, outputs, bc, out);
      warn_if_most_grew(grid, sites.grid.step, bc, out);
      release_free_memory();
    }
    merge_stage.emplace(bc, "merge");
    MergeStats merge;
    TECM_RETURN_IF_ERROR(merge_tiles(grid, outputs, graph, &merge));
    out.seam_points = merge.seam_points;
  }
  release_free_memory();
  merge_stage.reset();
  const BuildContext::Stage stage(bc, "ECM");
  return form_ecm(sites, std::move(graph), out.ecm, &out.medial_axis);
}

/// The tile-major build (DESIGN.md §10): tiles run in id order, at most two
/// per thread in flight; each one, once final, is written to the file and
/// freed but for its portals, which the merge links at the end.  The file's
/// bytes do not depend on the threads: tiles are written in id order and
/// each tile's part is in canonical order.
Status tiled_stream(const Backend& backend, const BuildOptions& options, std::int64_t steps, bool one_tile,
                    BuildContext& bc, BuildResult& out, const TileMajorOutput& output) {
  const Sites& sites = out.sites;
  TileGrid grid;
  std::int64_t halo = 0;
  TECM_RETURN_IF_ERROR(choose_tiling(sites, options, steps, bc, out, grid, halo));
  if (options.comm && options.comm->size() > 1)
    return tiled_distributed(*options.comm, backend, options, grid, halo, one_tile, bc, out, output);
  TileMajorWriter writer(output.path, output.h5, output.file);
  const EcmFileInfo info = file_info(sites, options, output, grid, halo, one_tile);
  TECM_RETURN_IF_ERROR(writer.open(sites, info, {grid.ox, grid.oy, grid.size, grid.nx, grid.ny}));
  PortalMerge merge(grid);
  {
    const BuildContext::Stage stage(bc, "tiles");
    TileStage ts(sites, backend, options, grid, halo);  // not const: the tiles teach its halo hint
    // The file's obstacles (written by open) and the indexes' sorting are
    // freed: kept in the heap, they would be the tile phase's high-water mark.
    release_free_memory();
    double phase_seconds[TileOutput::kPhases] = {};
    Status failure;
    const auto count = static_cast<std::uint32_t>(grid.count());
    std::vector<std::uint32_t> ids(count);
    std::iota(ids.begin(), ids.end(), 0u);
    stream_tiles(
        ts.ctx, ids, out.threads, [&] { bc.advance(count); },
        [&](TileOutput& o, Status s) {
          if (s.ok()) s = writer.add_tile(o.id, o.core, o.skipped, o);
          if (!s.ok()) {
            failure = std::move(s);
            return false;
          }
          merge.add(o.id, o.core, o);
          summarize_tile(grid, o, out, phase_seconds);
          return true;
        });
    TECM_RETURN_IF_ERROR(failure);
    add_phase_times(phase_seconds, bc);
    warn_if_most_grew(grid, sites.grid.step, bc, out);
  }
  release_free_memory();
  const BuildContext::Stage stage(bc, "merge");
  TECM_RETURN_IF_ERROR(merge.finish());
  out.seam_points = merge.seam_points();
  TECM_RETURN_IF_ERROR(
      writer.finish([&](std::uint32_t id) -> const std::vector<Portal>& { return merge.portals(id); }));
  out.tile_major = true;
  out.streamed = {writer.nodes(), writer.vertices(), writer.fragments(), writer.portals()};
  return {};
}

/// The single tile, or the tiles of --tile or of --tile auto.
Status tiles_or_one(const Backend& backend, const BuildOptions& options, bool force_single, BuildContext& bc,
                    BuildResult& out, const TileMajorOutput* stream) {
  // A tile-major file of one tile: a core as large as the scene.
  const IBox bounds = site_bounds(out.sites);
  const std::int64_t one_tile = std::max(bounds.x1 - bounds.x0, bounds.y1 - bounds.y0) + 1;
  if (force_single || (!options.tile_auto && options.tile == 0))
    return stream ? tiled_stream(backend, options, one_tile, true, bc, out, *stream) : single_tile(backend, bc, out);
  std::int64_t steps = 0;
  if (options.tile_auto) {
    const AutoTile a =
        // A distributed build plans for every rank's threads.
        choose_auto_tile(out.sites, options.auto_tile_threads > 0
                                        ? options.auto_tile_threads
                                        : out.threads * (options.comm ? options.comm->size() : 1));
    out.tile_auto = true;
    out.tile_reason = a.reason;
    if (a.steps == 0)
      return stream ? tiled_stream(backend, options, one_tile, true, bc, out, *stream) : single_tile(backend, bc, out);
    steps = a.steps;
  } else {
    TECM_RETURN_IF_ERROR(fixed_tile_steps(out.sites, options, steps));
  }
  return stream ? tiled_stream(backend, options, steps, false, bc, out, *stream)
                : tiled(backend, options, steps, bc, out);
}

/// What an internal error (a build that failed on input it accepted) adds to
/// its message: that it is a bug, how to read its grid coordinates in world
/// units, and what to try.
std::string internal_error_note(const GridSpec& grid, const BuildOptions& options) {
  const std::string steps =
      grid.span_steps > 0
          ? fmt::format("; coordinates in grid steps are world (x, y) = ({}, {}) + steps * {}",
                        format_double(grid.origin.x), format_double(grid.origin.y), format_double(grid.step))
          : "";
  return fmt::format(
      " (an internal error: a bug in tiled_ecm, not in the scene; please report it with the scene{}{}{})",
      options.source.empty() ? "" : " " + options.source, steps,
      options.tile > 0 || options.tile_auto ? "; --tile 0 builds it without tiles" : "");
}

/// `owned`: `scene` itself when the caller gave it up (build(Scene&&)):
/// normalization frees it as it snaps it.
Status run(const Scene& scene, const BuildOptions& options, BuildResult& out, bool force_single, Scene* owned = nullptr,
           const TileMajorOutput* stream = nullptr) {
  if (options.threads < 0) return Status::usage("--threads must be 0 (all cores) or more");
  if (!(options.tile >= 0) || !std::isfinite(options.tile))
    return Status::usage(
        fmt::format("--tile {}: expected 0 (one tile) or a positive size", format_double(options.tile)));
  // Negative is the default (learned); anything else must be a size.
  if (!(options.overlap < 0) && !(options.overlap > 0 && std::isfinite(options.overlap)))
    return Status::usage(
        fmt::format("--overlap {}: expected a positive finite size in world units", format_double(options.overlap)));
  Status error;
  const auto backend = make_backend(options.backend, BackendOptions{options.gpu_resolution}, error);
  if (!backend) return error;
  // Every diagram is validated; one that fails is recomputed by CGAL, the
  // exact backend (backends/validate.h).
  std::unique_ptr<Backend> exact;
  if (options.backend != "cgal" && !(exact = make_backend("cgal", error))) return error;
  const ValidatingBackend validated(*backend, exact.get());
  BuildContext own;
  BuildContext& bc = options.context ? *options.context : own;
  Status result;
  Comm* const comm = options.comm && options.comm->size() > 1 ? options.comm : nullptr;
  if (comm && !stream)
    return Status::usage("a build over several processes writes the tile-major file (--format 2) only");
  auto work = [&] {
    out.threads = tbb::this_task_arena::max_concurrency();
    if (comm && options.broadcast_sites) {  // rank 0 normalizes for all
      if (comm->rank() == 0) result = normalize_stage(scene, options, bc, out, owned);
      result = agree(*comm, result);
      if (result.ok()) result = broadcast_sites(*comm, out.sites);
    } else {
      result = normalize_stage(scene, options, bc, out, owned);
      if (comm) result = agree(*comm, result);  // every rank goes on, or none
    }
    if (!result.ok()) return;
    result = tiles_or_one(validated, options, force_single, bc, out, stream);
  };
  if (options.caller_arena) {
    work();
  } else {
    tbb::task_arena arena(options.threads == 0 ? tbb::task_arena::automatic : options.threads);
    arena.execute(work);
  }
  for (std::size_t k = 0; k < MedialAxisStats::kPhases; ++k)
    bc.add_time(std::string("ecm/") + MedialAxisStats::kPhaseNames[k], out.medial_axis.phase_seconds[k]);
  out.measures = bc.measures();
  out.diagrams_validated = validated.calls();
  out.diagrams_recomputed = validated.recomputed();
  out.diagrams_undecided = validated.undecided();
  out.backend_report = backend->report();
  if (result.code() == StatusCode::internal && result.message().find("a bug") == std::string::npos)
    result = Status::internal(result.message() + internal_error_note(out.sites.grid, options));
  if (comm) {
    result = agree(*comm, result);
    if (result.ok()) {  // rank 0 reports every rank's diagrams
      const auto sums = sum_on_rank0(*comm, {out.diagrams_validated, out.diagrams_recomputed, out.diagrams_undecided});
      out.diagrams_validated = sums[0];
      out.diagrams_recomputed = sums[1];
      out.diagrams_undecided = sums[2];
    }
  }
  return result;
}

}  // namespace

Status build(const Scene& scene, const BuildOptions& options, BuildResult& out) {
  return run(scene, options, out, false);
}

Status build(Scene&& scene, const BuildOptions& options, BuildResult& out) {
  return run(scene, options, out, false, &scene);
}

Status build_single_tile(const Scene& scene, const BuildOptions& options, BuildResult& out) {
  return run(scene, options, out, true);
}

Status build_tile_major(Scene&& scene, const BuildOptions& options, const TileMajorOutput& output, BuildResult& out) {
  return run(scene, options, out, false, &scene, &output);
}

Status build_tile_major(const Scene& scene, const BuildOptions& options, const TileMajorOutput& output,
                        BuildResult& out) {
  return run(scene, options, out, false, nullptr, &output);
}

}  // namespace tecm
