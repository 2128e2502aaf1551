#include "tiled_ecm/src/render/render.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <memory>
#include <numbers>
#include <span>
#include <vector>

#include "tiled_ecm/io/atomic_file.h"
#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/io/ecm_tiles.h"
#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {

constexpr std::uint64_t kChunkRows = std::uint64_t{1} << 18;
constexpr std::int64_t kMaxSide = 32767;                       // Cairo's limit
constexpr std::int64_t kMaxPixels = std::int64_t{1} << 28;     // 1 GiB of ARGB32

struct Rgb {
  double r, g, b;
};
constexpr Rgb kObstacle{0.36, 0.36, 0.40};
constexpr Rgb kFree{1, 1, 1};
constexpr Rgb kEdge{0.0, 0.33, 0.86};
constexpr Rgb kVertex{0.86, 0.08, 0.08};
constexpr Rgb kEvent{1.0, 0.58, 0.0};
constexpr Rgb kTile{0.05, 0.6, 0.2};

// A viridis-like ramp for clearance, low to high.
constexpr std::array<Rgb, 5> kRamp{{{0.267, 0.005, 0.329},
                                    {0.229, 0.322, 0.546},
                                    {0.128, 0.567, 0.551},
                                    {0.369, 0.789, 0.383},
                                    {0.993, 0.906, 0.144}}};
constexpr int kClearanceBins = 48;

Rgb ramp(double t) {
  t = std::clamp(t, 0.0, 1.0) * static_cast<double>(kRamp.size() - 1);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(t), kRamp.size() - 2);
  const double f = t - static_cast<double>(i);
  const Rgb &a = kRamp[i], &b = kRamp[i + 1];
  return {a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b)};
}

/// World to pixel: x right, y down.
struct Transform {
  double x0 = 0, y1 = 0, s = 1;
  Bbox world;  ///< the view, grown by a few pixels: what can show
  double px(double x) const { return (x - x0) * s; }
  double py(double y) const { return (y1 - y) * s; }
  bool shows(const Bbox& b) const {
    return b.xmax >= world.xmin && b.xmin <= world.xmax && b.ymax >= world.ymin && b.ymin <= world.ymax;
  }
  bool shows(const Vec2& p) const {
    return p.x >= world.xmin && p.x <= world.xmax && p.y >= world.ymin && p.y <= world.ymax;
  }
};

struct CairoDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using SurfacePtr = std::unique_ptr<cairo_surface_t, CairoDeleter>;
using ContextPtr = std::unique_ptr<cairo_t, CairoDeleter>;

void set_colour(cairo_t* cr, const Rgb& c) { cairo_set_source_rgb(cr, c.r, c.g, c.b); }

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::char_traits<char>::length(suffix);
  if (s.size() < n) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i]) return false;
  return true;
}

/// Boundary loops of the obstacles: the one-sided segments reversed (so the
/// obstacle is on the left) and chained; at a vertex where several loops touch
/// the walk takes the first segment clockwise from where it came, so each
/// loop bounds one face.
struct Loops {
  std::vector<std::uint64_t> offsets{0};
  std::vector<std::uint32_t> points;  ///< vertex indices
};

Loops chain_loops(std::span<const Vec2> pts, std::span<const std::uint32_t> ends, std::span<const std::uint8_t> sides) {
  const std::size_t n = pts.size(), m = sides.size();
  std::vector<std::uint32_t> out_begin(n + 1, 0);
  for (std::size_t e = 0; e < m; ++e)
    if (sides[e] == 1) ++out_begin[ends[2 * e + 1] + 1];
  for (std::size_t v = 0; v < n; ++v) out_begin[v + 1] += out_begin[v];
  std::vector<std::uint32_t> out(out_begin[n]), fill(out_begin.begin(), out_begin.end() - 1);
  for (std::size_t e = 0; e < m; ++e)
    if (sides[e] == 1) out[fill[ends[2 * e + 1]]++] = static_cast<std::uint32_t>(e);
  const auto from = [&](std::uint32_t e) { return ends[2 * e + 1]; };
  const auto to = [&](std::uint32_t e) { return ends[2 * e]; };
  std::vector<std::uint8_t> used(m, 0);
  Loops loops;
  const auto next_edge = [&](std::uint32_t prev, std::uint32_t cur) -> std::int64_t {
    const std::uint32_t b = out_begin[cur], e = out_begin[cur + 1];
    std::int64_t best = -1;
    if (e - b == 1) return used[out[b]] ? -1 : out[b];
    const double back = std::atan2(pts[prev].y - pts[cur].y, pts[prev].x - pts[cur].x);
    double best_turn = HUGE_VAL;
    for (std::uint32_t k = b; k < e; ++k) {
      if (used[out[k]]) continue;
      const Vec2& q = pts[to(out[k])];
      double turn = back - std::atan2(q.y - pts[cur].y, q.x - pts[cur].x);  // clockwise from `back`
      while (turn <= 0) turn += 2 * std::numbers::pi;
      while (turn > 2 * std::numbers::pi) turn -= 2 * std::numbers::pi;
      if (turn < best_turn) best_turn = turn, best = out[k];
    }
    return best;
  };
  for (std::size_t s = 0; s < m; ++s) {
    if (sides[s] != 1 || used[s]) continue;
    const std::uint32_t start = from(static_cast<std::uint32_t>(s));
    used[s] = 1;
    loops.points.push_back(start);
    std::uint32_t prev = start, cur = to(static_cast<std::uint32_t>(s));
    while (cur != start) {
      loops.points.push_back(cur);
      const std::int64_t f = next_edge(prev, cur);
      if (f < 0) break;  // an open chain (not from a normalized scene): closed as it is
      used[static_cast<std::size_t>(f)] = 1;
      prev = cur;
      cur = to(static_cast<std::uint32_t>(f));
    }
    loops.offsets.push_back(loops.points.size());
  }
  return loops;
}

