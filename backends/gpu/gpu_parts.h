// The GPU backend's internal pieces (backends/gpu/gpu_backend.h says what the
// backend does): the tile's sites and a grid over them, the raster and the
// draw list, vertex validation and stars, and the bisector curves, shared by
// gpu_backend.cpp (drawing and reading back) and assemble.cpp (from pixels to
// a proven diagram).  Not part of any interface outside backends/gpu/.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>
#include <numbers>
#include <string>
#include <unordered_map>
#include <vector>

#include "tiled_ecm/backends/backend.h"
#include "tiled_ecm/backends/gpu/gl_context.h"
#include "tiled_ecm/src/kernel/kernel.h"

namespace tecm::gpu_parts {

/// Totals over every build() call of one GPU backend (thread-safe).
struct GpuCounters {
  std::atomic<std::uint64_t> calls{0}, fallbacks{0}, completions{0}, candidates{0}, pixels{0};
  /// Nanoseconds of: drawing, reading back, extraction (pixels to candidates),
  /// validation (vertices, stars, edges, completion), the Boost fallback.
  std::atomic<std::uint64_t> nanos[5] = {};
};


using LD = long double;
/// How far (grid units) a circle's touch point may lie beyond a segment's end
/// and still count as on it: rounding of positions near 2^31.
constexpr LD kFootSlack = 1e-6L;
using Clock = std::chrono::steady_clock;

inline std::uint64_t nanos_since(Clock::time_point t0) {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count());
}

/// The backend's tolerances (grid units) at radius r and coordinate
/// magnitude mag = |x| + |y|, from the long double rounding of canonical
/// solutions and of coordinates up to 2^31.  A site within on_circle of a
/// circle is on it; beyond off_circle it is off; in between the tile is not
/// decided here.  Along an edge, another site must be farther than the edge's
/// own by edge_margin.
inline LD on_circle(LD r, LD mag) { return 1e-10L + 1e-13L * r + 1e-17L * mag; }
inline LD off_circle(LD r, LD mag) { return 1e-8L + 1e-10L * r + 1e-15L * mag; }
inline LD edge_margin(LD r, LD mag) { return 1e-10L + 1e-13L * r + 1e-16L * mag; }

/// Why a tile's own answer was not proven: the reason, and where.
struct Unproven {
  std::string reason;
  explicit operator bool() const { return !reason.empty(); }
};

/// How far (grid units) the point of segment s nearest to q, were s a whole
/// line, lies beyond s's ends (0 or less: inside s).  Points: 0.
inline LD beyond_ends(const SiteShape& s, const LPoint& q) {
  if (!s.segment) return 0;
  const LD dx = static_cast<LD>(s.q.x - s.p.x), dy = static_cast<LD>(s.q.y - s.p.y);
  const LD len = std::sqrt(dx * dx + dy * dy);
  const LD along = ((q.x - s.p.x) * dx + (q.y - s.p.y) * dy) / len;
  return std::max(-along, along - len);
}

/// Whether a circle centred at q touches each segment of `ids` inside it (a
/// circle through a segment's end belongs to the end's curves, not the
/// segment's).
inline bool touches_inside(const Sites& sites, std::span<const SiteId> ids, const LPoint& q) {
  for (SiteId id : ids)
    if (is_segment_site(id) && beyond_ends(site_shape(sites, id), q) > kFootSlack) return false;
  return true;
}

// ---------------------------------------------------------------------------
// The tile's sites and a uniform grid over them (range queries).

struct TileSites {
  const Sites* sites = nullptr;
  std::vector<SiteId> ids;  ///< every site: isolated points, segment endpoints, segments
  std::vector<SiteShape> shape;
  std::vector<IPoint> points;  ///< every point site's position (isolated points and endpoints)
  std::int64_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< their bounding box
};

