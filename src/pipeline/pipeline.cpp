#include "src/pipeline/pipeline.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <optional>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include "backends/backend.h"
#include "backends/validate.h"
#include "merge/merge.h"
#include "src/kernel/kernel.h"
#include "src/memory.h"
#include "src/text.h"
#include "tiler/auto_tile.h"
#include "tiler/site_index.h"
#include "tiler/tile_build.h"

namespace tecm {
namespace {

/// Most tiles one build may have.
constexpr std::uint64_t kMaxTiles = 1u << 22;

Status normalize_stage(const Scene& scene, const BuildOptions& options, BuildContext& bc, BuildResult& out) {
  const BuildContext::Stage stage(bc, "normalize");
  NormalizeOptions n;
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
  return build_ecm(out.sites, diagram, out.ecm, &out.medial_axis);
}

/// Tells a warning now (before the work it is about) and keeps it.
void warn(BuildContext& bc, BuildResult& out, std::string text) {
  if (bc.on_warning) bc.on_warning(text);
  out.warnings.push_back(std::move(text));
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

/// Warns when most tiles that built a diagram had to grow their first
/// window: the halo is small against the scene's open areas.  Names the
/// halo the grown tiles ended with and the tile twice as large.
void warn_if_most_grew(const TileGrid& grid, const std::vector<TileOutput>& outputs, double step, BuildContext& bc,
                       BuildResult& out) {
  std::uint64_t built = 0, grown = 0;
  std::int64_t reach = 0;
  for (const TileOutput& o : outputs) {
    if (o.skipped) continue;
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

/// The build result's tile rows and totals from the tiles' outputs.
void summarize_tiles(const TileGrid& grid, const std::vector<TileOutput>& outputs, BuildContext& bc,
                     BuildResult& out) {
  out.tiles.resize(outputs.size());
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const TileOutput& o = outputs[i];
    TileSummary& s = out.tiles[i];
    s.core = o.core;
    s.window = o.window;
    s.sites = o.sites;
    s.nodes = o.owned.nodes.size();
    s.fragments = o.fragments.size();
    s.iterations = o.iterations;
    out.skipped_tiles += o.skipped;
    s.fallback = o.fallback;
    s.seconds = o.seconds;
    if (o.fallback && out.fallback_tiles++ == 0)
      out.fallback_reason = tile_name(grid, static_cast<std::uint32_t>(i)) + ": " + o.fallback_reason;
  }
  for (int k = 0; k < TileOutput::kPhases; ++k) {  // CPU seconds summed over tiles
    double sum = 0;
    for (const TileOutput& o : outputs) sum += o.phase_seconds[k];
    bc.add_time(std::string("tile/") + kTilePhaseNames[k], sum);
  }
}

Status tiled(const Backend& backend, const BuildOptions& options, std::int64_t steps, BuildContext& bc,
             BuildResult& out) {
  const Sites& sites = out.sites;
  TileGrid grid;
  std::int64_t halo = 0;
  TECM_RETURN_IF_ERROR(choose_tiling(sites, options, steps, bc, out, grid, halo));
  MaGraph graph;
  std::optional<BuildContext::Stage> merge_stage;  // ends once the tiles' memory is given back
  {  // what only the tiles need is freed before the ECM stage
    const FreeSides free_sides(sites);
    const SiteIndex index(sites, grid.size);
    TileContext ctx;
    ctx.free_sides = &free_sides;
    ctx.index = &index;
    ctx.backend = &backend;
    ctx.grid = grid;
    ctx.halo = halo;
    HaloHint learn(halo);  // --overlap given: every first window uses it
    if (options.overlap < 0) ctx.learn = &learn;
    std::vector<TileOutput> outputs;
    {
      const BuildContext::Stage stage(bc, "tiles");
      TECM_RETURN_IF_ERROR(run_tiles(ctx, bc, outputs));
      summarize_tiles(grid, outputs, bc, out);
      warn_if_most_grew(grid, outputs, sites.grid.step, bc, out);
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

/// The single tile, or the tiles of --tile or of --tile auto.
Status tiles_or_one(const Backend& backend, const BuildOptions& options, bool force_single, BuildContext& bc,
                    BuildResult& out) {
  if (force_single || (!options.tile_auto && options.tile == 0)) return single_tile(backend, bc, out);
  std::int64_t steps = 0;
  if (options.tile_auto) {
    const AutoTile a = choose_auto_tile(out.sites, out.threads);
    out.tile_auto = true;
    out.tile_reason = a.reason;
    if (a.steps == 0) return single_tile(backend, bc, out);
    steps = a.steps;
  } else {
    TECM_RETURN_IF_ERROR(fixed_tile_steps(out.sites, options, steps));
  }
  return tiled(backend, options, steps, bc, out);
}

Status run(const Scene& scene, const BuildOptions& options, BuildResult& out, bool force_single,
           const std::function<void()>& release = {}) {
  if (options.threads < 0) return Status::usage("--threads must be 0 (all cores) or more");
  if (!(options.tile >= 0) || !std::isfinite(options.tile))
    return Status::usage(
        fmt::format("--tile {}: expected 0 (one tile) or a positive size", format_double(options.tile)));
  if (options.tile > 0 && options.overlap >= 0 && !(options.overlap > 0))
    return Status::usage("--overlap must be positive");
  Status error;
  const auto backend = make_backend(options.backend, BackendOptions{options.gpu_resolution}, error);
  if (!backend) return error;
  // Every diagram is validated; one that fails is recomputed by CGAL, the
  // exact backend (backends/validate.h).
  std::unique_ptr<Backend> exact;
  if (options.backend != "cgal" && !(exact = make_backend("cgal", error))) return error;
  const ValidatingBackend validated(*backend, exact.get());
  tbb::task_arena arena(options.threads == 0 ? tbb::task_arena::automatic : options.threads);
  BuildContext own;
  BuildContext& bc = options.context ? *options.context : own;
  Status result;
  arena.execute([&] {
    out.threads = tbb::this_task_arena::max_concurrency();
    result = normalize_stage(scene, options, bc, out);
    if (!result.ok()) return;
    if (release) release();
    result = tiles_or_one(validated, options, force_single, bc, out);
  });
  for (std::size_t k = 0; k < MedialAxisStats::kPhases; ++k)
    bc.add_time(std::string("ecm/") + MedialAxisStats::kPhaseNames[k], out.medial_axis.phase_seconds[k]);
  out.measures = bc.measures();
  out.diagrams_validated = validated.calls();
  out.diagrams_recomputed = validated.recomputed();
  out.diagrams_undecided = validated.undecided();
  out.backend_report = backend->report();
  return result;
}

}  // namespace

Status build(const Scene& scene, const BuildOptions& options, BuildResult& out) {
  return run(scene, options, out, false);
}

Status build(Scene&& scene, const BuildOptions& options, BuildResult& out) {
  return run(scene, options, out, false, [&scene] { scene = Scene{}; });
}

Status build_single_tile(const Scene& scene, const BuildOptions& options, BuildResult& out) {
  return run(scene, options, out, true);
}

}  // namespace tecm
