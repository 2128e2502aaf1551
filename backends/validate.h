// Validation of a backend's diagram against its sites, and the backend that
// recomputes a diagram that fails with the exact one (CGAL).
//
// Boost.Polygon's construct_voronoi is fast but not always right on
// near-degenerate input (Debian's 1.74 misplaces some point-point-segment
// circle events, boostorg/polygon#66): a star of walls through one point gave
// a diagram with vertices whose circles hold other sites, and an ECM that was
// wrong with exit 0.  So no diagram is taken on trust.  Every vertex is placed
// by the canonical routine from its key and its circle must be empty of the
// input's sites; every finite edge's sites must define both its end vertices
// and its midpoint must be nearest to them; every infinite edge must be a ray
// of a line bisector with no site nearer along it.  The tests are in long
// double.  "Nearer" allows for the error of the tested point's position
// (about 1e-9 of its radius r, far above the canonical routine's rounding)
// as far as it can move the difference of the two distances, |u_s - u_a|
// times it (u: unit vectors from the contact points), plus 1e-17 r: far from
// two sites close together a flat 1e-9 r hides swapped cells (DESIGN.md §6).
// A vertex of four or more sites must be one point, exactly (one_point.h):
// below what long double resolves Boost merges two vertices into one.  A
// site that ties with a vertex's own within the tolerance is compared with
// its circle exactly where the vertex's point can be computed; one that ties
// with an edge's own two at its midpoint (an edge 10^15 steps out that a
// third site is 0.011 steps nearer to) is compared with them at 256 bits, at
// the point of their bisector there.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "tiled_ecm/backends/backend.h"

namespace tecm {

/// "" when the diagram passes, else what failed, in grid coordinates.  With
/// `place`, a diagram that passes leaves there every vertex placed as
/// solve_node places it (the validation solves them all anyway).
std::string validate_diagram(const TileInput& input, const Diagram& d, std::vector<NodeSolution>* place = nullptr);

/// A backend whose every diagram is validated.  One that fails is recomputed
/// by `exact` (which must not be `primary`) and marked as a fallback with the
/// reason.  If the exact one's diagram fails as well, it is kept all the same
/// (its predicates are exact; the long double test is what cannot decide
/// there) and counted as undecided; with no exact backend the primary is
/// the exact one, and its diagram is kept and counted the same way.
class ValidatingBackend final : public Backend {
 public:
  ValidatingBackend(const Backend& primary, const Backend* exact) : primary_(primary), exact_(exact) {}
  std::string_view name() const override { return primary_.name(); }
  Status build(const TileInput& input, Diagram& out) const override;
  BackendReport report() const override { return primary_.report(); }

  /// Diagrams validated, and those that failed and were recomputed.
  std::uint64_t calls() const { return calls_.load(); }
  std::uint64_t recomputed() const { return recomputed_.load(); }
  std::uint64_t undecided() const { return undecided_.load(); }

 private:
  const Backend& primary_;
  const Backend* exact_;
  mutable std::atomic<std::uint64_t> calls_{0}, recomputed_{0}, undecided_{0};
};

}  // namespace tecm
