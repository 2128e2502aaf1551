// The .ecm.h5 file (DESIGN.md §9, docs/FORMAT.md "HDF5 output"): the
// normalized obstacles, the ECM and per-tile statistics, as chunked HDF5
// datasets of compound rows, readable with h5py and h5dump.  The file is
// written under a temporary name and renamed when complete.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tiled_ecm/src/ecm.h"
#include "tiled_ecm/src/sites.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

class AtomicFile;

/// One row of /tiles.
struct TileStats {
  double core[4] = {0, 0, 0, 0};    ///< xmin ymin xmax ymax, world units
  double window[4] = {0, 0, 0, 0};  ///< the final window
  std::uint64_t sites = 0, nodes = 0;
  std::uint32_t iterations = 1;
  std::uint8_t fallback = 0;  ///< 1: the backend's fallback (gpu: Boost) computed the final window
  double seconds = 0;
};

/// The root attributes.
struct EcmFileInfo {
  std::string source;   ///< the scene file
  std::string backend = "boost";
  double grid = 1;      ///< world units per grid step
  double origin[2] = {0, 0};
  double bbox[4] = {0, 0, 0, 0};  ///< xmin ymin xmax ymax of the sites, world units
  double tile = 0, overlap = 0;
  /// What the batch command compares to skip an unchanged level (docs/FORMAT.md
  /// "Root attributes"): "xxh3-128:" and the hash of the scene's bytes (and an
  /// imported scene's sidecar files), and the options that change the output,
  /// as canonical text.  Empty where unknown (standard input, an older file).
  std::string scene_hash;
  std::string build_options;
};

/// Everything a .ecm.h5 file holds.
struct EcmFile {
  EcmFileInfo info;
  std::vector<Vec2> site_points;               ///< /obstacles/vertices, world units
  std::vector<std::uint32_t> segment_ends;     ///< /obstacles/segments, 2 per segment
  std::vector<std::uint8_t> segment_sides;     ///< /obstacles/segment_sides: 1 left, 2 both
  std::vector<std::uint32_t> isolated;         ///< /obstacles/points
  Ecm ecm;
  std::vector<TileStats> tiles;
};

/// What is wrong with a file's content as read, naming the dataset and row,
/// or "": every index in range (vertices, nodes, sites, obstacle vertices),
/// every position, clearance and length finite (clearances and lengths not
/// negative), free sides 1 or 2, component counts summing to the vertices
/// and edges, the grid step positive, the boxes finite and ordered, and the
/// ECM's own invariants (Ecm::validate).  Every reader calls it before it
/// uses what it read: the file is untrusted input.
std::string file_problem(const EcmFile& file);

/// Fills the obstacle arrays of `file` from normalized sites.
void set_obstacles(const Sites& sites, EcmFile& file);
/// Only what set_obstacles sets in `file.info` (the sites' world box, the
/// grid and its origin), without the obstacle arrays: for a summary of a
/// file that is already written.
void set_obstacle_info(const Sites& sites, EcmFile& file);

struct H5WriteOptions {
  int deflate = 0;  ///< 0 none, 1..9 zlib level
};

Status write_ecm_h5(const std::string& path, const EcmFile& file, const H5WriteOptions& options = {});
/// The same into `out`'s temporary file, left for the caller to commit (a
/// run that commits all its outputs together).
Status write_ecm_h5(AtomicFile& out, const EcmFile& file, const H5WriteOptions& options = {});
/// What a file says of how it was made, read from its root attributes alone
/// (the batch command's test for an unchanged level): cheap, and an error
/// for anything that is not a tiled_ecm file.
struct EcmStamp {
  int format_version = 0;
  std::string scene_hash, build_options;  ///< empty when absent
};
Status read_ecm_stamp(const std::string& path, EcmStamp& out);

/// Reads the whole file and, with `validate`, checks it (file_problem; `check`
/// leaves that to the checker, whose failures are exit 1, not bad input).
Status read_ecm_h5(const std::string& path, EcmFile& out, bool validate = true);

