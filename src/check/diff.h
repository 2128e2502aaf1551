// Comparing two ECMs: by their defining sites (`tiled_ecm diff`: the same
// topology and positions within a tolerance, whatever the order or the
// backend), and bit for bit (the tiled-equals-single-tile contract).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tiled_ecm/io/ecm_h5.h"

namespace tecm {

struct DiffReport {
  static constexpr std::size_t kKept = 10;
  std::uint64_t count = 0;         ///< differences found
  std::vector<std::string> first;  ///< the first kKept, one line each
  double tolerance_world = 0;      ///< the tolerance used, world units
  bool same() const { return count == 0; }
};

/// Compares a and b (named name_a and name_b in the messages) by their
/// defining-site keys: every vertex of one is a vertex of the other with the
/// same sites, degree and, within `tolerance` times a's extent, position and
/// clearance; every edge has the same ends, site pairs and nodes.
DiffReport diff_ecms(const EcmFile& a, const EcmFile& b, double tolerance, std::string_view name_a,
                     std::string_view name_b);

/// The first array element at which a and b differ bit for bit ("vertex 12",
/// "edges 40 vs 41"), "" when they are equal.
std::string first_bitwise_difference(const Ecm& a, const Ecm& b);

}  // namespace tecm
