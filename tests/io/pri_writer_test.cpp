// The writer round-trips every scene the reader accepts: read(write(s)) == s,
// and writing what was read gives the same text.
#include "tiled_ecm/io/pri_writer.h"

#include <gtest/gtest.h>

#include "tiled_ecm/io/pri_reader.h"
#include "tiled_ecm/src/gen/rng.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

void expect_round_trip(const Scene& scene, const std::string& what) {
  const std::string text = pri_text(scene);
  Scene back;
  const Status s = read_pri_text(text, what, back);
  ASSERT_TRUE(s.ok()) << what << ": " << s.to_string();
  EXPECT_TRUE(back == scene) << what;
  EXPECT_EQ(pri_text(back), text) << what;
}

TEST(PriRoundTrip, EveryGeneratedFamilyOverSeveralSeeds) {
  using gen::Family;
  const std::pair<Family, std::uint64_t> cases[] = {
      {Family::aa, 8},       {Family::degpoints, 40}, {Family::degsegments, 40}, {Family::mccmp, 2},
      {Family::random, 100}, {Family::city, 300},     {Family::plaza, 1536},     {Family::overlap, 101},
      {Family::huge, 5000}};
  for (const auto& [family, size] : cases)
    for (std::uint64_t seed : {1u, 2u, 99u}) {
      const gen::GenConfig c = test::config(family, size, seed);
      expect_round_trip(test::generated(c), gen::describe(c));
    }
}

TEST(PriRoundTrip, ArbitraryDoublesSurviveExactly) {
  // Random values over many magnitudes, fractions and signs: the shortest
  // decimal form reads back to the same bits.
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    gen::Rng rng(seed);
    Scene scene;
    for (int i = 0; i < 200; ++i) {
      std::vector<double> v;
      const int n = 3 + static_cast<int>(rng.below(6));
      for (int k = 0; k < 2 * n; ++k) {
        const double magnitude = std::ldexp(1.0, static_cast<int>(rng.between(-60, 51)));
        v.push_back((rng.uniform() - 0.5) * magnitude);
      }
      const Kind kind = i % 3 == 0 ? Kind::polyline : Kind::polygon;
      ASSERT_TRUE(scene.add(kind, v).ok()) << "seed " << seed;
    }
    const double circle[] = {rng.uniform(-1e9, 1e9), 1.0 / 3.0, 1e-7 * (1 + rng.uniform()), 17};
    ASSERT_TRUE(scene.add(Kind::circle, circle).ok());
    expect_round_trip(scene, "random doubles, seed " + std::to_string(seed));
  }
}

TEST(PriWriteFile, WritesAtomicallyAndLeavesNothingOnFailure) {
  test::TempDir dir;
  const std::string path = dir.file("out.pri");
  const Scene scene = test::generated(test::config(gen::Family::mccmp, 2));
  ASSERT_TRUE(write_pri_file(path, [&](SceneSink& sink) { return replay(scene, sink); }, "made by a test").ok());
  const std::string text = test::slurp(path);
  EXPECT_EQ(text.rfind("pri 1\n# made by a test\n", 0), 0u) << text.substr(0, 40);
  Scene back;
  ASSERT_TRUE(read_pri_file(path, back).ok());
  EXPECT_TRUE(back == scene);

  // A producer that fails half-way: the old file stays, no temporary is left.
  const Status s = write_pri_file(path, [&](SceneSink& sink) {
    TECM_RETURN_IF_ERROR(replay(scene, sink));
    return Status::internal("stopped on purpose");
  });
  EXPECT_EQ(s.message(), "stopped on purpose");
  EXPECT_EQ(test::slurp(path), text);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.pri"});

  const std::string fresh = dir.file("fresh.pri");
  EXPECT_FALSE(write_pri_file(fresh, [](SceneSink&) { return Status::bad_input("no"); }).ok());
  EXPECT_FALSE(std::filesystem::exists(fresh));
  EXPECT_EQ(dir.entries().size(), 1u);

  const Status unwritable = write_pri_file("/nonexistent-dir/x.pri", [](SceneSink&) { return Status{}; });
  EXPECT_EQ(unwritable.code(), StatusCode::io_error);
  EXPECT_NE(unwritable.to_string().find("/nonexistent-dir/x.pri"), std::string::npos);
}

}  // namespace
}  // namespace tecm
