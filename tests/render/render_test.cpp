// render: decode the written PNG and look at pixels whose colour follows from
// the scene's geometry alone (an obstacle's inside, the outside of the
// boundary, a parabola's apex computed by hand), plus what the ECM file says
// (its vertices).
#include "tiled_ecm/src/render/render.h"

#include <cairo.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/pipeline/ecm_file.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

struct Pixel {
  int r = 0, g = 0, b = 0;
};

class Image {
 public:
  explicit Image(const std::string& path) : s_(cairo_image_surface_create_from_png(path.c_str())) {}
  ~Image() { cairo_surface_destroy(s_); }
  bool ok() const { return cairo_surface_status(s_) == CAIRO_STATUS_SUCCESS; }
  int width() const { return cairo_image_surface_get_width(s_); }
  int height() const { return cairo_image_surface_get_height(s_); }
  Pixel at(int x, int y) const {
    cairo_surface_flush(s_);
    const unsigned char* row = cairo_image_surface_get_data(s_) + y * cairo_image_surface_get_stride(s_);
    std::uint32_t v;
    std::memcpy(&v, row + 4 * x, 4);
    return {static_cast<int>((v >> 16) & 255), static_cast<int>((v >> 8) & 255), static_cast<int>(v & 255)};
  }
  /// The pixel that shows world point (x, y).
  Pixel world(const RenderReport& r, double x, double y) const {
    return at(static_cast<int>(std::floor((x - r.view[0]) * r.scale)), static_cast<int>(std::floor((r.view[3] - y) * r.scale)));
  }

 private:
  cairo_surface_t* s_;
};

/// Hue in degrees; mixing a colour with white (antialiasing) keeps its hue.
double hue(const Pixel& p) {
  const double r = p.r, g = p.g, b = p.b, mx = std::max({r, g, b}), mn = std::min({r, g, b});
  if (mx - mn < 1) return -1;
  double h = mx == r ? (g - b) / (mx - mn) : mx == g ? 2 + (b - r) / (mx - mn) : 4 + (r - g) / (mx - mn);
  h *= 60;
  return h < 0 ? h + 360 : h;
}

bool white(const Pixel& p) { return p.r > 245 && p.g > 245 && p.b > 245; }
bool obstacle(const Pixel& p) { return std::abs(p.r - p.g) < 8 && p.r > 70 && p.r < 115 && p.b > p.r; }
bool edge(const Pixel& p) { return p.b > 120 && p.b > p.r + 60; }
bool vertex_mark(const Pixel& p) { return p.r > 150 && p.r > p.b + 80 && p.g < 100; }

std::string built(test::TempDir& dir, const std::string& pri, double tile = 0) {
  BuildResult r;
  BuildOptions o;
  o.tile = tile;
  const Status s = build(test::parsed(pri), o, r);
  EXPECT_TRUE(s.ok()) << s.to_string();
  const EcmFile f = ecm_file(std::move(r), {"scene.pri", "boost", tile});
  const std::string path = dir.file("scene.ecm.h5");
  EXPECT_TRUE(write_ecm_h5(path, f).ok());
  return path;
}

// A point obstacle at (50, 60) over the boundary's bottom edge y = 20: their
// bisector is the parabola y = (x - 50)^2 / 80 + 40, from where it meets the
// corner bisectors y - 20 = x and y - 20 = 100 - x, at x = 90 -/+ sqrt(4000).
constexpr const char* kParabolaScene = "boundary 0 20 100 20 100 100 0 100\npoint 50 60\nrect 44 85 56 95\n";

RenderReport rendered(const std::string& file, const std::string& out, RenderOptions o) {
  o.output = out;
  RenderReport r;
  const Status s = render_ecm(file, o, &r);
  EXPECT_TRUE(s.ok()) << s.to_string();
  return r;
}

