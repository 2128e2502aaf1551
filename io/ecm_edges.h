// The whole edges of a .ecm.h5 file, one at a time, without joining the file
// (DESIGN.md §10 "Reading a tile-major file", docs/FORMAT.md): the reader for
// a consumer that walks every corridor of a world larger than memory.
//
// A format_version 1 file (or a tile-major file EcmReader joined) is read a
// chunk of edges at a time.  A tile-major file opened with join_tiles false
// is walked tile by tile: from each ECM vertex its tiles own, in tile order,
// along each of its chains of fragments, through event points, seam portals
// and the nodes other tiles own, to the vertex at the other end; then the
// closed loops of event points no vertex reached.  The tiles a walk reaches
// are read and kept in a cache of bounded size; a bit per fragment row says
// which are walked.  Each edge comes out as the joined ECM has it: run from
// its canonically smaller end, its nodes, closest points, length and least
// clearance bitwise the same (src/medial_axis.h, edge_nodes); only the order
// of the edges and the names of their vertices differ.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/ecm.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

/// One whole ECM edge.
struct WholeEdge {
  /// Its end vertices.  A format_version 1 file: their rows of
  /// /ecm/vertices.  A tile-major file walked by tiles: (tile << 32) | the
  /// vertex's row among its tile's /ecm/nodes.  Equal ids: the same vertex.
  std::uint64_t v0 = 0, v1 = 0;
  std::vector<EcmNode> nodes;  ///< v0 first, v1 last: the nodes of /ecm/nodes for this edge
  double length = 0, min_clearance = 0;
};

/// What the tile walk read (zero for a file read by rows).
struct EdgeStreamStats {
  std::uint64_t tiles = 0;          ///< tiles in the file
  std::uint64_t loads = 0;          ///< tile reads (a tile evicted and reached again is read again)
  std::uint64_t most_resident = 0;  ///< the most tiles held at once
  std::uint64_t most_bytes = 0;     ///< the most bytes of tiles held at once (approximate)
};

/// Not thread-safe: one stream per thread (each may share the EcmReader).
class EcmEdgeStream {
 public:
  EcmEdgeStream();
  ~EcmEdgeStream();
  EcmEdgeStream(const EcmEdgeStream&) = delete;
  EcmEdgeStream& operator=(const EcmEdgeStream&) = delete;

  /// Over `reader`, which is open and outlives the stream.  A tile-major
  /// file not joined is walked by tiles, keeping about `cache_bytes` of
  /// tiles (and at least 9: a tile and its neighbours); its obstacles are
  /// read whole (the closest points are computed from them).
  Status open(const EcmReader& reader, std::uint64_t cache_bytes = std::uint64_t{64} << 20);
  /// The next edge into `out`; `got` false at the end.  Anything wrong in
  /// the file (a link that does not lead back, a node whose pieces do not
  /// match its degree, sites out of range) is bad input naming the tile and
  /// the row, and ends the stream.
  Status next(WholeEdge& out, bool& got);
  EdgeStreamStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tecm
