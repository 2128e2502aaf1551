// The tile-level fuzz (issue 24): random mixed scenes (polylines, small
// polygons, points, rects on the integer grid, --grid 1) cut into small and
// odd tiles (1 to 1000 grid steps, the scene a few tiles wide), built with
// Boost and with CGAL: every build completes and equals the single-tile
// Boost build.  TECM_TILE_FUZZ_SCENES scenes (default 12) from
// TECM_TILE_FUZZ_SEED (default 1); benchmarks/tile_fuzz.sh runs it long.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

/// A scene of `side` grid steps: a few of each kind, integer coordinates.
std::string mixed_scene(std::mt19937_64& rng, std::int64_t side) {
  std::uniform_int_distribution<std::int64_t> c(0, side);
  std::uniform_int_distribution<int> count(1, 6), kind(0, 3), verts(2, 7);
  const std::int64_t small = std::max<std::int64_t>(1, side / 6);
  std::uniform_int_distribution<std::int64_t> d(-small, small);
  std::string t = "pri 1\nboundary 0 0 " + std::to_string(side) + " 0 " + std::to_string(side) + " " + std::to_string(side) +
                  " 0 " + std::to_string(side) + "\n";
  auto clamp = [&](std::int64_t v) { return std::clamp<std::int64_t>(v, 0, side); };
  const int n = count(rng) + count(rng);
  for (int i = 0; i < n; ++i) {
    const std::int64_t x = c(rng), y = c(rng);
    switch (kind(rng)) {
      case 0: {  // a polyline: a short random walk
        t += "polyline";
        std::int64_t px = x, py = y;
        for (int k = verts(rng); k > 0; --k) {
          t += " " + std::to_string(px) + " " + std::to_string(py);
          px = clamp(px + d(rng));
          py = clamp(py + d(rng));
        }
        t += "\n";
        break;
      }
      case 1: {  // a small triangle (skipped by the reader's rules if degenerate)
        const std::int64_t x1 = clamp(x + d(rng)), y1 = clamp(y + d(rng)), x2 = clamp(x + d(rng)), y2 = clamp(y + d(rng));
        if ((x1 - x) * (y2 - y) - (y1 - y) * (x2 - x) == 0) break;
        t += "polygon " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(x1) + " " + std::to_string(y1) +
             " " + std::to_string(x2) + " " + std::to_string(y2) + "\n";
        break;
      }
      case 2: t += "point " + std::to_string(x) + " " + std::to_string(y) + "\n"; break;
      default: {
        const std::int64_t x1 = clamp(x + std::abs(d(rng)) + 1), y1 = clamp(y + std::abs(d(rng)) + 1);
        if (x1 == x || y1 == y) break;
        t += "rect " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(x1) + " " + std::to_string(y1) + "\n";
      }
    }
  }
  return t;
}

TEST(TileFuzz, SmallOddTilesEqualTheSingleTileWithBoostAndCgal) {
  const char* env_n = std::getenv("TECM_TILE_FUZZ_SCENES");
  const char* env_seed = std::getenv("TECM_TILE_FUZZ_SEED");
  const long scenes = env_n ? std::atol(env_n) : 12;
  std::mt19937_64 rng(env_seed ? std::strtoull(env_seed, nullptr, 10) : 1);
  std::uniform_real_distribution<double> log_tile(0, std::log(1000.0));
  std::uniform_int_distribution<int> across(2, 9);
  long built = 0;
  for (long i = 0; i < scenes; ++i) {
    const auto tile = static_cast<std::int64_t>(std::exp(log_tile(rng))) | 1;  // odd, 1 .. 999
    const std::int64_t side = std::max<std::int64_t>(8, tile * across(rng) + tile / 2);
    const std::string text = mixed_scene(rng, side);
    Scene scene;
    ASSERT_TRUE(read_pri_text(text, "tile_fuzz.pri", scene).ok()) << text;
    BuildOptions single;
    single.grid = 1;
    BuildResult ref;
    const Status s = build_single_tile(scene, single, ref);
    if (!s.ok() && s.code() == StatusCode::bad_input) continue;  // refused, and said why
    ASSERT_TRUE(s.ok()) << "scene " << i << ": " << s.to_string() << "\n" << text;
    for (const char* backend : {"boost", "cgal"}) {
      BuildOptions o = single;
      o.backend = backend;
      o.tile = static_cast<double>(tile);
      o.threads = 2;
      BuildResult r;
      const Status st = build(scene, o, r);
      ASSERT_TRUE(st.ok()) << "scene " << i << ", " << backend << ", --tile " << tile << ": " << st.to_string() << "\n" << text;
      EXPECT_TRUE(ref.ecm == r.ecm) << "scene " << i << ", " << backend << ", --tile " << tile << ": differs from --tile 0 ("
                                    << r.ecm.vertices.size() << " vertices vs " << ref.ecm.vertices.size() << ")\n"
                                    << text;
      ++built;
    }
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GE(built, scenes);  // most scenes are accepted (two builds each)
}

}  // namespace
}  // namespace tecm