TEST(Render, ObstaclesFreeSpaceAndTheParabolaNotItsChord) {
  test::TempDir dir;
  const std::string file = built(dir, kParabolaScene);
  RenderOptions o;
  o.width = 600;
  o.has_view = true;
  const double view[4] = {-10, 10, 110, 110};
  std::copy(view, view + 4, o.view);
  o.markers = RenderOptions::Markers::off;
  const RenderReport r = rendered(file, dir.file("a.png"), o);
  EXPECT_EQ(r.width, 600);
  EXPECT_EQ(r.height, 500);
  EXPECT_DOUBLE_EQ(r.scale, 5);
  const Image img(dir.file("a.png"));
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img.width(), 600);
  EXPECT_EQ(img.height(), 500);
  EXPECT_TRUE(obstacle(img.world(r, 50, 90))) << "inside the rect";
  EXPECT_TRUE(obstacle(img.world(r, -5, 50))) << "outside the boundary";
  EXPECT_TRUE(obstacle(img.world(r, 50, 15))) << "below the boundary";
  EXPECT_TRUE(white(img.world(r, 15, 60))) << "free space away from the ECM";
  // The parabola's apex and a point on its flank are drawn ...
  EXPECT_TRUE(edge(img.world(r, 50, 40)));
  EXPECT_TRUE(edge(img.world(r, 40, 100.0 / 80 + 40)));
  // ... and the chord between its ends, 6.75 units above the apex, is not.
  const double end_x = 90 - std::sqrt(4000.0), end_y = end_x + 20;
  EXPECT_TRUE(white(img.world(r, 50, end_y))) << "a straight chord was drawn";
  EXPECT_TRUE(white(img.world(r, 50, 43.4))) << "between apex and chord";
  // Every ECM vertex in the view is on a drawn edge.
  EcmFile f;
  ASSERT_TRUE(read_ecm_h5(file, f).ok());
  ASSERT_GT(f.ecm.vertices.size(), 4u);
  for (const EcmVertex& v : f.ecm.vertices) EXPECT_TRUE(edge(img.world(r, v.x, v.y))) << v.x << " " << v.y;
  EXPECT_EQ(r.vertices, f.ecm.vertices.size());
  EXPECT_EQ(r.edges, f.ecm.edges.size());
  EXPECT_FALSE(r.markers);
}

TEST(Render, MarkersTilesAndClearance) {
  test::TempDir dir;
  const std::string file = built(dir, kParabolaScene, 40);
  RenderOptions o;
  o.width = 600;
  o.has_view = true;
  const double view[4] = {-10, 10, 110, 110};
  std::copy(view, view + 4, o.view);
  o.tiles = true;
  const RenderReport r = rendered(file, dir.file("m.png"), o);
  EXPECT_TRUE(r.markers) << "a few vertices: marked by default";
  const Image img(dir.file("m.png"));
  ASSERT_TRUE(img.ok());
  EcmFile f;
  ASSERT_TRUE(read_ecm_h5(file, f).ok());
  for (const EcmVertex& v : f.ecm.vertices) EXPECT_TRUE(vertex_mark(img.world(r, v.x, v.y))) << v.x << " " << v.y;
  // The tile cores' lines (dashed): seams at x = 40 and 80 of the tiled build.
  ASSERT_GE(f.tiles.size(), 4u);
  int green = 0, rows = 0;
  for (double y = 30; y < 80; y += 0.2, ++rows) {
    const Pixel p = img.world(r, f.tiles[1].core[0] + 0.05, y);
    green += p.g > p.r + 60 && p.g > p.b + 40;
  }
  EXPECT_GT(green, rows / 3) << "the seam at x = " << f.tiles[1].core[0];

  o.tiles = false;
  o.markers = RenderOptions::Markers::off;
  o.clearance = true;
  const RenderReport c = rendered(file, dir.file("c.png"), o);
  std::vector<double> cl;
  for (const EcmNode& n : f.ecm.nodes) cl.push_back(n.clearance);
  std::sort(cl.begin(), cl.end());
  EXPECT_EQ(c.clearance_min, cl.front());
  EXPECT_LE(c.clearance_max, cl.back());
  EXPECT_GE(c.clearance_max, cl[cl.size() * 9 / 10]) << "the 98th percentile";
  const Image ci(dir.file("c.png"));
  // Clearance 20 at the apex, 25 on the flank at x = 30 (y = 45): the ramp
  // turns from violet through blue and green to yellow, its hue falling.
  const Pixel apex = ci.world(c, 50, 40), flank = ci.world(c, 30, 45);
  EXPECT_FALSE(white(apex));
  EXPECT_FALSE(white(flank));
  o.has_clearance_range = true;
  o.clearance_range[0] = 15;
  o.clearance_range[1] = 25;
  const RenderReport fixed = rendered(file, dir.file("f.png"), o);
  EXPECT_EQ(fixed.clearance_min, 15);
  EXPECT_EQ(fixed.clearance_max, 25);
  EXPECT_TRUE(fixed.clearance_clamped) << "the corners reach clearance " << cl.back();
  EXPECT_GT(hue(apex), hue(flank) + 5) << "apex " << hue(apex) << ", flank " << hue(flank) << ", range "
                                       << c.clearance_min << ".." << c.clearance_max;
}

