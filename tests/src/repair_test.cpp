// Ring repair (issue 14): rings that cross or touch themselves, spikes,
// repeated rings, a boundary that crosses itself, rings that cross only after
// snapping.  Each hand-made case asserts the repaired sites; the fuzz builds
// random self-crossing walks and checks them against the nonzero-winding
// region counted directly, against `check`, and tiled against --tile 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>

#include "tiled_ecm/src/normalize.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tests/test_check.h"
#include "tests/test_geometry.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

struct Normalized {
  Sites sites;
  NormalizeReport report;
};

/// Normalizes a scene on the grid of 1 world unit.
Status normalize_on_grid_1(const std::string& text, Sites& sites, NormalizeReport& report) {
  NormalizeOptions o;
  o.grid = 1;
  return normalize(test::parsed(text), o, sites, report);
}

/// A fuzzed scene normalized on the grid of 1: false where it is refused,
/// which must be as bad input; otherwise its sites must be valid (a failure
/// is recorded against the scene's text either way).
bool normalized_or_refused(const std::string& text, Sites& s, NormalizeReport& report) {
  const Status st = normalize_on_grid_1(text, s, report);
  if (!st.ok()) {
    EXPECT_EQ(st.code(), StatusCode::bad_input) << st.to_string() << "\n" << text;
    return false;
  }
  EXPECT_EQ(s.validate(), "") << text;
  return true;
}

Normalized norm(const std::string& text) {
  Normalized n;
  const Status st = normalize_on_grid_1(text, n.sites, n.report);
  EXPECT_TRUE(st.ok()) << st.to_string();
  EXPECT_EQ(n.sites.validate(), "");
  return n;
}

/// The segments as ((x, y), (x, y), side) with the smaller end first, sorted.
using Seg = std::tuple<IPoint, IPoint, int>;
std::vector<Seg> segments(const Sites& s) {
  std::vector<Seg> out;
  for (const SiteSegment& g : s.segments) {
    IPoint a = s.points[g.a], b = s.points[g.b];
    if (b < a) std::swap(a, b);
    out.emplace_back(a, b, static_cast<int>(g.side));
  }
  std::sort(out.begin(), out.end());
  return out;
}

int count_side(const Sites& s, SegmentSide side) {
  return static_cast<int>(std::count_if(s.segments.begin(), s.segments.end(), [&](const SiteSegment& g) { return g.side == side; }));
}

const char* kBox = "boundary -10 -10 30 -10 30 30 -10 30\n";

TEST(Repair, AFigureEightTouchingItselfAtAVertexIsTwoSquares) {
  // The ring passes (10, 10) twice: two squares meeting at that corner.
  const Normalized n = norm(std::string(kBox) + "polygon 0 0 10 0 10 10 20 10 20 20 10 20 10 10 0 10\n");
  EXPECT_EQ(n.report.rings_repaired, 1u);
  EXPECT_EQ(n.report.self_touching_rings, 1u);
  EXPECT_EQ(n.report.touching_lines, std::vector<std::uint64_t>{2});
  EXPECT_NE(describe(n.report).find("1 self-touching ring repaired (line 2)"), std::string::npos) << describe(n.report);
  EXPECT_EQ(count_side(n.sites, SegmentSide::left), 4 + 8);
  EXPECT_EQ(count_side(n.sites, SegmentSide::both), 0);
}

TEST(Repair, ARingTouchingItselfAlongAnEdgeIsOneRegion) {
  // A U whose two arms touch along x = 10 (from y = 0 to 5): the shared
  // stretch is inside the union, which is one 20 x 10 region with a notch.
  const Normalized n = norm(std::string(kBox) + "polygon 0 0 10 0 10 5 10 0 20 0 20 10 0 10\n");
  EXPECT_EQ(n.report.rings_repaired, 1u);
  // The doubled-back stretch (10, 0)-(10, 5) lies inside the obstacle: gone.
  for (const auto& [a, b, side] : segments(n.sites)) EXPECT_FALSE(a.x == 10 && b.x == 10) << "a piece of x = 10 kept";
  EXPECT_EQ(count_side(n.sites, SegmentSide::both), 0);
}