class Renderer {
 public:
  /// `tiles`: a tile-major file's tiles (format_version 2); the ECM is then
  /// read from the tiles whose cores meet the view, one tile at a time.
  Renderer(const EcmReader& reader, const TileMajorReader* tiles, const RenderOptions& options, cairo_t* cr,
           const Transform& t, RenderReport& r)
      : reader_(reader), tiles_(tiles), options_(options), cr_(cr), t_(t), report_(r) {}

  /// The obstacles: areas filled (the outermost loop first), then thin
  /// walls and point obstacles.
  Status obstacles() {
    Obstacles o;
    TECM_RETURN_IF_ERROR(read_obstacles(o));
    fill_loops(o);
    draw_walls(o);
    TECM_RETURN_IF_ERROR(draw_points(o));
    if (tiles_) {  // kept: a fragment's end at a portal needs the closest points on its sites
      site_points_ = std::move(o.pts);
      site_ends_ = std::move(o.ends);
    }
    return {};
  }

  /// Counts the vertices in view and decides whether markers are drawn.
  Status count_vertices() {
    std::uint64_t in_view = 0;
    TECM_RETURN_IF_ERROR(for_each_vertex([&](const EcmVertex& v) { in_view += t_.shows(Vec2{v.x, v.y}); }));
    report_.vertices = in_view;
    const double pixels = static_cast<double>(report_.width) * static_cast<double>(report_.height);
    report_.markers = options_.markers == RenderOptions::Markers::on ||
                      (options_.markers == RenderOptions::Markers::automatic &&
                       static_cast<double>(in_view) <= pixels / 256);
    return {};
  }

  /// The clearance range of the nodes in view, for the colour scale: the
  /// least to the 98th percentile, estimated from a fixed-seed reservoir sample
  /// of at most a million nodes (bounded memory on any file).
  Status clearance_range() {
    constexpr std::size_t kSample = 1 << 20;
    std::vector<double> sample;
    std::uint64_t seen = 0, rng = 0x9e3779b97f4a7c15ull;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    TECM_RETURN_IF_ERROR(for_each_edge([&](const EcmEdge&, std::span<const EcmNode> nodes) {
      for (const EcmNode& n : nodes) {
        if (!t_.shows(Vec2{n.x, n.y})) continue;
        lo = std::min(lo, n.clearance);
        hi = std::max(hi, n.clearance);
        ++seen;
        if (sample.size() < kSample) {
          sample.push_back(n.clearance);
        } else {
          rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
          if (const std::uint64_t j = rng % seen; j < kSample) sample[j] = n.clearance;
        }
      }
    }));
    if (options_.has_clearance_range) {
      report_.clearance_min = options_.clearance_range[0];
      report_.clearance_max = options_.clearance_range[1];
    } else if (sample.empty()) {
      report_.clearance_min = 0;
      report_.clearance_max = 1;
    } else {
      const std::size_t k =
          std::min(sample.size() - 1, static_cast<std::size_t>(0.98 * static_cast<double>(sample.size())));
      std::nth_element(sample.begin(), sample.begin() + static_cast<std::ptrdiff_t>(k), sample.end());
      report_.clearance_min = lo;
      report_.clearance_max = std::max(sample[k], lo + 1e-9 * std::max(1.0, std::abs(lo)));
    }
    report_.clearance_clamped = hi > report_.clearance_max;
    return {};
  }

