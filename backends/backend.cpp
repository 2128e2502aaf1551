#include "backends/backend.h"

#include <algorithm>

#include "backends/boost/boost_backend.h"
#include "backends/cgal/cgal_backend.h"
#include "backends/gpu/gpu_backend.h"

namespace tecm {

TileInput TileInput::whole(const Sites& sites) {
  TileInput t;
  t.sites = &sites;
  t.points = sites.isolated;
  t.segments.resize(sites.segments.size());
  for (std::uint32_t i = 0; i < t.segments.size(); ++i) t.segments[i] = i;
  if (!sites.points.empty()) {
    t.has_focus = true;
    t.focus[0] = t.focus[2] = sites.points[0].x;
    t.focus[1] = t.focus[3] = sites.points[0].y;
    for (const IPoint& p : sites.points) {
      t.focus[0] = std::min(t.focus[0], p.x);
      t.focus[1] = std::min(t.focus[1], p.y);
      t.focus[2] = std::max(t.focus[2], p.x);
      t.focus[3] = std::max(t.focus[3], p.y);
    }
  }
  return t;
}

std::unique_ptr<Backend> make_backend(std::string_view name, const BackendOptions& options, Status& error) {
  if (name == "boost") return make_boost_backend();
  if (name == "cgal") return make_cgal_backend();
  if (name == "gpu") return make_gpu_backend(GpuOptions{options.gpu_resolution}, error);
  error = Status::usage("unknown backend '" + std::string(name) + "'; available: boost, cgal, gpu");
  return nullptr;
}

std::unique_ptr<Backend> make_backend(std::string_view name, Status& error) { return make_backend(name, {}, error); }

std::vector<std::string> backend_names() { return {"boost", "cgal", "gpu"}; }

}  // namespace tecm
