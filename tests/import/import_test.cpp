// The importers (import/): OBJ meshes and GIS vector data become the scenes
// worked out here by hand (free areas computed from the corners), and the ECM
// of an imported scene equals the ECM of the same geometry written as .pri.
#include "tiled_ecm/import/scene_input.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "tests/test_util.h"
#include "tiled_ecm/import/free_region.h"
#include "tiled_ecm/src/check/diff.h"
#include "tiled_ecm/src/pipeline/ecm_file.h"
#include "tiled_ecm/src/pipeline/pipeline.h"

namespace tecm {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    char name[] = "/tmp/tecm_import_XXXXXX";
    path_ = ::mkdtemp(name);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name, const std::string& text) const {
    const std::string p = path_ + "/" + name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

Status import_text(const std::string& name, const std::string& text, Scene& out, const ImportOptions& o = {},
                   ImportReport* report = nullptr) {
  const TempDir dir;
  return read_scene_file(dir.file(name, text), out, o, report);
}

Scene imported(const std::string& name, const std::string& text, const ImportOptions& o = {}) {
  Scene s;
  const Status st = import_text(name, text, s, o);
  EXPECT_TRUE(st.ok()) << st.to_string();
  return s;
}

double ring_area(std::span<const double> v) {
  double a = 0;
  const std::size_t n = v.size() / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    a += v[2 * i] * v[2 * j + 1] - v[2 * j] * v[2 * i + 1];
  }
  return std::abs(a) / 2;
}

/// The free area of a scene as the importers emit it: the boundary, less the
/// box obstacle, plus its holes, less the islands.
double free_area(const Scene& s) {
  double area = 0;
  for (const Primitive& p : s.primitives()) {
    const double a = ring_area(s.values(p));
    if (p.kind == Kind::boundary || p.kind == Kind::hole) area += a;
    if (p.kind == Kind::polygon) area -= a;
  }
  return area;
}

std::vector<std::array<double, 4>> segments(const Scene& s) {
  std::vector<std::array<double, 4>> out;
  for (const Primitive& p : s.primitives())
    if (p.kind == Kind::segment) {
      const auto v = s.values(p);
      out.push_back({v[0], v[1], v[2], v[3]});
    }
  return out;
}

EcmFile built(const Scene& scene) {
  BuildOptions options;
  BuildResult result;
  const Status s = build(scene, options, result);
  EXPECT_TRUE(s.ok()) << s.to_string();
  return ecm_file(std::move(result));
}

void expect_same_ecm(const Scene& a, const Scene& b) {
  const EcmFile fa = built(a), fb = built(b);
  const DiffReport d = diff_ecms(fa, fb, 1e-12, "imported", "pri");
  EXPECT_TRUE(d.same()) << d.count << " differences; first: " << (d.first.empty() ? "" : d.first.front());
  EXPECT_EQ(fa.ecm.vertices.size(), fb.ecm.vertices.size());
  EXPECT_GT(fa.ecm.vertices.size(), 0u);
}

// A 10 x 10 floor (y up: the plane point of (x, y, z) is (x, -z)) and a
// 2 x 2 pillar on it from (4, 4) to (6, 6), 3 high.
constexpr const char* kFloor = "v 0 0 0\nv 10 0 0\nv 10 0 -10\nv 0 0 -10\nvn 0 1 0\nf 1//1 2//1 3//1 4//1\n";
constexpr const char* kPillar =
    "v 4 0 -4\nv 6 0 -4\nv 6 0 -6\nv 4 0 -6\nv 4 3 -4\nv 6 3 -4\nv 6 3 -6\nv 4 3 -6\n"
    "f 5 6 10 9\nf 6 7 11 10\nf 7 8 12 11\nf 8 5 9 12\nf 9 10 11 12\n";

TEST(ChainRings, SquaresTouchingAtACornerStayTwoRings) {
  // [0,1]^2 and [1,2]^2, both counter-clockwise, share the vertex (1, 1).
  const std::vector<DirectedEdge> b = {{{0, 0}, {1, 0}}, {{1, 0}, {1, 1}}, {{1, 1}, {0, 1}}, {{0, 1}, {0, 0}},
                                       {{1, 1}, {2, 1}}, {{2, 1}, {2, 2}}, {{2, 2}, {1, 2}}, {{1, 2}, {1, 1}}};
  const auto rings = chain_rings(b);
  ASSERT_EQ(rings.size(), 2u);
  for (const auto& r : rings) {
    EXPECT_EQ(r.size(), 4u);
    EXPECT_EQ(twice_signed_area(r), 2);
  }
}

