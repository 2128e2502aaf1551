#include "src/diagram.h"

namespace tecm {

TileInput TileInput::whole(const Sites& sites) {
  TileInput t;
  t.sites = &sites;
  t.points = sites.isolated;
  t.segments.resize(sites.segments.size());
  for (std::uint32_t i = 0; i < t.segments.size(); ++i) t.segments[i] = i;
  t.has_focus = integer_bounds(sites.points, t.focus);
  return t;
}

}  // namespace tecm
