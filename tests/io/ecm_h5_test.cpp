#include "tiled_ecm/io/ecm_h5.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <cstring>
#include <vector>

#include "tiled_ecm/io/h5_common.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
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

/// A whole dataset of `file`, as elements of the native type `type`.
template <class T>
std::vector<T> read_all(const std::string& path, const char* name, hid_t type) {
  h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  h5::Handle d(H5Dopen2(f.get(), name, H5P_DEFAULT), H5Dclose);
  h5::Handle space(H5Dget_space(d.get()), H5Sclose);
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  std::vector<T> out(n);
  if (n > 0 && H5Dread(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) out.clear();
  return out;
}

TEST(EcmH5, ObstaclesWrittenFromTheSitesBlockByBlockAreSetObstaclesRows) {
  // Two blocks of the writer (16 chunks of 65536 rows each) and part of a
  // third, against the arrays set_obstacles makes and the one-write path.
  test::TempDir dir;
  Sites s;
  s.grid.step = 0.5;
  s.grid.origin = {3, -7};
  const std::uint32_t n = 2 * 16 * 65536 + 12345;
  for (std::uint32_t i = 0; i < n; ++i) s.points.push_back({i, static_cast<std::int64_t>(i * 7919u % 1000u) - 500});
  for (std::uint32_t i = 0; i + 1 < n; ++i)
    s.segments.push_back({i, i + 1, i % 3 ? SegmentSide::left : SegmentSide::both});
  s.isolated = {5, 17};
  EcmFile ref;
  set_obstacles(s, ref);
  std::string paths[2];
  for (int blocks = 0; blocks < 2; ++blocks) {
    paths[blocks] = dir.file(blocks ? "blocks.h5" : "whole.h5");
    h5::silence_hdf5();
    h5::Handle f(H5Fcreate(paths[blocks].c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(h5::write_header(f.get(), paths[blocks], ref, 2, 0, blocks ? &s : nullptr).ok());
  }
  for (const std::string& path : paths) {
    const auto vertices = read_all<double>(path, "/obstacles/vertices", H5T_NATIVE_DOUBLE);
    ASSERT_EQ(vertices.size(), 2 * ref.site_points.size()) << path;
    for (std::size_t i = 0; i < ref.site_points.size(); ++i)
      ASSERT_TRUE(vertices[2 * i] == ref.site_points[i].x && vertices[2 * i + 1] == ref.site_points[i].y)
          << path << " row " << i;
    EXPECT_EQ(read_all<std::uint32_t>(path, "/obstacles/segments", H5T_NATIVE_UINT32), ref.segment_ends) << path;
    EXPECT_EQ(read_all<std::uint8_t>(path, "/obstacles/segment_sides", H5T_NATIVE_UINT8), ref.segment_sides) << path;
    EXPECT_EQ(read_all<std::uint32_t>(path, "/obstacles/points", H5T_NATIVE_UINT32), ref.isolated) << path;
  }
  EXPECT_EQ(test::slurp(paths[0]), test::slurp(paths[1])) << "the same bytes, written whole or by blocks";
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

// /tiles rows are structs with padding: what the padding bytes hold must not
// reach the file.
TEST(EcmH5, TheSameEcmWrittenSecondsApartGivesTheSameBytes) {
  // The root group's header once held its creation time.
  test::TempDir dir;
  const EcmFile a = built(gen::Family::city, 20);
  ASSERT_TRUE(write_ecm_h5(dir.file("a.h5"), a).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  ASSERT_TRUE(write_ecm_h5(dir.file("b.h5"), a).ok());
  EXPECT_EQ(test::slurp(dir.file("a.h5")), test::slurp(dir.file("b.h5")));
}

TEST(EcmH5, PaddingOfTileRowsDoesNotReachTheFile) {
  test::TempDir dir;
  EcmFile a = built(gen::Family::city, 60), b = a;
  for (EcmFile* f : {&a, &b}) {
    const std::vector<TileStats> rows = f->tiles;
    std::memset(static_cast<void*>(f->tiles.data()), f == &a ? 0x00 : 0xab, f->tiles.size() * sizeof(TileStats));
    for (std::size_t i = 0; i < rows.size(); ++i) {
      TileStats& t = f->tiles[i];
      std::copy(rows[i].core, rows[i].core + 4, t.core);
      std::copy(rows[i].window, rows[i].window + 4, t.window);
      t.sites = rows[i].sites;
      t.nodes = rows[i].nodes;
      t.iterations = rows[i].iterations;
      t.fallback = rows[i].fallback;
      t.seconds = rows[i].seconds;
    }
  }
  ASSERT_TRUE(write_ecm_h5(dir.file("a.h5"), a).ok());
  ASSERT_TRUE(write_ecm_h5(dir.file("b.h5"), b).ok());
  EXPECT_EQ(test::slurp(dir.file("a.h5")), test::slurp(dir.file("b.h5")));
  EcmFile back;
  ASSERT_TRUE(read_ecm_h5(dir.file("b.h5"), back).ok());
  ASSERT_EQ(back.tiles.size(), a.tiles.size());
  EXPECT_EQ(back.tiles[0].iterations, a.tiles[0].iterations);
  EXPECT_EQ(back.tiles[0].seconds, a.tiles[0].seconds);
}

TEST(EcmH5, ReaderRangesAddUpToTheWholeFile) {
  test::TempDir dir;
  const EcmFile f = built(gen::Family::city, 60);
  ASSERT_TRUE(write_ecm_h5(dir.file("a.h5"), f).ok());
  EcmReader reader;
  ASSERT_TRUE(reader.open(dir.file("a.h5")).ok());
  using D = EcmReader::Dataset;
  ASSERT_EQ(reader.rows(D::nodes), f.ecm.nodes.size());
  ASSERT_EQ(reader.rows(D::segments), f.segment_sides.size());
  EXPECT_EQ(reader.event_points(), f.ecm.event_points);
  // Odd-sized ranges, across HDF5 chunk boundaries.
  std::vector<EcmNode> nodes, part;
  for (std::uint64_t first = 0; first < f.ecm.nodes.size(); first += 997) {
    const std::uint64_t count = std::min<std::uint64_t>(997, f.ecm.nodes.size() - first);
    ASSERT_TRUE(reader.read_nodes(first, count, part).ok());
    nodes.insert(nodes.end(), part.begin(), part.end());
  }
  EXPECT_TRUE(nodes == f.ecm.nodes);
  std::vector<std::uint32_t> ends;
  std::vector<std::uint8_t> sides;
  ASSERT_TRUE(reader.read_segments(5, 7, ends, sides).ok());
  EXPECT_EQ(ends, std::vector<std::uint32_t>(f.segment_ends.begin() + 10, f.segment_ends.begin() + 24));
  EXPECT_EQ(sides, std::vector<std::uint8_t>(f.segment_sides.begin() + 5, f.segment_sides.begin() + 12));
  std::vector<EcmEdge> edges;
  const Status past = reader.read_edges(f.ecm.edges.size() - 1, 2, edges);
  EXPECT_EQ(past.code(), StatusCode::bad_input);
  EXPECT_NE(past.message().find("/ecm/edges"), std::string::npos) << past.message();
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
