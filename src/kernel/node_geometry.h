// The canonical geometry routine (DESIGN.md §2.3): every position, clearance
// and closest point of the ECM is computed here from the defining sites alone,
// in long double on integer grid coordinates, so that any backend and any tile
// give bitwise-identical numbers for the same sites.
//
// A node is the centre q of a circle of radius r touching its sites: |q - p| = r
// for a point site p, and n.(q - P) = s |n| r for a segment P->Q with left
// normal n, s = +1 or -1 for the side q is on.  A point that is an endpoint of a
// segment site adds the linear condition (Q - P).(q - p) = 0 instead.  The
// linear conditions (lines, those perpendiculars, and differences of the point
// equations) are solved directly when three are independent, else two of them
// and one point equation give a quadratic; the backend's hint only chooses
// the side s of each line and between the two roots.
//
// Error: the inputs are integers below 2^31; the solution is the long double
// (64-bit mantissa) evaluation of closed forms, so positions carry a relative
// error around 1e-17 of the coordinates for well-conditioned nodes, growing as
// the defining sites become nearly degenerate.
#pragma once

#include <span>

#include "tiled_ecm/src/diagram.h"
#include "tiled_ecm/src/kernel/node_solution.h"
#include "tiled_ecm/src/sites.h"

namespace tecm {

/// A site's geometry in grid units.
struct SiteShape {
  bool segment = false;
  IPoint p, q;  ///< the point, or the segment p -> q
  SegmentSide side = SegmentSide::both;
};
SiteShape site_shape(const Sites& sites, SiteId id);

/// A grid coordinate in world units, as every output writes it.
inline double to_world(long double v, double origin, double step) {
  return static_cast<double>(static_cast<long double>(origin) + static_cast<long double>(step) * v);
}

/// Solves for the node of `ids` (sorted, at least 3).  False if the sites do
/// not determine a point (a backend bug or an unsupported degeneracy).  On a
/// grid whose step is a power of two, the position gives through to_world
/// the exact node's world coordinates correctly rounded (but where a
/// coordinate is far smaller than the origin's).  With `unrounded`, also
/// the solution before that rounding step moved it (in a world whose doubles
/// are as coarse as its steps, by up to a 64th of its radius): the place to
/// test the sites' distances at.
bool solve_node(const Sites& sites, std::span<const SiteId> ids, const Vec2& hint, NodeSolution& out,
                NodeSolution* unrounded = nullptr);

/// Every circle that touches all of `ids` (sorted, at least 3; a segment
/// clamped to its ends): each choice of sides and roots of the canonical
/// equations, solved as solve_node would, without duplicates.  At most `cap`
/// are written to `out`; returns how many there are (the GPU backend's search
/// for the next vertex along a bisector).
int solve_node_all(const Sites& sites, std::span<const SiteId> ids, NodeSolution* out, int cap);

/// The point of a site nearest to q (segments: the projection, clamped).
LPoint closest_point(const SiteShape& s, const LPoint& q);

/// Distance from q to a site.
long double site_distance(const SiteShape& s, const LPoint& q);

/// The point halfway along the bisector piece of sites a and b between nodes u
/// and w (for a parabola: at the middle of the projections onto the segment).
LPoint piece_midpoint(const SiteShape& a, const SiteShape& b, const LPoint& u, const LPoint& w);

/// Arc length and least clearance of that bisector piece.
void piece_measure(const SiteShape& a, const SiteShape& b, const LPoint& u, const LPoint& w, long double& length,
                   long double& min_clearance);

}  // namespace tecm
