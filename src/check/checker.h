// The independent checker behind `tiled_ecm check SCENE.pri FILE.ecm.h5`
// (DESIGN.md §2.4).  It trusts nothing the builder computed: it reads the
// file's normalized sites and ECM, and the scene as written, and verifies
//
//   - every node (vertex and event point) is equidistant to its left and
//     right closest points, those lie on the named sites, and no site is
//     nearer (a uniform grid of the sites; tolerance 1e-9 of the extent; a
//     comparison too close for long double to call is decided in GMP);
//   - points sampled along every edge piece (pulled onto the bisector of the
//     piece's two sites, so curved pieces are followed) lie in free space of
//     the scene as written (its polygons, holes, rects, circles, boundary),
//     and have no site nearer than their two;
//   - every vertex has one incident edge per gap between the directions of
//     its closest points (an edge dropped or added changes that);
//   - the number of ECM components equals the number of free-space
//     components, counted independently as the bounded faces of the site
//     graph whose left side is free;
//   - Held's imprecision 1 - sqrt(min d^2 / max d^2) over the distances from
//     each node to its defining sites, with d^2 exact in GMP rationals, and
//     its floor: the same measure of the exact node rounded to doubles
//     (src/check/floor.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/scene.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

struct CheckOptions {
  double tolerance = 1e-9;       ///< relative to the scene's extent
  std::size_t max_failures = 20; ///< failures listed in full; the rest are counted
};

struct CheckReport {
  std::vector<std::string> failures;  ///< the first max_failures, each naming what and where
  std::uint64_t failure_count = 0;
  std::uint64_t nodes = 0, samples = 0, vertices = 0;
  std::uint64_t ecm_components = 0, free_components = 0;
  double held_mean = 0, held_max = 0;
  /// The floor: Held's measure of the exact nodes (MPFR, 256 bits) rounded
  /// correctly to doubles, over the floor_nodes nodes whose sites determine
  /// one; floor_held_mean is the stored nodes' mean over those same nodes.
  double floor_mean = 0, floor_max = 0, floor_held_mean = 0;
  std::uint64_t floor_nodes = 0;
  /// Of those, the stored nodes that are the exact node rounded correctly
  /// (both coordinates the same doubles).
  std::uint64_t floor_same = 0;
  /// Nodes of four or more sites that do not all meet one point (a collapse
  /// of vertices a sliver apart): no exact node, so not in the floor.
  std::uint64_t floor_unmet = 0;
  double tolerance_world = 0;
  bool ok() const { return failure_count == 0; }
};

Status check_ecm(const Scene& scene, const EcmFile& file, const CheckOptions& options, CheckReport& report);

}  // namespace tecm
