#include "tiled_ecm/src/grid.h"

#include <cmath>
#include <fmt/format.h>

#include "tiled_ecm/src/text.h"

namespace tecm {

Status choose_grid(const Bbox& box, double user_step, GridSpec& out) {
  if (box.empty()) return Status::bad_input("the scene is empty: no boundary and no obstacles");
  if (user_step < 0 || !std::isfinite(user_step))
    return Status::usage(
        fmt::format("--grid must be a positive number of world units per step; found {}", format_double(user_step)));
  GridSpec g;
  if (user_step > 0) {
    g.automatic = false;
    g.step = user_step;
    const double reach = std::max({std::fabs(box.xmin), std::fabs(box.xmax), std::fabs(box.ymin),
                                   std::fabs(box.ymax)}) / user_step;
    if (!(reach <= kMaxGridSteps))
      return Status::bad_input(
          fmt::format("with --grid {} the scene reaches {} steps from the origin; the int32 grid holds at most "
                      "2147483647: choose a coarser --grid",
                      format_double(user_step), format_double(std::round(reach))));
  } else {
    const double extent = std::max(box.extent(), 1e-300);
    int e = static_cast<int>(std::ceil(std::log2(extent / kDefaultGridSteps)));
    // log2 may round; settle on the smallest e with extent / 2^e <= 2^30.
    while (std::ldexp(extent, -e) > kDefaultGridSteps) ++e;
    while (std::ldexp(extent, -(e - 1)) <= kDefaultGridSteps) --e;
    // No finer than the doubles where the scene lies: a scene 0.06 units
    // wide 2.3e6 from the origin would get steps of 2^-34, a quarter of an
    // ulp there, and its grid points (the sites it writes, the nodes'
    // frames) would not be doubles.  Its input is on that ulp's grid anyway.
    const double reach = std::max({std::fabs(box.xmin), std::fabs(box.xmax), std::fabs(box.ymin), std::fabs(box.ymax)});
    if (reach > 0 && std::isfinite(reach)) e = std::max(e, std::ilogb(reach) - 52);
    g.step = std::ldexp(1.0, e);
    g.step_log2 = e;
    const double cx = 0.5 * (box.xmin + box.xmax), cy = 0.5 * (box.ymin + box.ymax);
    g.origin = {std::round(cx / g.step) * g.step, std::round(cy / g.step) * g.step};
  }
  g.span_steps = box.extent() / g.step;
  out = g;
  return {};
}

}  // namespace tecm
