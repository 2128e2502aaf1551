// What both query engines (the whole ECM, ecm_query.cpp; tile by tile,
// tiled_query.cpp) know of the obstacles: a grid over the sites for the
// nearest obstacle point, the winding test for free space, the retraction
// ray, and the exact length and least clearance of a bisector piece.  The
// obstacles of a file are always resident; only the ECM may be read in tiles.
// Internal to query/.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/query/ecm_query.h"
#include "tiled_ecm/src/kernel/node_geometry.h"
#include "tiled_ecm/src/sites.h"
#include "tiled_ecm/src/status.h"

namespace tecm::query_detail {

inline double dist(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }
/// The closest point of segment ab to p and its parameter.
Vec2 closest_on_segment(Vec2 a, Vec2 b, Vec2 p, double& t);

/// A uniform grid over the obstacles' box: each cell lists the obstacle
/// segments and point obstacles whose boxes meet it.
struct SiteGrid {
  double x0 = 0, y0 = 0, cell = 1;
  std::int64_t nx = 1, ny = 1;
  std::vector<std::uint64_t> begin;
  std::vector<std::uint32_t> items;  ///< segment i as 2i + 1, point obstacle vertex v as 2v (SiteIds)

  std::int64_t col(double x) const;
  std::int64_t row(double y) const;
};

class Obstacles {
 public:
  /// The obstacles of `f` (kept by the caller, which must outlive this).
  Status build(const EcmFile& f);

  const Sites& sites() const { return sites_; }
  Vec2 point(std::uint32_t v) const { return f_->site_points[v]; }
  /// The closest point of site s to p; `exact_site` is the end point's site
  /// where that is a segment's end.
  Vec2 closest(SiteId s, Vec2 p, SiteId& exact_site) const;
  /// The nearest site to p (ring search over the grid), ties to the smaller site.
  double nearest_site(Vec2 p, SiteId& best, Vec2& best_point) const;
  /// The winding number of the one-sided obstacle boundaries around p: 1 in free space.
  int winding(Vec2 p) const;
  /// Smallest t >= lo at which some site other than s is as near to
  /// c + t u as c is (|c + t u - site| = t): the disk tangent to s at c grows
  /// along u until it touches another site.  Searched in grid boxes that
  /// double until the answer is nearer than anything outside them.
  double retract(SiteId s, Vec2 c, Vec2 u, double lo, SiteId& hit) const;
  /// Everything nearest() says but the ECM edge it lands on.  False when p is
  /// not in free space (then `out` says where it is).
  bool locate(Vec2 p, Nearest& out) const;
  /// Whether `foot`, a closest point on site s, is an obstacle corner or a point obstacle.
  bool corner(SiteId s, Vec2 foot) const;
  /// A retraction's portal: its two closest points, left and right of the direction `d` of travel there.
  Route::Portal retraction_portal(const Nearest& n, Vec2 d) const;
  /// The route's first portal, at the start's retraction: travelling to the
  /// first of `points` (start, retraction, ...) past it, or to the goal.
  Route::Portal start_portal(const Nearest& s, const std::vector<Vec2>& points, Vec2 goal) const;
  /// Its last, at the goal's retraction (the last of `points`): travelling
  /// from the last point before it, or from the start.
  Route::Portal goal_portal(const Nearest& g, const std::vector<Vec2>& points, Vec2 start) const;

  /// Grid units from world units and back (as the ECM's writers place nodes).
  LPoint grid_point(Vec2 w) const;
  Vec2 world(const LPoint& q) const;
  /// The bisector piece of sites a and b from P to Q (grid units): its arc
  /// length and least clearance, in grid units (node_geometry.h).
  void measure(SiteId a, SiteId b, const LPoint& P, const LPoint& Q, long double& length,
               long double& min_clearance) const {
    piece_measure(site_shape(sites_, a), site_shape(sites_, b), P, Q, length, min_clearance);
  }
  double step() const { return sites_.grid.step; }

 private:
  const EcmFile* f_ = nullptr;
  Sites sites_;
  SiteGrid grid_;
};

}  // namespace tecm::query_detail
