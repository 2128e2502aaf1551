// The exactness holes of near-degenerate input (stars of walls through one
// point at float angles, dense circles, nested and overlapping holes), each
// kept as a scene in tests/data/exactness/.  Every one must build with the
// default backend, pass the independent checker, equal CGAL's ECM where CGAL
// takes the scene, and give the same ECM tiled.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>
#include <sstream>
#include <optional>
#include <string>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/io/pri_reader.h"
#include "tiled_ecm/src/check/checker.h"
#include "tiled_ecm/src/gen/generator.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tiled_ecm/src/snap_round.h"
#include "tests/test_check.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

Scene read_scene(const std::string& path) {
  Scene scene;
  const Status s = read_pri_file(path, scene);
  EXPECT_TRUE(s.ok()) << s.to_string();
  return scene;
}

/// Passes check_ecm against the scene as written, at the precision floor.
/// Returns the report.
CheckReport expect_checked(const Scene& scene, const BuildResult& r, const std::string& name) {
  const CheckReport report = test::check_result(scene, r);
  EXPECT_TRUE(report.ok()) << name << ": " << report.failure_count
                           << " failures; first: " << test::first_failure(report);
  // Precision at its floor: the stored nodes' mean Held imprecision within
  // 1.5x of the exact nodes rounded to doubles (MPFR), over the same nodes.
  EXPECT_GT(report.floor_nodes, 0u) << name;
  EXPECT_LE(report.floor_held_mean, 1.5 * report.floor_mean + 1e-19)
      << name << ": mean " << report.floor_held_mean << " against a floor of " << report.floor_mean;
  return report;
}

/// Boost's single tile passes the checker at the floor, equals CGAL (with
/// `with_cgal`) and the build at `tile` (if positive).  With
/// `rounded_at_least`, the floor measures that many nodes or more and every
/// one is the exact node correctly rounded.
void expect_exact(const std::string& path, bool with_cgal, double tile, std::uint64_t rounded_at_least = 0) {
  SCOPED_TRACE(path);
  const Scene scene = read_scene(path);
  BuildOptions boost;
  BuildResult a;
  const Status s = build_single_tile(scene, boost, a);
  ASSERT_TRUE(s.ok()) << s.to_string();
  const CheckReport report = expect_checked(scene, a, path);
  if (rounded_at_least > 0) {
    EXPECT_GE(report.floor_nodes, rounded_at_least);
    EXPECT_EQ(report.floor_same, report.floor_nodes);
  }
  if (with_cgal) {
    BuildOptions cgal;
    cgal.backend = "cgal";
    BuildResult b;
    const Status sc = build_single_tile(scene, cgal, b);
    ASSERT_TRUE(sc.ok()) << sc.to_string();
    EXPECT_TRUE(a.ecm == b.ecm) << "boost and cgal differ";
  }
  if (tile > 0) {
    BuildOptions tiled;
    tiled.tile = tile;
    BuildResult t;
    const Status st = build(scene, tiled, t);
    ASSERT_TRUE(st.ok()) << st.to_string();
    EXPECT_TRUE(a.ecm == t.ecm) << "tiled (" << tile << ") differs from one tile";
  }
}

TEST(Exactness, EveryFamilyIsWithinOneAndAHalfOfThePrecisionFloor) {
  using gen::Family;
  for (auto [f, n] : std::vector<std::pair<Family, std::uint64_t>>{{Family::aa, 16},
                                                                   {Family::city, 2000},
                                                                   {Family::random, 500},
                                                                   {Family::degsegments, 64},
                                                                   {Family::degpoints, 100},
                                                                   {Family::plaza, 1536},
                                                                   {Family::mccmp, 3},
                                                                   {Family::overlap, 120}}) {
    const gen::GenConfig c = test::config(f, n, 2);
    const Scene scene = test::generated(c);
    BuildResult r;
    const Status built = build_single_tile(scene, {}, r);
    ASSERT_TRUE(built.ok()) << gen::describe(c) << ": " << built.to_string();
    const CheckReport report = expect_checked(scene, r, gen::describe(c));
    // Every node the floor measures is the exact node rounded correctly: the
    // families lie about the origin, where long double's grid is finer than
    // double's (a build without the rounding step misses 0.04 to 0.8%).
    EXPECT_EQ(report.floor_same, report.floor_nodes) << gen::describe(c);
  }
}

TEST(Exactness, StarsOfWallsThroughOnePointPassCheckAndEqualCgal) {
  int scenes = 0;
  for (int n : {6, 8, 9, 10, 12, 15, 18, 19, 20, 30, 40, 50, 60, 70, 80, 90, 100, 500}) {
    expect_exact("tests/data/exactness/star" + std::to_string(n) + ".pri", n <= 100, 64);
    ++scenes;
  }
  EXPECT_EQ(scenes, 18);
}

