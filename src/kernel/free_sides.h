// Where free space F lies around each site (DESIGN.md §1): on the left of a
// boundary segment, on both sides of a thin wall, and in the free sectors
// around a point.  Built once from the whole scene's sites and shared read-only
// by every tile, so that tiles decide "is this piece in F" and "which corner
// node does this edge end at" the same way the single-tile build does.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "tiled_ecm/src/diagram.h"
#include "tiled_ecm/src/kernel/node_geometry.h"
#include "tiled_ecm/src/sites.h"

namespace tecm {

class FreeSides {
 public:
  explicit FreeSides(const Sites& sites);

  /// Whether m, whose nearest site is `site`, lies in F.
  bool free_at(SiteId site, const LPoint& m) const;

  /// The face of the site graph around point `pt` that contains the
  /// direction to m, as an id among the faces at `pt` (the first of pt's
  /// rays, by angle, on that face's boundary cycle).  Corner nodes at one point
  /// are one node per face: walls meeting at a point inside one room give one
  /// vertex there, while rooms touching at a corner, or a room closed off by
  /// walls, stay apart.
  std::uint32_t cluster_at(std::uint32_t pt, const LPoint& m) const;

  const Sites& sites() const { return sites_; }

 private:
  // A ray is the half-edge leaving its point: 2j runs a -> b along segment
  // j, 2j + 1 runs b -> a.  Its angle is computed when needed (4 bytes a ray
  // instead of 16: at 10M segments, 240 MB of a tiled build's steady memory).
  // Directions need not be exact: m is well away from every ray (it is
  // nearer to the site than to any other, at positive clearance).
  double angle(std::uint32_t half_edge) const;
  /// The index in rays_ of a half-edge, among its tail point's rays.
  std::uint32_t position_of(std::uint32_t half_edge) const;
  const std::uint32_t* ray_clockwise_of(std::uint32_t pt, const LPoint& m) const;
  void trace_faces();

  const Sites& sites_;
  std::vector<std::uint32_t> offset_;  ///< point i's rays: rays_[offset_[i], offset_[i + 1]), by angle
  std::vector<std::uint32_t> rays_;    ///< half-edges leaving each point
  // The face left of each ray, as the index among its point's rays of the
  // first ray on the same boundary cycle: a byte a ray (kWideLabel: in
  // wide_label_) instead of a global cycle id's four, since only faces at
  // one point are ever told apart (at 100M segments, 600 MB less).
  static constexpr std::uint8_t kWideLabel = 255;
  std::vector<std::uint8_t> label_;
  std::unordered_map<std::uint32_t, std::uint32_t> wide_label_;
};

}  // namespace tecm
