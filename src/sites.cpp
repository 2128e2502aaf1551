#include "tiled_ecm/src/sites.h"

#include <algorithm>
#include <fmt/format.h>
#include <string>

namespace tecm {

std::optional<IBox> integer_bounds(const SitePoints& points) {
  if (points.empty()) return std::nullopt;
  const PackedPoint first = points.packed().front();
  std::int32_t x0 = first.x, y0 = first.y, x1 = first.x, y1 = first.y;
  for (const PackedPoint& p : points.packed()) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  return IBox{x0, y0, x1, y1};
}

std::string Sites::validate() const {
  for (std::size_t i = 1; i < points.size(); ++i)
    if (!(points[i - 1] < points[i])) return fmt::format("points not sorted and unique at {}", i);
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const SiteSegment& s = segments[i];
    if (s.a >= points.size() || s.b >= points.size() || s.a == s.b) return fmt::format("bad segment {}", i);
    if (i > 0 && !(std::minmax(segments[i - 1].a, segments[i - 1].b) < std::minmax(s.a, s.b)))
      return fmt::format("segments not sorted and unique at {}", i);
  }
  for (std::uint32_t p : isolated)
    if (p >= points.size()) return "bad isolated point";
  return "";
}

}  // namespace tecm