TEST(Exactness, StarsNoLongerReachTheBackendCrossingOrWrong) {
  // Before: n = 9, 15, 100 left crossing pieces (rounded split points), and
  // Boost's diagram of n = 6, 12 held vertices whose circles hold sites.
  for (int n : {6, 9, 12, 15, 100}) {
    const Scene scene = read_scene("tests/data/exactness/star" + std::to_string(n) + ".pri");
    BuildResult r;
    ASSERT_TRUE(build_single_tile(scene, {}, r).ok());
    EXPECT_EQ(r.diagrams_validated, 1u);
    if (n == 6 || n == 12) {
      EXPECT_EQ(r.diagrams_recomputed, 1u) << n << ": Boost's diagram was expected to fail validation";
    }
    // The sites reaching the backend meet only at shared endpoints (exact).
    std::vector<SnapSegment> segs;
    for (const SiteSegment& g : r.sites.segments) segs.push_back({r.sites.points[g.a], r.sites.points[g.b], 0});
    for (std::size_t i = 0; i < segs.size(); ++i)
      for (std::size_t j = i + 1; j < segs.size(); ++j)
        EXPECT_FALSE(improper_pair(segs[i], segs[j])) << "star " << n << ": sites " << i << " and " << j << " meet";
  }
}

TEST(Exactness, NestedAndOverlappingHolesSubtractTheirUnion) {
  for (const char* f : {"nested_holes", "overlapping_holes"}) {
    const std::string path = std::string("tests/data/exactness/") + f + ".pri";
    expect_exact(path, true, 16);
    BuildResult r;
    ASSERT_TRUE(build_single_tile(read_scene(path), {}, r).ok());
    EXPECT_EQ(r.normalize.holes_merged, 1u) << f;
    EXPECT_EQ(r.normalize.holes_clipped, 0u) << f;
  }
  // A hole reaching outside its polygon is clipped to it, and said so.
  const std::string text =
      "boundary 0 0 100 0 100 100 0 100\npolygon 10 10 60 10 60 60 10 60\nhole 40 40 80 40 80 80 40 80\n";
  Scene scene;
  ASSERT_TRUE(read_pri_text(text, "clip.pri", scene).ok());
  BuildResult r;
  ASSERT_TRUE(build_single_tile(scene, {}, r).ok());
  EXPECT_EQ(r.normalize.holes_clipped, 1u);
  expect_checked(scene, r, "clip.pri");
  // Far outside: the grid holds the hole's coordinates too.
  const std::string far = "tests/data/exactness/hole_far_outside.pri";
  expect_exact(far, true, 16);
  BuildResult f;
  ASSERT_TRUE(build_single_tile(read_scene(far), {}, f).ok());
  EXPECT_EQ(f.normalize.holes_clipped, 1u);
  EXPECT_EQ(f.normalize.holes_merged, 0u);
}

TEST(Exactness, DenseCirclePlacesEveryVertexAndPassesCheck) {
  // Vertices of three nearly parallel edges far from them: the determinant is
  // 1e-13 of its terms, beyond long double (placed in __float128).
  expect_exact("tests/data/exactness/dense_circle_65536.pri", false, 0);
}

}  // namespace
}  // namespace tecm