TEST(Obj, APillarOnAFloorIsFourWallsAroundIt) {
  ImportReport report;
  Scene s;
  const Status st = import_text("pillar.obj", std::string(kFloor) + kPillar, s, {}, &report);
  ASSERT_TRUE(st.ok()) << st.to_string();
  EXPECT_EQ(report.faces, 6u);
  EXPECT_EQ(report.walkable, 2u);  // the floor and the pillar's top
  EXPECT_EQ(report.steep, 4u);
  EXPECT_DOUBLE_EQ(free_area(s), 100);
  const auto walls = segments(s);
  ASSERT_EQ(walls.size(), 4u);
  for (const auto& w : walls) {  // each on the pillar's outline
    const bool vertical = w[0] == w[2] && (w[0] == 4 || w[0] == 6);
    const bool horizontal = w[1] == w[3] && (w[1] == 4 || w[1] == 6);
    EXPECT_TRUE(vertical || horizontal) << w[0] << " " << w[1] << " " << w[2] << " " << w[3];
  }
  // The floor around the pillar and the top of it: two components.
  EXPECT_EQ(built(s).ecm.components.size(), 2u);
}

TEST(Obj, ARampSteeperThanTheSlopeIsObstacleAndAGentleOneIsFloor) {
  // A ramp over [4, 6] x [4, 5] rising along the plane's y: 5 high (79 degrees), or 0.5 (27 degrees).
  auto mesh = [](double rise) {
    return std::string(kFloor) + "v 4 0 -4\nv 6 0 -4\nv 6 " + std::to_string(rise) + " -5\nv 4 " +
           std::to_string(rise) + " -5\nf 5 6 7 8\n";
  };
  EXPECT_DOUBLE_EQ(free_area(imported("ramp.obj", mesh(5))), 98);
  EXPECT_DOUBLE_EQ(free_area(imported("ramp.obj", mesh(0.5))), 100);
  ImportOptions steep;
  steep.max_slope = 80;
  EXPECT_DOUBLE_EQ(free_area(imported("ramp.obj", mesh(5), steep)), 100);
}

TEST(Obj, TwoFloorsAndABandThatChoosesOne) {
  // Ground 10 x 10 at height 0, a 10 x 4 gallery at height 5 beside it.
  const std::string mesh = std::string(kFloor) + "v 20 5 0\nv 30 5 0\nv 30 5 -4\nv 20 5 -4\nf 5 6 7 8\n";
  EXPECT_DOUBLE_EQ(free_area(imported("two.obj", mesh)), 140);
  ImportOptions ground, gallery;
  ground.band = gallery.band = true;
  ground.floor0 = -1;
  ground.floor1 = 1;
  gallery.floor0 = 4;
  gallery.floor1 = 6;
  const Scene g = imported("two.obj", mesh, ground);
  EXPECT_DOUBLE_EQ(free_area(g), 100);
  EXPECT_EQ(g.bbox().xmax, 10);
  const Scene h = imported("two.obj", mesh, gallery);
  EXPECT_DOUBLE_EQ(free_area(h), 40);
  EXPECT_EQ(h.bbox().xmin, 20);
}

TEST(Obj, InvertedWindingIsRefusedWithTheWayOutAndTwoSidedTakesIt) {
  // Wound clockwise seen from above, its vertex normals up.
  const std::string mesh = "v 0 0 0\nv 10 0 0\nv 10 0 -10\nv 0 0 -10\nvn 0 1 0\nf 4//1 3//1 2//1 1//1\n";
  Scene s;
  const Status st = import_text("inv.obj", mesh, s);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.exit_code(), 2);
  EXPECT_NE(st.message().find("wind against their vertex normals"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("--two-sided"), std::string::npos) << st.message();
  ImportOptions two;
  two.two_sided = true;
  EXPECT_DOUBLE_EQ(free_area(imported("inv.obj", mesh, two)), 100);
}

