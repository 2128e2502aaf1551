// The baseline of the scaling table (benchmarks/scaling.sh): Boost.Polygon's
// bare construct_voronoi, single-threaded, on the normalized sites of a .pri
// scene — no medial axis, no output.
//
//   build/benchmarks/bare_voronoi SCENE.pri
//
// Prints "voronoi_seconds peak_rss_mib sites" on one line (normalization is
// done first and not counted in the seconds; the peak includes it).
#include <boost/polygon/polygon.hpp>
#include <boost/polygon/voronoi.hpp>

#include <chrono>
#include <cstdio>
#include <sys/resource.h>

#include "normalized_sites.h"
#include "tiled_ecm/src/cli/memory.h"

int main(int argc, char** argv) {
  namespace bp = boost::polygon;
  if (argc != 2) {
    std::fprintf(stderr, "usage: bare_voronoi SCENE.pri\n");
    return 2;
  }
  tecm::cli::tune_allocator();
  std::size_t nsites = 0;
  std::vector<bp::point_data<int>> points;
  std::vector<bp::segment_data<int>> segs;
  {
    tecm::Sites sites;
    if (!tecm::bench::normalized_sites(argv[1], sites)) return 2;
    for (std::uint32_t i : sites.isolated)
      points.emplace_back(static_cast<int>(sites.points[i].x), static_cast<int>(sites.points[i].y));
    for (const tecm::SiteSegment& s : sites.segments) {
      const tecm::IPoint a = sites.points[s.a], b = sites.points[s.b];
      segs.emplace_back(bp::point_data<int>(static_cast<int>(a.x), static_cast<int>(a.y)),
                        bp::point_data<int>(static_cast<int>(b.x), static_cast<int>(b.y)));
    }
    nsites = sites.points.size() + sites.segments.size();
  }
  const auto start = std::chrono::steady_clock::now();
  bp::voronoi_diagram<double> vd;
  bp::construct_voronoi(points.begin(), points.end(), segs.begin(), segs.end(), &vd);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  std::printf("%.3f %.1f %zu\n", seconds, static_cast<double>(u.ru_maxrss) / 1024.0, nsites);
  return vd.num_vertices() > 0 ? 0 : 1;
}