inline TileSites tile_sites(const TileInput& in) {
  TileSites t;
  t.sites = in.sites;
  const Sites& s = *in.sites;
  std::vector<std::uint32_t> pts(in.points.begin(), in.points.end());
  for (std::uint32_t j : in.segments) {
    pts.push_back(s.segments[j].a);
    pts.push_back(s.segments[j].b);
  }
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  for (std::uint32_t i : pts) t.ids.push_back(point_site(i));
  for (std::uint32_t j : in.segments) t.ids.push_back(segment_site(j));
  t.shape.reserve(t.ids.size());
  for (SiteId id : t.ids) t.shape.push_back(site_shape(s, id));
  for (std::uint32_t i : pts) t.points.push_back(s.points[i]);
  if (const auto box = integer_bounds(t.points)) {
    t.x0 = box->x0;
    t.y0 = box->y0;
    t.x1 = box->x1;
    t.y1 = box->y1;
  }
  return t;
}

/// Sites by grid cell, for "every site that may meet this box".
class SiteGrid {
 public:
  explicit SiteGrid(const TileSites& t) : t_(t) {
    const LD w = static_cast<LD>(t.x1 - t.x0) + 1, h = static_cast<LD>(t.y1 - t.y0) + 1;
    const LD cells = std::max<LD>(1, static_cast<LD>(t.ids.size()));
    cell_ = std::max<LD>(1, std::sqrt(w * h / cells));
    nx_ = static_cast<std::int64_t>(std::min<LD>(4096, std::floor(w / cell_) + 1));
    ny_ = static_cast<std::int64_t>(std::min<LD>(4096, std::floor(h / cell_) + 1));
    cell_ = std::max(w / static_cast<LD>(nx_), h / static_cast<LD>(ny_)) * (1 + 1e-12L);
    std::vector<std::uint32_t> count(static_cast<std::size_t>(nx_ * ny_) + 1, 0);
    auto each_cell = [&](std::uint32_t k, auto&& f) {
      const SiteShape& s = t.shape[k];
      if (!s.segment) {
        f(cx(static_cast<LD>(s.p.x)), cy(static_cast<LD>(s.p.y)));
        return;
      }
      // Every row the segment crosses, the columns of its stretch there (one
      // cell of slack each way).
      const LD ax = static_cast<LD>(s.p.x), ay = static_cast<LD>(s.p.y), bx = static_cast<LD>(s.q.x),
               by = static_cast<LD>(s.q.y);
      const std::int64_t r0 = cy(std::min(ay, by)), r1 = cy(std::max(ay, by));
      for (std::int64_t r = r0; r <= r1; ++r) {
        LD ylo = static_cast<LD>(t.y0) + static_cast<LD>(r) * cell_, yhi = ylo + cell_;
        ylo = std::max(ylo, std::min(ay, by));
        yhi = std::min(yhi, std::max(ay, by));
        LD xa = ax, xb = bx;
        if (ay != by) {
          xa = ax + (bx - ax) * (ylo - ay) / (by - ay);
          xb = ax + (bx - ax) * (yhi - ay) / (by - ay);
        }
        const std::int64_t c0 = std::max<std::int64_t>(0, cx(std::min(xa, xb)) - 1);
        const std::int64_t c1 = std::min<std::int64_t>(nx_ - 1, cx(std::max(xa, xb)) + 1);
        for (std::int64_t c = c0; c <= c1; ++c) f(c, r);
      }
    };
    const std::uint32_t n = static_cast<std::uint32_t>(t.ids.size());
    for (std::uint32_t k = 0; k < n; ++k)
      each_cell(k, [&](std::int64_t c, std::int64_t r) { ++count[static_cast<std::size_t>(r * nx_ + c)]; });
    offset_.assign(count.size(), 0);
    for (std::size_t i = 1; i < count.size(); ++i) offset_[i] = offset_[i - 1] + count[i - 1];
    items_.resize(offset_.back());
    std::vector<std::uint32_t> fill(offset_.begin(), offset_.end() - 1);
    for (std::uint32_t k = 0; k < n; ++k)
      each_cell(k, [&](std::int64_t c, std::int64_t r) { items_[fill[static_cast<std::size_t>(r * nx_ + c)]++] = k; });
    stamp_.assign(n, 0);
  }

