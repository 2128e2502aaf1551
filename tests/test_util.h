// Helpers shared by the tests: generating scenes in memory, reading rings as
// integer points, temporary directories.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <cctype>
#include <vector>

#include "tiled_ecm/io/pri_reader.h"
#include "tiled_ecm/src/gen/generator.h"
#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/scene.h"
#include "tiled_ecm/src/sites.h"

namespace tecm::test {

/// The longer side of the sites' box, world units: what tests divide into
/// tile sizes.
inline double extent_of(const Sites& s) {
  const IBox b = integer_bounds(s.points).value_or(IBox{});
  return static_cast<double>(std::max(b.x1 - b.x0, b.y1 - b.y0)) * s.grid.step;
}

/// The scene of a generator config, checked on the way in.
inline Scene generated(const gen::GenConfig& config) {
  Scene scene;
  ValidatingSink checked(scene);
  const Status s = gen::generate(config, checked);
  EXPECT_TRUE(s.ok()) << s.to_string();
  return scene;
}

/// The scene of a .pri text (the test links tecm::io), checked on the way in.
inline Scene parsed(const std::string& text, const std::string& name = "test.pri") {
  Scene scene;
  const Status s = read_pri_text(text, name, scene);
  EXPECT_TRUE(s.ok()) << s.to_string();
  return scene;
}

inline gen::GenConfig config(gen::Family family, std::uint64_t size, std::uint64_t seed = 1) {
  gen::GenConfig c;
  c.family = family;
  c.size = size;
  c.seed = seed;
  return c;
}

/// Every generator family at a size the tiling tests use (tests/tiler/,
/// tests/io/tile_major_test.cpp): one of each, the random kinds and smooth.
inline std::vector<gen::GenConfig> tiling_families() {
  std::vector<gen::GenConfig> cases;
  for (auto [f, n] : std::vector<std::pair<gen::Family, std::uint64_t>>{{gen::Family::aa, 16},
                                                                        {gen::Family::degpoints, 100},
                                                                        {gen::Family::degsegments, 64},
                                                                        {gen::Family::mccmp, 3},
                                                                        {gen::Family::city, 400},
                                                                        {gen::Family::overlap, 120},
                                                                        {gen::Family::plaza, 1536},
                                                                        {gen::Family::huge, 3000}})
    cases.push_back(config(f, n, 5));
  for (auto kind : {gen::RandomKind::star, gen::RandomKind::two_opt}) {
    gen::GenConfig c = config(gen::Family::random, 400, 9);
    c.random_kind = kind;
    cases.push_back(c);
  }
  gen::GenConfig smooth = config(gen::Family::random, 400, 11);
  smooth.smooth = true;
  cases.push_back(smooth);
  return cases;
}

/// A gtest parameter name for a generated scene: its description with every
/// character that is not a letter or digit as '_', then the index.
inline std::string family_test_name(const gen::GenConfig& c, std::size_t index) {
  std::string name = gen::describe(c);
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name + "_" + std::to_string(index);
}

/// Tiles of 16 from x = 0 put seams at x, y = 16, 32, 48: the squares' edges
/// lie on seams, a square's corner sits on a seam crossing, and the two
/// symmetric squares put their bisector (and its vertices) on x = 32.
inline constexpr const char* kSeamsThroughVerticesScene =
    "boundary 0 0 64 0 64 64 0 64\n"
    "rect 20 16 28 32\n"
    "rect 36 16 44 32\n"
    "rect 48 40 56 48\n"
    "polyline 8 48 24 48 24 56\n"
    "point 32 8\n";

/// A primitive's x y pairs as integer points (they must be integers).
inline std::vector<IPoint> ipoints(const Scene& scene, const Primitive& p) {
  std::vector<IPoint> out;
  const auto v = scene.values(p);
  for (std::size_t i = 0; i + 1 < v.size(); i += 2) {
    EXPECT_EQ(v[i], std::floor(v[i])) << "non-integer coordinate";
    out.push_back({static_cast<std::int64_t>(v[i]), static_cast<std::int64_t>(v[i + 1])});
  }
  return out;
}

/// A fresh directory under the system temporary directory, removed at the end.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("tecm_" + std::string(info ? info->name() : "test") + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name), std::ios::binary) << text;
    return file(name);
  }
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(path_)) out.push_back(e.path().filename().string());
    return out;
  }

 private:
  std::filesystem::path path_;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace tecm::test