TEST(Repair, ASpikeOutOfAnObstacleIsAWall) {
  const Normalized n = norm(std::string(kBox) + "polygon 0 0 10 0 10 10 5 10 5 20 5 10 0 10\n");
  EXPECT_EQ(n.report.rings_repaired, 1u);
  EXPECT_EQ(n.report.zero_width_parts, 1u);
  EXPECT_NE(describe(n.report).find("1 zero-width part of a repaired ring kept as a wall (line 2)"), std::string::npos)
      << describe(n.report);
  const std::vector<Seg> segs = segments(n.sites);
  EXPECT_NE(std::find(segs.begin(), segs.end(), Seg{{5, 10}, {5, 20}, static_cast<int>(SegmentSide::both)}), segs.end())
      << "the spike, a wall";
  EXPECT_EQ(count_side(n.sites, SegmentSide::left), 4 + 5) << "the square keeps (5, 10) on its top";
}

TEST(Repair, ARingWithoutAreaAfterSnappingIsWalls) {
  // Out and back along one line: no area at all, a wall.
  NormalizeReport r;
  const Normalized n = norm(std::string(kBox) + "polygon 0 0 10 0 20 0 10 0\n");
  EXPECT_EQ(count_side(n.sites, SegmentSide::both), 1);
}

TEST(Repair, ARingDrawnTwiceIsWoundTwiceAndIsOneSquare) {
  const Normalized twice = norm(std::string(kBox) + "polygon 0 0 10 0 10 10 0 10 0 0 10 0 10 10 0 10\n");
  const Normalized once = norm(std::string(kBox) + "polygon 0 0 10 0 10 10 0 10\n");
  EXPECT_EQ(segments(twice.sites), segments(once.sites));
  EXPECT_EQ(twice.report.rings_repaired, 1u);
  EXPECT_EQ(twice.report.repeated_rings, 1u);
  EXPECT_EQ(twice.report.self_touching_rings, 0u);
  EXPECT_EQ(twice.report.repeated_lines, std::vector<std::uint64_t>{2});
}

// The same obstacle given again, from another vertex, the other way round,
// and as a rect: one square, and each repeat named by its line.  A ring
// that only shares vertices with it (a different fourth corner) is not one.
TEST(Repair, AnObstacleGivenAgainIsTakenOnceAndReported) {
  const Normalized again = norm(std::string(kBox) +
                                "polygon 0 0 10 0 10 10 0 10\n"
                                "polygon 10 10 10 0 0 0 0 10\n"
                                "rect 0 0 10 10\n"
                                "polygon 0 0 10 0 10 10 0 11\n");
  const Normalized once = norm(std::string(kBox) + "polygon 0 0 10 0 10 10 0 10\npolygon 0 0 10 0 10 10 0 11\n");
  EXPECT_EQ(segments(again.sites), segments(once.sites));
  EXPECT_EQ(again.report.duplicate_rings, 2u);
  EXPECT_EQ(again.report.duplicate_lines, (std::vector<std::uint64_t>{3, 4}));
  EXPECT_EQ(once.report.duplicate_rings, 0u);
}

TEST(Repair, ABoundaryThatCrossesItself) {
  // A bow-tie boundary: both triangles are walkable, meeting at (10, 10).
  const Normalized n = norm("boundary 0 0 20 20 20 0 0 20\npoint 15 10\npoint 5 10\n");
  EXPECT_EQ(n.report.rings_repaired, 1u);
  EXPECT_EQ(count_side(n.sites, SegmentSide::left), 6);
  EXPECT_EQ(n.sites.isolated.size(), 2u);
}

TEST(Repair, AHoleCrossingItself) {
  // A bow-tie hole in a square obstacle: both triangles are free.
  const Normalized n = norm(std::string(kBox) + "polygon -5 -5 25 -5 25 25 -5 25\nhole 0 0 20 20 20 0 0 20\n");
  EXPECT_EQ(n.report.rings_repaired, 1u);
  EXPECT_EQ(count_side(n.sites, SegmentSide::left), 4 + 4 + 6);
}

TEST(Repair, ARingThatCrossesItselfOnlyAfterSnapping) {
  // A V whose tip is 0.05 above the bottom edge: simple as written; snapped
  // to a grid of 1 the tip lands on that edge, and the ring touches itself.
  const Normalized n = norm(std::string(kBox) + "polygon 0 0.4 10 0.4 10 10 5 0.45 0 10\n");
  EXPECT_EQ(n.report.rings_repaired, 1u) << describe(n.report);
}