  /// Calls f(k) once for every site k (index into TileSites) in a cell that
  /// meets the box.
  template <typename F>
  void query(LD x0, LD y0, LD x1, LD y1, F&& f) {
    ++epoch_;
    const std::int64_t c0 = cx(x0), c1 = cx(x1), r0 = cy(y0), r1 = cy(y1);
    for (std::int64_t r = r0; r <= r1; ++r)
      for (std::int64_t c = c0; c <= c1; ++c) {
        const std::size_t cell = static_cast<std::size_t>(r * nx_ + c);
        for (std::uint32_t i = offset_[cell]; i < offset_[cell + 1]; ++i) {
          const std::uint32_t k = items_[i];
          if (stamp_[k] == epoch_) continue;
          stamp_[k] = epoch_;
          f(k);
        }
      }
  }

 private:
  std::int64_t cx(LD x) const {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((x - static_cast<LD>(t_.x0)) / cell_)), 0,
                                    nx_ - 1);
  }
  std::int64_t cy(LD y) const {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((y - static_cast<LD>(t_.y0)) / cell_)), 0,
                                    ny_ - 1);
  }
  const TileSites& t_;
  LD cell_ = 1;
  std::int64_t nx_ = 1, ny_ = 1;
  std::vector<std::uint32_t> offset_, items_, stamp_;
  std::uint32_t epoch_ = 0;
};

// ---------------------------------------------------------------------------
// Rendering: the box, the pixels, and how far each site reaches.

struct Raster {
  LD x0 = 0, y0 = 0;  ///< grid coordinates of the framebuffer's lower-left corner
  LD step = 1;        ///< grid units per pixel
  int width = 0, height = 0;
  LD px(LD x) const { return (x - x0) / step; }
  LD py(LD y) const { return (y - y0) / step; }
  LPoint grid(LD i, LD j) const { return {x0 + i * step, y0 + j * step}; }
};

inline Raster make_raster(const TileInput& in, const TileSites& t, int resolution) {
  LD bx0 = static_cast<LD>(t.x0), by0 = static_cast<LD>(t.y0), bx1 = static_cast<LD>(t.x1), by1 = static_cast<LD>(t.y1);
  if (in.has_focus) {  // the focus, where it holds sites
    bx0 = std::max(bx0, static_cast<LD>(in.focus.x0));
    by0 = std::max(by0, static_cast<LD>(in.focus.y0));
    bx1 = std::min(bx1, static_cast<LD>(in.focus.x1));
    by1 = std::min(by1, static_cast<LD>(in.focus.y1));
    if (bx1 < bx0 || by1 < by0) {
      bx0 = static_cast<LD>(t.x0), by0 = static_cast<LD>(t.y0), bx1 = static_cast<LD>(t.x1),
      by1 = static_cast<LD>(t.y1);
    }
  }
  // A margin for the vertices just outside.
  const LD side = std::max<LD>({bx1 - bx0, by1 - by0, 1});
  const LD margin = side / 32 + 1;
  bx0 -= margin;
  by0 -= margin;
  bx1 += margin;
  by1 += margin;
  Raster r;
  r.step = std::max(bx1 - bx0, by1 - by0) / resolution;
  r.width = std::clamp(static_cast<int>(std::ceil((bx1 - bx0) / r.step)), 16, resolution);
  r.height = std::clamp(static_cast<int>(std::ceil((by1 - by0) / r.step)), 16, resolution);
  r.x0 = bx0;
  r.y0 = by0;
  return r;
}

