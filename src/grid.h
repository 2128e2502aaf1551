// The integer grid that normalization snaps to (DESIGN.md §4).
//
// A world coordinate x becomes the integer round((x - origin) / step).  The
// default step is a power of two, the smallest for which the scene (its
// boundary, or the default boundary) spans at most 2^30 steps; a power of two
// keeps integer (and dyadic) input coordinates exact, and the origin, a
// multiple of the step at the scene's centre, makes a translated scene snap to
// the same integers.  Boost.Polygon needs int32 coordinates: 2^30 steps leave a
// factor of two of headroom on each side for windows that reach past the scene.
#pragma once

#include <cmath>
#include <cstdint>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

/// The most steps a scene may span with a user-chosen grid (int32).
inline constexpr double kMaxGridSteps = 2147483647.0;
/// The span the default grid aims at.
inline constexpr double kDefaultGridSteps = 1073741824.0;  // 2^30

struct GridSpec {
  double step = 1;     ///< world units per grid step
  Vec2 origin{0, 0};   ///< world position of integer (0, 0)
  int step_log2 = 0;   ///< step == 2^step_log2 when the step is the default; else 0
  bool automatic = true;
  /// Grid steps across the scene's longer side.
  double span_steps = 0;
};

/// The grid for a scene whose extent (boundary included) is `box`.
/// `user_step` 0 picks the default; otherwise the step is user_step world units
/// and the origin is (0, 0), and the scene must fit within +-(2^31 - 1) steps.
Status choose_grid(const Bbox& box, double user_step, GridSpec& out);

/// World coordinates to the grid's integers (the nearest grid point) and back.
/// Normalization and the importers (import/) snap with this one rule.
class Snapper {
 public:
  explicit Snapper(const GridSpec& g) : g_(g) {}
  IPoint operator()(double x, double y) const {
    return {std::llround((x - g_.origin.x) / g_.step), std::llround((y - g_.origin.y) / g_.step)};
  }
  double step() const { return g_.step; }
  Vec2 world(const IPoint& p) const {
    return {g_.origin.x + static_cast<double>(p.x) * g_.step, g_.origin.y + static_cast<double>(p.y) * g_.step};
  }

 private:
  GridSpec g_;
};

}  // namespace tecm