TEST(Obj, NGonFacesNonConvexToo) {
  // An L of area 7 as one 6-gon, and a hexagon of side 2 beside it.
  const double r3 = std::sqrt(3.0);
  std::string mesh = "v 0 0 0\nv 4 0 0\nv 4 0 -1\nv 1 0 -1\nv 1 0 -4\nv 0 0 -4\nf 1 2 3 4 5 6\n";
  for (int k = 0; k < 6; ++k)
    mesh += "v " + std::to_string(10 + 2 * std::cos(k * M_PI / 3)) + " 0 " +
            std::to_string(-(2 + 2 * std::sin(k * M_PI / 3))) + "\n";
  mesh += "f 7 8 9 10 11 12\n";
  ImportReport report;
  Scene s;
  ASSERT_TRUE(import_text("ngon.obj", mesh, s, {}, &report).ok());
  EXPECT_EQ(report.triangles, 8u);
  // The hexagon's corners are written to 6 decimals: its area to 2e-5.
  EXPECT_NEAR(free_area(s), 7 + 6 * r3, 2e-5);
}

TEST(Obj, NegativeIndicesAndMissingNormalsGiveTheSameScene) {
  const std::string relative =
      "v 0 0 0\nv 10 0 0\nv 10 0 -10\nv 0 0 -10\nf -4 -3 -2 -1\n"
      "v 4 0 -4\nv 6 0 -4\nv 6 0 -6\nv 4 0 -6\nv 4 3 -4\nv 6 3 -4\nv 6 3 -6\nv 4 3 -6\n"
      "f -8 -7 -3 -4\nf -7 -6 -2 -3\nf -6 -5 -1 -2\nf -5 -8 -4 -1\nf -4 -3 -2 -1\n";
  const Scene a = imported("abs.obj", std::string(kFloor) + kPillar);
  const Scene b = imported("rel.obj", relative);
  EXPECT_TRUE(a == b);
  // With texture coordinates and normals on every corner (v/vt/vn): the same.
  const std::string full =
      "v 0 0 0\nv 10 0 0\nv 10 0 -10\nv 0 0 -10\nvt 0 0\nvn 0 1 0\nf 1/1/1 2/1/1 3/1/1 4/1/1\n"
      "v 4 0 -4\nv 6 0 -4\nv 6 0 -6\nv 4 0 -6\nv 4 3 -4\nv 6 3 -4\nv 6 3 -6\nv 4 3 -6\n"
      "f 5/1 6/1 10/1 9/1\nf 6 7 11 10\nf 7 8 12 11\nf 8 5 9 12\no top\nusemtl stone\nf 9//1 10//1 11//1 12//1\n";
  EXPECT_TRUE(imported("full.obj", full) == a);
}

TEST(Obj, BadInputNamesTheLine) {
  struct Case {
    std::string text, expect;
    std::uint64_t line;
  };
  const Case cases[] = {
      {"v 0 0 0\nv 1 0 0\nv 1 0 -1\nf 1 2 9\n", "vertex index 9 is out of range: 3", 4},
      {"v 0 0 0\nv 1 x 0\n", "'x' is not a finite number", 2},
      {"v 0 0 0\nv 1 0 0\n\nf 1 2\n", "2 corner(s), expected at least 3", 4},
      {"v 0 0 0\nv 1 0 0\nv 1 0 -1\nf 1 0 2\n", "index '0' is not a nonzero whole number", 4},
      {"v 0 0 0\nv 1 0 0\nv 1 0 -1\nf 1 2 -4\n", "vertex index -4 is out of range", 4},
      {"v 0 0 0\nv 1 0 0\nv 1 0 -1\nvn 0 1 0\nf 1//1 2//2 3//1\n", "normal index 2 is out of range", 5},
      {"v 1e400 0 0\n", "not a finite number", 1},
      {"# nothing\nv 0 0 0\n", "no faces", 0},
      {"v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n", "no walkable face", 0},  // a vertical wall alone
  };
  for (const Case& c : cases) {
    Scene s;
    const Status st = import_text("bad.obj", c.text, s);
    ASSERT_FALSE(st.ok()) << c.text;
    EXPECT_EQ(st.exit_code(), 2) << c.text;
    EXPECT_NE(st.message().find(c.expect), std::string::npos) << st.to_string();
    EXPECT_EQ(st.where().line, c.line) << st.to_string();
    EXPECT_NE(st.where().file.find("bad.obj"), std::string::npos);
  }
}