/// The sites to draw, in pixels (segments clipped to the raster grown by its
/// diagonal, farther than any pixel's nearest site), reach not yet set.
inline std::vector<gpu::IdRenderer::Site> draw_list(const TileSites& t, const Raster& r) {
  const LD W = r.width, H = r.height, diag = std::hypot(W, H);
  const LD lo_x = -diag, lo_y = -diag, hi_x = W + diag, hi_y = H + diag;
  std::vector<gpu::IdRenderer::Site> out;
  out.reserve(t.ids.size());
  for (std::uint32_t k = 0; k < t.ids.size(); ++k) {
    const SiteShape& s = t.shape[k];
    const LD ax = r.px(static_cast<LD>(s.p.x)), ay = r.py(static_cast<LD>(s.p.y));
    const LD bx = r.px(static_cast<LD>(s.q.x)), by = r.py(static_cast<LD>(s.q.y));
    if (!s.segment) {
      if (ax < lo_x || ax > hi_x || ay < lo_y || ay > hi_y) continue;
      out.push_back({static_cast<float>(ax), static_cast<float>(ay), static_cast<float>(ax), static_cast<float>(ay), 0,
                     t.ids[k] + 1});
      continue;
    }
    // Liang-Barsky clip to the grown box.
    LD t0 = 0, t1 = 1;
    const LD dx = bx - ax, dy = by - ay;
    bool visible = true;
    auto clip = [&](LD p, LD q) {
      if (p == 0) {
        if (q < 0) visible = false;
        return;
      }
      const LD u = q / p;
      if (p < 0) t0 = std::max(t0, u);
      else t1 = std::min(t1, u);
    };
    clip(-dx, ax - lo_x);
    clip(dx, hi_x - ax);
    clip(-dy, ay - lo_y);
    clip(dy, hi_y - ay);
    if (!visible || t0 >= t1) continue;
    out.push_back({static_cast<float>(ax + t0 * dx), static_cast<float>(ay + t0 * dy), static_cast<float>(ax + t1 * dx),
                   static_cast<float>(ay + t1 * dy), 0, t.ids[k] + 1});
  }
  return out;
}

