// Queries on a built ECM (DESIGN.md §11): the nearest obstacle point of a
// point, its retraction onto the medial axis, and a route for a disk of a
// given radius along the ECM's edges (A*, optionally steered by landmarks).  Built on the .ecm.h5 reader alone
// (no backend, no CGAL, Embree or EGL).  An open EcmQuery is read-only: any
// number of threads may query it at once.
//
// A tile-major file (format_version 2) is joined whole at open, or, with
// QueryOptions::tile_cache_bytes, read tile by tile as queries reach its
// tiles, with at most that many bytes of tiles kept (tiled_query.cpp): the
// same answers, in memory bounded by the cache and the obstacles.
// python/module.cpp is the Python module over these queries.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

namespace query_detail {
class TiledEngine;
}

/// Nearest::tile of an ECM held whole.
inline constexpr std::uint32_t kNoTile = ~0u;

/// Where a point lies and what is nearest to it.
struct Nearest {
  enum class Where {
    free,      ///< in free space: `retracted` is its retraction onto the ECM
    obstacle,  ///< inside an obstacle or outside the boundary (not free space)
    /// On an obstacle's boundary: nearer to it than a millionth of a grid step or
    /// 1e-10 of the coordinates (no direction to retract along).
    boundary,
    unreadable,  ///< read tile by tile: a tile it needs could not be read (`error` says why)
  };
  Where where = Where::obstacle;
  Vec2 obstacle_point;   ///< the nearest obstacle point
  SiteId site = 0;       ///< its site (point or segment, as in /ecm/edge_nodes)
  double clearance = 0;  ///< the distance to it
  // Only for Where::free:
  Vec2 retracted;    ///< the point moved away from obstacle_point until it reaches the ECM
  Vec2 other_point;  ///< there, the closest point on the other site: as far as obstacle_point
  SiteId other_site = 0;
  double retracted_clearance = 0;
  /// The ECM edge it lands on; read tile by tile, the fragment of `tile`
  /// (a tile-major file has no global edge numbers).
  std::uint32_t edge = 0;
  std::uint32_t piece = 0;       ///< whole ECM: its piece, between the edge's nodes piece and piece + 1
  std::uint32_t tile = kNoTile;  ///< read tile by tile: the tile of `edge`
  /// How far along that edge (fragment) from its v0 (first end): the exact
  /// arc length along the medial axis, world units (0 .. its length).
  double offset = 0;
  std::string error;  ///< Where::unreadable: what could not be read
};

/// A route for a disk: from the start, straight to its retraction, along ECM
/// edges whose clearance admits the disk, to the goal's retraction, straight
/// to the goal.
struct Route {
  enum class Outcome {
    found,
    start_not_free,  ///< the start is not in free space (Nearest says where)
    goal_not_free,
    start_too_close,  ///< the disk does not fit at the start (or where it retracts)
    goal_too_close,
    no_path,     ///< different components, or every way has a passage narrower than the disk
    unreadable,  ///< read tile by tile: a tile the search reached could not be read (`error`)
  };
  Outcome outcome = Outcome::no_path;
  Nearest start, goal;
  std::vector<Vec2> points;  ///< start, retraction, the ECM nodes passed, retraction, goal
  /// The corridor along the ECM part: at each node passed (at a vertex, as
  /// the route arrives and as it leaves), its position and its closest points
  /// to the left and right of the direction of travel.
  struct Portal {
    Vec2 at, left, right;
    /// Whether the closest point is an obstacle corner or a point obstacle
    /// (a disk bends around it) rather than inside an obstacle segment.
    bool left_corner = false, right_corner = false;
  };
  std::vector<Portal> corridor;
  /// The ECM edges used, in order (partial at the ends); empty when the file
  /// is read tile by tile (it has no global edge numbers).
  std::vector<std::uint32_t> edges;
  double length = 0;                 ///< of `points`, world units; the ECM part by its exact edge lengths
  double ecm_length = 0;             ///< the part along the ECM
  double radius = 0;                 ///< the disk's, as asked
  std::uint32_t searched = 0;        ///< vertices A* expanded (what landmarks save); tile by tile: nodes and portals
  std::string error;                 ///< Outcome::unreadable: what could not be read
};

