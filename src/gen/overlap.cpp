// overlap M: M obstacles in clusters of two (one cluster of three when M is
// odd), each cluster a configuration that normalization must resolve: every
// obstacle overlaps or touches another one of its cluster, and clusters are
// at least 5 units apart.  Each cluster sits in a 64 x 64 cell, shifted by up
// to 3 units and turned by a random multiple of 90 degrees.
#include <cmath>

#include "tiled_ecm/src/gen/generator.h"
#include "tiled_ecm/src/gen/rng.h"

namespace tecm::gen {
namespace {

constexpr std::uint64_t kOverlapTag = 5;
constexpr double kCell = 64;
constexpr int kTwoObstacleKinds = 11;

/// Maps a cluster's local coordinates (in [0, 64]^2) into its cell.
class CellSink {
 public:
  CellSink(SceneSink& next, double x0, double y0, int quarter) : next_(next), x0_(x0), y0_(y0), quarter_(quarter) {}

  Status add(Kind kind, std::initializer_list<double> local) {
    std::vector<double> v(local);
    if (kind == Kind::circle) {
      map(v[0], v[1]);
    } else {
      for (std::size_t i = 0; i + 1 < v.size(); i += 2) map(v[i], v[i + 1]);
    }
    if (kind == Kind::rect)
      v = {std::min(v[0], v[2]), std::min(v[1], v[3]), std::max(v[0], v[2]), std::max(v[1], v[3])};
    return next_.add(kind, v, 0);
  }

 private:
  void map(double& x, double& y) const {
    for (int r = 0; r < quarter_; ++r) {
      const double nx = 64 - y, ny = x;  // a quarter turn about (32, 32)
      x = nx;
      y = ny;
    }
    x += x0_;
    y += y0_;
  }
  SceneSink& next_;
  double x0_, y0_;
  int quarter_;
};

Status two_obstacles(int type, CellSink& s) {
  switch (type) {
    case 0:  // two rectangles sharing part of an edge
      TECM_RETURN_IF_ERROR(s.add(Kind::rect, {8, 16, 32, 48}));
      return s.add(Kind::polygon, {32, 20, 56, 20, 56, 44, 32, 44});
    case 1:  // crossing walls (an X)
      TECM_RETURN_IF_ERROR(s.add(Kind::segment, {8, 8, 56, 56}));
      return s.add(Kind::segment, {8, 56, 56, 8});
    case 2:  // overlapping rectangles
      TECM_RETURN_IF_ERROR(s.add(Kind::rect, {8, 8, 40, 40}));
      return s.add(Kind::rect, {24, 24, 56, 56});
    case 3:  // a polyline wall straight through a triangle
      TECM_RETURN_IF_ERROR(s.add(Kind::polygon, {16, 12, 52, 20, 28, 52}));
      return s.add(Kind::polyline, {6, 30, 30, 34, 58, 6});
    case 4:  // a point lying on a wall
      TECM_RETURN_IF_ERROR(s.add(Kind::segment, {8, 32, 56, 32}));
      return s.add(Kind::point, {20, 32});
    case 5:  // a pillar (circle) overlapping a rectangle's corner
      TECM_RETURN_IF_ERROR(s.add(Kind::rect, {8, 8, 36, 36}));
      return s.add(Kind::circle, {40, 40, 12, 16});
    case 6:  // collinear overlapping walls
      TECM_RETURN_IF_ERROR(s.add(Kind::segment, {8, 20, 40, 20}));
      return s.add(Kind::segment, {24, 20, 56, 20});
    case 7:  // a T-junction: a wall ending on another wall's interior
      TECM_RETURN_IF_ERROR(s.add(Kind::polyline, {8, 40, 32, 40, 56, 40}));
      return s.add(Kind::segment, {32, 40, 32, 10});
    case 8:  // the same polygon twice, with a duplicate and a collinear vertex
      TECM_RETURN_IF_ERROR(s.add(Kind::polygon, {12, 12, 32, 12, 52, 12, 52, 52, 52, 52, 12, 52}));
      return s.add(Kind::polygon, {12, 12, 32, 12, 52, 12, 52, 52, 52, 52, 12, 52});
    case 9:  // a rectangle across the edge of another polygon's hole
      TECM_RETURN_IF_ERROR(s.add(Kind::polygon, {6, 6, 58, 6, 58, 58, 6, 58}));
      TECM_RETURN_IF_ERROR(s.add(Kind::hole, {18, 18, 18, 46, 46, 46, 46, 18}));
      return s.add(Kind::rect, {12, 26, 30, 38});
    default:  // a rectangle inside a polygon
      TECM_RETURN_IF_ERROR(s.add(Kind::polygon, {8, 8, 56, 8, 56, 56, 8, 56}));
      return s.add(Kind::rect, {24, 24, 40, 40});
  }
}

Status three_obstacles(CellSink& s) {
  // Two rectangles sharing an edge, and a wall across both.
  TECM_RETURN_IF_ERROR(s.add(Kind::rect, {8, 16, 32, 48}));
  TECM_RETURN_IF_ERROR(s.add(Kind::rect, {32, 16, 56, 48}));
  return s.add(Kind::segment, {4, 32, 60, 34});
}

}  // namespace

Status gen_overlap(std::uint64_t m, std::uint64_t seed, SceneSink& sink) {
  const std::uint64_t clusters = m / 2;  // the last one takes three when m is odd
  const auto per_row = static_cast<std::uint64_t>(std::ceil(std::sqrt(static_cast<double>(clusters))));
  const std::uint64_t rows = (clusters + per_row - 1) / per_row;
  const double w = static_cast<double>(per_row) * kCell + 8, h = static_cast<double>(rows) * kCell + 8;
  const double v[] = {0, 0, w, 0, w, h, 0, h};
  TECM_RETURN_IF_ERROR(sink.add(Kind::boundary, v, 0));
  for (std::uint64_t c = 0; c < clusters; ++c) {
    Rng rng = Rng::for_item(seed, kOverlapTag, c);
    const double x0 = static_cast<double>(c % per_row) * kCell + static_cast<double>(rng.between(1, 4));
    const double y0 = static_cast<double>(c / per_row) * kCell + static_cast<double>(rng.between(1, 4));
    CellSink cell(sink, x0, y0, static_cast<int>(rng.below(4)));
    const int type = static_cast<int>(rng.below(kTwoObstacleKinds));
    if (c + 1 == clusters && m % 2 == 1) {
      TECM_RETURN_IF_ERROR(three_obstacles(cell));
    } else {
      TECM_RETURN_IF_ERROR(two_obstacles(type, cell));
    }
  }
  return {};
}

}  // namespace tecm::gen
