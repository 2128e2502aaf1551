// A node as the canonical solve places it: the small value type that the
// diagram (src/diagram.h) carries from a validating backend to the medial
// axis, and that the kernel's solvers (node_geometry.h) write.
#pragma once

namespace tecm {

struct LPoint {
  long double x = 0, y = 0;
};

struct NodeSolution {
  LPoint q;             ///< grid units
  long double r = 0;    ///< grid units
  /// A bound, with a margin, on q's error from the solve (grid units; the
  /// roundings of storing and converting q come on top).
  double error = 0;
  /// Solved in __float128 (a poorly conditioned node): the rounding step
  /// goes on to MPFR where q is too near a midpoint, as a second __float128
  /// solve would give the same bits.
  bool wide = false;
};

}  // namespace tecm