/// The shortest path for the route's disk inside the route's corridor: the
/// corridor shrunk by the radius is bounded by lines (obstacle segments
/// moved out by the radius) and circles of the radius around obstacle
/// corners and point obstacles, so the path is straight segments tangent to
/// those circles and arcs along them.  Radius 0: a polyline bending only at
/// obstacle points.
struct ShortestPath {
  /// A straight piece, or an arc of the disk's radius around an obstacle point.
  struct Piece {
    enum class Kind { segment, arc };
    Kind kind = Kind::segment;
    Vec2 from, to;
    Vec2 center;       ///< arcs: the obstacle point
    bool ccw = false;  ///< arcs: counter-clockwise (the obstacle on the left)
    double length = 0;
  };
  double radius = 0;
  std::vector<Piece> pieces;  ///< from the start to the goal, each starting where the one before ends
  /// Radius 0: start, the obstacle points it bends at, goal.  A disk: the
  /// pieces as a polyline, arcs as chords of at most 5 degrees.
  std::vector<Vec2> points;
  double length = 0;  ///< of the pieces (arcs exactly)
};
/// Fails (usage) for a route that was not found.  Deque funnel over the
/// corridor's portals (Lee and Preparata), its elements the circles of the
/// disk's radius around corners and the points where each portal meets an
/// obstacle segment moved out by the radius.
Status shortest_path(const Route& route, ShortestPath& out);

/// In words, for messages.
const char* to_string(Nearest::Where w);
const char* to_string(Route::Outcome o);
/// Stable keys for machine-readable output (JSON, Python): "free",
/// "obstacle", "boundary"; "found", "start_not_free", ..., "no_path".
const char* key(Nearest::Where w);
const char* key(Route::Outcome o);

struct QueryOptions {
  /// A tile-major file: 0 joins it whole at open, as a format_version 1
  /// file is read.  Otherwise its tiles are read as queries reach them and
  /// at most this many bytes of decoded tiles are kept (the least recently
  /// used go first; each query thread also holds the one tile it is in).
  /// Landmarks need the whole ECM and are not prepared then.
  std::uint64_t tile_cache_bytes = 0;
};

/// How a file read tile by tile has been read.
struct TileCacheStats {
  std::uint64_t tiles = 0;       ///< tiles in the file
  std::uint64_t tiles_read = 0;  ///< tiles read at least once
  std::uint64_t loads = 0;       ///< tiles read (a tile read again after eviction counts again)
  std::uint64_t hits = 0;        ///< tiles found in the cache
  std::uint64_t resident = 0;    ///< tiles in the cache now
  std::uint64_t bytes = 0;       ///< their size
  std::uint64_t most_bytes = 0;  ///< the most the cache has held
  std::uint64_t limit = 0;       ///< QueryOptions::tile_cache_bytes
};

class EcmQuery {
 public:
  EcmQuery();
  ~EcmQuery();
  EcmQuery(EcmQuery&&) noexcept;
  EcmQuery& operator=(EcmQuery&&) noexcept;

  /// Reads and checks `path` (either format; a tile-major file is joined,
  /// or read tile by tile: QueryOptions).
  Status open(const std::string& path, const QueryOptions& options = {});
  /// From a file already read (tests).
  Status open(EcmFile file);

  Nearest nearest(Vec2 p) const;
  /// A* over the ECM (cost: length along edges; an edge is usable when its
  /// least clearance is at least `radius`; heuristic: the straight distance,
  /// or with landmarks the larger of it and their bound).
  Route route(Vec2 start, Vec2 goal, double radius) const;

  /// Landmarks for route() (ALT: A*, landmarks and the triangle inequality;
  /// Goldberg and Harrelson): every vertex's distance along the ECM from
  /// `count` vertices on the rim of its largest component, so that A* is
  /// steered by a lower bound on the distance along the ECM instead of the
  /// straight one.  The bound holds at every radius (a disk only loses
  /// edges) and is consistent, so routes keep their length; A* searches
  /// fewer vertices.  Costs 4 bytes per vertex per landmark and one Dijkstra
  /// over the whole ECM per landmark, on up to `threads` threads (0: all
  /// cores); count 0 removes them.  At most kMaxLandmarks.  Nothing for a
  /// file read tile by tile (they need the whole ECM).  Not while
  /// queries run.
  void prepare_landmarks(unsigned count, unsigned threads = 0);
  unsigned landmarks() const;
  static constexpr unsigned kMaxLandmarks = 32;

  /// The file as read; tile by tile, its attributes and obstacles only (no ECM).
  const EcmFile& file() const;
  /// Whether the file is read tile by tile, and how that went.
  bool tile_by_tile() const;
  TileCacheStats tile_cache() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<query_detail::TiledEngine> tiled_;
};

}  // namespace tecm
