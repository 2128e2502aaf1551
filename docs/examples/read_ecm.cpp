// Reading a .ecm.h5 file from C++ with the io/ library (docs/USER_GUIDE.md,
// "Reading the ECM from C++").  Built as build/docs/read_ecm_example and run by
// CTest.  Prints the corridor an agent of radius R can use: the edges whose
// least clearance is at least R.
//
//   read_ecm_example level.ecm.h5 [R]
#include <cstdio>
#include <cstdlib>
#include <string>

#include <tiled_ecm/io/ecm_edges.h>
#include <tiled_ecm/io/ecm_h5.h>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE.ecm.h5 [RADIUS]\n", argv[0]);
    return 2;
  }
  const double radius = argc > 2 ? std::strtod(argv[2], nullptr) : 0;

  // Small and medium files: everything at once, checked for consistency.
  tecm::EcmFile file;
  if (const tecm::Status s = tecm::read_ecm_h5(argv[1], file); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.to_string().c_str());
    return s.exit_code();
  }
  const tecm::Ecm& ecm = file.ecm;
  std::size_t passable = 0;
  double length = 0;
  for (const tecm::EcmEdge& e : ecm.edges) {
    if (e.min_clearance < radius) continue;
    ++passable;
    length += e.length;
  }
  std::printf("%zu vertices, %zu edges, %zu nodes\n", ecm.vertices.size(), ecm.edges.size(), ecm.nodes.size());
  std::printf("radius %g: %zu edges, %g world units of corridor\n", radius, passable, length);

  // The first edge, node by node: position, clearance and the closest
  // obstacle points on its left and right.
  if (!ecm.edges.empty()) {
    const tecm::EcmEdge& e = ecm.edges[0];
    for (std::uint32_t k = 0; k < e.node_count; ++k) {
      const tecm::EcmNode& n = ecm.nodes[e.node_offset + k];
      std::printf("  node (%g, %g) clearance %g, left (%g, %g), right (%g, %g)\n", n.x, n.y, n.clearance, n.left_x,
                  n.left_y, n.right_x, n.right_y);
    }
  }

  // Huge files: whole edges one at a time.  A tile-major file opened without
  // joining its tiles is walked tile by tile, with a bounded cache of tiles;
  // each edge has the nodes and numbers of the joined file's.
  tecm::EcmReader tiles;
  if (const tecm::Status s = tiles.open(argv[1], /*join_tiles=*/false); !s.ok()) return s.exit_code();
  tecm::EcmEdgeStream stream;
  if (const tecm::Status s = stream.open(tiles, std::uint64_t{16} << 20); !s.ok()) return s.exit_code();
  tecm::WholeEdge edge;
  std::size_t streamed = 0;
  for (bool got = true;;) {
    if (const tecm::Status s = stream.next(edge, got); !s.ok()) {
      std::fprintf(stderr, "%s\n", s.to_string().c_str());
      return s.exit_code();
    }
    if (!got) break;
    streamed += edge.min_clearance >= radius;
  }
  std::printf("radius %g: %zu edges, streamed edge by edge\n", radius, streamed);

  // Or a range of rows at a time.
  tecm::EcmReader reader;
  if (const tecm::Status s = reader.open(argv[1]); !s.ok()) return s.exit_code();
  std::vector<tecm::EcmVertex> chunk;
  std::size_t dead_ends = 0;
  const std::uint64_t total = reader.rows(tecm::EcmReader::Dataset::ecm_vertices);
  for (std::uint64_t first = 0; first < total; first += 100000) {
    if (!reader.read_vertices(first, std::min<std::uint64_t>(100000, total - first), chunk).ok()) return 1;
    for (const tecm::EcmVertex& v : chunk) dead_ends += v.degree == 1;
  }
  std::printf("%zu dead ends (vertices of degree 1), streamed\n", dead_ends);
  return 0;
}
