// The checker passes every family and catches each planted fault.
#include "src/check/checker.h"

#include <gtest/gtest.h>

#include "src/pipeline.h"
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
  set_obstacles(r.sites, b.file);
  b.file.ecm = r.ecm;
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
  EXPECT_FALSE(r.ok());
  EXPECT_NE(failures(r).find("but its sites are at"), std::string::npos) << failures(r);
}

TEST_F(PlantedFault, WrongClosestPoint) {
  EcmNode& n = b_.file.ecm.nodes[b_.file.ecm.edges[3].node_offset + 1];
  n.left_x += n.clearance / 2;
  const CheckReport r = planted();
  EXPECT_FALSE(r.ok());
  EXPECT_NE(failures(r).find("is not the nearest point of its site"), std::string::npos) << failures(r);
}

TEST_F(PlantedFault, DroppedEdge) {
  Ecm& e = b_.file.ecm;
  // Drop an edge between two degree-3 vertices, keeping the file consistent.
  std::size_t i = 0;
  while (!(e.vertices[e.edges[i].v0].degree == 3 && e.vertices[e.edges[i].v1].degree == 3)) ++i;
  const EcmEdge gone = e.edges[i];
  --e.vertices[gone.v0].degree;
  --e.vertices[gone.v1].degree;
  e.edges.erase(e.edges.begin() + static_cast<std::ptrdiff_t>(i));
  ASSERT_EQ(e.validate(), "");
  const CheckReport r = planted();
  EXPECT_FALSE(r.ok());
  EXPECT_NE(failures(r).find("branches leave between its closest points"), std::string::npos) << failures(r);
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

}  // namespace
}  // namespace tecm
