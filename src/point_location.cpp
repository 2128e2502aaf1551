#include "tiled_ecm/src/point_location.h"

#include <algorithm>

namespace tecm {

bool even_odd_step(const DirectedEdge& e, const IPoint& q2, bool& inside) {
  const IPoint a{2 * e.a.x, 2 * e.a.y}, b{2 * e.b.x, 2 * e.b.y};
  const int o = orient(a, b, q2);
  if (o == 0 && std::min(a.x, b.x) <= q2.x && q2.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= q2.y &&
      q2.y <= std::max(a.y, b.y))
    return false;
  if ((a.y > q2.y) != (b.y > q2.y) && ((b.y > a.y) ? o > 0 : o < 0)) inside = !inside;
  return true;
}

int classify_doubled(const IPoint& q2, std::span<const DirectedEdge> edges) {
  bool inside = false;
  for (const DirectedEdge& e : edges)
    if (!even_odd_step(e, q2, inside)) return 0;
  return inside ? 1 : -1;
}

}  // namespace tecm
