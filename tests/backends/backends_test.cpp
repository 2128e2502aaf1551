// One test body over every backend: each family's ECM passes the checker and
// equals the Boost backend's ECM exactly (the backends decide topology, the
// core computes every number from the defining sites).
#include <gtest/gtest.h>

#include <filesystem>

#include "tiled_ecm/backends/backend.h"
#include "tiled_ecm/io/pri_reader.h"

#include "tiled_ecm/src/check/checker.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tests/test_check.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

class Backends : public ::testing::TestWithParam<std::string> {};

/// The scene's single-tile ECM with `backend` equals Boost's in every array
/// and passes the independent checker.
void expect_boosts_ecm_and_checked(const Scene& scene, const std::string& backend, const std::string& name) {
  BuildOptions reference, mine;
  mine.backend = backend;
  mine.gpu_resolution = 1024;  // gpu: a tile it cannot prove is Boost's; equal either way
  BuildResult a, b;
  ASSERT_TRUE(build_single_tile(scene, reference, a).ok()) << name;
  const Status s = build_single_tile(scene, mine, b);
  ASSERT_TRUE(s.ok()) << name << ": " << s.to_string();
  EXPECT_TRUE(a.ecm == b.ecm) << name << ": " << backend << " differs from boost";
  test::expect_passes_check(scene, b, name + " with " + backend);
}

TEST_P(Backends, EveryFamilyPassesCheckAndEqualsBoostExactly) {
  using gen::Family;
  std::vector<gen::GenConfig> cases;
  for (auto [f, n] : std::vector<std::pair<Family, std::uint64_t>>{{Family::aa, 16},
                                                                   {Family::degpoints, 4},
                                                                   {Family::degpoints, 100},
                                                                   {Family::degsegments, 5},
                                                                   {Family::degsegments, 64},
                                                                   {Family::mccmp, 3},
                                                                   {Family::city, 300},
                                                                   {Family::overlap, 120},
                                                                   {Family::plaza, 1536}})
    cases.push_back(test::config(f, n, 3));
  for (auto kind : {gen::RandomKind::star, gen::RandomKind::two_opt}) {
    gen::GenConfig c = test::config(Family::random, 300, 7);
    c.random_kind = kind;
    cases.push_back(c);
  }
  for (const gen::GenConfig& c : cases) expect_boosts_ecm_and_checked(test::generated(c), GetParam(), gen::describe(c));
}

// Random scenes from fuzzing (tests/data/near_degenerate/): walls one grid step
// apart far from the origin, where CGAL's double positions are too coarse to
// pick a node's root.  Every backend gives Boost's ECM and passes the checker.
TEST_P(Backends, NearDegenerateFuzzScenesEqualBoostExactly) {
  int scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator("tests/data/near_degenerate")) {
    const std::string path = entry.path().string();
    Scene scene;
    ASSERT_TRUE(read_pri_file(path, scene).ok()) << path;
    expect_boosts_ecm_and_checked(scene, GetParam(), path);
    ++scenes;
  }
  EXPECT_EQ(scenes, 9);
}

INSTANTIATE_TEST_SUITE_P(All, Backends, ::testing::ValuesIn(backend_names()));

TEST(Backends, UnknownNameIsAUsageError) {
  Status error;
  EXPECT_EQ(make_backend("vroni", error), nullptr);
  EXPECT_EQ(error.code(), StatusCode::usage);
  EXPECT_NE(error.message().find("available: boost, cgal"), std::string::npos);
}

}  // namespace
}  // namespace tecm
