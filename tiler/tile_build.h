// One tile of the tiled build (DESIGN.md §3): gather the window's sites,
// compute their diagram and MA(F), apply the finality rule, grow the window
// over the disks that failed until it holds (adaptive halo), then clip MA(F)
// to the core.  Sparse tiles cost next to nothing (docs/TILING.md "Sparse
// tiles"): a core that no site meets and that is not free space (inside an
// obstacle, outside the boundary) holds no part of MA(F) and is skipped; a
// first window with few sites is replaced at once by one that the nearest
// site proves large enough.  The clipped output is what merge/ joins:
//
//  - the nodes the core owns (half-open: x0 <= x < x1, y0 <= y < y1);
//  - fragments: the stretches of each piece that lie in the core, between
//    breakpoints that are nodes or seam points (the piece's crossings with the
//    core's boundary lines, from src/kernel/bisector.h).  A fragment names its ends:
//    a node by (key, position), wherever it is owned, or a seam point by its
//    key.  Two tiles compute a shared seam point bitwise equal.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <vector>

#include "tiled_ecm/backends/backend.h"
#include "tiled_ecm/src/build_context.h"
#include "tiled_ecm/src/kernel/kernel.h"
#include "tiled_ecm/src/medial_axis.h"
#include "tiled_ecm/src/status.h"
#include "tiled_ecm/src/tile_part.h"
#include "tiled_ecm/tiler/site_index.h"
#include "tiled_ecm/tiler/tile_grid.h"

namespace tecm {

struct TileOutput : TilePart {
  std::uint32_t id = 0;
  IBox core, window;            ///< the final window
  std::uint64_t sites = 0;      ///< sites in the final window
  std::uint32_t iterations = 0;  ///< windows tried (0: skipped)
  /// No site meets the core and it is not free space: no diagram was built.
  bool skipped = false;
  /// The final window's diagram came from the backend's fallback (gpu:
  /// Boost), and why.
  bool fallback = false;
  std::string fallback_reason;
  double seconds = 0;
  /// Seconds of: gathering sites, the backend, MA(F), the finality rule, clipping.
  static constexpr int kPhases = 5;  ///< named by kTilePhaseNames (src/build_context.h)
  double phase_seconds[kPhases] = {};
};

/// The first halo of tiles not yet started, learned from the tiles that are
/// done (shared by all workers): a little more than the farthest any final
/// tile's disks reached past its core, never more than the configured halo.
class HaloHint {
 public:
  explicit HaloHint(std::int64_t cap) : cap_(cap) {}
  std::int64_t first_halo() const {
    const std::int64_t seen = reach_.load(std::memory_order_relaxed);
    if (done_.load(std::memory_order_relaxed) < 2) return cap_;
    return std::clamp<std::int64_t>(seen + seen / 4 + 2, 1, cap_);
  }
  void tile_done(long double reach) {
    const std::int64_t r = static_cast<std::int64_t>(std::ceil(std::max<long double>(reach, 0)));
    std::int64_t cur = reach_.load(std::memory_order_relaxed);
    while (r > cur && !reach_.compare_exchange_weak(cur, r, std::memory_order_relaxed)) {
    }
    done_.fetch_add(1, std::memory_order_relaxed);
  }

 private:
  std::int64_t cap_;
  std::atomic<std::int64_t> reach_{0};
  std::atomic<std::uint64_t> done_{0};
};

struct TileContext {
  const FreeSides* free_sides = nullptr;
  const SiteIndex* index = nullptr;
  const Backend* backend = nullptr;
  TileGrid grid;
  std::int64_t halo = 1;  ///< grid units: the first window's halo, and the margin when growing
  HaloHint* learn = nullptr;  ///< if set, the first halo comes from here (at most `halo`)
  std::uint32_t max_iterations = 64;
  /// A first window with fewer sites than this is sparse: the tile's window
  /// comes from the nearest site's distance instead (0: never).
  std::uint64_t sparse_sites = 16;
  bool skip_outside_free_space = true;  ///< skip cores that no site meets and that are not free
};

/// What the nearest site proves about a core (d: the distance from the
/// core's centre c to its nearest site, h: the core's half diagonal).  Every
/// point q of the core has clearance at most |q - c| + d <= h + d, so:
///  - `halo`: the core grown by h + d + 4 steps holds every clearance disk of
///    the core (the rule checks nodes a step past the core and wants their
///    disks strictly inside);
///  - `keep`: a site farther than d + 2h + 8 steps from c is strictly farther
///    from every point within a step of the core than that point's nearest
///    site, so the diagram there is the same without it.
struct ProvenWindow {
  std::int64_t halo = 0;
  long double keep = 0;
  LPoint centre;
};
ProvenWindow proven_window(const SiteIndex& index, const IBox& core);

/// Runs tile `id` of ctx.grid.  A backend failure is reported with the tile's
/// name and the backend's message.
Status run_tile(const TileContext& ctx, std::uint32_t id, TileOutput& out);

/// Clips a (final) MA graph to `core`: owned nodes, fragments, seam points.
/// seam[l] says whether side l (x0, x1, y0, y1) is shared with another tile;
/// a side that is not (the grid's outer sides) bounds the tile at the sites'
/// box `bounds`, closed, where MA(F) ends.
Status clip_to_core(const Sites& sites, const MaGraph& graph, const IBox& core, const bool seam[4], const IBox& bounds,
                    TileOutput& out);

}  // namespace tecm