TEST(Repair, StrictRefusesTheFirstRepairWithItsLine) {
  Sites s;
  NormalizeReport r;
  NormalizeOptions o;
  o.grid = 1;
  o.strict = true;
  o.source = "spike.pri";
  const Status st = normalize(test::parsed(std::string(kBox) + "polygon 0 0 10 0 10 10 5 10 5 20 5 10 0 10\n"), o, s, r);
  EXPECT_EQ(st.code(), StatusCode::bad_input);
  EXPECT_EQ(st.where().line, 2u);
}

TEST(Repair, TouchingPiecesAndTheirUnionGiveTheSameEcm) {
  // Four "counties" of a state drawn as touching squares, and the state
  // drawn once as its outline.
  const std::string pieces = std::string(kBox) +
                             "polygon 0 0 10 0 10 10 0 10\npolygon 10 0 20 0 20 10 10 10\n"
                             "polygon 0 10 10 10 10 20 0 20\npolygon 10 10 20 10 20 20 10 20\n";
  const std::string outline = std::string(kBox) + "polygon 0 0 10 0 20 0 20 10 20 20 10 20 0 20 0 10\n";
  BuildOptions o;
  o.grid = 1;
  BuildResult a, b;
  ASSERT_TRUE(build_single_tile(test::parsed(pieces), o, a).ok());
  ASSERT_TRUE(build_single_tile(test::parsed(outline), o, b).ok());
  EXPECT_TRUE(a.ecm == b.ecm);
  EXPECT_EQ(a.sites.segments.size(), b.sites.segments.size());
}

/// Each kept failure of the fuzz below: builds, passes check, equals its tiled build.
TEST(Repair, KeptFuzzFailures) {
  for (const char* path : {"tests/data/repair/sliver_closed_with_a_hole.pri"}) {
    Scene scene;
    ASSERT_TRUE(read_pri_file(path, scene).ok()) << path;
    BuildOptions o;
    o.grid = 1;
    BuildResult a, t;
    ASSERT_TRUE(build_single_tile(scene, o, a).ok()) << path;
    test::expect_passes_check(scene, a, path);
    o.tile = 97;
    ASSERT_TRUE(build(scene, o, t).ok()) << path;
    EXPECT_TRUE(a.ecm == t.ecm) << path;
  }
}

/// A random walk of n vertices in a box, snapped: a ring that crosses itself
/// many times.
std::string walk(std::mt19937_64& rng, int n, double extent) {
  std::uniform_real_distribution<double> u(0.05 * extent, 0.95 * extent);
  std::string t = "polygon";
  char buf[64];
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, " %.6f %.6f", u(rng), u(rng));
    t += buf;
  }
  return t + "\n";
}

/// Many small cases, normalization only (issue 14 asks for 10k in a few
/// seconds): TECM_REPAIR_SMALL_CASES (default 10000) walks of 3 to 12
/// vertices in a 64-step box, one to three per scene, sometimes a hole, in
/// coordinates off the grid.  Normalization must succeed or refuse with bad
/// input, keep its contract (checked exactly by Sites::validate and the
/// pairwise test), and its free space must agree with the nonzero-winding
/// region of the rings as written at the centre of every grid cell farther
/// than a step from every input edge.
TEST(Repair, ManySmallSelfCrossingRingsKeepTheNonzeroWindingRegion) {
  const char* env_n = std::getenv("TECM_REPAIR_SMALL_CASES");
  const long cases = env_n ? std::atol(env_n) : 10000;
  std::mt19937_64 rng(1414);
  std::uniform_real_distribution<double> u(2, 62);
  std::uniform_int_distribution<int> count(3, 12), rings_n(1, 3);
  char buf[64];
  long compared = 0, repaired = 0;
  for (long i = 0; i < cases; ++i) {
    std::string text = "boundary 0 0 64 0 64 64 0 64\n";
    std::vector<std::vector<IPoint>> rings;  // snapped as the grid of 1 does (round half away from zero)
    std::vector<char> hole;
    const int k = rings_n(rng);
    for (int r = 0; r < k; ++r) {
      const bool is_hole = r > 0 && i % 4 == 0;
      text += is_hole ? "hole" : "polygon";
      std::vector<IPoint> ring;
      for (int v = count(rng); v > 0; --v) {
        const double x = u(rng), y = u(rng);
        std::snprintf(buf, sizeof buf, " %.3f %.3f", x, y);
        text += buf;
        ring.push_back({std::llround(x), std::llround(y)});
      }
      text += "\n";
      rings.push_back(ring);
      hole.push_back(is_hole);
    }
    Sites s;
    NormalizeReport report;
    const bool built = normalized_or_refused(text, s, report);
    ASSERT_FALSE(::testing::Test::HasFailure());  // stop at the first bad scene
    if (!built) continue;
    repaired += report.rings_repaired > 0;
    for (std::int64_t cx = 0; cx < 64; cx += 3)
      for (std::int64_t cy = 1; cy < 64; cy += 3) {
        const IPoint q2{2 * cx + 1, 2 * cy + 1};
        const double qx = static_cast<double>(cx) + 0.5, qy = static_cast<double>(cy) + 0.5;
        bool near = false;
        for (const auto& r : rings) near = near || test::distance_to_ring(qx, qy, r) < 1.5;
        if (near) continue;
        const bool in_obstacle = test::in_obstacle(rings, hole, q2);
        const int f = test::free_winding(s, q2);
        ASSERT_TRUE(f == 0 || f == 1) << text;
        ASSERT_EQ(f == 1, !in_obstacle) << "case " << i << " at (" << qx << ", " << qy << ")\n" << text;
        ++compared;
      }
  }
  EXPECT_GT(repaired, cases / 4) << "most cases need a repair";
  EXPECT_GT(compared, cases * 10);
}

