#include "tiled_ecm/src/grid.h"

#include <gtest/gtest.h>

#include <cmath>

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
