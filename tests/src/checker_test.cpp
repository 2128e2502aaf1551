// The checker passes every family and catches each planted fault.
#include "tiled_ecm/src/check/checker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tiled_ecm/src/pipeline/ecm_file.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

struct Built {
  Scene scene;
  EcmFile file;
};

Built build(const gen::GenConfig& c) {
  Built b;
  b.scene = test::generated(c);
  BuildResult r;
  const Status s = build_single_tile(b.scene, {}, r);
  EXPECT_TRUE(s.ok()) << s.to_string();
  b.file = ecm_file(r);
  return b;
}

CheckReport check(const Built& b) {
  CheckReport r;
  const Status s = check_ecm(b.scene, b.file, {}, r);
  EXPECT_TRUE(s.ok()) << s.to_string();
  return r;
}

std::string failures(const CheckReport& r) {
  std::string s;
  for (const auto& f : r.failures) s += f + "\n";
  return s;
}

/// The check fails, and one of its failures says `what`.
void expect_fails_with(const CheckReport& r, const std::string& what) {
  EXPECT_FALSE(r.ok());
  EXPECT_NE(failures(r).find(what), std::string::npos) << "no failure says \"" << what << "\":\n" << failures(r);
}

TEST(Checker, EveryFamilyAtTestSizesPasses) {
  using gen::Family;
  std::vector<gen::GenConfig> cases;
  for (std::uint64_t n : {16u, 64u}) cases.push_back(test::config(Family::aa, n));
  for (std::uint64_t n : {4u, 5u, 16u, 100u, 512u}) {
    cases.push_back(test::config(Family::degpoints, n));
    cases.push_back(test::config(Family::degsegments, n));
  }
  for (std::uint64_t k : {1u, 2u, 4u}) cases.push_back(test::config(Family::mccmp, k));
  for (auto kind : {gen::RandomKind::star, gen::RandomKind::two_opt}) {
    gen::GenConfig c = test::config(Family::random, 400, 5);
    c.random_kind = kind;
    cases.push_back(c);
  }
  cases.push_back(test::config(Family::city, 400, 2));
  cases.push_back(test::config(Family::overlap, 150, 3));
  cases.push_back(test::config(Family::plaza, 1536, 1));
  for (const gen::GenConfig& c : cases) {
    const Built b = build(c);
    const CheckReport r = check(b);
    EXPECT_TRUE(r.ok()) << gen::describe(c) << "\n" << failures(r);
    EXPECT_EQ(r.ecm_components, r.free_components) << gen::describe(c);
    EXPECT_LT(r.held_max, 1e-10) << gen::describe(c);
    EXPECT_GT(r.nodes, 0u);
  }
}

TEST(Checker, FreeSpaceComponentsAreCountedIndependently) {
  const Built b = build(test::config(gen::Family::mccmp, 3));
  EXPECT_EQ(check(b).free_components, 3u * 3u + 3u);
}

class PlantedFault : public ::testing::Test {
 protected:
  void SetUp() override { b_ = build(test::config(gen::Family::city, 60, 4)); }
  CheckReport planted() { return check(b_); }
  Built b_;
};

TEST_F(PlantedFault, MovedVertex) {
  ASSERT_TRUE(check(b_).ok());
  Ecm& e = b_.file.ecm;
  // Move a vertex of degree 3 and the ends of its edges by a tenth of its clearance.
  std::uint32_t v = 0;
  while (e.vertices[v].degree != 3) ++v;
  const double dx = e.vertices[v].clearance / 10;
  e.vertices[v].x += dx;
  for (const EcmEdge& edge : e.edges) {
    if (edge.v0 == v) e.nodes[edge.node_offset].x += dx;
    if (edge.v1 == v) e.nodes[edge.node_offset + edge.node_count - 1].x += dx;
  }
  const CheckReport r = planted();
  expect_fails_with(r, "but its sites are at");
}

TEST_F(PlantedFault, WrongClosestPoint) {
  EcmNode& n = b_.file.ecm.nodes[b_.file.ecm.edges[3].node_offset + 1];
  n.left_x += n.clearance / 2;
  const CheckReport r = planted();
  expect_fails_with(r, "are not its sites' nearest points");
}

