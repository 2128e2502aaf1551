// The bisector curve of two sites and its crossings with axis-parallel lines:
// the one canonical function behind seam points (DESIGN.md §3).  Two tiles
// that share a seam compute the crossings of the same site pair with the same
// line from the sites alone, so they get bitwise the same points, and decide
// on which side of the line any stretch of the curve lies by counting those
// crossings, never by rounding a point near the line.
//
// Curves: two points, two segments (the angle bisector on the sides where the
// piece lies) and a segment with its own endpoint (the perpendicular there) give
// lines; a point and a segment give the parabola with the point as focus.
// Every curve has a parameter t that grows along it: the projection onto the
// line's direction, or onto the parabola's directrix.
#pragma once

#include <cstdint>
#include <vector>

#include "tiled_ecm/src/diagram.h"
#include "tiled_ecm/src/kernel/node_geometry.h"
#include "tiled_ecm/src/sites.h"

namespace tecm {

struct Bisector {
  enum class Kind : std::uint8_t { none, line, parabola };
  Kind kind = Kind::none;
  SiteId a = 0, b = 0;     ///< the sites, a < b
  std::uint8_t sides = 0;  ///< two segments: which sides of them the curve lies on (bit 0: of a, bit 1: of b)
  LPoint o, d;             ///< line: the points o + s d; t = (m - o) . d
  IPoint focus, base, dir, toward;  ///< parabola: focus, a directrix point, its direction, the normal toward the focus
};

/// The curve that the bisector piece of sites a and b passing through `on_piece`
/// lies on (on_piece decides between the two angle bisectors of two segments).
/// Kind::none when the sites have no such curve (a point on the line of a
/// segment it is not an endpoint of).
Bisector make_bisector(const Sites& sites, SiteId a, SiteId b, const LPoint& on_piece);

/// The curve parameter of a point (on or near the curve).
long double bisector_param(const Bisector& c, const LPoint& m);

/// The point of the curve at parameter t (bisector_param's inverse).
LPoint bisector_point(const Bisector& c, long double t);

struct Crossing {
  long double t = 0;
  LPoint q;                      ///< q's coordinate on the line's axis is the line's, exactly
  std::uint8_t multiplicity = 1; ///< 2 where the curve touches the line
};

/// The crossings of the curve with the line {axis coordinate == coord}
/// (axis 0: x = coord, 1: y = coord), at most two, by increasing t.
int bisector_crossings(const Bisector& c, int axis, std::int64_t coord, Crossing out[2]);

/// On which side of that line the curve is at parameter t, given its
/// crossings: +1 where the axis coordinate is >= coord, -1 where it is below.
/// t must not be a crossing's own parameter.
int bisector_side(const Bisector& c, int axis, std::int64_t coord, const Crossing* crossings, int count, long double t);

}  // namespace tecm

namespace tecm {

/// An infinite diagram edge as rays of its line bisector: from `from` in the
/// direction sign * c.d.  One ray when the edge has a finite vertex (the way
/// along which that vertex's other sites are farther), two for a whole line.
struct EdgeRay {
  LPoint from;
  int sign = 1;
};

/// The rays of infinite edge e (one of v0, v1 is Diagram::kNone); 0 when its
/// bisector is not a line (not expected of a Voronoi diagram).
int infinite_edge_rays(const Sites& sites, const Diagram& d, const std::vector<NodeSolution>& place,
                       const Diagram::Edge& e, Bisector& c, EdgeRay out[2]);

/// A point on ray r at distance `dist` from its start.
LPoint ray_point(const Bisector& c, const EdgeRay& r, long double dist);

}  // namespace tecm
