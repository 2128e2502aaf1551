// Whether the sites of a vertex with four or more of them meet at one point,
// decided exactly where the point is rational.
//
// A backend that rounds merges two vertices a sliver apart into one vertex
// of all their sites (Boost: circle events within a few ulps of each other).
// The lost piece between them can be a fraction of a grid step long (an
// end P of two segments that turn there by 1e-6, 0.3 steps from a wall: the
// piece of P's cell between the segments' perpendiculars at P is 2e-7 steps
// long), far below what a long double test of distances resolves.  But the
// key itself says where its point must be, through conditions that are
// linear in it:
//  - a segment S of the key and its end P: the cells of S and P meet only on
//    S's perpendicular at P;
//  - two points of the key: their bisector;
//  - two segments whose directions have rational length (axis-aligned ones,
//    3-4-5 ones) seen from the same sides as the backend's vertex: one of the
//    two bisectors of their lines.
// Two independent conditions give the point, with rational coordinates; each
// site of the key must then be exactly as near, and a segment must reach it
// (the point within its closed strip; sides play no part, the diagram is of
// the segments alone, inside obstacles too).  Exactly computed in
// GMP integers (homogeneous coordinates, no gcd), or in 128-bit integers where
// the point is a grid point below 2^30 (one_point_fast: the degenerate
// vertices of axis-aligned scenes, half of a grid of squares' vertices).  The
// first two kinds of condition are necessary, so two of
// them that cannot both hold make the key impossible.  Keys with too few
// linear conditions (a circle through two segments at general angles and a
// point) are undecided here.
#pragma once

#include <memory>
#include <optional>
#include <span>

#include "tiled_ecm/src/diagram.h"

namespace tecm {

enum class KeyPoint {
  one,         ///< the sites meet at one point: a vertex of the exact diagram (a degenerate one)
  none,        ///< no one point is equally near all of them: two or more vertices merged
  undecided,   ///< not decided here (the point is not rational, or too few conditions)
};

/// `key`: sorted site ids, four or more; `hint`: the backend's position of
/// the vertex (grid units), used for the sides of segments and to choose
/// between two roots.
KeyPoint one_point_of_key(const Sites& sites, std::span<const SiteId> key, const Vec2& hint);

/// one_point_of_key(...) == KeyPoint::one: the exact test the medial axis's
/// collapse step asks (src/medial_axis.h, OnePointTest).
bool meet_at_one_point(const Sites& sites, std::span<const SiteId> key, const Vec2& hint);

/// The same test in 128-bit integers, where it applies (coordinates below
/// 2^30, the point a grid point found from conditions with integer
/// coefficients: the degenerate vertices of axis-aligned scenes); nullopt
/// where it does not.  one_point_of_key tries it first.
std::optional<KeyPoint> one_point_fast(const Sites& sites, std::span<const SiteId> key, const Vec2& hint);

/// The exact point of a key of three or more sites, where it is rational or
/// a root in Q(sqrt D) along a line of condition, to ask exactly whether
/// another site is nearer: a near tie that the long double test cannot
/// decide (Boost has flipped the Delaunay edge of four nearly cocircular
/// sites 0.8 grid steps from their common point).
class ExactVertex {
 public:
  /// The point, with `verdict` one; or nullopt with verdict none (no one
  /// point) or undecided.
  static std::optional<ExactVertex> of(const Sites& sites, std::span<const SiteId> key, const Vec2& hint,
                                       KeyPoint& verdict);
  /// The sign of (the distance from the point to site s) - (its sites'):
  /// -1 nearer, 0 as near, +1 farther.  Exact.
  int compare(const Sites& sites, SiteId s) const;

  ExactVertex(ExactVertex&&) noexcept;
  ExactVertex& operator=(ExactVertex&&) noexcept;
  ~ExactVertex();

 private:
  ExactVertex();
  struct Where;
  std::unique_ptr<Where> where_;  ///< the point, and its squared distance to the key's first site
};

}  // namespace tecm
