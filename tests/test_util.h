// Helpers shared by the tests: generating scenes in memory, reading rings as
// integer points, temporary directories.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/pri_reader.h"
#include "src/gen/generator.h"
#include "src/scene.h"

namespace tecm::test {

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
