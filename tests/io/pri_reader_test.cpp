#include "tiled_ecm/io/pri_reader.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/test_util.h"

namespace tecm {
namespace {

Status read(const std::string& text, Scene& scene, PriReadOptions o = {}) {
  return read_pri_text(text, "t.pri", scene, o);
}

/// Reads text that must fail; returns the Status.
Status fails(const std::string& text, PriReadOptions o = {}) {
  Scene scene;
  Status s = read(text, scene, o);
  EXPECT_FALSE(s.ok()) << "accepted:\n" << text;
  EXPECT_EQ(s.code(), StatusCode::bad_input);
  EXPECT_EQ(s.where().file, "t.pri");
  return s;
}

void expect_at(const Status& s, std::uint64_t line, std::uint32_t column, const std::string& words) {
  EXPECT_EQ(s.where().line, line) << s.to_string();
  EXPECT_EQ(s.where().column, column) << s.to_string();
  EXPECT_NE(s.message().find(words), std::string::npos) << s.to_string();
}

TEST(PriReader, ReadsEveryKeywordCommentsAndBlankLines) {
  const std::string text =
      "# a room\n"
      "pri 1\n"
      "\n"
      "boundary 0 0 100 0 100 80 0 80   # walls\n"
      "polygon 10 10 20 10 20 20 10 20\n"
      "hole 12 12 12 18 18 18\n"
      "hole 15 15 16 15 16 16\n"
      "polyline 30 30 40 30 40 45\n"
      "segment 50 50 60.5 50\n"
      "point -1e1 +3\n"
      "circle 70 20 5\n"
      "circle 70 60 5 12\n"
      "\t rect 1 2 3 4\r\n";
  Scene s;
  ASSERT_TRUE(read(text, s).ok()) << read(text, s).to_string();
  const auto& p = s.primitives();
  ASSERT_EQ(p.size(), 10u);
  EXPECT_EQ(p[0].kind, Kind::boundary);
  EXPECT_EQ(p[0].line, 4u);
  EXPECT_EQ(p[2].kind, Kind::hole);
  EXPECT_EQ(p[6].kind, Kind::point);
  EXPECT_EQ(std::vector<double>(s.values(p[6]).begin(), s.values(p[6]).end()), (std::vector<double>{-10, 3}));
  EXPECT_EQ(s.values(p[5])[2], 60.5);
  EXPECT_EQ(s.values(p[7])[3], 32) << "circle default n";
  EXPECT_EQ(s.values(p[8])[3], 12);
  EXPECT_EQ(p[9].kind, Kind::rect);
  EXPECT_EQ(s.values(p[9])[3], 4) << "CR before LF is whitespace";
}

TEST(PriReader, LinesStraddlingChunksReadTheSameAsInMemory) {
  Scene expected;
  const Scene city = test::generated(test::config(gen::Family::city, 200, 3));
  std::string text = "pri 1\n# comment\n";
  for (const Primitive& p : city.primitives()) {
    text += std::string(kind_name(p.kind));
    for (double v : city.values(p)) text += " " + std::to_string(static_cast<long long>(v));
    text += "\n";
  }
  text += "polyline";  // a long last line without a newline
  for (int i = 0; i < 5000; ++i) text += " " + std::to_string(i) + " " + std::to_string(i % 7);
  ASSERT_TRUE(read(text, expected).ok());
  test::TempDir dir;
  const std::string path = dir.write("c.pri", text);
  for (std::size_t chunk : {16u, 17u, 100u, 4096u}) {
    Scene got;
    PriReadOptions o;
    o.chunk_bytes = chunk;
    const Status st = read_pri_file(path, got, o);
    ASSERT_TRUE(st.ok()) << st.to_string();
    EXPECT_TRUE(got == expected) << "chunk " << chunk;
    EXPECT_EQ(got.primitives().back().line, expected.primitives().back().line);
  }
}

// One test per class of bad input (issue 2): each names line, column, what was
// found and what was expected.
TEST(PriReaderErrors, UnknownKeyword) {
  const Status s = fails("pri 1\npolygn 0 0 1 0 1 1\n");
  expect_at(s, 2, 1, "found 'polygn' where a keyword was expected");
  EXPECT_NE(s.message().find("boundary, polygon, hole"), std::string::npos);
  expect_at(fails("  12 3\n"), 1, 3, "found '12' where a keyword was expected");
}

TEST(PriReaderErrors, OddNumberOfCoordinates) {
  expect_at(fails("polygon 0 0 1 0 1 1 7\n"), 1, 21, "polygon takes x y pairs; found 7 numbers (an odd count)");
}

TEST(PriReaderErrors, TooFewVertices) {
  expect_at(fails("\n\npolygon 0 0 1 0\n"), 3, 1, "polygon needs at least 3 vertices; found 2 vertices");
  expect_at(fails("polyline 5 5\n"), 1, 1, "polyline needs at least 2 vertices; found 1 vertex");
  expect_at(fails("segment 1 2 3\n"), 1, 1, "segment takes exactly 4 numbers");
  expect_at(fails("point 1 2 3\n"), 1, 11, "point takes exactly 2 numbers (x y); found 3 numbers");
}

TEST(PriReaderErrors, NanInfAndUnparsableNumbers) {
  expect_at(fails("point nan 0\n"), 1, 7, "found 'nan': NaN and infinity are not allowed");
  expect_at(fails("point 0 -inf\n"), 1, 9, "found '-inf': NaN and infinity are not allowed");
  expect_at(fails("point 0 1e999\n"), 1, 9, "too large for a double");
  expect_at(fails("point 0 -1e400\n"), 1, 9, "too large for a double");
  // Too small is a number: the nearest double (0 here), as every parser reads it.
  Scene tiny;
  ASSERT_TRUE(read("point 1e-400 -1e-330\n", tiny).ok());
  ASSERT_EQ(tiny.primitives().size(), 1u);
  EXPECT_EQ(tiny.values(tiny.primitives()[0])[0], 0.0);
  EXPECT_LE(std::abs(tiny.values(tiny.primitives()[0])[1]), 1e-320);
  expect_at(fails("rect 0 0 1.2.3 4\n"), 1, 10, "found '1.2.3' where a number was expected");
  expect_at(fails("segment 0 0 0x10 1\n"), 1, 13, "found '0x10' where a number was expected");
  expect_at(fails("point 3,4 5\n"), 1, 7, "found '3,4'");
}

TEST(PriReaderErrors, HoleWithoutPolygon) {
  expect_at(fails("hole 0 0 1 0 1 1\n"), 1, 1, "hole without a polygon");
  const Status s = fails("polygon 0 0 9 0 9 9\nsegment 0 0 1 1\nhole 1 1 2 1 2 2\n");
  expect_at(s, 3, 1, "hole without a polygon");
  EXPECT_NE(s.message().find("(line 2) is a segment"), std::string::npos) << s.message();
}

TEST(PriReaderErrors, SecondBoundary) {
  const Status s = fails("boundary 0 0 9 0 9 9\n# again\nboundary 0 0 8 0 8 8\n");
  expect_at(s, 3, 1, "a second boundary");
  EXPECT_NE(s.message().find("line 1"), std::string::npos) << s.message();
}

TEST(PriReaderErrors, ValuesBeyondTheRepresentableGrid) {
  PriReadOptions o;
  o.grid = 0.001;
  expect_at(fails("point 0 0\nsegment 0 0 3000000 1\n", o), 2, 13, "beyond the representable grid");
  expect_at(fails("point 5e15 0\n"), 1, 7, "beyond the representable range of +-2^52");
  Scene ok;
  EXPECT_TRUE(read("segment 0 0 2000000 1\n", ok, o).ok());
}

TEST(PriReaderErrors, BadValuesOfValidShape) {
  expect_at(fails("circle 0 0 0\n"), 1, 12, "circle radius must be > 0");
  expect_at(fails("circle 0 0 1 2\n"), 1, 14, "vertex count n must be an integer from 3");
  expect_at(fails("rect 0 0 -1 1\n"), 1, 10, "rect needs xmin < xmax");
  expect_at(fails("pri 2\n"), 1, 5, "unsupported format version 2");
  expect_at(fails("point 0 0\npri 1\n"), 2, 1, "the 'pri' header must come before every primitive");
}

TEST(PriReaderErrors, NonPrintableBytesAreShownEscaped) {
  const Status s = fails(std::string("po\x01ygon 0 0 1 0 1 1\n"));
  EXPECT_NE(s.message().find("po\\x01ygon"), std::string::npos) << s.message();
}

TEST(PriReaderErrors, NothingReachesTheSinkAfterTheError) {
  Scene s;
  EXPECT_FALSE(read("point 0 0\npoint 1\npoint 2 2\n", s).ok());
  EXPECT_EQ(s.primitives().size(), 1u);
}

TEST(PriReaderFiles, MissingFileAndDirectory) {
  Scene s;
  Status st = read_pri_file("/nonexistent/x.pri", s);
  EXPECT_EQ(st.code(), StatusCode::bad_input);
  EXPECT_NE(st.message().find("cannot open"), std::string::npos);
  EXPECT_EQ(st.where().file, "/nonexistent/x.pri");
  test::TempDir dir;
  st = read_pri_file(dir.file(""), s);
  EXPECT_NE(st.message().find("is a directory"), std::string::npos) << st.to_string();
}

}  // namespace
}  // namespace tecm
