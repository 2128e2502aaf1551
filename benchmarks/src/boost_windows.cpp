// Does Boost.Polygon's Voronoi leave its multiprecision path when a tile's
// sites are given relative to the tile (issue 18)?  The scene's normalized
// sites are cut into K x K windows (each tile grown by a quarter of its side
// on every side, as a first window is), and each window's diagram is built
// twice: in the scene's grid coordinates (about 2^30 steps across), and
// shifted by the window's centre (an exact integer shift, a few bits fewer).
// Both must give the same number of vertices; the seconds are summed.
//
//   build/benchmarks/boost_windows SCENE.pri K [MAX_WINDOWS]
//
// Prints "windows sites absolute_s relative_s relative/absolute".  The share
// of the time in Boost's multiprecision circle events is perf's to tell:
//   perf record build/benchmarks/boost_windows city.pri 9 10; perf report
// (extended_int and mp_circle_formation_functor).
#include <boost/polygon/polygon.hpp>
#include <boost/polygon/voronoi.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "normalized_sites.h"

namespace {

namespace bp = boost::polygon;

struct Window {
  std::int64_t x0, y0, x1, y1, cx, cy;
};

/// The diagram of the sites meeting `w`, shifted by (sx, sy): seconds and vertices.
std::pair<double, std::size_t> diagram(const tecm::Sites& sites, const Window& w, std::int64_t sx, std::int64_t sy,
                                       std::size_t& count) {
  std::vector<bp::point_data<int>> points;
  std::vector<bp::segment_data<int>> segments;
  auto in = [&](std::int64_t lo_x, std::int64_t hi_x, std::int64_t lo_y, std::int64_t hi_y) {
    return hi_x >= w.x0 && lo_x <= w.x1 && hi_y >= w.y0 && lo_y <= w.y1;
  };
  for (const std::uint32_t i : sites.isolated) {
    const tecm::IPoint p = sites.points[i];
    if (in(p.x, p.x, p.y, p.y)) points.emplace_back(static_cast<int>(p.x - sx), static_cast<int>(p.y - sy));
  }
  for (const tecm::SiteSegment& s : sites.segments) {
    const tecm::IPoint a = sites.points[s.a], b = sites.points[s.b];
    if (!in(std::min(a.x, b.x), std::max(a.x, b.x), std::min(a.y, b.y), std::max(a.y, b.y))) continue;
    segments.emplace_back(bp::point_data<int>(static_cast<int>(a.x - sx), static_cast<int>(a.y - sy)),
                          bp::point_data<int>(static_cast<int>(b.x - sx), static_cast<int>(b.y - sy)));
  }
  count = points.size() + segments.size();
  const auto start = std::chrono::steady_clock::now();
  bp::voronoi_diagram<double> vd;
  bp::construct_voronoi(points.begin(), points.end(), segments.begin(), segments.end(), &vd);
  return {std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), vd.num_vertices()};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || std::atoi(argv[2]) < 1) {
    std::fprintf(stderr, "usage: boost_windows SCENE.pri K [MAX_WINDOWS]\n");
    return 2;
  }
  const int k = std::atoi(argv[2]);
  const int most = argc > 3 ? std::max(1, std::atoi(argv[3])) : std::numeric_limits<int>::max();
  tecm::Sites sites;
  if (!tecm::bench::normalized_sites(argv[1], sites)) return 2;
  std::int64_t x0 = std::numeric_limits<std::int64_t>::max(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const tecm::IPoint& p : sites.points)
    x0 = std::min<std::int64_t>(x0, p.x), y0 = std::min<std::int64_t>(y0, p.y), x1 = std::max<std::int64_t>(x1, p.x),
    y1 = std::max<std::int64_t>(y1, p.y);
  const double tw = static_cast<double>(x1 - x0) / k, th = static_cast<double>(y1 - y0) / k;
  double absolute = 0, relative = 0;
  std::size_t total = 0;
  int windows = 0;
  for (int ty = 0; ty < k && windows < most; ++ty)
    for (int tx = 0; tx < k && windows < most; ++tx, ++windows) {
      auto at = [](std::int64_t origin, double step, double tiles) {
        return origin + static_cast<std::int64_t>(std::floor(step * tiles));
      };
      Window w{at(x0, tw, tx - 0.25), at(y0, th, ty - 0.25), at(x0, tw, tx + 1.25), at(y0, th, ty + 1.25), 0, 0};
      w.cx = (w.x0 + w.x1) / 2, w.cy = (w.y0 + w.y1) / 2;
      std::size_t n = 0;
      const auto [sa, va] = diagram(sites, w, 0, 0, n);
      const auto [sr, vr] = diagram(sites, w, w.cx, w.cy, n);
      if (va != vr) {
        std::fprintf(stderr, "window (%d, %d): %zu vertices absolute, %zu relative\n", tx, ty, va, vr);
        return 1;
      }
      absolute += sa, relative += sr, total += n;
    }
  std::printf("%d %zu %.3f %.3f %.3f\n", windows, total, absolute, relative, absolute > 0 ? relative / absolute : 0.0);
  return 0;
}