/// Renders the nearest site of pixels in passes of growing reach: the first
/// draws every site as far as a few times the mean spacing; each next one
/// draws, four times farther, only the sites that come that near a pixel no
/// site has reached yet.  A pixel reached in pass k has its true nearest
/// site: that site is within the pass's reach of it and was drawn in it.
/// Passes stop when the next would draw more than 8 framebuffers' worth of
/// fragments: the middle of a huge empty plaza stays unreached (id 0), and
/// its few vertices are found by completion instead of by drawing every
/// site of its rim across it.
inline Status render_ids(gpu::IdRenderer& renderer, const std::vector<gpu::IdRenderer::Site>& sites, const Raster& r,
                  std::vector<std::uint32_t>& ids, GpuCounters& counters) {
  const int W = r.width, H = r.height;
  const float diag = static_cast<float>(std::hypot(static_cast<double>(W), static_cast<double>(H)));
  float reach = std::clamp(3.0f * std::sqrt(static_cast<float>(W) * static_cast<float>(H) /
                                            static_cast<float>(std::max<std::size_t>(1, sites.size()))),
                           4.0f, diag);
  TECM_RETURN_IF_ERROR(renderer.clear());
  std::vector<gpu::IdRenderer::Site> pass = sites;
  for (;;) {
    for (auto& s : pass) s.reach = reach;
    double draw_s = 0, read_s = 0;
    TECM_RETURN_IF_ERROR(renderer.draw(pass, diag, draw_s));
    TECM_RETURN_IF_ERROR(renderer.read(ids, read_s));
    counters.nanos[0] += static_cast<std::uint64_t>(draw_s * 1e9);
    counters.nanos[1] += static_cast<std::uint64_t>(read_s * 1e9);
    if (reach >= diag) return {};
    // Pixels not reached, as a summed-area table over 8 x 8 blocks.
    constexpr int B = 8;
    const int bw = (W + B - 1) / B, bh = (H + B - 1) / B;
    std::vector<std::uint32_t> sat(static_cast<std::size_t>(bw + 1) * (bh + 1), 0);
    bool any = false;
    for (int j = 0; j < H; ++j) {
      const std::uint32_t* row = ids.data() + static_cast<std::size_t>(j) * W;
      for (int i = 0; i < W; ++i)
        if (row[i] == 0) {
          sat[static_cast<std::size_t>(j / B + 1) * (bw + 1) + (i / B + 1)] = 1;
          any = true;
        }
    }
    if (!any) return {};
    for (int j = 1; j <= bh; ++j)
      for (int i = 1; i <= bw; ++i) {
        std::uint32_t& v = sat[static_cast<std::size_t>(j) * (bw + 1) + i];
        v = (v != 0) + sat[static_cast<std::size_t>(j - 1) * (bw + 1) + i] +
            sat[static_cast<std::size_t>(j) * (bw + 1) + i - 1] -
            sat[static_cast<std::size_t>(j - 1) * (bw + 1) + i - 1];
      }
    reach = std::min(diag, reach * 4);
    pass.clear();
    for (const auto& s : sites) {
      const float x0 = std::min(s.px, s.qx) - reach, x1 = std::max(s.px, s.qx) + reach;
      const float y0 = std::min(s.py, s.qy) - reach, y1 = std::max(s.py, s.qy) + reach;
      const int i0 = std::clamp(static_cast<int>(std::floor(x0 / B)), 0, bw),
                i1 = std::clamp(static_cast<int>(std::floor(x1 / B)) + 1, 0, bw);
      const int j0 = std::clamp(static_cast<int>(std::floor(y0 / B)), 0, bh),
                j1 = std::clamp(static_cast<int>(std::floor(y1 / B)) + 1, 0, bh);
      const std::uint32_t n =
          sat[static_cast<std::size_t>(j1) * (bw + 1) + i1] - sat[static_cast<std::size_t>(j0) * (bw + 1) + i1] -
          sat[static_cast<std::size_t>(j1) * (bw + 1) + i0] + sat[static_cast<std::size_t>(j0) * (bw + 1) + i0];
      if (n > 0) pass.push_back(s);
    }
    double area = 0;
    for (const auto& s : pass) {
      const double len = std::hypot(static_cast<double>(s.qx - s.px), static_cast<double>(s.qy - s.py));
      area += (len + 2.0 * reach) * 2.0 * reach;
    }
    if (area > 8.0 * W * H) return {};
  }
}

// ---------------------------------------------------------------------------
// Vertices: validation against every site, keys, stars.

struct Vertex {
  std::vector<SiteId> key;  ///< sorted
  NodeSolution at;          ///< where it was validated
  LPoint hint;              ///< where the core's solve_node of the whole key puts it
};

struct HalfEdge {
  std::uint32_t v;
  SiteId a, b;  ///< a < b
  LPoint dir;   ///< unit direction leaving the vertex
};

class Validator {
 public:
  Validator(const TileSites& t, SiteGrid& grid) : t_(t), grid_(grid) {}

  /// The Voronoi vertex at `sol` if it is one: no site nearer than its radius
  /// (false otherwise); every site at that distance in `key`.  A near tie sets
  /// `why` (undecidable here).
  bool classify(const NodeSolution& sol, std::vector<SiteId>& key, Unproven& why) {
    key.clear();
    const LD r = sol.r;
    // Ties: a site this close to the circle is on it (long double rounding of
    // the canonical solution and of coordinates up to 2^31); farther than
    // `amb` it is off; in between the tile is not decided here.
    const LD mag = std::fabs(sol.q.x) + std::fabs(sol.q.y);
    const LD on = on_circle(r, mag);
    const LD amb = off_circle(r, mag);
    bool inside = false, ambiguous = false;
    grid_.query(sol.q.x - r - amb, sol.q.y - r - amb, sol.q.x + r + amb, sol.q.y + r + amb, [&](std::uint32_t k) {
      if (inside) return;
      const SiteShape& s = t_.shape[k];
      const LD d = site_distance(s, sol.q);
      if (d < r - amb) {
        inside = true;
        return;
      }
      const LD gap = std::fabs(d - r);
      if (gap > amb) return;
      // A segment's own point there must be inside it (else its endpoint is
      // the site at that distance).
      if (beyond_ends(s, sol.q) > on) return;
      if (gap <= on) key.push_back(t_.ids[k]);
      else ambiguous = true;
    });
    if (inside) return false;
    if (ambiguous && !why)
      why.reason = fmt::format("a near tie at a Voronoi vertex near ({:.6g}, {:.6g})", sol.q.x, sol.q.y);
    if (ambiguous) return false;
    std::sort(key.begin(), key.end());
    return key.size() >= 3;
  }