TEST(Obj, FarAwayStepFacesAreClippedAndFarCoordinatesRefused) {
  // A wall and a steep slab a billion units away change nothing on the floor
  // (and snapping them to the floor's fine grid must not overflow).
  const std::string far =
      "v 1e9 0 0\nv 2e9 0 0\nv 2e9 5 0\nv 1e9 5 0\nf 13 14 15 16\n"  // a vertical wall
      "v -1e9 0 1e9\nv 10 0 -5\nv 10 50 -5.5\nf 17 18 19\n";         // a steep sliver reaching the floor
  const Scene near = imported("near.obj", std::string(kFloor) + kPillar);
  const Scene with = imported("far.obj", std::string(kFloor) + kPillar + far);
  EXPECT_DOUBLE_EQ(free_area(near), 100);
  // The sliver, half a unit wide, crosses the floor from (10, 5) down to y = 0.
  EXPECT_GT(free_area(with), 96);
  EXPECT_LT(free_area(with), 99);
  EXPECT_EQ(segments(with).size(), segments(near).size());  // the far wall is gone
  Scene s;
  const Status st = import_text("huge.obj", std::string(kFloor) + "v 1e20 0 0\n", s);
  EXPECT_EQ(st.exit_code(), 2);
  EXPECT_NE(st.message().find("beyond 2^52"), std::string::npos) << st.to_string();
  EXPECT_EQ(st.where().line, 7u);
}

/// Random rectangles in a W x H room, as .pri and as an extruded OBJ level:
/// the floor is the room's cells outside every rectangle, each rectangle a
/// prism of walls and a top at height 3.
struct Extruded {
  std::string pri, obj;
};

Extruded extruded_scene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int w = 40, h = 30;
  std::vector<std::array<int, 4>> rects;
  std::uniform_int_distribution<int> x(1, w - 8), y(1, h - 8), side(1, 7);
  for (int i = 0; i < 6; ++i) {
    const int x0 = x(rng), y0 = y(rng);
    rects.push_back({x0, y0, x0 + side(rng), y0 + side(rng)});
  }
  Extruded e;
  e.pri = "pri 1\nboundary 0 0 40 0 40 30 0 30\n";
  for (const auto& r : rects)
    e.pri += "rect " + std::to_string(r[0]) + " " + std::to_string(r[1]) + " " + std::to_string(r[2]) + " " +
             std::to_string(r[3]) + "\n";
  std::vector<int> xs{0, w}, ys{0, h};
  for (const auto& r : rects) {
    xs.insert(xs.end(), {r[0], r[2]});
    ys.insert(ys.end(), {r[1], r[3]});
  }
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  std::sort(ys.begin(), ys.end());
  ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
  int n = 0;
  auto vertex = [&](double px, double height, double py) {
    e.obj += "v " + std::to_string(px) + " " + std::to_string(height) + " " + std::to_string(-py) + "\n";
    return ++n;
  };
  auto face = [&](std::initializer_list<int> ids) {
    e.obj += "f";
    for (int id : ids) e.obj += " " + std::to_string(id);
    e.obj += "\n";
  };
  for (std::size_t i = 0; i + 1 < xs.size(); ++i)
    for (std::size_t j = 0; j + 1 < ys.size(); ++j) {
      const double cx = (xs[i] + xs[i + 1]) / 2.0, cy = (ys[j] + ys[j + 1]) / 2.0;
      bool covered = false;
      for (const auto& r : rects) covered = covered || (r[0] < cx && cx < r[2] && r[1] < cy && cy < r[3]);
      if (covered) continue;
      // Two triangles per cell, counter-clockwise seen from above.
      const int a = vertex(xs[i], 0, ys[j]), b = vertex(xs[i + 1], 0, ys[j]), c = vertex(xs[i + 1], 0, ys[j + 1]),
                d = vertex(xs[i], 0, ys[j + 1]);
      face({a, b, c});
      face({a, c, d});
    }
  for (const auto& r : rects) {
    const double px[4] = {double(r[0]), double(r[2]), double(r[2]), double(r[0])};
    const double py[4] = {double(r[1]), double(r[1]), double(r[3]), double(r[3])};
    int lo[4], hi[4];
    for (int k = 0; k < 4; ++k) {
      lo[k] = vertex(px[k], 0, py[k]);
      hi[k] = vertex(px[k], 3, py[k]);
    }
    for (int k = 0; k < 4; ++k) face({lo[k], lo[(k + 1) % 4], hi[(k + 1) % 4], hi[k]});
    face({hi[0], hi[1], hi[2], hi[3]});
  }
  return e;
}

TEST(Obj, TheEcmOfAnExtrudedPriSceneIsTheEcmOfThePri) {
  ImportOptions ground;  // the tops at height 3 are another floor
  ground.band = true;
  ground.floor0 = -0.5;
  ground.floor1 = 0.5;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Extruded e = extruded_scene(seed);
    expect_same_ecm(imported("level.obj", e.obj, ground), test::parsed(e.pri));
  }
}

