#include "backends/backend.h"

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
  t.has_focus = integer_bounds(sites.points, t.focus);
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