  Status edges() {
    cairo_set_line_width(cr_, 1.25);
    cairo_set_line_cap(cr_, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
    if (options_.clearance) bins_.assign(kClearanceBins, {});
    std::uint64_t edges = 0;
    TECM_RETURN_IF_ERROR(for_each_edge([&](const EcmEdge&, std::span<const EcmNode> nodes) {
      ++edges;
      for (std::size_t i = 0; i + 1 < nodes.size(); ++i) stretch(nodes[i], nodes[i + 1]);
      if (!options_.clearance) end_polyline();
      for (std::size_t i = 1; i + 1 < nodes.size(); ++i) {  // the event points
        const Vec2 p{nodes[i].x, nodes[i].y};
        if (!t_.shows(p)) continue;
        ++report_.event_points;
        if (report_.markers) events_.push_back(p);
      }
    }));
    if (tiles_)  // the tiles' nodes of degree 2
      TECM_RETURN_IF_ERROR(for_each_tile_node([&](const TileNodeRow& n) {
        const Vec2 p{n.x, n.y};
        if (n.degree != 2 || !t_.shows(p)) return;
        ++report_.event_points;
        if (report_.markers) events_.push_back(p);
      }));
    report_.edges = edges;
    if (options_.clearance) {
      for (int b = 0; b < kClearanceBins; ++b) flush_bin(b);
    } else {
      set_colour(cr_, kEdge);
      cairo_stroke(cr_);
    }
    return {};
  }

  Status markers() {
    if (!report_.markers) return {};
    set_colour(cr_, kEvent);
    std::uint64_t pending = 0;
    for (const Vec2& p : events_) {
      cairo_new_sub_path(cr_);
      cairo_arc(cr_, t_.px(p.x), t_.py(p.y), 1.75, 0, 2 * std::numbers::pi);
      if (++pending == 20000) cairo_fill(cr_), pending = 0;
    }
    cairo_fill(cr_);
    set_colour(cr_, kVertex);
    TECM_RETURN_IF_ERROR(for_each_vertex([&](const EcmVertex& v) {
      if (!t_.shows(Vec2{v.x, v.y})) return;
      cairo_new_sub_path(cr_);
      cairo_arc(cr_, t_.px(v.x), t_.py(v.y), 2.75, 0, 2 * std::numbers::pi);
      if (++pending == 20000) cairo_fill(cr_), pending = 0;
    }));
    cairo_fill(cr_);
    return {};
  }

  Status tiles() {
    std::vector<TileStats> tiles;
    if (tiles_) {
      tiles.resize(tiles_->tile_count());
      for (std::uint32_t k = 0; k < tiles.size(); ++k) std::copy_n(tiles_->index(k).core, 4, tiles[k].core);
    } else {
      TECM_RETURN_IF_ERROR(reader_.read_tiles(0, reader_.rows(EcmReader::Dataset::tiles), tiles));
    }
    set_colour(cr_, kTile);
    cairo_set_line_width(cr_, 1.0);
    const double dash[2] = {6, 4};
    cairo_set_dash(cr_, dash, 2, 0);
    for (const TileStats& t : tiles) {
      Bbox b;
      b.add(Vec2{t.core[0], t.core[1]});
      b.add(Vec2{t.core[2], t.core[3]});
      if (!t_.shows(b)) continue;
      cairo_rectangle(cr_, t_.px(b.xmin), t_.py(b.ymax), (b.xmax - b.xmin) * t_.s, (b.ymax - b.ymin) * t_.s);
    }
    cairo_stroke(cr_);
    cairo_set_dash(cr_, nullptr, 0, 0);
    return {};
  }

  /// A route (options.path): the corridor's clearance disks, the route along
  /// the ECM (magenta), the shortest path (orange), the disk at both ends.
  void path(const RenderOptions::Path& p) {
    cairo_set_source_rgba(cr_, 0.20, 0.55, 1.0, 0.12);
    for (const auto& [x, y, c] : p.corridor) {
      cairo_new_sub_path(cr_);
      cairo_arc(cr_, t_.px(x), t_.py(y), c * t_.s, 0, 2 * std::numbers::pi);
      cairo_fill(cr_);
    }
    const auto stroke = [&](const std::vector<Vec2>& line, double r, double g, double b) {
      if (line.size() < 2) return;
      cairo_set_source_rgb(cr_, r, g, b);
      cairo_set_line_width(cr_, 2.0);
      cairo_move_to(cr_, t_.px(line[0].x), t_.py(line[0].y));
      for (std::size_t k = 1; k < line.size(); ++k) cairo_line_to(cr_, t_.px(line[k].x), t_.py(line[k].y));
      cairo_stroke(cr_);
    };
    stroke(p.route, 0.85, 0.10, 0.75);
    stroke(p.shortest, 1.0, 0.45, 0.0);
    const std::vector<Vec2>& ends = p.route.empty() ? p.shortest : p.route;
    if (ends.empty()) return;
    cairo_set_line_width(cr_, 1.5);
    for (const Vec2& e : {ends.front(), ends.back()}) {
      cairo_set_source_rgba(cr_, 0.85, 0.10, 0.75, 0.35);
      cairo_new_sub_path(cr_);
      cairo_arc(cr_, t_.px(e.x), t_.py(e.y), std::max(p.radius * t_.s, 3.0), 0, 2 * std::numbers::pi);
      cairo_fill_preserve(cr_);
      cairo_set_source_rgb(cr_, 0.85, 0.10, 0.75);
      cairo_stroke(cr_);
    }
  }

  void legend() {
    const double x = 12, w = std::min(256.0, report_.width - 24.0), h = 12;
    const double y = report_.height - 40.0;
    if (w < 32 || y < 0) return;
    cairo_set_source_rgba(cr_, 1, 1, 1, 0.85);
    cairo_rectangle(cr_, x - 6, y - 18, w + 12, h + 40);
    cairo_fill(cr_);
    cairo_pattern_t* gradient = cairo_pattern_create_linear(x, 0, x + w, 0);
    for (int i = 0; i <= 16; ++i) {
      const Rgb c = ramp(i / 16.0);
      cairo_pattern_add_color_stop_rgb(gradient, i / 16.0, c.r, c.g, c.b);
    }
    cairo_set_source(cr_, gradient);
    cairo_rectangle(cr_, x, y, w, h);
    cairo_fill(cr_);
    cairo_pattern_destroy(gradient);
    cairo_set_source_rgb(cr_, 0, 0, 0);
    cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, 11);
    cairo_move_to(cr_, x, y - 5);
    cairo_show_text(cr_, "clearance");
    cairo_move_to(cr_, x, y + h + 13);
    cairo_show_text(cr_, fmt::format("{:.4g}", report_.clearance_min).c_str());
    const std::string text = fmt::format("{}{:.4g}", report_.clearance_clamped ? ">= " : "", report_.clearance_max);
    cairo_text_extents_t ext;
    cairo_text_extents(cr_, text.c_str(), &ext);
    cairo_move_to(cr_, x + w - ext.x_advance, y + h + 13);
    cairo_show_text(cr_, text.c_str());
  }