// Two buildings (one with a courtyard), a pair of kiosks as one
// multipolygon, a fence and a tree, in a 40 x 30 boundary given as a polygon
// layer of its own... written as GeoJSON and as .pri.
constexpr const char* kGeoJson = R"({"type": "FeatureCollection", "features": [
 {"type": "Feature", "id": 7, "properties": {"kind": "building"}, "geometry": {"type": "Polygon",
  "coordinates": [[[2, 2], [14, 2], [14, 12], [2, 12], [2, 2]], [[5, 5], [5, 9], [10, 9], [10, 5], [5, 5]]]}},
 {"type": "Feature", "id": 8, "properties": {"kind": "building"}, "geometry": {"type": "Polygon",
  "coordinates": [[[20, 3], [26, 3], [23, 9], [20, 3]]]}},
 {"type": "Feature", "id": 9, "properties": {"kind": "kiosk"}, "geometry": {"type": "MultiPolygon",
  "coordinates": [[[[30, 20], [32, 20], [32, 22], [30, 22], [30, 20]]], [[[34, 20], [36, 20], [36, 22], [34, 22],
  [34, 20]]]]}},
 {"type": "Feature", "id": 10, "properties": {"kind": "fence"}, "geometry": {"type": "LineString",
  "coordinates": [[4, 18], [16, 18], [16, 25]]}},
 {"type": "Feature", "id": 11, "properties": {"kind": "tree"}, "geometry": {"type": "Point", "coordinates": [25, 15]}}
]})";
constexpr const char* kGeoPri =
    "pri 1\npolygon 2 2 14 2 14 12 2 12\nhole 5 5 5 9 10 9 10 5\npolygon 20 3 26 3 23 9\n"
    "polygon 30 20 32 20 32 22 30 22\npolygon 34 20 36 20 36 22 34 22\npolyline 4 18 16 18 16 25\npoint 25 15\n";

TEST(Ogr, AGeoJsonIsTheSameScene) {
  ImportReport report;
  Scene s;
  ASSERT_TRUE(import_text("map.geojson", kGeoJson, s, {}, &report).ok());
  EXPECT_EQ(report.features, 5u);
  EXPECT_EQ(report.polygons, 4u);
  EXPECT_EQ(report.lines, 1u);
  EXPECT_EQ(report.points, 1u);
  EXPECT_TRUE(s == test::parsed(kGeoPri));
  expect_same_ecm(s, test::parsed(kGeoPri));
  // --where keeps the buildings only; --scale multiplies every coordinate.
  ImportOptions where;
  where.where = "kind = 'building'";
  EXPECT_EQ(imported("map.geojson", kGeoJson, where).counts().of(Kind::polygon), 2u);
  ImportOptions scaled;
  scaled.scale = 0.5;
  EXPECT_EQ(imported("map.geojson", kGeoJson, scaled).bbox().xmax, 18);
}

TEST(Ogr, AShapefileWrittenByOgr2ogrIsTheSameScene) {
  const TempDir dir;
  const std::string in = dir.file("map.geojson", kGeoJson);
  const std::string shp = dir.path() + "/buildings.shp";
  const std::string cmd =
      "ogr2ogr -q -f 'ESRI Shapefile' -where \"kind = 'building'\" -nlt POLYGON " + shp + " " + in + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  Scene s;
  const Status st = read_scene_file(shp, s, {});
  ASSERT_TRUE(st.ok()) << st.to_string();
  expect_same_ecm(s, test::parsed("pri 1\npolygon 2 2 14 2 14 12 2 12\nhole 5 5 5 9 10 9 10 5\n"
                                  "polygon 20 3 26 3 23 9\n"));
  // The hash of a Shapefile covers its sidecars: another attribute table, another hash.
  std::string before, after;
  ASSERT_TRUE(scene_hash(shp, before).ok());
  std::ofstream(dir.path() + "/buildings.dbf", std::ios::app) << "x";
  ASSERT_TRUE(scene_hash(shp, after).ok());
  EXPECT_NE(before, after);
}