TEST(Render, SvgAndErrors) {
  test::TempDir dir;
  const std::string file = built(dir, kParabolaScene);
  RenderOptions o;
  o.width = 320;
  const RenderReport r = rendered(file, dir.file("a.svg"), o);
  const std::string svg = test::slurp(dir.file("a.svg"));
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("width=\"320px\""), std::string::npos) << svg.substr(0, 300);
  EXPECT_NE(svg.find("height=\"" + std::to_string(r.height) + "px\""), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);

  RenderOptions bad = o;
  bad.output = dir.file("a.jpg");
  EXPECT_EQ(render_ecm(file, bad).code(), StatusCode::usage);
  bad.output = dir.file("b.png");
  bad.has_view = true;
  const double flipped[4] = {10, 10, 0, 20};
  std::copy(flipped, flipped + 4, bad.view);
  const Status s = render_ecm(file, bad);
  EXPECT_EQ(s.code(), StatusCode::usage);
  EXPECT_NE(s.message().find("x0 < x1"), std::string::npos) << s.message();
  {  // a view whose width overflows a double
    RenderOptions huge;
    huge.output = dir.file("h.png");
    huge.has_view = true;
    const double v[4] = {-1e308, -1e308, 1e308, 1e308};
    std::copy(v, v + 4, huge.view);
    const Status hs = render_ecm(file, huge);
    EXPECT_EQ(hs.code(), StatusCode::usage) << hs.to_string();
    EXPECT_NE(hs.message().find("too large to draw"), std::string::npos) << hs.message();
  }
  const double thin[4] = {0, 0, 1, 1000};
  std::copy(thin, thin + 4, bad.view);
  EXPECT_EQ(render_ecm(file, bad).code(), StatusCode::usage) << "an image 320000 pixels high";
  o.output = dir.file("c.png");
  EXPECT_EQ(render_ecm(dir.write("x.ecm.h5", "not hdf5"), o).code(), StatusCode::bad_input);
  std::vector<std::string> entries = dir.entries();
  std::sort(entries.begin(), entries.end());
  EXPECT_EQ(entries, (std::vector<std::string>{"a.svg", "scene.ecm.h5", "x.ecm.h5"})) << "no partial image";
}

// A tile-major file (--format 2) is drawn from its tiles in view: the same
// picture as the format 1 file of the scene, reading only the tiles the view
// meets.
TEST(Render, ATileMajorFileDrawsFromTheTilesInView) {
  test::TempDir dir;
  const std::string one = built(dir, kParabolaScene, 0);
  const std::string tm = dir.file("tm.ecm.h5");
  BuildOptions bo;
  bo.tile = 20;  // seams cross the parabola
  BuildResult br;
  ASSERT_TRUE(build_tile_major(test::parsed(kParabolaScene), bo, {tm, {}, "scene.pri", "boost", 20}, br).ok());
  RenderOptions o;
  o.width = 600;
  o.markers = RenderOptions::Markers::on;
  const RenderReport r1 = rendered(one, dir.file("one.png"), o);
  const RenderReport r2 = rendered(tm, dir.file("tm.png"), o);
  EXPECT_EQ(r2.vertices, r1.vertices);
  EXPECT_EQ(r2.event_points, r1.event_points);
  EXPECT_GE(r2.tiles, 16u);
  EXPECT_EQ(r2.tiles_read, r2.tiles) << "the whole scene in view";
  const Image a(dir.file("one.png")), b(dir.file("tm.png"));
  ASSERT_TRUE(a.ok() && b.ok());
  std::uint64_t edge_a = 0, differ = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      edge_a += edge(a.at(x, y));
      differ += edge(a.at(x, y)) != edge(b.at(x, y));
    }
  EXPECT_GT(edge_a, 2000u);
  EXPECT_LT(differ * 50, edge_a) << "the same edges, up to antialiasing where the pieces are cut at seams";
  // The parabola across the seams: apex drawn, chord not.
  EXPECT_TRUE(edge(b.world(r2, 50, 40)));
  EXPECT_TRUE(white(b.world(r2, 50, 43.4)));
  // A view inside a few tiles reads those tiles only, and shows what the
  // format 1 file shows there.
  o.has_view = true;
  const double view[4] = {42, 30, 58, 50};
  std::copy(view, view + 4, o.view);
  const RenderReport v1 = rendered(one, dir.file("v1.png"), o);
  const RenderReport v2 = rendered(tm, dir.file("v2.png"), o);
  EXPECT_LE(v2.tiles_read, 9u);
  EXPECT_LT(v2.tiles_read * 2, v2.tiles);
  EXPECT_EQ(v2.vertices, v1.vertices);
  EXPECT_EQ(v2.event_points, v1.event_points);
  const Image c(dir.file("v2.png"));
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(edge(c.world(v2, 50, 40)));
}

}  // namespace
}  // namespace tecm