/// Exact areas where nothing is rounded: TECM_REPAIR_RECTILINEAR_CASES
/// (default 5000) closed rectilinear walks of 4 to 24 steps on the integer
/// grid of a 32 x 32 box, one to three per scene, sometimes a hole.  Every
/// crossing of axis-parallel edges is a grid point, so normalization moves
/// nothing, and the free area from the sites (half the sum of a x b over the
/// free-side segments: their boundary runs with free space on its left)
/// must equal the box less the unit cells whose centres the rings as
/// written wind around by the scene's rule, counted cell by cell.  Walks
/// double back along themselves, overlap each other and touch at corners.
TEST(Repair, RectilinearWalksKeepTheExactFreeArea) {
  const char* env_n = std::getenv("TECM_REPAIR_RECTILINEAR_CASES");
  const long cases = env_n ? std::atol(env_n) : 5000;
  std::mt19937_64 rng(1515);
  std::uniform_int_distribution<int> coord(1, 31), steps(2, 12), rings_n(1, 3);
  long repaired = 0, checked = 0, wound_twice = 0;
  for (long i = 0; i < cases; ++i) {
    std::string text = "boundary 0 0 32 0 32 32 0 32\n";
    std::vector<std::vector<IPoint>> rings;
    std::vector<char> hole;
    for (int r = 0, k = rings_n(rng); r < k; ++r) {
      const bool is_hole = r > 0 && i % 4 == 0;
      // Alternate x and y moves; the last two return to the start.
      std::vector<IPoint> ring{{coord(rng), coord(rng)}};
      for (int m = steps(rng); m > 0; --m) {
        ring.push_back({coord(rng), ring.back().y});
        ring.push_back({ring.back().x, coord(rng)});
      }
      ring.push_back({ring.front().x, ring.back().y});
      text += is_hole ? "hole" : "polygon";
      for (const IPoint& v : ring) text += " " + std::to_string(v.x) + " " + std::to_string(v.y);
      text += "\n";
      rings.push_back(ring);
      hole.push_back(is_hole);
    }
    Sites s;
    NormalizeReport report;
    const bool built = normalized_or_refused(text, s, report);
    ASSERT_FALSE(::testing::Test::HasFailure());  // stop at the first bad scene
    if (!built) continue;
    repaired += report.rings_repaired > 0;
    Int128 twice_free = 0;
    for (const SiteSegment& g : s.segments) {
      if (g.side != SegmentSide::left) continue;
      const IPoint &a = s.points[g.a], &b = s.points[g.b];
      twice_free += static_cast<Int128>(a.x) * b.y - static_cast<Int128>(a.y) * b.x;
    }
    std::int64_t obstacle_cells = 0;
    bool twice = false;
    for (std::int64_t cx = 0; cx < 32; ++cx)
      for (std::int64_t cy = 0; cy < 32; ++cy) {
        const IPoint q2{2 * cx + 1, 2 * cy + 1};
        obstacle_cells += test::in_obstacle(rings, hole, q2);
        for (const auto& r : rings) twice = twice || std::abs(test::ring_winding(r, q2)) >= 2;
      }
    wound_twice += twice;
    ASSERT_EQ(static_cast<std::int64_t>(twice_free), 2 * (32 * 32 - obstacle_cells)) << "case " << i << "\n" << text;
    ++checked;
  }
  EXPECT_GT(repaired, cases / 2) << "most cases need a repair";
  EXPECT_GT(wound_twice, cases / 5) << "where even-odd and nonzero winding differ";
  EXPECT_GT(checked, cases * 9 / 10);
  std::printf("%ld cases, %ld checked, %ld repaired, %ld wound twice somewhere\n", cases, checked, repaired,
              wound_twice);
}

