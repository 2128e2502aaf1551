// The tile-major .ecm.h5 file, format_version 2 (DESIGN.md §10,
// docs/FORMAT.md "format_version 2"): like a Detour navmesh, a set of tiles.
// Tile t's rows are contiguous in every dataset and /tiles says where they
// are, so one tile, or the tiles of a view, is read alone:
//
//  - nodes: the MA(F) nodes its core owns (degree 2: event points; others:
//    ECM vertices), world and exact grid positions, and their sites with the
//    closest point on each (node_sites);
//  - fragments: MA(F) clipped to the core, between two ends that are a node
//    of the tile or a portal;
//  - portals: where a fragment leaves the tile, a seam point or a node
//    another tile owns, linked to the neighbour's matching portal or node.
//
// A whole ECM edge is a chain of fragments through event points and portals.
// TileMajorWriter writes tiles in id order as they become final and the
// portals (with their links) last; it holds only a chunk of rows per dataset.
// TileMajorReader reads the index and single tiles; assemble_ecm joins every
// chain and forms the ECM in the canonical order of format_version 1, so
// that check, diff and render read either version.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/ecm.h"
#include "tiled_ecm/src/sites.h"
#include "tiled_ecm/src/status.h"
#include "tiled_ecm/src/tile_part.h"

namespace tecm {

inline constexpr int kTileMajorVersion = 2;

/// /ecm/nodes.  (qx + qx_lo, qy + qy_lo) is the node's exact position in grid
/// units (a long double as the sum of two doubles).
struct TileNodeRow {
  double x = 0, y = 0, clearance = 0;
  double qx = 0, qx_lo = 0, qy = 0, qy_lo = 0;
  std::uint32_t degree = 0;                       ///< pieces of MA(F) at the node: 2 for an event point
  std::uint32_t site_offset = 0, site_count = 0;  ///< the tile's node_sites rows, from the tile's first
};

/// /ecm/node_sites: a node's defining site and the closest point on it.
struct TileNodeSiteRow {
  std::uint32_t site = 0;
  double x = 0, y = 0;
};

/// /ecm/fragments: a stretch of the bisector of sites a and b between two
/// ends; kind 0: end is a node of the tile, 1: a portal of the tile.
struct TileFragmentRow {
  std::uint32_t a = 0, b = 0;
  std::uint32_t end0 = 0, end1 = 0;
  std::uint8_t kind0 = 0, kind1 = 0;
};

/// /ecm/portals: fragment end `side` of the tile's fragment `fragment`.
/// kind 1 (a seam point): linked to portal link_index of tile link_tile;
/// kind 2 (a node another tile owns): linked to node link_index of link_tile.
struct TilePortalRow {
  double x = 0, y = 0, qx = 0, qx_lo = 0, qy = 0, qy_lo = 0;
  std::uint32_t fragment = 0;
  std::uint8_t side = 0, kind = 0;
  std::uint32_t link_tile = 0, link_index = 0;
};

/// /tiles of a tile-major file: the core (world units) and the tile's rows.
struct TileIndexRow {
  double core[4] = {0, 0, 0, 0};
  std::uint64_t node_first = 0, node_count = 0, site_first = 0, site_count = 0;
  std::uint64_t fragment_first = 0, fragment_count = 0, portal_first = 0, portal_count = 0;
  std::uint64_t vertices = 0;  ///< nodes of degree other than 2
  std::uint8_t skipped = 0;    ///< no site meets the core, which is not free space
};

/// The tile grid, in grid units (root attributes tile_origin, tile_steps,
/// tiles).
struct TileMajorLayout {
  std::int64_t ox = 0, oy = 0, size = 1;
  std::uint32_t nx = 1, ny = 1;
};

class TileMajorWriter {
 public:
  /// With `into` (whose path is `path`), the file is written into its
  /// temporary and finish() leaves the rename to the caller.
  TileMajorWriter(std::string path, const H5WriteOptions& options, AtomicFile* into = nullptr);
  ~TileMajorWriter();  ///< without finish(): the temporary file is removed
  TileMajorWriter(const TileMajorWriter&) = delete;
  TileMajorWriter& operator=(const TileMajorWriter&) = delete;