  /// A vertex from a candidate solution: classified there (its position from
  /// the three sites that gave it, the best conditioned), with the canonical
  /// position of its whole key as the hint the core will place it from.
  bool vertex(const NodeSolution& sol, Vertex& out, Unproven& why) {
    std::vector<SiteId> key;
    if (!classify(sol, key, why)) return false;
    NodeSolution canon = sol;
    if (key.size() > 3 &&
        !solve_node(*t_.sites, key, {static_cast<double>(sol.q.x), static_cast<double>(sol.q.y)}, canon)) {
      if (!why)
        why.reason = fmt::format("no canonical circle for the {} sites of a vertex near ({:.6g}, {:.6g})", key.size(),
                                 sol.q.x, sol.q.y);
      return false;
    }
    if (key.size() > 3) {
      // The core places this vertex from all its sites: that position must
      // touch them all too, or the core's geometry would not be this vertex.
      const LD tol = off_circle(canon.r, std::fabs(canon.q.x) + std::fabs(canon.q.y));
      for (SiteId id : key)
        if (!(std::fabs(site_distance(site_shape(*t_.sites, id), canon.q) - canon.r) <= tol)) {
          if (!why)
            why.reason = fmt::format(
                "the {} sites of the vertex near ({:.6g}, {:.6g}) give an ill-conditioned canonical position",
                key.size(), sol.q.x, sol.q.y);
          return false;
        }
    }
    out.key = std::move(key);
    out.at = sol;
    out.hint = canon.q;
    return true;
  }

  /// The star of v: its edges, from the angular order of where it touches its
  /// sites (a corner of radius 0: from the directions of its segments).
  bool star(std::uint32_t vi, const Vertex& v, std::vector<HalfEdge>& out, Unproven& why) {
    return v.at.r == 0 ? corner_star(vi, v, out, why) : circle_star(vi, v, out, why);
  }

 private:
  static LPoint unit(LD x, LD y) {
    const LD n = std::hypot(x, y);
    return LPoint{x / n, y / n};
  }
  static void push(std::vector<HalfEdge>& out, std::uint32_t vi, SiteId a, SiteId b, LPoint d) {
    out.push_back({vi, std::min(a, b), std::max(a, b), d});
  }

