#include "src/pipeline.h"

#include <chrono>

#include <oneapi/tbb/task_arena.h>

#include "backends/backend.h"

namespace tecm {
namespace {
double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

Status build_in_arena(const Scene& scene, const BuildOptions& options, BuildResult& out);

Status build_single_tile(const Scene& scene, const BuildOptions& options, BuildResult& out) {
  if (options.threads < 0) return Status::usage("--threads must be 0 (all cores) or more");
  tbb::task_arena arena(options.threads == 0 ? tbb::task_arena::automatic : options.threads);
  Status result;
  arena.execute([&] { result = build_in_arena(scene, options, out); });
  return result;
}

Status build_in_arena(const Scene& scene, const BuildOptions& options, BuildResult& out) {
  Status error;
  const auto backend = make_backend(options.backend, error);
  if (!backend) return error;
  auto t = std::chrono::steady_clock::now();
  NormalizeOptions n;
  n.grid = options.grid;
  n.source = options.source;
  TECM_RETURN_IF_ERROR(normalize(scene, n, out.sites, out.normalize));
  out.seconds_normalize = since(t);
  if (options.on_stage) options.on_stage("normalize", out.seconds_normalize);

  t = std::chrono::steady_clock::now();
  Diagram diagram;
  TECM_RETURN_IF_ERROR(backend->build(TileInput::whole(out.sites), diagram));
  out.seconds_voronoi = since(t);
  if (options.on_stage) options.on_stage("voronoi", out.seconds_voronoi);

  t = std::chrono::steady_clock::now();
  TECM_RETURN_IF_ERROR(build_ecm(out.sites, diagram, out.ecm, &out.medial_axis));
  out.seconds_medial_axis = since(t);
  if (options.on_stage) options.on_stage("medial axis", out.seconds_medial_axis);
  return {};
}

}  // namespace tecm