TEST(Ogr, FreeSpacePolygonsAreTheWalkableArea) {
  // Two overlapping rooms and a corridor with a pillar (a hole of the free area).
  const std::string free = R"({"type": "FeatureCollection", "features": [
   {"type": "Feature", "id": 1, "properties": {}, "geometry": {"type": "Polygon",
    "coordinates": [[[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]]}},
   {"type": "Feature", "id": 2, "properties": {}, "geometry": {"type": "Polygon",
    "coordinates": [[[5, 5], [15, 5], [15, 15], [5, 15], [5, 5]]]}},
   {"type": "Feature", "id": 3, "properties": {}, "geometry": {"type": "Polygon",
    "coordinates": [[[15, 8], [30, 8], [30, 12], [15, 12], [15, 8]], [[20, 9], [21, 9], [21, 10], [20, 10], [20, 9]]]}},
   {"type": "Feature", "id": 4, "properties": {}, "geometry": {"type": "Point", "coordinates": [2, 2]}}]})";
  ImportOptions o;
  o.free_space = true;
  ImportReport report;
  Scene s;
  const Status st = import_text("rooms.geojson", free, s, o, &report);
  ASSERT_TRUE(st.ok()) << st.to_string();
  EXPECT_DOUBLE_EQ(free_area(s), 100 + 100 - 25 + 60 - 1);
  EXPECT_EQ(report.free_components, 1u);
  EXPECT_EQ(report.islands, 1u);
  EXPECT_EQ(s.counts().of(Kind::point), 1u);
  EXPECT_EQ(built(s).ecm.components.size(), 1u);
}

TEST(Ogr, BadInputNamesTheFileLayerOrFeature) {
  Scene s;
  Status st = import_text("junk.geojson", "this is not json", s);
  EXPECT_EQ(st.exit_code(), 2);
  EXPECT_NE(st.where().file.find("junk.geojson"), std::string::npos) << st.to_string();
  ImportOptions layer;
  layer.layers = {"roads"};
  st = import_text("map.geojson", kGeoJson, s, layer);
  EXPECT_EQ(st.exit_code(), 2);
  EXPECT_NE(st.message().find("--layer roads: no such layer"), std::string::npos) << st.to_string();
  ImportOptions where;
  where.where = "kind = ";
  st = import_text("map.geojson", kGeoJson, s, where);
  EXPECT_EQ(st.exit_code(), 2);
  EXPECT_NE(st.message().find("not a valid OGR attribute filter"), std::string::npos) << st.to_string();
  ImportOptions huge;
  huge.scale = 1e300;
  st = import_text("map.geojson", kGeoJson, s, huge);
  EXPECT_EQ(st.exit_code(), 2);
  EXPECT_NE(st.message().find("feature 7"), std::string::npos) << st.to_string();
  const std::string empty = R"({"type": "FeatureCollection", "features": []})";
  st = import_text("empty.geojson", empty, s);
  EXPECT_EQ(st.exit_code(), 2);
  EXPECT_NE(st.message().find("no geometry"), std::string::npos) << st.to_string();
}

TEST(SceneHash, ChangesWithAnyByteAndOnlyThen) {
  const TempDir dir;
  const std::string a = dir.file("a.pri", "pri 1\nrect 0 0 1 1\n"), b = dir.file("b.pri", "pri 1\nrect 0 0 1 1\n"),
                    c = dir.file("c.pri", "pri 1\nrect 0 0 1 2\n");
  std::string ha, hb, hc;
  ASSERT_TRUE(scene_hash(a, ha).ok());
  ASSERT_TRUE(scene_hash(b, hb).ok());
  ASSERT_TRUE(scene_hash(c, hc).ok());
  EXPECT_EQ(ha, hb);
  EXPECT_NE(ha, hc);
  EXPECT_EQ(ha.rfind("xxh3-128:", 0), 0u);
  EXPECT_EQ(ha.size(), 9u + 32u);
  EXPECT_EQ(scene_hash(dir.path() + "/missing.pri", ha).exit_code(), 1);
}

TEST(SceneFormat, ByExtension) {
  EXPECT_EQ(scene_format("a/b.PRI"), SceneFormat::pri);
  EXPECT_EQ(scene_format("level.OBJ"), SceneFormat::obj);
  EXPECT_EQ(scene_format("map.geojson"), SceneFormat::ogr);
  EXPECT_EQ(scene_format("roads.shp"), SceneFormat::ogr);
  EXPECT_EQ(scene_format("-"), SceneFormat::pri);
  EXPECT_EQ(scene_format("dir.obj/scene"), SceneFormat::pri);
  EXPECT_TRUE(is_scene_file("x.gpkg"));
  EXPECT_FALSE(is_scene_file("x.ecm.h5"));
  EXPECT_FALSE(is_scene_file("x.dbf"));
}

}  // namespace
}  // namespace tecm