  /// A corner P: its segments by direction; between two of them either
  /// their bisector (a gap below 180 degrees) or P's own cell with the
  /// perpendiculars of both.
  bool corner_star(std::uint32_t vi, const Vertex& v, std::vector<HalfEdge>& out, Unproven& why) {
    const Sites& s = *t_.sites;
    const LPoint q = v.at.q;
    SiteId point = 0;
    bool have_point = false;
    struct Dir {
      LD angle;
      SiteId id;
      IPoint d;
    };
    std::vector<Dir> dirs;
    for (SiteId id : v.key) {
      if (!is_segment_site(id)) {
        point = id;
        have_point = true;
        continue;
      }
      const SiteSegment& seg = s.segments[site_index(id)];
      const IPoint a = s.points[seg.a], b = s.points[seg.b];
      const bool at_a = static_cast<LD>(a.x) == q.x && static_cast<LD>(a.y) == q.y;
      const IPoint d = at_a ? IPoint{b.x - a.x, b.y - a.y} : IPoint{a.x - b.x, a.y - b.y};
      dirs.push_back({std::atan2(static_cast<LD>(d.y), static_cast<LD>(d.x)), id, d});
    }
    if (!have_point || dirs.size() < 2) {
      why.reason = fmt::format("a corner vertex near ({:.6g}, {:.6g}) without its point", q.x, q.y);
      return false;
    }
    std::sort(dirs.begin(), dirs.end(), [](const Dir& x, const Dir& y) { return x.angle < y.angle; });
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const Dir& d0 = dirs[i];
      const Dir& d1 = dirs[(i + 1) % dirs.size()];
      const Int128 cross = Int128{d0.d.x} * d1.d.y - Int128{d0.d.y} * d1.d.x;
      const Int128 dot = Int128{d0.d.x} * d1.d.x + Int128{d0.d.y} * d1.d.y;
      if (cross == 0 && dot > 0) {
        why.reason = fmt::format("two segments in one direction from ({:.6g}, {:.6g})", q.x, q.y);
        return false;
      }
      const bool below_half = cross > 0;  // the ccw gap from d0 to d1 is below 180 degrees
      const LPoint u0 = unit(static_cast<LD>(d0.d.x), static_cast<LD>(d0.d.y));
      const LPoint u1 = unit(static_cast<LD>(d1.d.x), static_cast<LD>(d1.d.y));
      if (below_half) {
        push(out, vi, d0.id, d1.id, unit(u0.x + u1.x, u0.y + u1.y));
      } else {
        push(out, vi, d0.id, point, {-u0.y, u0.x});  // d0 turned +90 degrees, into the gap
        push(out, vi, point, d1.id, {u1.y, -u1.x});  // d1 turned -90 degrees
      }
    }
    return true;
  }

  struct Touch {
    LD angle;
    SiteId id;
    LPoint at;
  };

  /// Ties among the touch points in angular order: segments touching at
  /// their common endpoint P, with P itself.  Going counter-clockwise: the
  /// segments that run clockwise from P, then P's own cell, then those that
  /// run counter-clockwise.
  bool order_ties(const LPoint& q, std::vector<Touch>& touch, Unproven& why) {
    const Sites& s = *t_.sites;
    for (std::size_t i = 0; i < touch.size();) {
      std::size_t j = i + 1;
      while (j < touch.size() && std::fabs(touch[j].angle - touch[i].angle) <= 1e-12L) ++j;
      if (j - i >= 2) {
        const LPoint at = touch[i].at;
        const LPoint tangent{-(at.y - q.y), at.x - q.x};
        auto rank = [&](const Touch& x) -> int {
          if (!is_segment_site(x.id)) return 0;
          const SiteSegment& sg = s.segments[site_index(x.id)];
          const IPoint a = s.points[sg.a], b = s.points[sg.b];
          // The end it touches at is the nearer one.
          const LD da = std::hypot(static_cast<LD>(a.x) - at.x, static_cast<LD>(a.y) - at.y);
          const LD db = std::hypot(static_cast<LD>(b.x) - at.x, static_cast<LD>(b.y) - at.y);
          const IPoint end = da <= db ? a : b, other = da <= db ? b : a;
          const LD along =
              (static_cast<LD>(other.x) - end.x) * tangent.x + (static_cast<LD>(other.y) - end.y) * tangent.y;
          return along > 0 ? 1 : -1;
        };
        std::sort(touch.begin() + static_cast<std::ptrdiff_t>(i), touch.begin() + static_cast<std::ptrdiff_t>(j),
                  [&](const Touch& x, const Touch& y) { return rank(x) < rank(y); });
        for (std::size_t k = i + 1; k < j; ++k)
          if (rank(touch[k]) == rank(touch[k - 1])) {
            why.reason = fmt::format("two sites touch a vertex near ({:.6g}, {:.6g}) at one point", q.x, q.y);
            return false;
          }
      }
      i = j;
    }
    return true;
  }

  /// A vertex of positive radius: an edge between each two sites whose
  /// touch points follow each other around the circle.
  bool circle_star(std::uint32_t vi, const Vertex& v, std::vector<HalfEdge>& out, Unproven& why) {
    const Sites& s = *t_.sites;
    const LPoint q = v.at.q;
    std::vector<Touch> touch;
    for (SiteId id : v.key) {
      const SiteShape sh = site_shape(s, id);
      const LPoint c = closest_point(sh, q);
      touch.push_back({std::atan2(c.y - q.y, c.x - q.x), id, c});
    }
    std::sort(touch.begin(), touch.end(), [](const Touch& x, const Touch& y) { return x.angle < y.angle; });
    if (!order_ties(q, touch, why)) return false;
    const std::size_t n = touch.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Touch& x = touch[i];
      const Touch& y = touch[(i + 1) % n];
      LD a0 = x.angle, a1 = y.angle;
      if (i + 1 == n) a1 += 2 * std::numbers::pi_v<LD>;
      const LD mid = (a0 + a1) / 2;
      push(out, vi, x.id, y.id, {std::cos(mid), std::sin(mid)});
    }
    return true;
  }

  const TileSites& t_;
  SiteGrid& grid_;
};

