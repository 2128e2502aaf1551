// GIS vector data as a scene (docs/IMPORT.md "GIS vector data"): the
// primitives libtiled_ecm_ogr.so reads (import/ogr_module.h), loaded on first
// use, become obstacles, walls and point obstacles, or with --free-space the
// polygons are the free area (import/free_region.h).
#include <dlfcn.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "tiled_ecm/import/free_region.h"
#include "tiled_ecm/import/importers.h"
#include "tiled_ecm/import/ogr_module.h"
#include "tiled_ecm/src/grid.h"

namespace tecm {
namespace {

constexpr const char* kModule = "libtiled_ecm_ogr.so";

/// Where the module may be: $TECM_OGR_MODULE, beside the binary, in the
/// install's lib/tiled_ecm (found from the binary, then as configured), and
/// where this tree built it.
std::vector<std::string> module_places() {
  std::vector<std::string> places;
  if (const char* env = std::getenv("TECM_OGR_MODULE"); env && *env) places.emplace_back(env);
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    places.push_back((exe.parent_path() / kModule).string());
    places.push_back((exe.parent_path().parent_path() / TECM_OGR_MODULE_LIBDIR / "tiled_ecm" / kModule).string());
  }
  places.emplace_back(TECM_OGR_MODULE_INSTALLED);
  places.emplace_back(TECM_OGR_MODULE_BUILT);
  return places;
}

Status load_module(OgrReadFunction& out) {
  static std::once_flag once;
  static OgrReadFunction function = nullptr;
  static std::string failure;
  std::call_once(once, [] {
    std::string tried;
    for (const std::string& place : module_places()) {
      std::error_code ec;
      if (!std::filesystem::exists(place, ec)) {
        tried += (tried.empty() ? "" : ", ") + place;
        continue;
      }
      void* handle = ::dlopen(place.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) {
        failure = fmt::format("cannot load {}: {}", place, ::dlerror());
        return;
      }
      function = reinterpret_cast<OgrReadFunction>(::dlsym(handle, "tecm_read_ogr"));
      if (!function) failure = fmt::format("{} has no tecm_read_ogr: not this build's module", place);
      return;  // kept loaded for the process
    }
    failure = fmt::format(
        "GIS input needs tiled_ecm's GDAL module {}, which is in none of: {} (set TECM_OGR_MODULE "
        "to its path)",
        kModule, tried);
  });
  out = function;
  return function ? Status{} : Status::unavailable(failure);
}

Status add(SceneSink& sink, const OgrItem& it, const std::string& path) {
  Status s = sink.add(it.kind, it.values, 0);
  if (s.ok()) return s;
  return Status::bad_input(fmt::format("{}: {}", it.where, s.message()), SourceLocation{path});
}

}  // namespace

Status read_ogr_file(const std::string& path, SceneSink& sink, const ImportOptions& o, ImportReport& report) {
  report.format = SceneFormat::ogr;
  OgrReadFunction read = nullptr;
  TECM_RETURN_IF_ERROR(load_module(read));
  std::vector<OgrItem> items;
  TECM_RETURN_IF_ERROR(read(path, o, report, items));
  if (items.empty())
    return Status::bad_input(fmt::format("no geometry: {} feature(s) read, none with a point, line or polygon{}",
                                         report.features, o.where.empty() ? "" : " (after --where)"),
                             SourceLocation{path});
  if (!o.free_space) {
    for (const OgrItem& it : items) TECM_RETURN_IF_ERROR(add(sink, it, path));
    return {};
  }
  // Free space: the union of the polygons less their holes, in their box.
  Bbox box;
  for (const OgrItem& it : items)
    if (it.kind == Kind::polygon)
      for (std::size_t i = 0; i + 1 < it.values.size(); i += 2) box.add(it.values[i], it.values[i + 1]);
  if (box.empty())
    return Status::bad_input("--free-space: no polygon to be the free space (only lines and points)",
                             SourceLocation{path});
  GridSpec grid;
  TECM_RETURN_IF_ERROR(choose_grid(box, o.grid, grid));
  FreeRegion region(grid, box);
  std::vector<Vec2> ring;
  for (const OgrItem& it : items) {
    if (it.kind != Kind::polygon && it.kind != Kind::hole) continue;
    ring.clear();
    for (std::size_t i = 0; i + 1 < it.values.size(); i += 2) ring.push_back({it.values[i], it.values[i + 1]});
    region.add_free_ring(ring, it.kind == Kind::hole);
  }
  FreeRegionCounts counts;
  TECM_RETURN_IF_ERROR(region.emit(sink, path, counts));
  report.free_components = counts.outer_rings;
  report.islands = counts.inner_rings;
  for (const OgrItem& it : items)
    if (it.kind == Kind::polyline || it.kind == Kind::point) TECM_RETURN_IF_ERROR(add(sink, it, path));
  return {};
}

}  // namespace tecm
