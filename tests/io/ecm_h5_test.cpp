#include "io/ecm_h5.h"

#include <gtest/gtest.h>

#include "src/pipeline.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

EcmFile built(gen::Family family, std::uint64_t size) {
  BuildResult r;
  EXPECT_TRUE(build_single_tile(test::generated(test::config(family, size)), {}, r).ok());
  EcmFile f;
  f.info.source = "generated";
  set_obstacles(r.sites, f);
  f.ecm = r.ecm;
  TileStats t;
  t.sites = r.sites.points.size();
  t.nodes = r.ecm.nodes.size();
  t.seconds = 0.25;
  f.tiles.push_back(t);
  return f;
}

TEST(EcmH5, ReadingBackGivesAnEqualEcm) {
  test::TempDir dir;
  for (const auto& [family, size] : {std::pair{gen::Family::mccmp, 2u}, {gen::Family::overlap, 40u}}) {
    const EcmFile f = built(family, size);
    const std::string path = dir.file("x.ecm.h5");
    for (int deflate : {0, 6}) {
      H5WriteOptions o;
      o.deflate = deflate;
      ASSERT_TRUE(write_ecm_h5(path, f, o).ok());
      EcmFile back;
      const Status s = read_ecm_h5(path, back);
      ASSERT_TRUE(s.ok()) << s.to_string();
      EXPECT_TRUE(back.ecm == f.ecm);
      EXPECT_EQ(back.site_points.size(), f.site_points.size());
      EXPECT_EQ(back.segment_ends, f.segment_ends);
      EXPECT_EQ(back.segment_sides, f.segment_sides);
      EXPECT_EQ(back.isolated, f.isolated);
      EXPECT_EQ(back.info.grid, f.info.grid);
      EXPECT_EQ(back.info.source, "generated");
      ASSERT_EQ(back.tiles.size(), 1u);
      EXPECT_EQ(back.tiles[0].seconds, 0.25);
    }
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"x.ecm.h5"}) << "no temporary file left";
  }
}

TEST(EcmH5, SameEcmSameDatasetBytes) {
  test::TempDir dir;
  const EcmFile f = built(gen::Family::city, 60);
  ASSERT_TRUE(write_ecm_h5(dir.file("a.h5"), f).ok());
  ASSERT_TRUE(write_ecm_h5(dir.file("b.h5"), f).ok());
  EXPECT_EQ(test::slurp(dir.file("a.h5")), test::slurp(dir.file("b.h5")));
}

TEST(EcmH5, RefusesWhatIsNotAnEcmFile) {
  test::TempDir dir;
  EcmFile f;
  Status s = read_ecm_h5(dir.write("t.txt", "hello"), f);
  EXPECT_EQ(s.code(), StatusCode::bad_input);
  EXPECT_NE(s.message().find("not an HDF5 file"), std::string::npos);
  s = read_ecm_h5(dir.file("none.h5"), f);
  EXPECT_FALSE(s.ok());
  s = write_ecm_h5("/nonexistent-dir/x.ecm.h5", built(gen::Family::mccmp, 1));
  EXPECT_EQ(s.code(), StatusCode::io_error);
}

}  // namespace
}  // namespace tecm