/// Reads a .ecm.h5 file a range of rows at a time, for files too big to hold
/// in memory (render streams the ECM of a 10M-segment world this way).  open()
/// checks the format and reads the root attributes; each read_* call fills
/// `out` with rows [first, first + count) of one dataset.  A tile-major file
/// (format_version 2, io/ecm_tiles.h) is joined into the canonical ECM of
/// format_version 1 in memory at open(), and read from there; its /tiles rows
/// are its cores (window = core).  TileMajorReader reads its tiles alone,
/// EcmEdgeStream (io/ecm_edges.h) its whole edges without joining it.
class EcmReader {
 public:
  /// The datasets, for rows().
  enum class Dataset { vertices, segments, points, ecm_vertices, vertex_sites, edges, nodes, components, tiles };

  EcmReader();
  ~EcmReader();
  EcmReader(const EcmReader&) = delete;
  EcmReader& operator=(const EcmReader&) = delete;

  /// `join_tiles` false: a tile-major file's ECM is not joined (its ECM
  /// datasets then have no rows here; read its tiles with TileMajorReader).
  Status open(const std::string& path, bool join_tiles = true);
  /// The file is tile-major (format_version 2).
  bool tile_major() const { return tile_major_; }
  /// Its ECM datasets have rows here: a format_version 1 file, or a
  /// tile-major one joined at open().
  bool joined() const;
  const std::string& path() const { return path_; }
  const EcmFileInfo& info() const { return info_; }
  std::uint64_t event_points() const { return event_points_; }
  /// Rows of a dataset (segments: one row per segment).
  std::uint64_t rows(Dataset d) const;

  Status read_site_points(std::uint64_t first, std::uint64_t count, std::vector<Vec2>& out) const {
    static_assert(sizeof(Vec2) == 2 * sizeof(double));
    return read_into(Dataset::vertices, first, count, out);
  }
  /// Two ends per segment in `ends`, one side code per segment in `sides`.
  Status read_segments(std::uint64_t first, std::uint64_t count, std::vector<std::uint32_t>& ends,
                       std::vector<std::uint8_t>& sides) const;
  Status read_isolated(std::uint64_t first, std::uint64_t count, std::vector<std::uint32_t>& out) const {
    return read_into(Dataset::points, first, count, out);
  }
  Status read_vertices(std::uint64_t first, std::uint64_t count, std::vector<EcmVertex>& out) const {
    return read_into(Dataset::ecm_vertices, first, count, out);
  }
  Status read_vertex_sites(std::uint64_t first, std::uint64_t count, std::vector<SiteId>& out) const {
    return read_into(Dataset::vertex_sites, first, count, out);
  }
  Status read_edges(std::uint64_t first, std::uint64_t count, std::vector<EcmEdge>& out) const {
    return read_into(Dataset::edges, first, count, out);
  }
  Status read_nodes(std::uint64_t first, std::uint64_t count, std::vector<EcmNode>& out) const {
    return read_into(Dataset::nodes, first, count, out);
  }
  Status read_components(std::uint64_t first, std::uint64_t count, std::vector<EcmComponent>& out) const {
    return read_into(Dataset::components, first, count, out);
  }
  Status read_tiles(std::uint64_t first, std::uint64_t count, std::vector<TileStats>& out) const {
    return read_into(Dataset::tiles, first, count, out);
  }

 private:
  struct Impl;
  Status read(Dataset d, std::uint64_t first, std::uint64_t count, void* out) const;
  Status read_index(int index, std::uint64_t first, std::uint64_t count, void* out) const;
  Status check_range(int index, std::uint64_t first, std::uint64_t count) const;
  /// A tile-major file (format_version 2): joins its tiles into the
  /// canonical ECM held in memory, which the read_* calls then serve.
  Status assemble(const std::string& path);
  static int index_of(Dataset d);
  /// Range checked before the vector grows, so a wild count is an error, not an allocation.
  template <typename T>
  Status read_into(Dataset d, std::uint64_t first, std::uint64_t count, std::vector<T>& out) const {
    TECM_RETURN_IF_ERROR(check_range(index_of(d), first, count));
    out.resize(count);
    return read(d, first, count, out.data());
  }
  std::string path_;
  EcmFileInfo info_;
  std::uint64_t event_points_ = 0;
  bool tile_major_ = false;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tecm
