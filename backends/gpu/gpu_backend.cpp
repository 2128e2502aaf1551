#include "tiled_ecm/backends/gpu/gpu_backend.h"

#include <algorithm>
#include <atomic>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "tiled_ecm/backends/boost/boost_backend.h"
#include "tiled_ecm/backends/gpu/assemble.h"
#include "tiled_ecm/backends/gpu/gl_context.h"
#include "tiled_ecm/backends/gpu/gpu_parts.h"
#include "tiled_ecm/src/kernel/kernel.h"

namespace tecm {
namespace {

using namespace gpu_parts;
// ---------------------------------------------------------------------------
// The backend.

/// "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6,
/// surfaceless" or the reason there is no device.
std::string device_description() {
  gpu::GlDeviceInfo info;
  const Status s = gpu::gl_device(&info);
  if (!s.ok()) return s.message();
  return info.renderer + ", OpenGL " + info.version + ", " + info.platform;
}

class GpuBackend final : public Backend {
 public:
  explicit GpuBackend(const GpuOptions& o) : options_(o), fallback_(make_boost_backend()) {}
  std::string_view name() const override { return "gpu"; }

  BackendReport report() const override {
    BackendReport r;
    const std::string device = device_description();
    r.headline = fmt::format("gpu ({}, {} px)", device, options_.resolution);
    r.fallback = "boost";
    r.fields = {{"device", device},
                {"resolution", static_cast<std::int64_t>(options_.resolution)},
                {"calls", counters_.calls.load()},
                {"fallbacks", counters_.fallbacks.load()},
                {"completions", counters_.completions.load()},
                {"candidates", counters_.candidates.load()},
                {"pixels", counters_.pixels.load()}};
    static constexpr const char* kPhases[5] = {"draw", "readback", "extraction", "validation", "fallback"};
    for (int i = 0; i < 5; ++i)
      r.seconds.emplace_back(kPhases[i], static_cast<double>(counters_.nanos[i].load()) * 1e-9);
    return r;
  }

  Status build(const TileInput& in, Diagram& out) const override {
    ++counters_.calls;
    Unproven why;
    Diagram d;
    TECM_RETURN_IF_ERROR(build_gpu(in, d, why));
    if (!why) {
      out = std::move(d);
      return {};
    }
    const auto t0 = Clock::now();
    ++counters_.fallbacks;
    TECM_RETURN_IF_ERROR(fallback_->build(in, out));
    out.fallback = true;
    out.fallback_reason = why.reason;
    counters_.nanos[4] += nanos_since(t0);
    return {};
  }

 private:
  Status build_gpu(const TileInput& in, Diagram& out, Unproven& why) const;

  GpuOptions options_;
  std::unique_ptr<Backend> fallback_;
  mutable gpu::ContextPool pool_;
  mutable GpuCounters counters_;
};

Status GpuBackend::build_gpu(const TileInput& in, Diagram& out, Unproven& why) const {
  const TileSites t = tile_sites(in);
  if (t.ids.size() < 3) {
    why.reason = "fewer than three sites";
    return {};
  }
  const Raster r = make_raster(in, t, options_.resolution);
  auto t0 = Clock::now();
  const std::vector<gpu::IdRenderer::Site> draw = draw_list(t, r);
  counters_.nanos[0] += nanos_since(t0);
  std::vector<std::uint32_t> ids;
  {
    std::unique_ptr<gpu::ContextPool::Lease> lease;
    TECM_RETURN_IF_ERROR(pool_.acquire(lease));
    gpu::IdRenderer& renderer = (*lease)->renderer();
    TECM_RETURN_IF_ERROR(renderer.resize(r.width, r.height));
    TECM_RETURN_IF_ERROR(render_ids(renderer, draw, r, ids, counters_));
  }
  counters_.pixels += ids.size();
  SiteGrid grid(t);
  assemble_diagram(in, t, grid, r, ids, counters_, out, why);
  return {};
}


}  // namespace

std::unique_ptr<Backend> make_gpu_backend(const GpuOptions& options, Status& error) {
  gpu::GlDeviceInfo info;
  if (Status s = gpu::gl_device(&info); !s.ok()) {
    error = s;
    return nullptr;
  }
  if (options.resolution < 16 || options.resolution > info.max_renderbuffer) {
    error = Status::usage(fmt::format("--gpu-resolution {} is outside 16 .. {} (the largest renderbuffer of {})",
                                      options.resolution, info.max_renderbuffer, info.renderer));
    return nullptr;
  }
  return std::make_unique<GpuBackend>(options);
}

}  // namespace tecm
