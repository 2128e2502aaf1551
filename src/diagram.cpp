#include "tiled_ecm/src/diagram.h"

namespace tecm {

TileInput TileInput::whole(const Sites& sites) {
  TileInput t;
  t.sites = &sites;
  t.points = sites.isolated;
  t.segments.resize(sites.segments.size());
  for (std::uint32_t i = 0; i < t.segments.size(); ++i) t.segments[i] = i;
  const auto box = integer_bounds(sites.points);
  t.has_focus = box.has_value();
  if (box) t.focus = *box;
  return t;
}

}  // namespace tecm
