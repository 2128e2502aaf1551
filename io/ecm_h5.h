// The .ecm.h5 file (DESIGN.md §9, docs/FORMAT.md "HDF5 output"): the
// normalized obstacles, the ECM and per-tile statistics, as chunked HDF5
// datasets of compound rows, readable with h5py and h5dump.  The file is
// written under a temporary name and renamed when complete.
#pragma once

#include <string>
#include <vector>

#include "src/ecm.h"
#include "src/sites.h"
#include "src/status.h"

namespace tecm {

/// One row of /tiles.
struct TileStats {
  double core[4] = {0, 0, 0, 0};    ///< xmin ymin xmax ymax, world units
  double window[4] = {0, 0, 0, 0};  ///< the final window
  std::uint64_t sites = 0, nodes = 0;
  std::uint32_t iterations = 1;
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

/// Fills the obstacle arrays of `file` from normalized sites.
void set_obstacles(const Sites& sites, EcmFile& file);

struct H5WriteOptions {
  int deflate = 0;  ///< 0 none, 1..9 zlib level
};

Status write_ecm_h5(const std::string& path, const EcmFile& file, const H5WriteOptions& options = {});
Status read_ecm_h5(const std::string& path, EcmFile& out);

}  // namespace tecm
