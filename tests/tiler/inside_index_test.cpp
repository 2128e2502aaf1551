// Embree with exact arbitration gives exactly the brute-force answer, on
// random points and on adversarial ones: vertices, points on edges, points
// one ulp off vertices and edges, points level with vertices.
#include "tiled_ecm/tiler/inside_index.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tiled_ecm/src/gen/rng.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

std::vector<Vec2> probes(const std::vector<ObstacleRings>& obstacles, const Bbox& box, std::uint64_t seed, int randoms) {
  gen::Rng rng(seed);
  std::vector<Vec2> q;
  for (int i = 0; i < randoms; ++i) q.push_back({rng.uniform(box.xmin, box.xmax), rng.uniform(box.ymin, box.ymax)});
  for (const ObstacleRings& o : obstacles)
    for (const auto& ring : o)
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Vec2 a = ring[i], b = ring[(i + 1) % ring.size()];
        q.push_back(a);  // a vertex
        q.push_back({std::nextafter(a.x, 1e300), a.y});
        q.push_back({std::nextafter(a.x, -1e300), a.y});
        q.push_back({a.x, std::nextafter(a.y, 1e300)});
        q.push_back({a.x, std::nextafter(a.y, -1e300)});
        q.push_back({0.5 * (a.x + b.x), 0.5 * (a.y + b.y)});  // on (or next to) an edge
        const double t = rng.uniform();
        q.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
        q.push_back({rng.uniform(box.xmin, box.xmax), a.y});  // level with a vertex
      }
  return q;
}

void expect_agreement(const Scene& scene, std::uint64_t seed, int randoms) {
  const auto obstacles = scene_rings(scene).obstacles;
  std::unique_ptr<InsideIndex> index;
  ASSERT_TRUE(InsideIndex::build(obstacles, 1, index).ok());
  const Bbox box = scene.bbox();
  std::size_t disagree = 0, inside = 0;
  const auto points = probes(obstacles, box, seed, randoms);
  for (const Vec2& q : points) {
    const bool fast = index->inside(q), exact = index->inside_brute_force(q);
    if (fast != exact && ++disagree <= 5) ADD_FAILURE() << "at (" << q.x << ", " << q.y << "): embree " << fast << ", exact " << exact;
    inside += exact;
  }
  EXPECT_EQ(disagree, 0u) << "of " << points.size() << " points";
  EXPECT_GT(inside, 0u);
  EXPECT_LT(inside, points.size());
}

TEST(InsideIndex, AgreesWithTheExactTestOnSquares) {
  expect_agreement(test::generated(test::config(gen::Family::aa, 64)), 1, 50000);
}

TEST(InsideIndex, AgreesWithTheExactTestOnCitiesAndHoles) {
  expect_agreement(test::generated(test::config(gen::Family::city, 400, 3)), 2, 50000);
  expect_agreement(test::generated(test::config(gen::Family::mccmp, 4)), 3, 20000);
  expect_agreement(test::generated(test::config(gen::Family::random, 2000, 4)), 4, 50000);
}

TEST(InsideIndex, ClosedObstaclesAndNearlyFlatEdges) {
  // A square's boundary is inside; a sliver whose top edge rises by less than
  // float precision over its length is decided exactly too.
  std::vector<ObstacleRings> o(2);
  o[0] = {{{0, 0}, {10, 0}, {10, 10}, {0, 10}}};
  o[1] = {{{100, 0}, {1100, 1e-9}, {1100, 5}, {100, 5}}};
  std::unique_ptr<InsideIndex> index;
  ASSERT_TRUE(InsideIndex::build(o, 1, index).ok());
  EXPECT_TRUE(index->inside({5, 10}));
  EXPECT_TRUE(index->inside({10, 5}));
  EXPECT_TRUE(index->inside({0, 0}));
  EXPECT_FALSE(index->inside({5, std::nextafter(10.0, 11.0)}));
  EXPECT_TRUE(index->inside({600, 4}));
  EXPECT_TRUE(index->inside({600, 5e-10}));
  EXPECT_FALSE(index->inside({600, 4e-10}));
  EXPECT_EQ(index->inside({600, 4e-10}), index->inside_brute_force({600, 4e-10}));
}

}  // namespace
}  // namespace tecm