 private:
  /// The obstacle arrays, checked, and their boundary loops.
  struct Obstacles {
    std::vector<Vec2> pts;
    std::vector<std::uint32_t> ends;
    std::vector<std::uint8_t> sides;
    Loops loops;
  };

  Status read_obstacles(Obstacles& o) {
    using D = EcmReader::Dataset;
    TECM_RETURN_IF_ERROR(reader_.read_site_points(0, reader_.rows(D::vertices), o.pts));
    TECM_RETURN_IF_ERROR(reader_.read_segments(0, reader_.rows(D::segments), o.ends, o.sides));
    for (std::size_t e = 0; e < o.sides.size(); ++e) {
      if (o.ends[2 * e] >= o.pts.size() || o.ends[2 * e + 1] >= o.pts.size())
        return bad(fmt::format("/obstacles/segments row {} refers to vertex {}; the file has {} vertices", e,
                               std::max(o.ends[2 * e], o.ends[2 * e + 1]), o.pts.size()));
      if (o.sides[e] != 1 && o.sides[e] != 2)
        return bad(fmt::format("/obstacles/segment_sides row {} is {}; expected 1 or 2", e, o.sides[e]));
    }
    o.loops = chain_loops(o.pts, o.ends, o.sides);
    return {};
  }

  /// Fills every boundary loop in view, largest first: obstacle where it
  /// runs counter-clockwise, free space where clockwise (a boundary, or a
  /// hole's edge); below a pixel, a pixel-sized mark.
  void fill_loops(const Obstacles& o) {
    const Loops& loops = o.loops;
    const std::size_t count = loops.offsets.size() - 1;
    std::vector<double> area(count);
    std::vector<Bbox> boxes(count);
    for (std::size_t l = 0; l < count; ++l) {
      const std::span<const std::uint32_t> ring(loops.points.data() + loops.offsets[l],
                                                loops.offsets[l + 1] - loops.offsets[l]);
      const Vec2 origin = o.pts[ring[0]];
      double a = 0;
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Vec2 &p = o.pts[ring[i]], &q = o.pts[ring[(i + 1) % ring.size()]];
        a += (p.x - origin.x) * (q.y - origin.y) - (q.x - origin.x) * (p.y - origin.y);
        boxes[l].add(p);
      }
      area[l] = a / 2;
    }
    std::vector<std::uint32_t> order(count);
    for (std::size_t l = 0; l < count; ++l) order[l] = static_cast<std::uint32_t>(l);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return std::abs(area[a]) != std::abs(area[b]) ? std::abs(area[a]) > std::abs(area[b]) : a < b;
    });
    // The outermost loop running clockwise is a boundary: outside it is obstacle.
    if (count > 0 && area[order[0]] < 0) {
      set_colour(cr_, kObstacle);
      cairo_paint(cr_);
    }
    cairo_set_fill_rule(cr_, CAIRO_FILL_RULE_WINDING);
    for (const std::uint32_t l : order) {
      if (!t_.shows(boxes[l])) continue;
      ++report_.obstacle_loops;
      const Bbox& b = boxes[l];
      const double w = (b.xmax - b.xmin) * t_.s, h = (b.ymax - b.ymin) * t_.s;
      if (w < 1 && h < 1) {  // below a pixel: a pixel-sized mark, so small obstacles stay visible
        if (area[l] < 0) continue;
        cairo_rectangle(cr_, t_.px((b.xmin + b.xmax) / 2) - 0.5, t_.py((b.ymin + b.ymax) / 2) - 0.5, 1, 1);
      } else {
        trace_loop(o, l);
      }
      set_colour(cr_, area[l] > 0 ? kObstacle : kFree);
      cairo_fill(cr_);
    }
  }

  /// Loop l as a closed path, skipping points a quarter pixel from the last.
  void trace_loop(const Obstacles& o, std::size_t l) {
    double lx = HUGE_VAL, ly = HUGE_VAL;
    for (std::uint64_t i = o.loops.offsets[l]; i < o.loops.offsets[l + 1]; ++i) {
      const Vec2& p = o.pts[o.loops.points[i]];
      const double x = t_.px(p.x), y = t_.py(p.y);
      if (i == o.loops.offsets[l]) {
        cairo_move_to(cr_, x, y);
      } else if (std::abs(x - lx) + std::abs(y - ly) < 0.25) {
        continue;
      } else {
        cairo_line_to(cr_, x, y);
      }
      lx = x, ly = y;
    }
    cairo_close_path(cr_);
  }

  void draw_walls(const Obstacles& o) {
    set_colour(cr_, kObstacle);
    cairo_set_line_width(cr_, 1.5);
    cairo_set_line_cap(cr_, CAIRO_LINE_CAP_ROUND);
    std::uint64_t pending = 0;
    for (std::size_t e = 0; e < o.sides.size(); ++e) {
      if (o.sides[e] != 2) continue;
      const Vec2 &a = o.pts[o.ends[2 * e]], &b = o.pts[o.ends[2 * e + 1]];
      Bbox box;
      box.add(a);
      box.add(b);
      if (!t_.shows(box)) continue;
      ++report_.walls;
      cairo_move_to(cr_, t_.px(a.x), t_.py(a.y));
      cairo_line_to(cr_, t_.px(b.x), t_.py(b.y));
      if (++pending == 20000) cairo_stroke(cr_), pending = 0;
    }
    cairo_stroke(cr_);
  }

  Status draw_points(const Obstacles& o) {
    std::vector<std::uint32_t> isolated;
    TECM_RETURN_IF_ERROR(reader_.read_isolated(0, reader_.rows(EcmReader::Dataset::points), isolated));
    std::uint64_t pending = 0;
    for (const std::uint32_t i : isolated) {
      if (i >= o.pts.size())
        return bad(fmt::format("/obstacles/points refers to vertex {}; the file has {} vertices", i, o.pts.size()));
      if (!t_.shows(o.pts[i])) continue;
      ++report_.points;
      cairo_new_sub_path(cr_);
      cairo_arc(cr_, t_.px(o.pts[i].x), t_.py(o.pts[i].y), 2.0, 0, 2 * std::numbers::pi);
      if (++pending == 20000) cairo_fill(cr_), pending = 0;
    }
    cairo_fill(cr_);
    return {};
  }

  Status bad(const std::string& message) const { return Status::bad_input(message, SourceLocation{reader_.path()}); }

  /// Calls f(node) for every node of the tiles whose cores meet the view.
  template <typename F>
  Status for_each_tile_node(F&& f) {
    for (std::uint32_t id : tiles_in_view()) {
      TECM_RETURN_IF_ERROR(tiles_->read_tile(id, tile_));
      for (const TileNodeRow& n : tile_.nodes) f(n);
    }
    return {};
  }

  std::vector<std::uint32_t> tiles_in_view() {
    const Bbox& w = t_.world;
    std::vector<std::uint32_t> ids = tiles_->tiles_in(w.xmin, w.ymin, w.xmax, w.ymax);
    report_.tiles = tiles_->tile_count();
    report_.tiles_read = ids.size();
    return ids;
  }

  /// The closest point on site `site` to p (world units), from the obstacles.
  Vec2 closest_on_site(SiteId site, const Vec2& p) const {
    const std::size_t k = site_index(site);
    if (!is_segment_site(site)) return k < site_points_.size() ? site_points_[k] : p;
    if (2 * k + 1 >= site_ends_.size()) return p;
    const Vec2 a = site_points_[site_ends_[2 * k]], b = site_points_[site_ends_[2 * k + 1]];
    const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
    const double t = len2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
    return {a.x + t * dx, a.y + t * dy};
  }

  /// A fragment's end as a node of a piece from site a (left) to b (right).
  EcmNode fragment_end(const TileMajorReader::Tile& tile, std::uint8_t kind, std::uint32_t end, SiteId a,
                       SiteId b) const {
    EcmNode n;
    n.left_site = a;
    n.right_site = b;
    bool have[2] = {false, false};
    if (kind == 0) {
      const TileNodeRow& row = tile.nodes[end];
      n.x = row.x;
      n.y = row.y;
      n.clearance = row.clearance;
      for (std::uint32_t k = 0; k < row.site_count; ++k) {
        const TileNodeSiteRow& s = tile.node_sites[row.site_offset + k];
        if (s.site == a) n.left_x = s.x, n.left_y = s.y, have[0] = true;
        if (s.site == b) n.right_x = s.x, n.right_y = s.y, have[1] = true;
      }
    } else {
      n.x = tile.portals[end].x;
      n.y = tile.portals[end].y;
    }
    const Vec2 p{n.x, n.y};
    if (!have[0]) {
      const Vec2 c = closest_on_site(a, p);
      n.left_x = c.x, n.left_y = c.y;
    }
    if (!have[1]) {
      const Vec2 c = closest_on_site(b, p);
      n.right_x = c.x, n.right_y = c.y;
    }
    if (kind != 0) n.clearance = std::hypot(n.left_x - n.x, n.left_y - n.y);
    return n;
  }

  template <typename F>
  Status for_each_vertex(F&& f) {
    if (tiles_)
      return for_each_tile_node([&](const TileNodeRow& n) {
        if (n.degree != 2) f(EcmVertex{n.x, n.y, n.clearance, n.degree, 0, 0, 0});
      });
    const std::uint64_t total = reader_.rows(EcmReader::Dataset::ecm_vertices);
    for (std::uint64_t first = 0; first < total; first += kChunkRows) {
      TECM_RETURN_IF_ERROR(reader_.read_vertices(first, std::min(kChunkRows, total - first), vertices_));
      for (const EcmVertex& v : vertices_) f(v);
    }
    return {};
  }

  /// Calls f(edge, its nodes) for every edge that may show in the view; for
  /// a tile-major file, f(an empty edge, the fragment's two ends) for every
  /// fragment of the tiles in view.
  template <typename F>
  Status for_each_edge(F&& f) {
    if (tiles_) {
      for (std::uint32_t id : tiles_in_view()) {
        TECM_RETURN_IF_ERROR(tiles_->read_tile(id, tile_));
        for (const TileFragmentRow& fr : tile_.fragments) {
          const EcmNode ends[2] = {fragment_end(tile_, fr.kind0, fr.end0, fr.a, fr.b),
                                   fragment_end(tile_, fr.kind1, fr.end1, fr.a, fr.b)};
          Bbox b;
          for (const EcmNode& n : ends) {
            b.add(Vec2{n.x, n.y});
            b.add(Vec2{n.left_x, n.left_y});
            b.add(Vec2{n.right_x, n.right_y});
          }
          b.grow(std::max(ends[0].clearance, ends[1].clearance));
          if (t_.shows(b)) f(EcmEdge{}, std::span<const EcmNode>(ends, 2));
        }
      }
      return {};
    }
    const std::uint64_t total = reader_.rows(EcmReader::Dataset::edges);
    const std::uint64_t node_rows = reader_.rows(EcmReader::Dataset::nodes);
    for (std::uint64_t first = 0; first < total; first += kChunkRows) {
      TECM_RETURN_IF_ERROR(reader_.read_edges(first, std::min(kChunkRows, total - first), edges_));
      std::uint64_t lo = UINT64_MAX, hi = 0, sum = 0;
      for (std::size_t k = 0; k < edges_.size(); ++k) {
        const EcmEdge& e = edges_[k];
        const std::uint64_t end = std::uint64_t{e.node_offset} + e.node_count;
        if (e.node_count < 2 || end > node_rows)
          return bad(fmt::format(
              "/ecm/edges row {} has nodes [{}, {}); expected at least 2 within the {} rows of /ecm/edge_nodes",
              first + k, e.node_offset, end, node_rows));
        lo = std::min<std::uint64_t>(lo, e.node_offset);
        hi = std::max(hi, end);
        sum += e.node_count;
      }
      if (edges_.empty()) continue;
      const bool span = hi - lo <= 2 * sum + 1024;  // nodes in edge order (as tiled_ecm writes them)
      if (span) TECM_RETURN_IF_ERROR(reader_.read_nodes(lo, hi - lo, nodes_));
      for (const EcmEdge& e : edges_) {
        std::span<const EcmNode> nodes;
        if (span) {
          nodes = std::span<const EcmNode>(nodes_.data() + (e.node_offset - lo), e.node_count);
        } else {
          TECM_RETURN_IF_ERROR(reader_.read_nodes(e.node_offset, e.node_count, one_edge_));
          nodes = one_edge_;
        }
        // Every point of a piece is within its largest clearance of the
        // closest points on its sides, which lie between the nodes' feet.
        Bbox b;
        double reach = 0;
        for (const EcmNode& n : nodes) {
          b.add(Vec2{n.x, n.y});
          b.add(Vec2{n.left_x, n.left_y});
          b.add(Vec2{n.right_x, n.right_y});
          reach = std::max(reach, n.clearance);
        }
        b.grow(reach);
        if (t_.shows(b)) f(e, nodes);
      }
    }
    return {};
  }

  /// One piece between two nodes, sampled exactly: a parabola for a point and
  /// a segment (from the segment's closest points), else a straight line.
  void stretch(const EcmNode& a, const EcmNode& b) {
    const bool left_segment = (a.left_site & 1u) != 0, right_segment = (a.right_site & 1u) != 0;
    const Vec2 la{a.left_x, a.left_y}, lb{b.left_x, b.left_y}, ra{a.right_x, a.right_y}, rb{b.right_x, b.right_y};
    Vec2 fa, fb, p;  // the segment's feet and the point, for a parabola
    bool parabola = false;
    if (left_segment != right_segment) {
      fa = left_segment ? la : ra;
      fb = left_segment ? lb : rb;
      p = left_segment ? ra : la;
      parabola = fa.x != fb.x || fa.y != fb.y;
    }
    const double chord_px = std::hypot(b.x - a.x, b.y - a.y) * t_.s;
    int samples = 1;
    if (parabola) {
      const double foot_px = std::hypot(fb.x - fa.x, fb.y - fa.y) * t_.s;
      samples = static_cast<int>(std::clamp(std::ceil(std::max(chord_px, foot_px) / 3.0), 1.0, 512.0));
    }
    Vec2 nrm{0, 0};
    if (parabola) {
      const double dx = fb.x - fa.x, dy = fb.y - fa.y, len = std::hypot(dx, dy);
      nrm = {-dy / len, dx / len};
      if ((a.x - fa.x) * nrm.x + (a.y - fa.y) * nrm.y < 0) nrm = {-nrm.x, -nrm.y};
    }
    Vec2 prev{a.x, a.y};
    double prev_c = a.clearance;
    if (!options_.clearance && !drawing_) start_polyline(prev);
    for (int k = 1; k <= samples; ++k) {
      Vec2 m{b.x, b.y};
      double c = b.clearance;
      if (k < samples) {
        const double s = static_cast<double>(k) / samples;
        const Vec2 f{fa.x + s * (fb.x - fa.x), fa.y + s * (fb.y - fa.y)};
        const double dx = p.x - f.x, dy = p.y - f.y, den = 2 * (dx * nrm.x + dy * nrm.y);
        const double t = den > 0 ? (dx * dx + dy * dy) / den : 0;
        m = {f.x + t * nrm.x, f.y + t * nrm.y};
        c = t;
      }
      if (options_.clearance) {
        segment_by_clearance(prev, m, (prev_c + c) / 2);
      } else {
        line_to(m, k == samples);
      }
      prev = m;
      prev_c = c;
    }
  }

  void start_polyline(const Vec2& p) {
    lx_ = t_.px(p.x);
    ly_ = t_.py(p.y);
    cairo_move_to(cr_, lx_, ly_);
    drawing_ = true;
  }

  void line_to(const Vec2& p, bool keep) {
    const double x = t_.px(p.x), y = t_.py(p.y);
    if (!keep && std::abs(x - lx_) + std::abs(y - ly_) < 0.3) return;  // below a pixel's resolution
    cairo_line_to(cr_, x, y);
    lx_ = x;
    ly_ = y;
    ++pending_;
  }

  void end_polyline() {
    drawing_ = false;
    if (pending_ >= 20000) {
      set_colour(cr_, kEdge);
      cairo_stroke(cr_);
      pending_ = 0;
    }
  }

  void segment_by_clearance(const Vec2& a, const Vec2& b, double c) {
    const double t = (c - report_.clearance_min) / (report_.clearance_max - report_.clearance_min);
    const int bin = std::clamp(static_cast<int>(t * kClearanceBins), 0, kClearanceBins - 1);
    std::vector<float>& v = bins_[static_cast<std::size_t>(bin)];
    v.insert(v.end(), {static_cast<float>(t_.px(a.x)), static_cast<float>(t_.py(a.y)), static_cast<float>(t_.px(b.x)),
                       static_cast<float>(t_.py(b.y))});
    if (v.size() >= 4 * 16384) flush_bin(bin);
  }

  void flush_bin(int bin) {
    std::vector<float>& v = bins_[static_cast<std::size_t>(bin)];
    if (v.empty()) return;
    for (std::size_t i = 0; i + 3 < v.size(); i += 4) {
      cairo_move_to(cr_, v[i], v[i + 1]);
      cairo_line_to(cr_, v[i + 2], v[i + 3]);
    }
    const Rgb c = ramp((bin + 0.5) / kClearanceBins);
    set_colour(cr_, c);
    cairo_stroke(cr_);
    v.clear();
  }

  const EcmReader& reader_;
  const TileMajorReader* tiles_;
  TileMajorReader::Tile tile_;
  std::vector<Vec2> site_points_;
  std::vector<std::uint32_t> site_ends_;
  const RenderOptions& options_;
  cairo_t* cr_;
  const Transform& t_;
  RenderReport& report_;
  std::vector<EcmVertex> vertices_;
  std::vector<EcmEdge> edges_;
  std::vector<EcmNode> nodes_, one_edge_;
  std::vector<Vec2> events_;
  std::vector<std::vector<float>> bins_;
  bool drawing_ = false;
  double lx_ = 0, ly_ = 0;
  std::uint64_t pending_ = 0;
};

