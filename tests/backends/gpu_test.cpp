// The GPU backend on Mesa's software renderer (llvmpipe through EGL's
// surfaceless platform): the id buffer is exact, every family's ECM is
// Boost's whether a tile was proven or fell back, wide features never fall
// back, degenerate scenes at a low resolution are exact or fall back, and
// contexts are made once per thread and freed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tiled_ecm/backends/gpu/gl_context.h"
#include "tiled_ecm/backends/gpu/gpu_backend.h"
#include "tiled_ecm/src/check/checker.h"
#include "tiled_ecm/src/pipeline/ecm_file.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tests/test_util.h"
#include "tiled_ecm/tiler/site_index.h"

namespace tecm {
namespace {

using gen::Family;

/// Skips (with the reason) where there is no EGL display at all; on the
/// machines this project builds on (Debian 12 with Mesa) there always is.
#define TECM_REQUIRE_GL()                                               \
  do {                                                                  \
    const Status gl = gpu::gl_device();                                 \
    if (!gl.ok()) GTEST_SKIP() << gl.message();                         \
  } while (0)

TEST(GpuIdBuffer, IdsAbove2To24RoundTripAndEachPixelHoldsItsNearestSite) {
  TECM_REQUIRE_GL();
  gpu::ContextPool pool;
  std::unique_ptr<gpu::ContextPool::Lease> lease;
  ASSERT_TRUE(pool.acquire(lease).ok());
  gpu::IdRenderer& r = (*lease)->renderer();
  constexpr int W = 96, H = 64;
  ASSERT_TRUE(r.resize(W, H).ok());
  // Ids a float colour buffer could not hold (above 2^24), up to 2^32 - 2.
  const std::uint32_t ids[] = {(1u << 24) + 1, (1u << 24) + 3, 0x7fffffffu, 0xfffffffeu, 123456789u, 0x80000001u};
  const float pos[][2] = {{10.5f, 10.5f}, {80.25f, 12.75f}, {40.5f, 50.5f}, {5.5f, 60.5f}, {60.0f, 33.0f}, {90.5f, 60.5f}};
  std::vector<gpu::IdRenderer::Site> sites;
  for (int i = 0; i < 6; ++i) sites.push_back({pos[i][0], pos[i][1], pos[i][0], pos[i][1], 200.0f, ids[i]});
  // And a segment, drawn where its interior is nearest.
  sites.push_back({20.5f, 30.5f, 30.5f, 30.5f, 200.0f, 0xfffffff0u});
  ASSERT_TRUE(r.clear().ok());
  double seconds = 0;
  ASSERT_TRUE(r.draw(sites, 200.0f, seconds).ok());
  std::vector<std::uint32_t> out;
  ASSERT_TRUE(r.read(out, seconds).ok());
  ASSERT_EQ(out.size(), static_cast<std::size_t>(W * H));
  // Each pixel against the nearest site by brute force, in doubles.
  int checked = 0;
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      const double x = i + 0.5, y = j + 0.5;
      double best = std::numeric_limits<double>::infinity(), second = best;
      std::uint32_t want = 0;
      bool ambiguous = false;
      for (const auto& s : sites) {
        double d;
        if (s.px == s.qx && s.py == s.qy) {
          d = std::hypot(x - s.px, y - s.py);
        } else {
          const double t = (x - s.px) / (s.qx - s.px);
          if (t < 0 || t > 1) continue;  // outside the interior's band: its endpoints (not sites here) would be
          if (t < 0.01 || t > 0.99) ambiguous = true;  // on the band's edge: rasterization rules decide
          d = std::fabs(y - s.py);
        }
        if (d < best) {
          second = best;
          best = d;
          want = s.id;
        } else {
          second = std::min(second, d);
        }
      }
      if (second - best < 1e-3 || ambiguous) continue;  // a tie: either answer is right
      ASSERT_EQ(out[static_cast<std::size_t>(j) * W + i], want) << "pixel " << i << ", " << j;
      ++checked;
    }
  EXPECT_GT(checked, W * H * 9 / 10);
  // The pixel under each point holds its id exactly.
  for (int k = 0; k < 6; ++k) {
    const int i = static_cast<int>(pos[k][0]), j = static_cast<int>(pos[k][1]);
    EXPECT_EQ(out[static_cast<std::size_t>(j) * W + i], ids[k]) << k;
  }
}

struct Built {
  BuildResult result;
  Status status;
};

Built build_with(const Scene& scene, const std::string& backend, double tile, int resolution, int threads = 2) {
  BuildOptions o;
  o.backend = backend;
  o.tile = tile;
  o.threads = threads;
  o.gpu_resolution = resolution;
  Built b;
  b.status = build(scene, o, b.result);
  return b;
}

/// A tile size of the scene's extent / 3.7 (a 4 x 4 grid), in world units.
double tile_for(const Scene& scene) {
  Built whole = build_with(scene, "boost", 0, 0, 1);
  EXPECT_TRUE(whole.status.ok());
  const IBox b = site_bounds(whole.result.sites);
  return static_cast<double>(std::max(b.x1 - b.x0, b.y1 - b.y0)) * whole.result.sites.grid.step / 3.7;
}

void expect_boosts(const Scene& scene, double tile, int resolution, const std::string& name, std::uint64_t* fallbacks = nullptr,
                   std::uint64_t* completions = nullptr) {
  const Built boost = build_with(scene, "boost", tile, resolution);
  const Built gpu = build_with(scene, "gpu", tile, resolution);
  ASSERT_TRUE(boost.status.ok()) << name;
  ASSERT_TRUE(gpu.status.ok()) << name << ": " << gpu.status.to_string();
  EXPECT_TRUE(gpu.result.ecm == boost.result.ecm)
      << name << " tile " << tile << " at " << resolution << " px: the gpu ECM differs from boost's ("
      << gpu.result.fallback_tiles << " tiles fell back)";
  ASSERT_FALSE(gpu.result.backend_report.empty());
  if (fallbacks) *fallbacks = gpu.result.backend_report.counter("fallbacks");
  if (completions) *completions = gpu.result.backend_report.counter("completions");
}

TEST(GpuBackend, EveryFamilyEqualsBoostTiledAndWhole) {
  TECM_REQUIRE_GL();
  std::vector<gen::GenConfig> cases;
  for (auto [f, n] : std::vector<std::pair<Family, std::uint64_t>>{
           {Family::aa, 12}, {Family::city, 300}, {Family::mccmp, 3}, {Family::plaza, 1536}, {Family::overlap, 120}})
    cases.push_back(test::config(f, n, 3));
  for (auto kind : {gen::RandomKind::star, gen::RandomKind::two_opt}) {
    gen::GenConfig c = test::config(Family::random, 300, 7);
    c.random_kind = kind;
    cases.push_back(c);
  }
  for (const gen::GenConfig& c : cases) {
    const Scene scene = test::generated(c);
    expect_boosts(scene, 0, 1024, gen::describe(c));
    expect_boosts(scene, tile_for(scene), 512, gen::describe(c));
  }
}

// Streets 8 units wide on a 1024-pixel box of about 200 units: every feature
// spans tens of pixels, so every tile is the GPU's own, proven answer.
TEST(GpuBackend, WideFeaturesNeverFallBack) {
  TECM_REQUIRE_GL();
  gen::GenConfig two_opt = test::config(Family::random, 300, 7);
  two_opt.random_kind = gen::RandomKind::two_opt;
  for (const gen::GenConfig& c : {test::config(Family::aa, 8, 1), test::config(Family::mccmp, 3, 1), two_opt}) {
    const Scene scene = test::generated(c);
    for (double tile : {0.0, tile_for(scene)}) {
      std::uint64_t fallbacks = 1;
      expect_boosts(scene, tile, 1024, gen::describe(c), &fallbacks);
      EXPECT_EQ(fallbacks, 0u) << gen::describe(c) << " tile " << tile;
    }
  }
}

// The study's GPU failures were "weaving" at co-circular points and
// "flowers" where many segments meet.  Here, at 64 pixels for 512 sites,
// either the pixels' vertices are proven and completed to the exact ECM, or
// the tile falls back: the ECM is Boost's and passes the checker either way.
TEST(GpuBackend, DegenerateScenesAtLowResolutionAreExactOrFallBack) {
  TECM_REQUIRE_GL();
  for (const gen::GenConfig& c : {test::config(Family::degpoints, 512), test::config(Family::degsegments, 512)}) {
    const Scene scene = test::generated(c);
    for (int resolution : {64, 256}) {
      std::uint64_t fallbacks = 0, completions = 0;
      expect_boosts(scene, 0, resolution, gen::describe(c), &fallbacks, &completions);
      // 512 sites on 64 pixels cannot all be seen: the proof had to work.
      if (resolution == 64) {
        EXPECT_GT(fallbacks + completions, 0u) << gen::describe(c);
      }
      const Built gpu = build_with(scene, "gpu", 0, resolution);
      ASSERT_TRUE(gpu.status.ok());
      const EcmFile file = ecm_file(gpu.result);
      CheckReport report;
      ASSERT_TRUE(check_ecm(scene, file, {}, report).ok());
      EXPECT_TRUE(report.ok()) << gen::describe(c) << " at " << resolution << " px: "
                               << (report.failures.empty() ? "" : report.failures[0]);
    }
  }
}

// Found by benchmarks/gpu/resolution.sh: with a looser tie tolerance, a
// 4-site vertex whose canonical position (the core's, from all four) lies
// off one of its sites gave, at 4096 px, an ECM with 8 differences from
// Boost's.  Such a vertex now makes its tile fall back; this scene, at the
// default resolution, equals Boost's.
TEST(GpuBackend, City3000AtTheDefaultResolutionEqualsBoost) {
  TECM_REQUIRE_GL();
  const Scene scene = test::generated(test::config(Family::city, 3000, 1));
  expect_boosts(scene, 0, 4096, "city 3000");
}

TEST(GpuBackend, ContextsAreMadeOncePerThreadReusedAndFreed) {
  TECM_REQUIRE_GL();
  const Scene scene = test::generated(test::config(Family::city, 300, 3));
  const double tile = tile_for(scene);
  const std::int64_t created = gpu::GlContext::created(), alive = gpu::GlContext::alive();
  const Built gpu = build_with(scene, "gpu", tile, 256, 2);
  ASSERT_TRUE(gpu.status.ok());
  EXPECT_GE(gpu.result.backend_report.counter("calls"), 16u);  // 16 tiles, some windows grown
  const std::int64_t made = gpu::GlContext::created() - created;
  EXPECT_GE(made, 1);
  EXPECT_LE(made, 2) << "one context per worker thread, reused for every tile";
  EXPECT_EQ(gpu::GlContext::alive(), alive) << "the backend's contexts are destroyed with it";
}

TEST(GpuBackend, ResolutionOutsideTheDevicesRangeIsAUsageError) {
  TECM_REQUIRE_GL();
  for (int bad : {8, 1 << 20}) {
    Status error;
    EXPECT_EQ(make_gpu_backend(GpuOptions{bad}, error), nullptr);
    EXPECT_EQ(error.code(), StatusCode::usage) << bad;
    EXPECT_NE(error.message().find("--gpu-resolution " + std::to_string(bad)), std::string::npos) << error.message();
  }
}

}  // namespace
}  // namespace tecm
