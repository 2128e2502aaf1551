// The Explicit Corridor Map (DESIGN.md §1, §9) as plain arrays in canonical
// order, ready for HDF5.  Positions are in world units.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tiled_ecm/src/diagram.h"
#include "tiled_ecm/src/sites.h"

namespace tecm {

struct EcmVertex {
  double x = 0, y = 0, clearance = 0;
  std::uint32_t degree = 0;     ///< 1, or >= 3 (2 only for the one vertex that opens a closed loop)
  std::uint32_t component = 0;
  std::uint32_t site_offset = 0, site_count = 0;  ///< its defining sites in Ecm::vertex_sites
  friend bool operator==(const EcmVertex&, const EcmVertex&) = default;
};

struct EcmEdge {
  std::uint32_t v0 = 0, v1 = 0;
  std::uint32_t node_offset = 0, node_count = 0;  ///< its nodes in Ecm::nodes, v0 first, v1 last
  double length = 0, min_clearance = 0;
  friend bool operator==(const EcmEdge&, const EcmEdge&) = default;
};

/// A node along an edge with its closest points on the sites to the left and
/// right of the direction of travel (v0 to v1).
struct EcmNode {
  double x = 0, y = 0, clearance = 0;
  double left_x = 0, left_y = 0, right_x = 0, right_y = 0;
  SiteId left_site = 0, right_site = 0;
  friend bool operator==(const EcmNode&, const EcmNode&) = default;
};

struct EcmComponent {
  std::uint32_t vertices = 0, edges = 0;
  friend bool operator==(const EcmComponent&, const EcmComponent&) = default;
};

struct Ecm {
  std::vector<EcmVertex> vertices;
  std::vector<SiteId> vertex_sites;
  std::vector<EcmEdge> edges;
  std::vector<EcmNode> nodes;
  std::vector<EcmComponent> components;
  std::uint64_t event_points = 0;  ///< nodes of degree 2 (interior nodes of edges)

  /// Structural invariants (indices in range, degrees match, nodes chain up).
  std::string validate() const;
  friend bool operator==(const Ecm&, const Ecm&) = default;
};

}  // namespace tecm
