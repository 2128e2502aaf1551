// Reading every whole edge of a .ecm.h5 file: joined at open (EcmReader's
// default: the whole ECM in memory, then read by rows) against walked tile by
// tile with a bounded cache (EcmEdgeStream, io/ecm_edges.h).  One mode per
// run, so that the peak RSS is that mode's; benchmarks/edge_stream.sh runs
// every mode and prints the table.
//
//   build/benchmarks/edge_stream FILE joined|tiles [CACHE_MIB]
//
// Prints one row: mode, cache, edges, nodes, total length, seconds, tile
// loads, most tiles held, peak RSS (MiB).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tiled_ecm/io/ecm_edges.h"
#include "tiled_ecm/src/memory.h"

int main(int argc, char** argv) {
  if (argc < 3 || (std::string(argv[2]) != "joined" && std::string(argv[2]) != "tiles")) {
    std::fprintf(stderr, "usage: %s FILE.ecm.h5 joined|tiles [CACHE_MIB]\n", argv[0]);
    return 2;
  }
  const bool joined = std::string(argv[2]) == "joined";
  const double cache_mib = argc > 3 ? std::strtod(argv[3], nullptr) : 64;
  const auto start = std::chrono::steady_clock::now();
  tecm::EcmReader reader;
  tecm::EcmEdgeStream stream;
  tecm::Status s = reader.open(argv[1], joined);
  if (s.ok()) s = stream.open(reader, static_cast<std::uint64_t>(cache_mib * 1048576));
  std::uint64_t edges = 0, nodes = 0;
  long double length = 0;
  tecm::WholeEdge e;
  for (bool got = true; s.ok();) {
    s = stream.next(e, got);
    if (!got) break;
    ++edges;
    nodes += e.nodes.size();
    length += e.length;
  }
  if (!s.ok()) {
    std::fprintf(stderr, "%s\n", s.to_string().c_str());
    return s.exit_code();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const tecm::EdgeStreamStats st = stream.stats();
  std::printf("%-7s %9s %10llu %11llu %16.6Lf %8.2f %7llu %6llu %9.1f\n", joined ? "joined" : "tiles",
              joined ? "-" : (std::to_string(static_cast<int>(cache_mib)) + " MiB").c_str(),
              static_cast<unsigned long long>(edges), static_cast<unsigned long long>(nodes), length, seconds,
              static_cast<unsigned long long>(st.loads), static_cast<unsigned long long>(st.most_resident),
              tecm::peak_rss_mib());
  return 0;
}
