#include "tiled_ecm/backends/backend.h"

#include "tiled_ecm/backends/boost/boost_backend.h"
#include "tiled_ecm/backends/cgal/cgal_backend.h"
#include "tiled_ecm/backends/gpu/gpu_backend.h"

namespace tecm {

std::uint64_t BackendReport::counter(std::string_view name) const {
  for (const auto& [key, value] : fields)
    if (key == name) {
      if (const auto* u = std::get_if<std::uint64_t>(&value)) return *u;
    }
  return 0;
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
