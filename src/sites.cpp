#include "tiled_ecm/src/sites.h"

#include <algorithm>
#include <fmt/format.h>
#include <string>

namespace tecm {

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
