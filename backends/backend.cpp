#include "backends/backend.h"

#include "backends/boost/boost_backend.h"
#include "backends/cgal/cgal_backend.h"

namespace tecm {

TileInput TileInput::whole(const Sites& sites) {
  TileInput t;
  t.sites = &sites;
  t.points = sites.isolated;
  t.segments.resize(sites.segments.size());
  for (std::uint32_t i = 0; i < t.segments.size(); ++i) t.segments[i] = i;
  return t;
}

std::unique_ptr<Backend> make_backend(std::string_view name, Status& error) {
  if (name == "boost") return make_boost_backend();
  if (name == "cgal") return make_cgal_backend();
  error = Status::usage("unknown backend '" + std::string(name) + "'; available: boost, cgal");
  return nullptr;
}

std::vector<std::string> backend_names() { return {"boost", "cgal"}; }

}  // namespace tecm