namespace tecm {
namespace {

/// A random near-degenerate scene in float coordinates (the adversaries of
/// the exactness issue): a star of walls through one point, a polygon with a
/// nearly collinear run, a dense small circle, walls crossing at shallow
/// angles, points on and near a wall, a tiny feature next to a huge one.
std::string fuzz_scene(std::mt19937_64& rng, int max_circle = 2048) {
  std::uniform_real_distribution<double> u(0, 1);
  std::string t = "boundary -200 -200 200 -200 200 200 -200 200\n";
  char line[256];
  const int kinds = 1 + static_cast<int>(u(rng) * 3);
  for (int k = 0; k < kinds; ++k) {
    const double cx = (u(rng) - 0.5) * 200, cy = (u(rng) - 0.5) * 200;
    switch (static_cast<int>(u(rng) * 6)) {
      case 0: {
        const int n = 2 + static_cast<int>(u(rng) * 24);
        const bool regular = u(rng) < 0.5;
        for (int i = 0; i < n; ++i) {
          const double a = regular ? M_PI * i / n : M_PI * u(rng), r = 5 + 60 * u(rng);
          std::snprintf(line, sizeof line, "segment %.17g %.17g %.17g %.17g\n", cx - r * std::cos(a),
                        cy - r * std::sin(a), cx + r * std::cos(a), cy + r * std::sin(a));
          t += line;
        }
        break;
      }
      case 1: {  // a polygon with a nearly collinear run
        t += "polygon";
        const int n = 3 + static_cast<int>(u(rng) * 8);
        for (int i = 0; i < n; ++i) {
          std::snprintf(line, sizeof line, " %.17g %.17g", cx + 40.0 * i / n, cy + 1e-6 * u(rng) * (i % 2 ? 1 : -1));
          t += line;
        }
        std::snprintf(line, sizeof line, " %.17g %.17g\n", cx + 20, cy - 10 - 10 * u(rng));
        t += line;
        break;
      }
      case 2:  // 8 to 2048 vertices, or up to max_circle
        std::snprintf(line, sizeof line, "circle %.17g %.17g %.17g %d\n", cx, cy, 0.5 + 10 * u(rng),
                      std::min(8 << static_cast<int>(u(rng) * 9), max_circle));
        t += line;
        break;
      case 3: {  // shallow crossings
        const int n = 2 + static_cast<int>(u(rng) * 6);
        for (int i = 0; i < n; ++i) {
          const double a = 1e-4 * (u(rng) - 0.5);
          std::snprintf(line, sizeof line, "segment %.17g %.17g %.17g %.17g\n", cx - 50, cy + 50 * a + 1e-5 * i,
                        cx + 50, cy - 50 * a);
          t += line;
        }
        break;
      }
      case 4: {  // points on and near a wall
        std::snprintf(line, sizeof line, "segment %.17g %.17g %.17g %.17g\n", cx - 30, cy - 17, cx + 30, cy + 23);
        t += line;
        for (int i = 0; i < 5; ++i) {
          const double s = u(rng);
          std::snprintf(line, sizeof line, "point %.17g %.17g\n", cx - 30 + 60 * s, cy - 17 + 40 * s + (i % 2) * 1e-6);
          t += line;
        }
        break;
      }
      default:  // a tiny feature next to a huge one
        std::snprintf(line, sizeof line, "rect %.17g %.17g %.17g %.17g\npolygon %.17g %.17g %.17g %.17g %.17g %.17g\n",
                      cx - 80, cy - 5, cx, cy + 5, cx + 1e-3, cy, cx + 2e-3, cy + 1e-6, cx + 1e-3, cy + 2e-3);
        t += line;
    }
  }
  return t;
}

/// `text` (a fuzz scene) scaled by `scale` about the origin and moved by
/// (dx, dy): every coordinate pair, and a circle's radius; a circle's vertex
/// count is kept.
std::string placed(const std::string& text, double scale, double dx, double dy) {
  std::istringstream in(text);
  std::string out, line;
  char buf[64];
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string word;
    words >> word;
    out += word;
    std::vector<double> v;
    for (double x; words >> x;) v.push_back(x);
    const bool circle = word == "circle";
    for (std::size_t i = 0; i < v.size(); ++i) {
      double x = v[i];
      if (circle && i >= 2)
        x = i == 2 ? x * scale : x;  // the radius; the vertex count
      else
        x = x * scale + (i % 2 ? dy : dx);
      std::snprintf(buf, sizeof buf, circle && i == 3 ? " %.0f" : " %.17g", x);
      out += buf;
    }
    out += "\n";
  }
  return out;
}

// Found by the fuzzer: a node of two nearly collinear segments and a point,
// whose near root long double lost (now solved again in __float128).
TEST(Exactness, ShallowCrossingsNearRootNotAFarOne) {
  expect_exact("tests/data/exactness/shallow_crossings_far_vertex.pri", true, 37);
}

// Found by the fuzzer: tile diagrams of Boost's with two far cells swapped,
// which the validator's flat tolerance accepted; the seam then had a point
// without a partner.  Each tiled build now recomputes such a tile with CGAL.
TEST(Exactness, SwappedFarCellsAreRecomputed) {
  for (const char* name :
       {"points_near_wall_swapped_cells", "fuzz_seed4_scene100_swapped_cells", "fuzz_seed5_scene106_swapped_cells"}) {
    const std::string path = std::string("tests/data/exactness/") + name + ".pri";
    expect_exact(path, true, 37);
    BuildOptions tiled;
    tiled.tile = 37;
    BuildResult t;
    ASSERT_TRUE(build(read_scene(path), tiled, t).ok());
    EXPECT_GT(t.diagrams_recomputed, 0u) << name;
  }
}

// Found by the fuzzer: an end P of two segments that turn there by about
// 1e-6, beside a wall 0.1 to 0.3 grid steps away.  The exact diagram has a
// piece of P's cell, a fraction of a grid step long, between the vertex on
// each segment's perpendicular at P; Boost's circle events for the two fall
// within its comparison's ulps and it reports one vertex of all four sites.
// The same with the ends of two nearly parallel segments (seed 7, scene 43).
// Validation refuses such a vertex exactly (backends/one_point.h) and CGAL
// recomputes the diagram.
TEST(Exactness, MergedVerticesAtTheEndOfTwoTurningSegmentsAreRecomputed) {
  for (const char* name : {"micro_event_piece", "shallow_crossings_micro_event_piece",
                           "fuzz_seed3_scene27_micro_event_pieces", "fuzz_seed7_scene43_merged_vertices"}) {
    const std::string path = std::string("tests/data/exactness/") + name + ".pri";
    expect_exact(path, true, 37);
    BuildResult r;
    ASSERT_TRUE(build_single_tile(read_scene(path), {}, r).ok());
    EXPECT_EQ(r.diagrams_recomputed, 1u) << name;
  }
}

// Found by the fuzzer: Boost flipped the Delaunay edge of four nearly
// cocircular sites (walls crossing near one point, 0.8 grid steps from it).
// The fourth site is inside the circle by less than the long double test
// resolves; validation decides such near ties exactly where the vertex's
// point is rational or quadratic (backends/one_point.h).
TEST(Exactness, AFlippedEdgeOfNearlyCocircularSitesIsRecomputed) {
  const std::string path = "tests/data/exactness/fuzz_seed5_scene192_flipped_edge.pri";
  expect_exact(path, true, 37);
  BuildResult r;
  ASSERT_TRUE(build_single_tile(read_scene(path), {}, r).ok());
  EXPECT_EQ(r.diagrams_recomputed, 1u);
}

// Found by the fuzzer (seed 102, scene 95; the smaller scene is what delta
// debugging kept of it): a star of walls snapped into a cluster one grid step
// wide, where two walls meet at a bend of 1e-8 radians at a point 2^-21 world
// units from its neighbours.  The ECM was right (both backends agree); the
// checker, in world doubles at 73 (a grid step is a third of an ulp there),
// saw the two walls' closest points as one direction and on the line of
// travel.  It now leaves undecided what world doubles cannot decide.
TEST(Exactness, AWallBentBelowAWorldUlpPassesTheChecker) {
  for (const char* name : {"wall_bent_below_an_ulp", "fuzz_seed102_scene95_wall_bent_below_an_ulp"})
    expect_exact(std::string("tests/data/exactness/") + name + ".pri", true, 37);
}

// Found by the fuzzer (seed 138 scene 33, seed 144 scene 31): the line
// between two walls that bend by 1e-8 rad.  The checker took the sides of
// their closest points from its own sample of that line, which two nearly
// collinear walls place 2e-11 off it; a line's sides are now taken of its
// chord, from node to node.
//
// The same scenes missed the precision floor: their nodes' mean Held
// imprecision was 40 to 10,000 times it (3.4e-6 against 3.2e-10 on the
// smallest).  One vertex of the bend's two walls and a wall 10^8 steps long
// was solved about that wall's far end, whose constants (h = n.p, 10^16)
// rounded by 10^-20 of themselves, times the bend's condition of 10^8, put
// it 1.8e-4 steps off; the canonical routine now solves such a node again
// about itself, and it is its exact place rounded.
constexpr const char* kBentWallScenes[] = {"sample_off_a_bent_wall", "fuzz_seed138_scene33_sample_off_a_bent_wall",
                                           "fuzz_seed144_scene31_sample_off_a_bent_wall"};

TEST(Exactness, NodesBesideBentWallsPassTheCheckerAtThePrecisionFloor) {
  for (const char* name : kBentWallScenes) expect_exact(std::string("tests/data/exactness/") + name + ".pri", true, 37);
}

// Found by the fuzzer (seed 900, scene 8, at --tile 74; the file says more):
// a tile whose window was cut to the sites near its core lacked the boundary
// below it, and its diagram had a vertex 1.4e12 steps beyond the box, whose
// pieces crossed the seam line extended; the bottom row owned all below its
// core and made seam points there that its neighbour did not.
TEST(Exactness, NoSeamPointBeyondTheSitesBox) {
  const std::string path = "tests/data/exactness/fuzz_seed900_scene8_seam_point_beyond_the_box.pri";
  for (double tile : {74.0, 37.0, 20.0}) expect_exact(path, tile == 74.0, tile);
}

// Found by the fuzzer once it asserted the precision floor (seed 4 scene 5,
// seed 1009 scene 855; the files say more): nodes of poorly conditioned
// systems, two walls bent by 1e-7 rad and a near double root of the
// quadratic, which long double placed 10 and 1.5 times the floor off.  Such
// systems are solved in __float128.
TEST(Exactness, PoorlyConditionedNodesAreAtThePrecisionFloor) {
  expect_exact("tests/data/exactness/fuzz_seed4_scene5_poorly_conditioned_vertex.pri", true, 37);
  expect_exact("tests/data/exactness/fuzz_seed1009_scene855_near_double_root.pri", true, 37);
}

// Found by the fuzzer (seed 2005, scene 2, at --tile 76; the file says
// more), under a binary without __float128 for poorly conditioned nodes:
// the canonical routine took the far root of a vertex (7.7e22 steps up) when
// long double's near root missed the touching tolerance, and the tile's
// parabola piece to it ran through the core.  The hint's own root is now
// solved again in __float128 before any other is taken.
TEST(Exactness, TheHintsRootIsRefinedBeforeAFarOneIsTaken) {
  expect_exact("tests/data/exactness/fuzz_seed2005_scene2_far_parabola_piece.pri", true, 76);
}

// Found by the fuzzer (seed 2017 scene 556 and seed 3006 scene 923; the
// files say more): a vertex of clearance 0.47 steps whose exact x lies 2e-4
// ulp from a double's rounding midpoint, and event points of clearance 0.05
// steps.  Their long double positions rounded to the other double, and that
// one ulp at that clearance was 1.56 and 1.55 times the scenes' floor on the
// mean.  A node's world coordinates are now rounded from an exact sum of its
// solution and, within the solve's error of a midpoint, from __float128:
// every node the floor measures is the exact node correctly rounded.
TEST(Exactness, ATinyNodeBesideARoundingMidpointIsAtTheFloor) {
  expect_exact("tests/data/exactness/fuzz_seed2017_scene556_double_rounding.pri", true, 37, 40);
  expect_exact("tests/data/exactness/fuzz_seed3006_scene923_tiny_event_points.pri", true, 37, 40);
}

// Found by the fuzz test's count of correctly rounded nodes (seed 1 scenes
// 92 and 110, seed 12 scene 111, seed 4402 scene 1547, seed 4904 scene 540,
// seed 5121 scene 443, seed 5612 scene 948, seed 5821 scene 1019; the files
// say more): a root whose quadratic cancels
// its constant, a node stored in long double far from its equations' origin
// (both placed one or more ulps off where the rounding step trusted long
// double), a checker floor that took a wall's line for its end, a quadratic
// taken as linear (4.6e-4 steps off), a checker floor that took a short
// wall's end for its line (the stored node's rounding moved its foot past
// the end), a coordinate long double had decided replaced by a
// __float128 solve one ulp off, a node exactly on a rounding midpoint
// that no solve settled, rounded to the odd double, and a node solved in
// __float128 beside two walls 7e-8 rad apart whose error bound was 2^-62 of
// its size where it erred by 2^-65, and whose rounding a second __float128
// solve (the same bits) then took as decided (seed 5821 scene 1019).
// Each node must be the exact node correctly rounded.
TEST(Exactness, NodesNearRoundingLimitsAreTheExactNodeCorrectlyRounded) {
  for (const char* path : {"tests/data/exactness/fuzz_seed1_scene92_cancelling_quadratic.pri",
                           "tests/data/exactness/fuzz_seed1_scene110_stored_far_from_its_frame.pri",
                           "tests/data/exactness/fuzz_seed12_scene111_foot_at_a_wall_end.pri",
                           "tests/data/exactness/fuzz_seed4402_scene1547_quadratic_taken_as_linear.pri",
                           "tests/data/exactness/fuzz_seed4904_scene540_foot_beyond_a_short_wall.pri",
                           "tests/data/exactness/fuzz_seed5121_scene443_decided_axis_kept.pri",
                           "tests/data/exactness/fuzz_seed5612_scene948_node_on_a_midpoint.pri",
                           "tests/data/exactness/fuzz_seed5821_scene1019_wide_solve_near_a_midpoint.pri"})
    expect_exact(path, true, 37, 50);
}

// Found by the fuzz test's count of correctly rounded nodes (seed 5004 scene
// 1377; the file says more): a node of radius 1e8 steps between two walls
// 2.1e-7 rad apart, solved again in __float128 about a point 1e8 steps from
// the walls' end, where the line of their two planes lost a long double's
// worth of bits and the node was stored one ulp off.  Each node must be the
// exact node correctly rounded.
TEST(Exactness, ANodeSolvedAgainFarFromItsWallsIsTheExactNodeCorrectlyRounded) {
  expect_exact("tests/data/exactness/fuzz_seed5004_scene1377_wide_solve_far_from_its_frame.pri", true, 37, 60);
}

// Found by the fuzz test's count of correctly rounded nodes (seed 5225 scene
// 41, and 20 more scenes of stars; the file says more): two vertices 1.2e-9
// steps apart merged into a node of four walls that no one point touches.
// The floor measured it against one triple's node, which the build had
// rightly not taken.  Such a node has no exact node: the floor leaves it out
// and counts it, and every node it does measure is correctly rounded.  A
// square room's centre, whose four walls do meet at one point, stays in.
TEST(Exactness, AMergedNodeWhoseSitesMeetAtNoOnePointHasNoExactNodeInTheFloor) {
  const std::string path = "tests/data/exactness/fuzz_seed5225_scene41_merged_key_meets_no_one_point.pri";
  expect_exact(path, true, 37, 100);
  const Scene scene = read_scene(path);
  BuildResult r;
  ASSERT_TRUE(build_single_tile(scene, BuildOptions{}, r).ok());
  const CheckReport merged = expect_checked(scene, r, path);
  EXPECT_EQ(merged.floor_unmet, 1u);

  Scene room;
  ASSERT_TRUE(read_pri_text("boundary 0 0 64 0 64 64 0 64\n", "room.pri", room).ok());
  BuildResult rr;
  ASSERT_TRUE(build_single_tile(room, BuildOptions{}, rr).ok());
  const CheckReport square = expect_checked(room, rr, "room");
  EXPECT_EQ(square.floor_unmet, 0u);
  EXPECT_EQ(square.floor_same, square.floor_nodes);
  EXPECT_GE(square.floor_nodes, 1u);
}

// Found by the placed fuzz (scenes scaled and moved far from the origin for
// their size; the files say more): a checker that took world rounding from
// the scene's extent, not its coordinates' size (a parabola's length, a
// node's clearance), a grid finer than the doubles where the scene lies (its
// sites not doubles), a node moved half a step onto its wall to round right
// (a free triangle's component lost; alone, an internal error), and
// parabolas thinner than the doubles resolve (their sides, their least
// clearance), and a NaN backend position that let the node solver take a root
// 6e24 steps out.  Each passes the checker and
// equals CGAL and its tiled build.
TEST(Exactness, ScenesFarFromTheOriginForTheirSizePassTheChecker) {
  for (const auto& [name, tile] : {std::pair{"fuzz_placed_seed1_scene4_parabola_length_far_out", 218.40956484632815},
                                   {"fuzz_placed_seed1_scene13_clearance_far_out", 0.018727965229709213},
                                   {"fuzz_placed_seed1_scene105_grid_finer_than_doubles", 0.012254052193860119},
                                   {"fuzz_placed_seed1_scene132_node_moved_onto_its_wall", 0.27520126009330304},
                                   {"fuzz_placed_seed2_scene151_parabola_below_world_noise", 0.036424058424274312},
                                   {"fuzz_placed_seed101_scene1226_thin_parabola_clearance", 0.37},
                                   {"fuzz_placed_seed301_scene60_nan_hint_far_root", 0.17},
                                   {"one_step_triangle_where_doubles_are_steps", 0.0}})
    expect_exact(std::string("tests/data/exactness/") + name + ".pri", true, tile);
}

// Found by the fuzz test's count of undecided diagrams (placed seed 605
// scene 352; the file says more): where the doubles are two grid steps
// apart, validation tested the sites' distances at vertices the rounding
// step had moved to their world doubles, failed Boost's correct diagram and
// then CGAL's, and kept CGAL's undecided.  Every diagram must now pass.
TEST(Exactness, ValidationTestsVerticesWhereTheSolvePutThemNotWhereRoundingMovedThem) {
  const std::string path = "tests/data/exactness/fuzz_placed_seed605_scene352_rounded_vertices_validated.pri";
  const double tile = 0.26877170484894841;
  expect_exact(path, true, tile);
  BuildOptions tiled;
  tiled.tile = tile;
  BuildResult t;
  ASSERT_TRUE(build(read_scene(path), tiled, t).ok());
  EXPECT_GT(t.diagrams_validated, 1u);
  EXPECT_EQ(t.diagrams_recomputed, 0u) << t.fallback_reason;
  EXPECT_EQ(t.diagrams_undecided, 0u);
}

// Found by the placed fuzz's count of correctly rounded nodes (seed 601
// scenes 312 and 1318; the files say more): in worlds whose doubles are a
// grid step apart, the checker's floor took a corner node of three walls (two
// collinear) for a point of their lines half a step away, and a wall two
// steps long for its far end.  Every node the floor measures must be the
// exact node correctly rounded.
TEST(Exactness, TheFloorOfCornersAndShortWallsWhereDoublesAreStepsIsTheExactNode) {
  expect_exact("tests/data/exactness/fuzz_placed_seed601_scene312_floor_of_a_corner.pri", true, 0.3, 200);
  expect_exact("tests/data/exactness/fuzz_placed_seed601_scene1318_floor_of_a_short_wall.pri", true, 0.07, 200);
}

// Reduced from the placed fuzz (seed 103 scene 936; the file says more): a
// point 0.0067 steps and another 0.029 steps from a wall have two circles
// tangent to it through both, 10^15 and 10^16 steps out, which a tile's small
// window has as two vertices of one key.  Their quadratic's leading term was
// dropped as rounding noise, both were placed at one point, the loop piece
// between them was lost, and the neighbour's seam point had no partner (an
// internal error).  It must pass the checker and equal the tiled build, on
// its own grid.
TEST(Exactness, AThinParabolaLoopCrossingASeamFarOutHasAPartner) {
  const Scene scene = read_scene("tests/data/exactness/thin_parabola_loop_seam_without_partner.pri");
  BuildOptions one;
  one.grid = 2.3283064365386963e-10;
  BuildResult a, t;
  ASSERT_TRUE(build_single_tile(scene, one, a).ok());
  expect_checked(scene, a, "thin parabola loop");
  BuildOptions tiled = one;
  tiled.tile = 0.010433854036382412;
  const Status s = build(scene, tiled, t);
  ASSERT_TRUE(s.ok()) << s.to_string();
  EXPECT_TRUE(a.ecm == t.ecm);
}

// Found by the placed fuzz (seed 312 scene 184 and seed 523 scene 830; the
// files say more): points a fraction of a step off a wall.  A tile's window
// without the boundary got a Boost diagram whose edge of the wall and one
// point ran between two vertices 10^15 steps out, where the exact diagram's
// edge runs through the point's loop: a third point is 0.011 steps nearer
// to the edge's midpoint than its own two, less than the long double test
// resolves at that radius.  The tile missed the seam point its neighbour had
// (an internal error).  Validation now decides such near ties on the
// bisector at 256 bits, and CGAL recomputes the tile.
TEST(Exactness, AFarEdgeThatAThirdSiteIsNearerToByLessThanLongDoubleResolvesIsRecomputed) {
  for (const auto& [name, tile] : std::vector<std::pair<const char*, double>>{
           {"fuzz_placed_seed312_scene184_far_edge_of_a_near_tie", 0.17385924611633902},
           {"fuzz_placed_seed523_scene830_far_edge_of_a_near_tie", 0.02949380884933199}}) {
    const std::string path = std::string("tests/data/exactness/") + name + ".pri";
    expect_exact(path, true, tile);
    BuildOptions tiled;
    tiled.tile = tile;
    BuildResult t;
    ASSERT_TRUE(build(read_scene(path), tiled, t).ok());
    EXPECT_GT(t.diagrams_recomputed, 0u) << name;
    EXPECT_NE(t.fallback_reason.find("decided at 256 bits"), std::string::npos) << name << ": " << t.fallback_reason;
  }
}

// Found by the fuzzer (seed 4921 scene 455, reduced to three walls; the file
// says more): a node of a point, two walls ending there and a third wall,
// placed at the point, radius 0, 2.1 steps from where it is: the ECM ran along
// a wall, and CGAL's diagram gave the same.  It must pass the checker, equal
// CGAL and the tiled build.
TEST(Exactness, ANodeOfAPointAndTwoWallsEndingThereTouchesEveryOneOfItsSites) {
  expect_exact("tests/data/exactness/fuzz_seed4921_scene455_point_and_walls_ending_there.pri", true, 20);
}

// Found by the fuzzer (seed 4104, scene 665, at --tile 52; the file says
// more): a crash, SIGFPE.  A tile whose Boost diagram failed validation was
// recomputed by CGAL, whose circumcentre divided by zero in GMP.  The tiled
// build must now equal the single tile, and CGAL the Boost one.
TEST(Exactness, ATileRecomputedByCgalBesideNearlyCollinearWallsDoesNotCrash) {
  expect_exact("tests/data/exactness/fuzz_seed4104_scene665_cgal_divides_by_zero.pri", true, 52);
  // And where the intervals cannot decide, the exact kernel's place, not the
  // doubles' (seed 4302 scene 534: CGAL differed from Boost and failed check).
  expect_exact("tests/data/exactness/fuzz_seed4302_scene534_cgal_hint_in_doubles.pri", true, 37);
}

// Found by the fuzzer (seed 4416, scene 2749; the file says more): every
// build agreed and the checker failed a vertex whose closest points on two
// walls crossing at 1e-7 rad are 8.7e-10 rad apart, merging them as one
// direction.  The checker's count of branches now merges only what world
// doubles blur.
TEST(Exactness, TheCheckerTellsApartClosestPointsOfWallsCrossingAtShallowAngles) {
  expect_exact("tests/data/exactness/fuzz_seed4416_scene2749_checker_merged_two_branches.pri", true, 37);
}

// Found by the fuzzer (seed 2036, scene 1921; the file says more): --backend
// cgal wrote an ECM with a vertex 10^13 world units outside the boundary and
// exit 0, from a CGAL vertex whose place (the midpoint of its filtered
// construction's interval, certain but 10^8 steps wide) no circle of its
// sites touches near.  A wide interval is now a box, and the hint the one
// candidate circle in it: CGAL's ECM equals Boost's.  A vertex outside the
// sites' box stays an internal error, never a wrong file.
TEST(Exactness, CgalsWideIntervalVertexPlaceIsTheCandidateInItsBox) {
  const std::string path = "tests/data/exactness/fuzz_seed2036_scene1921_cgal_vertex_off_its_sites.pri";
  expect_exact(path, true, 37);
}

// Found by the fuzzer (seed 1001, scene 697, at --tile 16, and seed 1005,
// scene 762, at --tile 21; the files say more): a window lacking sites had an edge of two walls whose far end, 5.4e12
// steps beyond the box, was placed on another circle of its three sites, so
// its ends lay on opposite sides of a wall and the clipper followed the wrong
// bisector into the core.  Such an edge now fails the finality rule.
TEST(Exactness, AnEdgeWhoseEndsLieAcrossAWallGrowsTheWindow) {
  expect_exact("tests/data/exactness/fuzz_seed1001_scene697_edge_across_a_wall.pri", true, 16);
  expect_exact("tests/data/exactness/fuzz_seed1001_scene697_edge_across_a_wall.pri", false, 37);
  expect_exact("tests/data/exactness/fuzz_seed1005_scene762_edge_across_a_wall.pri", true, 21);
}

// Found by the fuzzer (seed 106, scene 79; the file says more): four sites
// meet at one point, which Boost reports as one vertex; CGAL reports two
// 3-site vertices there, which the canonical routine placed 0.027 grid steps
// apart (the bisector of two lines 2.6e-5 rad apart is ill-conditioned),
// above the collapse threshold, so a piece of that length stayed.  The
// collapse now asks the exact test (one_point.h) about ends a sliver apart.
TEST(Exactness, AnIllConditionedFourSiteVertexCollapsesInCgalToo) {
  expect_exact("tests/data/exactness/fuzz_seed106_scene79_uncollapsed_cgal_piece.pri", true, 37);
}

/// An environment variable as a number, or `fallback` where it is unset.
long env_or(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atol(v) : fallback;
}

// The fuzz run: TECM_FUZZ_SCENES scenes (default 20) from TECM_FUZZ_SEED
// (default 1); benchmarks/fuzz.sh runs it long, with TECM_FUZZ_THREADS
// (every build's threads; default all cores) and TECM_FUZZ_MAX_CIRCLE (the
// largest circle, default 2048 vertices).  TECM_FUZZ_PLACES=1 scales each
// scene by 10^-4 to 10^4 and moves it up to 10^7 away (its tile too), drawn
// for it from a stream of its own.  TECM_FUZZ_FROM=I builds scenes I
// onward only (the earlier ones are drawn and skipped), and
// TECM_FUZZ_KEEP=DIR writes each scene with a node not correctly rounded,
// or with a diagram validation kept undecided, there, to study.  Each scene: Boost passes the
// checker, equals CGAL where CGAL takes it, and equals the tiled build at a
// tile of 16 to 143 world units drawn for it (seams anywhere across its
// features).  A failing scene's text is in the failure, to keep as a test.
TEST(Exactness, FuzzedNearDegenerateScenes) {
  const long scenes = env_or("TECM_FUZZ_SCENES", 20);
  const std::uint64_t seed = static_cast<std::uint64_t>(env_or("TECM_FUZZ_SEED", 1));
  const int threads = static_cast<int>(env_or("TECM_FUZZ_THREADS", 0));
  const int max_circle = static_cast<int>(env_or("TECM_FUZZ_MAX_CIRCLE", 2048));
  const long from = env_or("TECM_FUZZ_FROM", 0);
  // TECM_FUZZ_PLACES=1: each scene at a scale and offset drawn for it.
  std::optional<std::mt19937_64> places;
  if (env_or("TECM_FUZZ_PLACES", 0) != 0) places.emplace(seed ^ 0x2545f4914f6cdd1dull);
  const char* keep = std::getenv("TECM_FUZZ_KEEP");
  std::mt19937_64 rng(seed);
  std::mt19937_64 tiles(seed ^ 0x9e3779b97f4a7c15ull);  // apart from the scenes: their stream is as before
  long refused = 0, with_cgal = 0;
  std::uint64_t floor_nodes = 0, floor_same = 0;
  for (long i = 0; i < scenes; ++i) {
    std::string text = fuzz_scene(rng, max_circle);
    double tile = 16 + static_cast<double>(tiles() % 128);
    if (places) {  // the scene scaled by 10^-4 to 10^4 and moved up to 10^7 away, tile and all
      std::uniform_real_distribution<double> u(0, 1);
      // Each draw in its own statement, so that the order (scale, then each
      // offset's sign and size) is the language's, not the compiler's.
      const double scale = std::pow(10.0, -4 + 8 * u(*places));
      double offset[2];
      for (double& o : offset) {
        const double sign = u(*places) < 0.5 ? -1 : 1;
        o = sign * std::pow(10.0, 7 * u(*places));
      }
      text = placed(text, scale, offset[0], offset[1]);
      tile *= scale;
    }
    if (i < from) continue;  // drawn, to keep the streams, and skipped
    Scene scene;
    ASSERT_TRUE(read_pri_text(text, "fuzz.pri", scene).ok()) << text;
    BuildResult a, b, t;
    BuildOptions boost;
    boost.threads = threads;
    const Status s = build_single_tile(scene, boost, a);
    if (!s.ok() && s.code() == StatusCode::bad_input) {  // e.g. no free space: refused, said so
      ++refused;
      continue;
    }
    ASSERT_TRUE(s.ok()) << "scene " << i << ": " << s.to_string() << "\n" << text;
    const CheckReport report = expect_checked(scene, a, "scene " + std::to_string(i) + "\n" + text);
    floor_nodes += report.floor_nodes;
    floor_same += report.floor_same;
    if (report.floor_same < report.floor_nodes)  // named for benchmarks/fuzz.sh, to study
      std::printf("misrounded: seed %llu scene %ld: %llu of %llu nodes the exact node correctly rounded\n",
                  static_cast<unsigned long long>(seed), i, static_cast<unsigned long long>(report.floor_same),
                  static_cast<unsigned long long>(report.floor_nodes));
    BuildOptions cgal = boost;
    cgal.backend = "cgal";
    if (build_single_tile(scene, cgal, b).ok()) {
      ++with_cgal;
      EXPECT_TRUE(a.ecm == b.ecm) << "scene " << i << ": cgal differs\n" << text;
    }
    BuildOptions tiled = boost;
    tiled.tile = tile;
    const Status st = build(scene, tiled, t);
    ASSERT_TRUE(st.ok()) << "scene " << i << ": tiled (" << tile << "): " << st.to_string() << "\n" << text;
    EXPECT_TRUE(a.ecm == t.ecm) << "scene " << i << ": tiled (" << tile << ") differs\n" << text;
    // Diagrams whose near ties neither long double nor an exact point
    // decided (kept as CGAL gave them), named to study.
    const std::uint64_t undecided = a.diagrams_undecided + t.diagrams_undecided;
    if (undecided > 0)
      std::printf(
          "undecided: seed %llu scene %ld: %llu diagrams kept that validation could not confirm (%llu of "
          "them tiled, --tile %.17g)\n",
          static_cast<unsigned long long>(seed), i, static_cast<unsigned long long>(undecided),
          static_cast<unsigned long long>(t.diagrams_undecided), tile);
    if (keep && *keep && (report.floor_same < report.floor_nodes || undecided > 0)) {
      std::ofstream out(std::string(keep) + "/fuzz_seed" + std::to_string(seed) + "_scene" + std::to_string(i) +
                        ".pri");
      out << text;
    }
    if (::testing::Test::HasFailure()) break;
  }
  // The counts, for benchmarks/fuzz.sh's totals.
  std::printf(
      "fuzzed: %ld scenes, %ld refused as bad input, %ld compared with CGAL; %llu of %llu nodes the exact node "
      "correctly rounded\n",
      scenes, refused, with_cgal, static_cast<unsigned long long>(floor_same),
      static_cast<unsigned long long>(floor_nodes));
  EXPECT_LT(refused, scenes / 4 + 1) << "most scenes should build";
}

}  // namespace
}  // namespace tecm