/// TECM_REPAIR_FUZZ_SCENES (default 20) random self-crossing walks of 10 to
/// TECM_REPAIR_FUZZ_VERTICES (default 80; the long run 1000) vertices, one or two per scene (and now and then as a hole): the free
/// space from the sites (winding of the free-side segments) equals the
/// complement of the nonzero-winding region of the rings as written, at
/// every sample point farther than a step from every input edge; the build
/// passes `check` and equals its tiled build.
TEST(Repair, FuzzedSelfCrossingWalks) {
  const char* env_n = std::getenv("TECM_REPAIR_FUZZ_SCENES");
  const long scenes = env_n ? std::atol(env_n) : 20;
  const char* env_v = std::getenv("TECM_REPAIR_FUZZ_VERTICES");
  const int most = env_v ? std::atoi(env_v) : 80;
  std::mt19937_64 rng(14);
  const double extent = 1000;
  std::uniform_int_distribution<int> log_n(0, 3);
  long compared = 0;
  for (long i = 0; i < scenes; ++i) {
    std::string text = "boundary 0 0 1000 0 1000 1000 0 1000\n";
    const int walks = 1 + static_cast<int>(i % 2);
    for (int w = 0; w < walks; ++w) {
      const int n = std::min(most, 10 * (1 << (3 * log_n(rng))) / (w + 1));
      text += walk(rng, std::max(3, n), extent);
    }
    if (i % 5 == 4) text += "hole" + walk(rng, 8, extent).substr(7);
    const Scene scene = test::parsed(text);
    BuildOptions o;
    o.grid = 1;
    BuildResult a;
    const Status s = build_single_tile(scene, o, a);
    if (!s.ok() && s.code() == StatusCode::bad_input) continue;  // no free space left: refused, said so
    ASSERT_TRUE(s.ok()) << "scene " << i << ": " << s.to_string() << "\n" << text;
    // Free space against the winding numbers of the rings as written,
    // snapped to the grid of 1.
    std::vector<std::vector<IPoint>> rings;
    std::vector<char> is_hole;
    for (const Primitive& p : scene.primitives()) {
      if (p.kind != Kind::polygon && p.kind != Kind::hole) continue;
      const auto v = scene.values(p);
      std::vector<IPoint> r;
      for (std::size_t k = 0; k + 1 < v.size(); k += 2) r.push_back({std::llround(v[k]), std::llround(v[k + 1])});
      rings.push_back(r);
      is_hole.push_back(p.kind == Kind::hole);
    }
    std::uniform_real_distribution<double> u(1, extent - 1);
    for (int sample = 0; sample < 200; ++sample) {
      const double qx = std::floor(u(rng)) + 0.5, qy = std::floor(u(rng)) + 0.5;
      const IPoint q2{static_cast<std::int64_t>(2 * qx), static_cast<std::int64_t>(2 * qy)};
      bool near = false;
      for (const auto& r : rings) near = near || test::distance_to_ring(qx, qy, r) < 2;
      if (near) continue;
      const bool in_obstacle = test::in_obstacle(rings, is_hole, q2);
      const int f = test::free_winding(a.sites, q2);
      ASSERT_TRUE(f == 0 || f == 1) << "scene " << i;
      EXPECT_EQ(f == 1, !in_obstacle) << "scene " << i << " at (" << qx << ", " << qy << ")\n" << text;
      ++compared;
    }
    test::expect_passes_check(scene, a, "scene " + std::to_string(i));
    BuildOptions tiled = o;
    tiled.tile = 97;
    BuildResult t;
    const Status st = build(scene, tiled, t);
    ASSERT_TRUE(st.ok()) << "scene " << i << ": tiled: " << st.to_string();
    EXPECT_TRUE(a.ecm == t.ecm) << "scene " << i << ": tiled differs";
    if (::testing::Test::HasFailure()) {
      std::printf("failing scene %ld:\n%s", i, text.c_str());
      break;
    }
  }
  EXPECT_GT(compared, 5 * scenes) << "sample points far enough from every edge to compare";
}

}  // namespace
}  // namespace tecm