// ---------------------------------------------------------------------------
// Curves: points on them, their parameter, the sign of a direction.

struct Curve {
  Bisector c;
  LPoint point(LD t) const { return bisector_point(c, t); }
  /// The box of the piece between parameters t0 and t1, grown by `radius`:
  /// it holds every disk of at most that radius centred on the piece.  Each
  /// coordinate of a line or a parabola is a polynomial of degree at most 2
  /// in t, so the ends, the middle and each coordinate's turning point (from
  /// the quadratic through those three) bound it.
  void piece_box(LD t0, LD t1, LD radius, LPoint& lo, LPoint& hi) const {
    const LPoint p0 = point(t0), pm = point((t0 + t1) / 2), p1 = point(t1);
    auto extent = [](LD x0, LD xm, LD x1, LD& low, LD& high) {
      low = std::min({x0, xm, x1});
      high = std::max({x0, xm, x1});
      const LD alpha = (x0 + x1) / 2 - xm, beta = (x1 - x0) / 2;  // x(s) = alpha s^2 + beta s + xm, s in [-1, 1]
      if (alpha != 0 && std::fabs(beta) < 2 * std::fabs(alpha)) {
        const LD turn = xm - beta * beta / (4 * alpha);
        low = std::min(low, turn);
        high = std::max(high, turn);
      }
    };
    extent(p0.x, pm.x, p1.x, lo.x, hi.x);
    extent(p0.y, pm.y, p1.y, lo.y, hi.y);
    lo = {lo.x - radius, lo.y - radius};
    hi = {hi.x + radius, hi.y + radius};
  }
  int sign(const LPoint& d) const {
    const LD v = c.kind == Bisector::Kind::line ? d.x * c.d.x + d.y * c.d.y
                                                 : d.x * static_cast<LD>(c.dir.x) + d.y * static_cast<LD>(c.dir.y);
    return v > 0 ? 1 : (v < 0 ? -1 : 0);
  }
};

inline bool is_point_pair(SiteId a, SiteId b) { return !is_segment_site(a) && !is_segment_site(b); }

inline bool is_secondary(const Sites& s, SiteId a, SiteId b) {
  if (is_segment_site(a) == is_segment_site(b)) return false;
  const SiteId seg = is_segment_site(a) ? a : b, pt = is_segment_site(a) ? b : a;
  const SiteSegment& sg = s.segments[site_index(seg)];
  return sg.a == site_index(pt) || sg.b == site_index(pt);
}

}  // namespace tecm::gpu_parts