TEST_F(PlantedFault, DroppedEdge) {
  Ecm& e = b_.file.ecm;
  // Drop an edge between two degree-3 vertices, keeping the file consistent.
  std::size_t i = 0;
  while (!(e.vertices[e.edges[i].v0].degree == 3 && e.vertices[e.edges[i].v1].degree == 3)) ++i;
  const EcmEdge gone = e.edges[i];
  --e.vertices[gone.v0].degree;
  --e.vertices[gone.v1].degree;
  --e.components[e.vertices[gone.v0].component].edges;
  e.edges.erase(e.edges.begin() + static_cast<std::ptrdiff_t>(i));
  ASSERT_EQ(e.validate(), "");
  ASSERT_EQ(file_problem(b_.file), "");
  const CheckReport r = planted();
  expect_fails_with(r, "branches leave between its closest points");
}

TEST_F(PlantedFault, VertexInsideAnObstacle) {
  Ecm& e = b_.file.ecm;
  // Put a node of an edge into the first building, clearance and closest points to match.
  const auto v = b_.scene.values(b_.scene.primitives()[0]);
  double cx = 0, cy = 0;
  for (std::size_t k = 0; k + 1 < v.size(); k += 2) {
    cx += v[k] / static_cast<double>(v.size() / 2);
    cy += v[k + 1] / static_cast<double>(v.size() / 2);
  }
  EcmNode& n = e.nodes[e.edges[0].node_offset + 1];
  n.x = cx;
  n.y = cy;
  const CheckReport r = planted();
  EXPECT_FALSE(r.ok()) << "a node inside a building cannot pass";
}

TEST_F(PlantedFault, EdgeThroughAnObstacle) {
  // Re-route an edge's interior nodes: the sampled curve leaves the medial axis.
  Ecm& e = b_.file.ecm;
  std::size_t i = 0;
  while (e.edges[i].node_count < 3) ++i;
  EcmNode& n = e.nodes[e.edges[i].node_offset + 1];
  n.y += 3 * n.clearance;
  const CheckReport r = planted();
  EXPECT_FALSE(r.ok());
}

// Issue 24: corruptions that keep every distance right, and the ECM of
// another scene; each must fail the check with its own message.

TEST_F(PlantedFault, LeftAndRightSwappedAlongAnEdge) {
  Ecm& e = b_.file.ecm;
  const EcmEdge& edge = e.edges[5];
  for (std::uint32_t k = 0; k < edge.node_count; ++k) {
    EcmNode& n = e.nodes[edge.node_offset + k];
    std::swap(n.left_site, n.right_site);
    std::swap(n.left_x, n.right_x);
    std::swap(n.left_y, n.right_y);
  }
  const CheckReport r = planted();
  expect_fails_with(r, "its left site lies right of the direction of travel");
}

TEST_F(PlantedFault, AVertexsDefiningSiteReplaced) {
  Ecm& e = b_.file.ecm;
  std::uint32_t v = 0;
  while (e.vertices[v].degree != 3) ++v;
  // A site point far from it (more than twice its clearance away).
  const EcmVertex& x = e.vertices[v];
  std::uint32_t far = 0;
  while (std::hypot(b_.file.site_points[far].x - x.x, b_.file.site_points[far].y - x.y) < 2 * x.clearance) ++far;
  e.vertex_sites[x.site_offset] = point_site(far);
  const CheckReport r = planted();
  expect_fails_with(r, "a defining site is at");
}

TEST_F(PlantedFault, AnEdgesLengthOrLeastClearanceWrong) {
  b_.file.ecm.edges[2].length *= 1.001;
  CheckReport r = planted();
  expect_fails_with(r, "edge 2: length");
  b_.file.ecm.edges[2].length /= 1.001;
  ASSERT_TRUE(planted().ok());
  b_.file.ecm.edges[7].min_clearance *= 0.999;
  r = planted();
  expect_fails_with(r, "edge 7: least clearance");
}

