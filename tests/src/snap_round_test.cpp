// Snap rounding against brute force: on adversarial segment sets (stars
// through one point at float angles, shallow crossings, long walls over many
// short ones, T-junctions and overlaps), the fragments pairwise meet at most
// in one shared endpoint (checked over all pairs, independently of the
// grid the code uses), and every fragment end is the centre of a hot pixel
// its source segment passes through (so nothing moves by more than half a
// diagonal step).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tiled_ecm/src/snap_round.h"
#include "tests/test_geometry.h"

namespace tecm {
namespace {

double distance(const IPoint& p, const IPoint& a, const IPoint& b) {
  return test::distance_to_segment(static_cast<double>(p.x), static_cast<double>(p.y), a, b);
}

void expect_clean(const std::vector<SnapSegment>& in, const std::string& name) {
  std::vector<SnapSegment> out = in;
  SnapRoundStats st;
  const Status s = snap_round(out, &st);
  ASSERT_TRUE(s.ok()) << name << ": " << s.to_string();
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_NE(out[i].a, out[i].b) << name;
    ASSERT_LT(out[i].tag, in.size());
    const SnapSegment& src = in[out[i].tag];
    for (const IPoint& p : {out[i].a, out[i].b})
      EXPECT_LE(distance(p, src.a, src.b), std::sqrt(0.5) + 1e-9) << name << ": a fragment end far from its source";
    // Same direction as the source.
    const Int128 dot = static_cast<Int128>(out[i].b.x - out[i].a.x) * (src.b.x - src.a.x) +
                       static_cast<Int128>(out[i].b.y - out[i].a.y) * (src.b.y - src.a.y);
    EXPECT_GE(dot, 0) << name;
    for (std::size_t j = i + 1; j < out.size(); ++j)
      ASSERT_FALSE(improper_pair(out[i], out[j]))
          << name << ": fragments " << i << " and " << j << " meet improperly after " << st.rounds << " rounds";
  }
  EXPECT_FALSE(find_improper_pair(out).has_value()) << name;
}

IPoint snapped(double x, double y, double scale) { return {std::llround(x * scale), std::llround(y * scale)}; }

TEST(SnapRound, StarsThroughOnePointAtFloatAngles) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 40; ++trial) {
    const int k = 2 + static_cast<int>(u(rng) * 60);
    const bool regular = trial % 2 == 0;
    const double cx = (u(rng) - 0.5) * 1e3, cy = (u(rng) - 0.5) * 1e3, scale = std::ldexp(1.0, 14 + trial % 9);  // up to 2^22 * 1100 < 2^31
    std::vector<SnapSegment> segs;
    for (int i = 0; i < k; ++i) {
      const double a = regular ? M_PI * i / k : M_PI * u(rng);
      const double r = 10 + 90 * u(rng);
      segs.push_back({snapped(cx - r * std::cos(a), cy - r * std::sin(a), scale),
                      snapped(cx + r * std::cos(a), cy + r * std::sin(a), scale), static_cast<std::uint32_t>(i)});
    }
    expect_clean(segs, "star " + std::to_string(trial));
  }
}

TEST(SnapRound, ShallowCrossingsOverlapsAndTJunctions) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> c(-1000, 1000), small(-3, 3);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<SnapSegment> segs;
    const int n = 5 + trial;
    for (int i = 0; i < n; ++i) {
      const IPoint a{c(rng), c(rng)};
      IPoint b;
      switch (i % 4) {
        case 0: b = {a.x + 2000, a.y + small(rng)}; break;          // nearly horizontal: shallow crossings
        case 1: b = {-a.x, -a.y + small(rng)}; break;                 // near the origin: a star
        case 2: b = segs.empty() ? IPoint{0, 0} : segs[0].b; break;  // ends on another's end or interior
        default: b = {a.x + small(rng), a.y + 1500}; break;
      }
      if (a != b) segs.push_back({a, b, static_cast<std::uint32_t>(segs.size())});
    }
    // An overlap: a piece along the first segment.
    segs.push_back({segs[0].a, {(segs[0].a.x + segs[0].b.x) / 2, (segs[0].a.y + segs[0].b.y) / 2}, static_cast<std::uint32_t>(segs.size())});
    expect_clean(segs, "mixed " + std::to_string(trial));
  }
}

TEST(SnapRound, LongWallsOverManyShortSegments) {
  std::vector<SnapSegment> segs;
  const double scale = std::ldexp(1.0, 20);
  // A dense polyline circle crossed by long diagonal walls.
  const int n = 4096;
  for (int i = 0; i < n; ++i) {
    const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
    segs.push_back({snapped(5 * std::cos(a0), 5 * std::sin(a0), scale), snapped(5 * std::cos(a1), 5 * std::sin(a1), scale),
                    static_cast<std::uint32_t>(segs.size())});
  }
  for (int k = 0; k < 16; ++k) {
    const double a = 0.1 + M_PI * k / 16;
    segs.push_back({snapped(-100 * std::cos(a), -100 * std::sin(a), scale), snapped(100 * std::cos(a), 100 * std::sin(a), scale),
                    static_cast<std::uint32_t>(segs.size())});
  }
  std::vector<SnapSegment> out = segs;
  ASSERT_TRUE(snap_round(out).ok());
  EXPECT_FALSE(find_improper_pair(out).has_value());
  EXPECT_GT(out.size(), segs.size());  // the walls are split where they cross the circle
}

TEST(SnapRound, FindImproperPairAgreesWithBruteForce) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::int64_t> c(0, 60);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<SnapSegment> segs;
    for (int i = 0; i < 6; ++i) {
      const IPoint a{c(rng), c(rng)}, b{c(rng), c(rng)};
      if (a != b) segs.push_back({a, b, 0});
    }
    bool brute = false;
    for (std::size_t i = 0; i < segs.size(); ++i)
      for (std::size_t j = i + 1; j < segs.size(); ++j) brute = brute || improper_pair(segs[i], segs[j]);
    EXPECT_EQ(find_improper_pair(segs).has_value(), brute) << trial;
  }
  // The cases by hand: sharing one end is proper, overlapping along a line or
  // touching an interior is not, identical segments are proper.
  EXPECT_FALSE(improper_pair({{0, 0}, {4, 0}, 0}, {{0, 0}, {0, 4}, 0}));
  EXPECT_TRUE(improper_pair({{0, 0}, {4, 0}, 0}, {{0, 0}, {2, 0}, 0}));
  EXPECT_TRUE(improper_pair({{0, 0}, {4, 0}, 0}, {{2, 0}, {2, 3}, 0}));
  EXPECT_FALSE(improper_pair({{0, 0}, {4, 0}, 0}, {{4, 0}, {0, 0}, 0}));
  EXPECT_TRUE(improper_pair({{0, 0}, {4, 4}, 0}, {{0, 4}, {4, 0}, 0}));
}

}  // namespace
}  // namespace tecm
