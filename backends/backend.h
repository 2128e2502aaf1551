// The backend interface (DESIGN.md §6): a backend computes the topology of
// the segment Voronoi diagram of a tile's sites, nothing else.  Positions it
// reports are hints only (they pick between the roots of the canonical
// routine, src/kernel/node_geometry.h); every coordinate the user sees is recomputed
// by the core from the defining sites.  Backends are safe to call concurrently
// on different tiles.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "tiled_ecm/src/diagram.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

/// What a backend says about its work beyond the diagrams, every item named,
/// for the build summary and --stats, which pass it through without knowing
/// which backend ran: its settings and device, counters summed over every
/// call, and seconds of its phases (CPU, summed over calls).  Empty for a
/// backend with nothing to add.
struct BackendReport {
  using Value = std::variant<std::string, std::int64_t, std::uint64_t>;
  std::vector<std::pair<std::string, Value>> fields;
  std::vector<std::pair<std::string, double>> seconds;
  /// The summary line's head ("gpu (llvmpipe ..., 4096 px)") and the backend
  /// a diagram falls back to ("boost"); "" where the backend has no fallback.
  std::string headline, fallback;

  bool empty() const { return fields.empty() && seconds.empty(); }
  /// The counter of that name, 0 where there is none.
  std::uint64_t counter(std::string_view name) const;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string_view name() const = 0;
  virtual Status build(const TileInput& input, Diagram& out) const = 0;
  /// The report over every build() call so far.
  virtual BackendReport report() const { return {}; }
};

/// Settings of the backends that have any.
struct BackendOptions {
  int gpu_resolution = 4096;  ///< gpu: pixels on the longer side of a tile's rendered box
};

/// The backend of a name ("boost", "cgal", "gpu"); nullptr and a usage error
/// for others (gpu: Status::unavailable without an EGL display).
std::unique_ptr<Backend> make_backend(std::string_view name, const BackendOptions& options, Status& error);
std::unique_ptr<Backend> make_backend(std::string_view name, Status& error);

/// The names make_backend knows, for --help.
std::vector<std::string> backend_names();

}  // namespace tecm
