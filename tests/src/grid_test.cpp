#include "tiled_ecm/src/grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

namespace tecm {
namespace {

Bbox box(double x0, double y0, double x1, double y1) {
  Bbox b;
  b.add(x0, y0);
  b.add(x1, y1);
  return b;
}

TEST(DefaultGrid, PowerOfTwoSpanningAbout2To30Steps) {
  for (double extent : {1e-3, 0.7, 1.0, 256.0, 1000.0, 40112.0, 1e6, 3e9, 1e15}) {
    GridSpec g;
    ASSERT_TRUE(choose_grid(box(0, 0, extent, extent / 3), 0, g).ok());
    EXPECT_EQ(g.step, std::ldexp(1.0, g.step_log2)) << extent;
    EXPECT_LE(g.span_steps, kDefaultGridSteps) << extent;
    EXPECT_GT(g.span_steps, kDefaultGridSteps / 2) << extent;
    EXPECT_DOUBLE_EQ(g.span_steps, extent / g.step);
  }
}

TEST(DefaultGrid, OriginIsOnTheGridSoTranslatedScenesSnapAlike) {
  GridSpec a, b;
  ASSERT_TRUE(choose_grid(box(0, 0, 1000, 1000), 0, a).ok());
  ASSERT_TRUE(choose_grid(box(1e9, 1e9, 1e9 + 1000, 1e9 + 1000), 0, b).ok());
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(std::fmod(b.origin.x, b.step), 0.0);
  // A corner snaps to the same integer relative to each scene's origin.
  EXPECT_EQ(std::round((0 - a.origin.x) / a.step), std::round((1e9 - b.origin.x) / b.step));
  // Every corner is within +-2^30 steps (int32 with headroom).
  EXPECT_LE(std::fabs((1e9 + 1000 - b.origin.x) / b.step), kDefaultGridSteps);
}

// A scene small for its distance from the origin (0.064 units wide at
// 2.3e6, where an ulp is 4.7e-10) gets steps no finer than the doubles there,
// so that its grid points are doubles; a scene 2^-22 of its distance wide or
// wider keeps its 2^30 steps.
TEST(DefaultGrid, NoFinerThanTheDoublesWhereTheSceneLies) {
  for (const auto& [x, y, extent] : {std::tuple{-215967.96, 2319955.58, 0.064},
                                     {-8365516.7, -8891719.9, 0.8},
                                     {5e6, 5e6, 1e-3},
                                     {1e15, -1e15, 1.0}}) {
    GridSpec g;
    ASSERT_TRUE(choose_grid(box(x, y, x + extent, y + extent), 0, g).ok());
    const double reach = std::max(std::fabs(x), std::fabs(y)) + extent;
    EXPECT_GE(g.step, reach * std::ldexp(1.0, -53)) << x;
    EXPECT_LE(g.span_steps, kDefaultGridSteps) << x;
    EXPECT_EQ(g.step, std::ldexp(1.0, g.step_log2));
    // Every grid point of the scene is a double: origin + k step is exact.
    for (double k : {-g.span_steps, -1.0, 1.0, 12345.0, g.span_steps}) {
      const long double at = static_cast<long double>(g.origin.x) + static_cast<long double>(g.step) * std::round(k);
      EXPECT_EQ(static_cast<long double>(static_cast<double>(at)), at) << x << " " << k;
    }
  }
  GridSpec g;
  ASSERT_TRUE(choose_grid(box(2.3e6, 0, 2.3e6 + 2.3e6 / 4e6, 1), 0, g).ok());
  EXPECT_GT(g.span_steps, kDefaultGridSteps / 2);
}

TEST(UserGrid, AcceptsWhatFitsInt32AndRefusesWhatDoesNot) {
  GridSpec g;
  ASSERT_TRUE(choose_grid(box(-1000, -1000, 1000, 1000), 1e-6, g).ok());
  EXPECT_FALSE(g.automatic);
  EXPECT_EQ(g.origin.x, 0);
  const Status s = choose_grid(box(-1000, -1000, 3000, 1000), 1e-6, g);
  EXPECT_EQ(s.code(), StatusCode::bad_input);
  EXPECT_NE(s.message().find("choose a coarser --grid"), std::string::npos) << s.message();
  EXPECT_EQ(choose_grid(box(0, 0, 1, 1), -1, g).code(), StatusCode::usage);
  EXPECT_FALSE(choose_grid(Bbox{}, 0, g).ok());
}

}  // namespace
}  // namespace tecm