TEST_F(PlantedFault, AClosestPointSlidAlongItsSite) {
  // Slide a closest point on a segment by a millionth of the extent: its
  // distance to the node changes by far less than the tolerance.
  Ecm& e = b_.file.ecm;
  const double extent = std::max(b_.file.info.bbox[2] - b_.file.info.bbox[0], b_.file.info.bbox[3] - b_.file.info.bbox[1]);
  for (EcmNode& n : e.nodes) {
    if (!is_segment_site(n.left_site) || n.clearance < extent / 100) continue;
    const std::uint32_t j = site_index(n.left_site);
    const Vec2 a = b_.file.site_points[b_.file.segment_ends[2 * j]], b = b_.file.site_points[b_.file.segment_ends[2 * j + 1]];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    n.left_x += 1e-6 * extent * (b.x - a.x) / len;
    n.left_y += 1e-6 * extent * (b.y - a.y) / len;
    break;
  }
  const CheckReport r = planted();
  expect_fails_with(r, "are not its sites' nearest points");
}

TEST_F(PlantedFault, AnEventPointMovedAlongItsEdge) {
  // Along a straight piece (two segments) an event point stays on the
  // bisector, equidistant; moved by a millionth of the extent, its stored
  // closest points are at the right distance to within the tolerance, but
  // they are not the nearest points any more.
  Ecm& e = b_.file.ecm;
  bool moved = false;
  for (const EcmEdge& edge : e.edges) {
    for (std::uint32_t k = 1; k + 1 < edge.node_count && !moved; ++k) {
      EcmNode& n = e.nodes[edge.node_offset + k];
      const EcmNode& next = e.nodes[edge.node_offset + k + 1];
      if (!is_segment_site(n.left_site) || !is_segment_site(n.right_site) || n.left_site != next.left_site ||
          n.right_site != next.right_site)
        continue;
      const double extent = std::max(b_.file.info.bbox[2] - b_.file.info.bbox[0], b_.file.info.bbox[3] - b_.file.info.bbox[1]);
      const double chord = std::hypot(next.x - n.x, next.y - n.y);
      n.x += 1e-6 * extent * (next.x - n.x) / chord;  // far less than the distances' tolerance shows
      n.y += 1e-6 * extent * (next.y - n.y) / chord;
      // Its clearance follows (both sites are at this distance).
      const std::uint32_t j = site_index(n.left_site);
      const Vec2 a = b_.file.site_points[b_.file.segment_ends[2 * j]], c = b_.file.site_points[b_.file.segment_ends[2 * j + 1]];
      const double dx = c.x - a.x, dy = c.y - a.y;
      const double t = std::clamp(((n.x - a.x) * dx + (n.y - a.y) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
      n.clearance = std::hypot(a.x + t * dx - n.x, a.y + t * dy - n.y);
      moved = true;
    }
    if (moved) break;
  }
  ASSERT_TRUE(moved);
  const CheckReport r = planted();
  expect_fails_with(r, "are not its sites' nearest points");
}

TEST(Checker, TheEcmOfADifferentSceneFails) {
  const std::string squares = "rect 10 10 20 20\nrect 40 10 50 20\nrect 25 40 35 50\n";
  const std::string text = "boundary 0 0 60 0 60 60 0 60\n" + squares;
  Built b;
  b.scene = test::parsed(text);
  BuildResult r;
  ASSERT_TRUE(build_single_tile(b.scene, {}, r).ok());
  b.file = ecm_file(r);
  ASSERT_TRUE(check(b).ok());
  for (const std::string& changed : {text + "point 30 30\n", text + "segment 5 30 15 31\n",
                                     std::string("boundary 0 0 60 0 60 60 0 60\nrect 10 10 20 20\nrect 40 10 50 20\n")}) {
    Built other = b;
    other.scene = test::parsed(changed);
    SCOPED_TRACE(changed);
    expect_fails_with(check(other), "the file's /obstacles are not this scene's sites");
  }
}

TEST_F(PlantedFault, AnInconsistentFileIsAFailedCheckNotBadInput) {
  b_.file.ecm.edges[0].v0 = static_cast<std::uint32_t>(b_.file.ecm.vertices.size() + 5);
  CheckReport r;
  const Status s = check_ecm(b_.scene, b_.file, {}, r);
  EXPECT_TRUE(s.ok()) << s.to_string();
  expect_fails_with(r, "inconsistent");
  b_.file.ecm.edges[0].v0 = 0;
  b_.file.ecm.nodes[0].left_site = segment_site(1u << 30);
  r = {};
  EXPECT_TRUE(check_ecm(b_.scene, b_.file, {}, r).ok());
  EXPECT_FALSE(r.ok());
}

}  // namespace
}  // namespace tecm
