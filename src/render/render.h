// `tiled_ecm render`: draws a .ecm.h5 file to PNG or SVG with Cairo.
//
// Obstacles are filled (their boundary loops chained from /obstacles, nested
// loops painted largest first), thin walls and point obstacles drawn, free
// space left white; ECM edges are drawn exactly: between two nodes an edge is
// the bisector of its two sites, so a point/segment piece is sampled as a
// parabola from the segment's closest points, never a chord.  Vertices and
// event points are marked, the tile cores (the seams) and a clearance colour
// scale are optional.  The ECM is streamed from the file in chunks and culled
// to the view, so a 10M-segment world renders in bounded memory; a
// tile-major file (format_version 2) is read tile by tile, only the tiles
// whose cores meet the view, and each fragment drawn as the piece it is.
#pragma once

#include <cstdint>
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

struct RenderOptions {
  std::string output;      ///< .png or .svg (by extension)
  int width = 2048;        ///< pixels across the view; the height follows its aspect
  bool has_view = false;   ///< else the obstacles' bounding box with a 2% margin
  double view[4] = {0, 0, 0, 0};  ///< x0 y0 x1 y1, world units
  bool tiles = false;      ///< draw the tile cores: the grid and its seams
  bool clearance = false;  ///< colour edges by clearance, with a legend
  /// The colour scale's range; unless set, from the least clearance of the
  /// nodes in view to the 98th percentile of theirs (higher ones clamp to it,
  /// so that one open plaza does not wash out the streets).
  bool has_clearance_range = false;
  double clearance_range[2] = {0, 0};
  enum class Markers { automatic, on, off };
  /// Vertex and event point markers; automatic draws them unless the view
  /// holds more than one vertex per 16 x 16 pixels.
  Markers markers = Markers::automatic;
  /// A route to draw over the ECM (`render --path`, from `tiled_ecm path
  /// --format json`): its corridor (clearance disks), the route, the
  /// shortest path when there is one, and the disk at both ends.
  struct Path {
    std::vector<Vec2> route, shortest;
    std::vector<std::array<double, 3>> corridor;  ///< x, y, clearance
    double radius = 0;
  };
  std::optional<Path> path;
  /// Called as each drawing stage ends, with its name and seconds (progress on
  /// huge files).
  std::function<void(std::string_view stage, double seconds)> on_stage;
};

/// What was drawn, for the summary line and tests.
struct RenderReport {
  int width = 0, height = 0;
  double view[4] = {0, 0, 0, 0};
  double scale = 0;  ///< pixels per world unit; pixel x = (x - view[0]) * scale, y = (view[3] - y) * scale
  std::uint64_t obstacle_loops = 0, walls = 0, points = 0;
  std::uint64_t edges = 0, vertices = 0, event_points = 0;  ///< those in the view
  bool markers = false;
  double clearance_min = 0, clearance_max = 0;  ///< the legend's range (with clearance)
  bool clearance_clamped = false;               ///< some clearance in view exceeds clearance_max
  /// A tile-major file (format_version 2): its tiles, and those read (the
  /// ones whose cores meet the view).  Its `edges` are fragments.
  std::uint64_t tiles = 0, tiles_read = 0;
};

Status render_ecm(const std::string& input, const RenderOptions& options, RenderReport* report = nullptr);

}  // namespace tecm
