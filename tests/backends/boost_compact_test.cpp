// The Boost backend writes Boost's builder output compactly (indices, not
// Boost's voronoi_diagram of pointers) and does the diagram's own clean-up
// itself: zero-length edges removed and their vertices merged by Boost's
// 128-ulp test.  Its diagrams must be the ones Boost's voronoi_diagram gives,
// array for array and bit for bit, on every family, on the fuzzed and exactness
// scenes, and on tile windows, where segments reach out of the window and
// their far endpoints are sites Boost adds itself.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fmt/format.h>

#include "tiled_ecm/backends/boost/boost_backend.h"
#include "tiled_ecm/io/pri_reader.h"
#include "tiled_ecm/src/normalize.h"
#include "tests/test_util.h"
#include "tiled_ecm/tiler/site_index.h"

namespace tecm {
namespace {

struct Counts {
  std::size_t diagrams = 0, merged = 0, windows_with_outside_ends = 0;
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same_diagram(const TileInput& in, const std::string& what, Counts& counts) {
  static const std::unique_ptr<Backend> boost = make_boost_backend();
  Diagram mine, reference;
  ASSERT_TRUE(boost->build(in, mine).ok()) << what;
  ASSERT_TRUE(boost_reference_diagram(in, reference).ok()) << what;
  ++counts.diagrams;
  ASSERT_EQ(mine.vertex_offset, reference.vertex_offset) << what;
  ASSERT_EQ(mine.vertex_sites, reference.vertex_sites) << what;
  ASSERT_EQ(mine.vertex_hint.size(), reference.vertex_hint.size()) << what;
  for (std::size_t v = 0; v < mine.vertex_hint.size(); ++v)
    ASSERT_TRUE(same_bits(mine.vertex_hint[v].x, reference.vertex_hint[v].x) &&
                same_bits(mine.vertex_hint[v].y, reference.vertex_hint[v].y))
        << what << ": vertex " << v;
  ASSERT_EQ(mine.edges.size(), reference.edges.size()) << what;
  for (std::size_t e = 0; e < mine.edges.size(); ++e) {
    const Diagram::Edge &a = mine.edges[e], &b = reference.edges[e];
    ASSERT_TRUE(a.a == b.a && a.b == b.b && a.v0 == b.v0 && a.v1 == b.v1 && a.secondary == b.secondary)
        << what << ": edge " << e;
  }
  // A vertex of four or more sites is two or more of Boost's, merged.
  for (std::size_t v = 0; v < mine.vertex_count(); ++v)
    counts.merged += mine.sites_of(static_cast<std::uint32_t>(v)).size() > 3;
}

Sites sites_of(const Scene& scene) {
  Sites s;
  NormalizeReport report;
  EXPECT_TRUE(normalize(scene, NormalizeOptions{}, s, report).ok());
  return s;
}

/// The whole scene, and windows over it of a third and a seventh of its span.
void expect_same_diagrams(const Scene& scene, const std::string& name, Counts& counts) {
  const Sites sites = sites_of(scene);
  if (sites.segments.empty() && sites.isolated.empty()) return;
  expect_same_diagram(TileInput::whole(sites), name, counts);
  const IBox all = site_bounds(sites);
  const std::int64_t span = std::max(all.width(), all.height()) + 1;
  for (std::int64_t parts : {3, 7}) {
    const std::int64_t size = std::max<std::int64_t>(1, span / parts);
    const SiteIndex index(sites, size);
    for (std::int64_t y = all.y0; y <= all.y1; y += size)
      for (std::int64_t x = all.x0; x <= all.x1; x += size) {
        const IBox window{x, y, x + size, y + size};
        TileInput in = index.gather(window);
        if (in.points.empty() && in.segments.empty()) continue;
        for (std::uint32_t j : in.segments) {
          const IPoint a = sites.points[sites.segments[j].a], b = sites.points[sites.segments[j].b];
          const auto outside = [&](const IPoint& p) {
            return p.x < window.x0 || p.x > window.x1 || p.y < window.y0 || p.y > window.y1;
          };
          if (outside(a) || outside(b)) {
            ++counts.windows_with_outside_ends;
            break;
          }
        }
        expect_same_diagram(in, fmt::format("{}, window [{}, {}] x [{}, {}]", name, x, x + size, y, y + size), counts);
      }
  }
}

TEST(BoostCompact, EveryFamilyAndItsWindowsGiveBoostsOwnDiagram) {
  Counts counts;
  for (const gen::GenConfig& c : test::tiling_families())
    expect_same_diagrams(test::generated(c), gen::describe(c), counts);
  // Equal streets and co-circular plazas: Boost makes their vertices of four
  // or more sites from zero-length edges, which the compact output removes.
  EXPECT_GT(counts.merged, 100u);
  EXPECT_GT(counts.windows_with_outside_ends, 10u);
  EXPECT_GT(counts.diagrams, 100u);
}

TEST(BoostCompact, FuzzedAndExactnessScenesGiveBoostsOwnDiagram) {
  Counts counts;
  int scenes = 0;
  for (const char* dir : {"tests/data/near_degenerate", "tests/data/exactness"})
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      Scene scene;
      if (!read_pri_file(entry.path().string(), scene).ok()) continue;  // some are bad input on purpose
      expect_same_diagrams(scene, entry.path().string(), counts);
      ++scenes;
    }
  EXPECT_GT(scenes, 30);
  EXPECT_GT(counts.merged, 0u);
}

}  // namespace
}  // namespace tecm