Status cairo_failed(cairo_status_t s, const std::string& what, const std::string& path) {
  return Status::io_error("cannot " + what + ": " + cairo_status_to_string(s), SourceLocation{path});
}

}  // namespace

namespace {

cairo_status_t write_stdout(void*, const unsigned char* data, unsigned int length) {
  return std::fwrite(data, 1, length, stdout) == length ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

Status check_options(const RenderOptions& options) {
  if (options.output != "-" && !ends_with(options.output, ".svg") && !ends_with(options.output, ".png"))
    return Status::usage("output '" + options.output +
                         "': expected a name ending in .png or .svg, or - (a PNG on "
                         "standard output)");
  if (options.width < 16 || options.width > kMaxSide)
    return Status::usage(fmt::format("--width {}: expected 16 to {} pixels", options.width, kMaxSide));
  if (options.has_clearance_range &&
      !(std::isfinite(options.clearance_range[0]) && std::isfinite(options.clearance_range[1]) &&
        options.clearance_range[1] > options.clearance_range[0]))
    return Status::usage(fmt::format("--clearance-range {} {}: expected two finite numbers, LO < HI",
                                     format_double(options.clearance_range[0]),
                                     format_double(options.clearance_range[1])));
  return {};
}

/// The view (x0 y0 x1 y1, world units): --view, or the sites' box with a
/// margin; the image's height, scale and the transform, in `report` and `t`.
Status choose_view(const RenderOptions& options, const EcmFileInfo& info, bool svg, RenderReport& report,
                   Transform& t) {
  double v[4];
  if (options.has_view) {
    std::copy(options.view, options.view + 4, v);
    for (int i = 0; i < 4; ++i)
      if (!std::isfinite(v[i]))
        return Status::usage(fmt::format("--view: {} is not a finite number", format_double(v[i])));
    if (!(v[2] > v[0]) || !(v[3] > v[1]))
      return Status::usage(fmt::format("--view {} {} {} {}: expected x0 < x1 and y0 < y1", format_double(v[0]),
                                       format_double(v[1]), format_double(v[2]), format_double(v[3])));
  } else {
    const double* b = info.bbox;
    const double extent = std::max({b[2] - b[0], b[3] - b[1], 1e-9});
    const double margin = 0.02 * extent;
    const double w = std::max(b[2] - b[0], extent * 1e-3), h = std::max(b[3] - b[1], extent * 1e-3);
    const double cx = (b[0] + b[2]) / 2, cy = (b[1] + b[3]) / 2;
    v[0] = cx - w / 2 - margin;
    v[1] = cy - h / 2 - margin;
    v[2] = cx + w / 2 + margin;
    v[3] = cy + h / 2 + margin;
  }
  const double scale = options.width / (v[2] - v[0]);
  const double height_exact = (v[3] - v[1]) * scale;
  if (!std::isfinite(v[2] - v[0]) || !std::isfinite(v[3] - v[1]) || !(scale > 0) || !std::isfinite(height_exact))
    return Status::usage(
        fmt::format("the view {} {} {} {} is too large to draw: its width or height is beyond a "
                    "double; expected a view of finite size",
                    format_double(v[0]), format_double(v[1]), format_double(v[2]), format_double(v[3])));
  if (!(height_exact <= static_cast<double>(kMaxSide)))
    return Status::usage(
        fmt::format("the view's aspect makes the image {} pixels high at --width {}; expected at most {} (lower "
                    "--width or widen the view)",
                    format_double(std::round(height_exact)), options.width, kMaxSide));
  const int height = std::max(1, static_cast<int>(std::lround(height_exact)));
  if (!svg && static_cast<std::int64_t>(options.width) * height > kMaxPixels)
    return Status::usage(
        fmt::format("a {} x {} PNG needs more than 1 GiB; expected at most 2^28 pixels (lower --width, or write .svg)",
                    options.width, height));
  report.width = options.width;
  report.height = height;
  report.scale = scale;
  std::copy(v, v + 4, report.view);
  t.x0 = v[0];
  t.y1 = v[3];
  t.s = scale;
  t.world = {v[0], v[1], v[2], v[3]};
  t.world.grow(4 / scale);
  return {};
}

/// Draws every layer, reporting each stage's seconds.
Status draw(Renderer& r, const RenderOptions& options) {
  auto lap = std::chrono::steady_clock::now();
  const auto stage = [&](std::string_view name) {
    const auto now = std::chrono::steady_clock::now();
    if (options.on_stage) options.on_stage(name, std::chrono::duration<double>(now - lap).count());
    lap = now;
  };
  TECM_RETURN_IF_ERROR(r.obstacles());
  stage("obstacles");
  TECM_RETURN_IF_ERROR(r.count_vertices());
  if (options.clearance) {
    TECM_RETURN_IF_ERROR(r.clearance_range());
    stage("clearance range");
  }
  TECM_RETURN_IF_ERROR(r.edges());
  stage("edges");
  if (options.tiles) TECM_RETURN_IF_ERROR(r.tiles());
  TECM_RETURN_IF_ERROR(r.markers());
  if (options.path) r.path(*options.path);
  if (options.clearance) r.legend();
  stage("markers");
  return {};
}

}  // namespace

Status render_ecm(const std::string& input, const RenderOptions& options, RenderReport* report_out) {
  TECM_RETURN_IF_ERROR(check_options(options));
  const bool svg = ends_with(options.output, ".svg");
  EcmReader reader;
  TECM_RETURN_IF_ERROR(reader.open(input, /*join_tiles=*/false));
  // A tile-major file is drawn from its tiles in view, never joined whole.
  std::unique_ptr<TileMajorReader> tiles;
  if (reader.tile_major()) {
    tiles = std::make_unique<TileMajorReader>();
    TECM_RETURN_IF_ERROR(tiles->open(input));
  }
  RenderReport report;
  Transform t;
  TECM_RETURN_IF_ERROR(choose_view(options, reader.info(), svg, report, t));

  // "-": a PNG on standard output, written once the image is drawn.
  const bool to_stdout = options.output == "-";
  AtomicFile out(to_stdout ? std::string() : options.output);
  if (!to_stdout) out.reserve();
  SurfacePtr surface(svg ? cairo_svg_surface_create(out.temp_path().c_str(), options.width, report.height)
                         : cairo_image_surface_create(CAIRO_FORMAT_RGB24, options.width, report.height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    return cairo_failed(cairo_surface_status(surface.get()), "create the image", options.output);
  if (svg) cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_PX);
  ContextPtr cr(cairo_create(surface.get()));
  set_colour(cr.get(), kFree);
  cairo_paint(cr.get());
  Renderer r(reader, tiles.get(), options, cr.get(), t, report);
  TECM_RETURN_IF_ERROR(draw(r, options));
  const auto written = std::chrono::steady_clock::now();
  if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
    return cairo_failed(cairo_status(cr.get()), "draw", options.output);
  cr.reset();
  if (svg) {
    cairo_surface_finish(surface.get());
    if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
      return cairo_failed(cairo_surface_status(surface.get()), "write the SVG", options.output);
  } else if (to_stdout) {
    const cairo_status_t s = cairo_surface_write_to_png_stream(surface.get(), write_stdout, nullptr);
    if (s != CAIRO_STATUS_SUCCESS || std::fflush(stdout) != 0)
      return Status::io_error("cannot write the PNG to standard output", SourceLocation{"-"});
  } else {
    const cairo_status_t s = cairo_surface_write_to_png(surface.get(), out.temp_path().c_str());
    if (s != CAIRO_STATUS_SUCCESS) return cairo_failed(s, "write the PNG", options.output);
  }
  surface.reset();
  if (!to_stdout) TECM_RETURN_IF_ERROR(out.commit());
  if (options.on_stage)
    options.on_stage("write", std::chrono::duration<double>(std::chrono::steady_clock::now() - written).count());
  if (report_out) *report_out = report;
  return {};
}

}  // namespace tecm
