#include "tiled_ecm/src/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace tecm {
namespace {

std::optional<PrimitiveProblem> check(Kind k, std::vector<double> v) { return check_primitive(k, v); }

TEST(CheckPrimitive, AcceptsEveryKindInItsForm) {
  EXPECT_FALSE(check(Kind::boundary, {0, 0, 1, 0, 1, 1}));
  EXPECT_FALSE(check(Kind::polygon, {0, 0, 1, 0, 1, 1, 0, 1}));
  EXPECT_FALSE(check(Kind::hole, {0, 0, 1, 0, 1, 1}));
  EXPECT_FALSE(check(Kind::polyline, {0, 0, 1, 0}));
  EXPECT_FALSE(check(Kind::segment, {0, 0, 1, 0}));
  EXPECT_FALSE(check(Kind::point, {3, 4}));
  EXPECT_FALSE(check(Kind::circle, {0, 0, 1}));
  EXPECT_FALSE(check(Kind::circle, {0, 0, 1, 5}));
  EXPECT_FALSE(check(Kind::rect, {0, 0, 1, 1}));
}

TEST(CheckPrimitive, NamesTheProblemAndTheValue) {
  auto p = check(Kind::polygon, {0, 0, 1, 0, 1});
  ASSERT_TRUE(p);
  EXPECT_NE(p->what.find("odd count"), std::string::npos) << p->what;
  EXPECT_EQ(p->value_index, 4);

  p = check(Kind::polygon, {0, 0, 1, 0});
  ASSERT_TRUE(p);
  EXPECT_NE(p->what.find("at least 3 vertices; found 2 vertices"), std::string::npos) << p->what;
  EXPECT_EQ(p->value_index, -1);

  p = check(Kind::polyline, {0, 0});
  ASSERT_TRUE(p);
  EXPECT_NE(p->what.find("at least 2 vertices"), std::string::npos) << p->what;

  p = check(Kind::segment, {0, 0, 1, 0, 7});
  ASSERT_TRUE(p);
  EXPECT_NE(p->what.find("exactly 4 numbers"), std::string::npos) << p->what;
  EXPECT_EQ(p->value_index, 4);

  p = check(Kind::circle, {0, 0, -1});
  ASSERT_TRUE(p);
  EXPECT_NE(p->what.find("radius must be > 0"), std::string::npos) << p->what;
  EXPECT_EQ(p->value_index, 2);

  p = check(Kind::circle, {0, 0, 1, 2.5});
  ASSERT_TRUE(p);
  EXPECT_NE(p->what.find("integer from 3"), std::string::npos) << p->what;
  EXPECT_EQ(p->value_index, 3);

  p = check(Kind::rect, {0, 5, 1, 2});
  ASSERT_TRUE(p);
  EXPECT_NE(p->what.find("ymin < ymax"), std::string::npos) << p->what;

  p = check(Kind::point, {std::numeric_limits<double>::quiet_NaN(), 0});
  ASSERT_TRUE(p);
  EXPECT_EQ(p->value_index, 0);

  p = check(Kind::point, {0, 1e16});
  ASSERT_TRUE(p);
  EXPECT_NE(p->what.find("beyond the representable range"), std::string::npos) << p->what;
  EXPECT_EQ(p->value_index, 1);
}

TEST(SequenceRules, OneBoundaryAndHolesAfterTheirPolygon) {
  SequenceRules r;
  EXPECT_FALSE(r.accept(Kind::boundary, 3));
  auto second = r.accept(Kind::boundary, 9);
  ASSERT_TRUE(second);
  EXPECT_NE(second->find("line 3"), std::string::npos) << *second;

  EXPECT_FALSE(r.accept(Kind::polygon, 10));
  EXPECT_FALSE(r.accept(Kind::hole, 11));
  EXPECT_FALSE(r.accept(Kind::hole, 12));
  EXPECT_FALSE(r.accept(Kind::segment, 13));
  auto orphan = r.accept(Kind::hole, 14);
  ASSERT_TRUE(orphan);
  EXPECT_NE(orphan->find("line 13) is a segment"), std::string::npos) << *orphan;

  SequenceRules first;
  EXPECT_TRUE(first.accept(Kind::hole, 1));
}

TEST(Scene, StoresCountsAndBoxes) {
  Scene s;
  ASSERT_TRUE(s.add(Kind::boundary, std::vector<double>{-10, -10, 10, -10, 10, 10, -10, 10}).ok());
  ASSERT_TRUE(s.add(Kind::polygon, std::vector<double>{0, 0, 2, 0, 2, 2}).ok());
  ASSERT_TRUE(s.add(Kind::hole, std::vector<double>{1, 0.5, 1.5, 1, 1, 1}).ok());
  ASSERT_TRUE(s.add(Kind::circle, std::vector<double>{5, 5, 1}).ok());
  ASSERT_TRUE(s.add(Kind::polyline, std::vector<double>{0, 5, 1, 6, 2, 5}).ok());
  ASSERT_TRUE(s.add(Kind::point, std::vector<double>{-3, -3}).ok());
  const SceneCounts c = s.counts();
  EXPECT_EQ(c.of(Kind::polygon), 1u);
  EXPECT_EQ(c.of(Kind::circle), 1u);
  EXPECT_EQ(c.segments, 4u + 3 + 3 + 32 + 2);
  EXPECT_EQ(c.points, 1u);
  // The circle is stored with its default vertex count.
  EXPECT_EQ(s.primitives()[3].count, 4u);
  EXPECT_EQ(s.values(s.primitives()[3])[3], kDefaultCircleVertices);
  EXPECT_DOUBLE_EQ(s.bbox().xmin, -10);
  EXPECT_DOUBLE_EQ(s.obstacle_bbox().xmin, -3);
  EXPECT_GT(s.obstacle_bbox().xmax, 6.0);  // the 32-gon reaches past the circle

  EXPECT_FALSE(s.add(Kind::boundary, std::vector<double>{0, 0, 1, 0, 1, 1}).ok());
  EXPECT_FALSE(s.add(Kind::segment, std::vector<double>{0, 0, 1}).ok());
  EXPECT_EQ(s.primitives().size(), 6u) << "a refused primitive is not stored";
}

TEST(Scene, ReleasesWholeBlocksBeforeAPrimitiveAndKeepsTheRest) {
  // 2.5M values: the 16 MiB blocks hold 2^21 each, and a primitive is never split.
  Scene scene;
  std::vector<double> big(600000, 1.0);
  for (std::size_t i = 0; i < big.size(); i += 2) big[i] = static_cast<double>(i);
  for (int k = 0; k < 4; ++k) {
    big[1] = k;
    ASSERT_TRUE(scene.add(Kind::polyline, big).ok());
  }
  ASSERT_TRUE(scene.add(Kind::segment, std::vector<double>{1, 2, 3, 4}).ok());
  const Scene copy = scene;
  EXPECT_TRUE(copy == scene);
  // The fourth polyline did not fit beside three: it starts the second block.
  EXPECT_EQ(scene.release_before(2), 0u) << "the first block still holds primitive 2";
  EXPECT_EQ(scene.release_before(3), (std::size_t{1} << 21) * sizeof(double));
  EXPECT_EQ(scene.release_before(3), 0u) << "freed once";
  const auto v = scene.values(scene.primitives()[3]);
  ASSERT_EQ(v.size(), big.size());
  EXPECT_EQ(v[1], 3.0);
  EXPECT_EQ(v[598], 598.0);
  const auto s = scene.values(scene.primitives()[4]);
  EXPECT_EQ(std::vector<double>(s.begin(), s.end()), (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(scene.release_before(scene.primitives().size()), (std::size_t{1} << 21) * sizeof(double));
}

TEST(Scene, EqualityComparesValuesNotWhereTheyAreStored) {
  Scene a, b;
  ASSERT_TRUE(a.add(Kind::polygon, std::vector<double>(2000000, 0.0)).ok());  // fills most of a block
  ASSERT_TRUE(b.add(Kind::polygon, std::vector<double>(2000000, 0.0)).ok());
  ASSERT_TRUE(a.add(Kind::segment, std::vector<double>{0, 0, 1, 1}).ok());
  EXPECT_FALSE(a == b);
  ASSERT_TRUE(b.add(Kind::segment, std::vector<double>{0, 0, 1, 1}).ok());
  EXPECT_TRUE(a == b);
  Scene c;
  ASSERT_TRUE(c.add(Kind::polygon, std::vector<double>(2000000, 0.0)).ok());
  Scene d = c;  // a copy's block has no room left: the segment goes to a second block
  ASSERT_TRUE(d.add(Kind::segment, std::vector<double>{0, 0, 1, 1}).ok());
  EXPECT_TRUE(d == a);
  ASSERT_TRUE(c.add(Kind::segment, std::vector<double>{0, 0, 1, 2}).ok());
  EXPECT_FALSE(c == a);
}

TEST(WalkableBox, BoundaryOrGrownObstacles) {
  Scene with;
  ASSERT_TRUE(with.add(Kind::rect, std::vector<double>{0, 0, 10, 10}).ok());
  ASSERT_TRUE(with.add(Kind::boundary, std::vector<double>{-5, -5, 20, -5, 20, 20}).ok());
  Bbox box;
  ASSERT_TRUE(walkable_box(with, box).ok());
  EXPECT_DOUBLE_EQ(box.xmin, -5);
  EXPECT_DOUBLE_EQ(box.xmax, 20);

  Scene without;
  ASSERT_TRUE(without.add(Kind::rect, std::vector<double>{0, 0, 10, 20}).ok());
  ASSERT_TRUE(walkable_box(without, box).ok());
  EXPECT_DOUBLE_EQ(box.xmin, -0.5);
  EXPECT_DOUBLE_EQ(box.ymax, 21);

  Scene empty;
  EXPECT_FALSE(walkable_box(empty, box).ok());
  Scene flat;
  ASSERT_TRUE(flat.add(Kind::segment, std::vector<double>{0, 0, 10, 0}).ok());
  const Status s = walkable_box(flat, box);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no area"), std::string::npos) << s.message();
}

TEST(TransformSink, ScalesAndShiftsCoordinatesNotCounts) {
  Scene out;
  TransformSink t(out, 2, {100, -50});
  ASSERT_TRUE(t.add(Kind::circle, std::vector<double>{1, 1, 3, 8}, 0).ok());
  ASSERT_TRUE(t.add(Kind::segment, std::vector<double>{1, 2, 3, 4}, 0).ok());
  const auto c = out.values(out.primitives()[0]);
  EXPECT_EQ(std::vector<double>(c.begin(), c.end()), (std::vector<double>{102, -48, 6, 8}));
  const auto s = out.values(out.primitives()[1]);
  EXPECT_EQ(std::vector<double>(s.begin(), s.end()), (std::vector<double>{102, -46, 106, -42}));
}

TEST(DescribeCounts, PluralsAndTotals) {
  SceneCounts c;
  c.add(Kind::polygon, std::vector<double>{0, 0, 1, 0, 1, 1});
  c.add(Kind::polygon, std::vector<double>{0, 0, 1, 0, 1, 1});
  c.add(Kind::boundary, std::vector<double>{0, 0, 1, 0, 1, 1});
  EXPECT_EQ(describe_counts(c), "1 boundary, 2 polygons (9 vertices, 9 segments)");
}

}  // namespace
}  // namespace tecm