  /// Creates the temporary file: root attributes and /obstacles.  `sites`
  /// must outlive the writer (add_tile measures nodes against them).
  Status open(const Sites& sites, const EcmFileInfo& info, const TileMajorLayout& layout);
  /// Tile `id` (ids in order, each once): `core` in grid units.
  Status add_tile(std::uint32_t id, const IBox& core, bool skipped, const TilePart& part);
  /// Every tile's portals, linked (portals(id)), then /tiles; renames the
  /// file over its target (not with `into`).
  Status finish(const std::function<const std::vector<Portal>&(std::uint32_t)>& portals);

  std::uint64_t nodes() const;
  std::uint64_t vertices() const;
  std::uint64_t fragments() const;
  std::uint64_t portals() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class TileMajorReader {
 public:
  struct Tile {
    TileIndexRow index;
    std::vector<TileNodeRow> nodes;
    std::vector<TileNodeSiteRow> node_sites;
    std::vector<TileFragmentRow> fragments;
    std::vector<TilePortalRow> portals;
  };

  TileMajorReader();
  ~TileMajorReader();
  TileMajorReader(const TileMajorReader&) = delete;
  TileMajorReader& operator=(const TileMajorReader&) = delete;

  /// Opens a format_version 2 file: its attributes and the /tiles index,
  /// checked (row ranges contiguous and within the datasets).
  Status open(const std::string& path);
  const EcmFileInfo& info() const { return info_; }
  const TileMajorLayout& layout() const { return layout_; }
  std::uint32_t tile_count() const { return static_cast<std::uint32_t>(index_.size()); }
  const TileIndexRow& index(std::uint32_t id) const { return index_[id]; }
  /// The tiles whose core meets the closed box (world units), in id order.
  std::vector<std::uint32_t> tiles_in(double xmin, double ymin, double xmax, double ymax) const;
  /// Reads tile `id`'s rows only; checks every index in them.
  Status read_tile(std::uint32_t id, Tile& out) const;
  /// Reads tile `id`'s portal rows only (a neighbour's links into a tile):
  /// their kinds, sides and links checked, not their fragments.
  Status read_portals(std::uint32_t id, std::vector<TilePortalRow>& out) const;
  /// A portal of one of tile `id`'s 8 neighbours that ends a fragment there
  /// at a node tile `id` owns (kind 2, linked to `id`).
  struct NodeLink {
    std::uint32_t tile = 0, portal = 0;  ///< the neighbour and the portal's row among its portals
    TilePortalRow row;
  };
  /// Those portals, in neighbour id and row order: with a tile's own
  /// fragments, they are every fragment end at its nodes (a fragment ends at
  /// another tile's node only where that node is on its core's edge, so in a
  /// neighbour).  Each link's node index is checked against the tile's nodes.
  Status read_node_links(std::uint32_t id, std::vector<NodeLink>& out) const;
  /// Rows read from the tile datasets so far (for tests: a tile reads its own).
  std::uint64_t rows_read() const { return rows_read_.load(); }
  /// The hid_t of the open file (io/ only).
  std::int64_t file_id() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  EcmFileInfo info_;
  TileMajorLayout layout_;
  std::vector<TileIndexRow> index_;
  mutable std::atomic<std::uint64_t> rows_read_{0};
};

/// The sites of a file's obstacles: each coordinate back on the grid (an
/// error where one is not a grid point), checked (Sites::validate).
Status sites_from_file(const EcmFile& file, Sites& out);

/// Joins every tile's fragments through their portals into the pieces of
/// MA(F), then forms the ECM (src/medial_axis.h): the same arrays, in the
/// same order, as a format_version 1 file of the scene.  `tiles` gets one row
/// per tile (core; window = core; nodes; iterations 0 for a skipped tile).
/// Every link is checked (in range, both ways, positions bitwise equal).
Status assemble_ecm(const TileMajorReader& reader, const Sites& sites, Ecm& out, std::vector<TileStats>& tiles);

}  // namespace tecm
