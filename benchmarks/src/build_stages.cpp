// Seconds and peak memory of each stage of the single-tile build, and the
// whole build against Boost.Polygon's bare construct_voronoi on the same
// sites (issue 3: the whole build should take at most 1.6x the bare Voronoi).
//
//   build/benchmarks/build_stages [S ...]     S: segments of a `huge` city (default 100000 1000000)
//
// Both use the allocator settings of the tiled_ecm binary (src/cli/memory.h).
// Prints one table row per size.  The pipeline and the bare Voronoi each run
// in a fresh child process (fork), so neither inherits the other's warm heap.
// Peak RSS is the pipeline process's high-water mark after each stage (it
// never goes down: each column includes the stages before it).
#include <boost/polygon/polygon.hpp>
#include <boost/polygon/voronoi.hpp>

#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tiled_ecm/backends/backend.h"
#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/gen/generator.h"
#include "tiled_ecm/src/medial_axis.h"
#include "tiled_ecm/src/cli/memory.h"
#include "tiled_ecm/src/normalize.h"

namespace {

double rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

double bare_voronoi(const tecm::Sites& s) {
  namespace bp = boost::polygon;
  std::vector<bp::point_data<int>> points;
  for (std::uint32_t i : s.isolated) points.emplace_back(static_cast<int>(s.points[i].x), static_cast<int>(s.points[i].y));
  std::vector<bp::segment_data<int>> segs;
  for (const tecm::SiteSegment& g : s.segments) {
    const tecm::IPoint a = s.points[g.a], b = s.points[g.b];
    segs.emplace_back(bp::point_data<int>(static_cast<int>(a.x), static_cast<int>(a.y)),
                      bp::point_data<int>(static_cast<int>(b.x), static_cast<int>(b.y)));
  }
  const auto t = std::chrono::steady_clock::now();
  bp::voronoi_diagram<double> vd;
  bp::construct_voronoi(points.begin(), points.end(), segs.begin(), segs.end(), &vd);
  return seconds_since(t);
}


struct Row {
  double t_norm = 0, t_vd = 0, t_ma = 0, t_write = 0, bare = 0;
  double m_norm = 0, m_vd = 0, m_ma = 0, m_write = 0;
  bool ok = false;
};

tecm::Sites normalized(std::uint64_t size, double& seconds) {
  tecm::Scene scene;
  tecm::gen::GenConfig c;
  c.family = tecm::gen::Family::huge;
  c.size = size;
  tecm::Sites sites;
  tecm::NormalizeReport report;
  if (!tecm::gen::generate(c, scene).ok()) std::exit(1);
  const auto t = std::chrono::steady_clock::now();
  if (!tecm::normalize(scene, {}, sites, report).ok()) std::exit(1);
  seconds = seconds_since(t);
  return sites;
}

Row pipeline(std::uint64_t size) {
  Row r;
  const tecm::Sites sites = normalized(size, r.t_norm);
  r.m_norm = rss_mib();
  tecm::Status error;
  const auto backend = tecm::make_backend("boost", error);
  auto t = std::chrono::steady_clock::now();
  tecm::Diagram diagram;
  if (!backend->build(tecm::TileInput::whole(sites), diagram).ok()) return r;
  r.t_vd = seconds_since(t);
  r.m_vd = rss_mib();
  t = std::chrono::steady_clock::now();
  tecm::Ecm ecm;
  if (!tecm::build_ecm(sites, diagram, ecm).ok()) return r;
  r.t_ma = seconds_since(t);
  r.m_ma = rss_mib();
  diagram = {};
  t = std::chrono::steady_clock::now();
  tecm::EcmFile file;
  tecm::set_obstacles(sites, file);
  file.ecm = std::move(ecm);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("tecm_stages_" + std::to_string(::getpid()) + ".h5")).string();
  if (!tecm::write_ecm_h5(path, file).ok()) return r;
  r.t_write = seconds_since(t);
  r.m_write = rss_mib();
  std::filesystem::remove(path);
  r.ok = true;
  return r;
}

/// Runs f in a child process and returns what it wrote back.
template <typename F>
Row in_child(F f) {
  int fd[2];
  if (pipe(fd) != 0) std::exit(1);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    const Row r = f();
    if (write(fd[1], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  Row r;
  if (read(fd[0], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) r.ok = false;
  close(fd[0]);
  waitpid(pid, nullptr, 0);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  tecm::cli::tune_allocator();  // as the tiled_ecm binary does, for both children
  std::vector<std::uint64_t> sizes;
  for (int i = 1; i < argc; ++i) sizes.push_back(std::stoull(argv[i]));
  if (sizes.empty()) sizes = {100000, 1000000};
  std::printf("%10s | %9s %9s %9s %9s | %9s %9s | %7s | %8s %8s %8s %8s\n", "segments", "normalize", "voronoi",
              "med.axis", "h5 write", "total", "bare vd", "ratio", "MiB:norm", "vd", "ma", "write");
  for (std::uint64_t size : sizes) {
    const Row r = in_child([&] { return pipeline(size); });
    const Row b = in_child([&] {
      Row x;
      double unused = 0;
      const tecm::Sites sites = normalized(size, unused);
      x.bare = bare_voronoi(sites);
      x.ok = true;
      return x;
    });
    if (!r.ok || !b.ok) {
      std::fprintf(stderr, "build_stages: the run for %llu segments failed\n", static_cast<unsigned long long>(size));
      return 1;
    }
    const double total = r.t_norm + r.t_vd + r.t_ma + r.t_write;
    std::printf("%10llu | %9.3f %9.3f %9.3f %9.3f | %9.3f %9.3f | %7.2f | %8.0f %8.0f %8.0f %8.0f\n",
                static_cast<unsigned long long>(size), r.t_norm, r.t_vd, r.t_ma, r.t_write, total, b.bare, total / b.bare,
                r.m_norm, r.m_vd, r.m_ma, r.m_write);
    std::fflush(stdout);
  }
  return 0;
}
