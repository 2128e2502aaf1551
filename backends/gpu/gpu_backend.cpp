#include "backends/gpu/gpu_backend.h"

#include <algorithm>
#include <atomic>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "backends/boost/boost_backend.h"
#include "backends/gpu/gl_context.h"
#include "src/kernel/kernel.h"

namespace tecm {
namespace {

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

std::uint64_t nanos_since(Clock::time_point t0) {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count());
}

std::string fmt(LD v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6Lg", v);
  return buf;
}

/// Why a tile's own answer was not proven: the reason, and where.
struct Unproven {
  std::string reason;
  explicit operator bool() const { return !reason.empty(); }
};

/// How far (grid units) the point of segment s nearest to q, were s a whole
/// line, lies beyond s's ends (0 or less: inside s).  Points: 0.
LD beyond_ends(const SiteShape& s, const LPoint& q) {
  if (!s.segment) return 0;
  const LD dx = static_cast<LD>(s.q.x - s.p.x), dy = static_cast<LD>(s.q.y - s.p.y);
  const LD len = std::sqrt(dx * dx + dy * dy);
  const LD along = ((q.x - s.p.x) * dx + (q.y - s.p.y) * dy) / len;
  return std::max(-along, along - len);
}

/// Whether a circle centred at q touches each segment of `ids` inside it (a
/// circle through a segment's end belongs to the end's curves, not the
/// segment's).
bool touches_inside(const Sites& sites, std::span<const SiteId> ids, const LPoint& q) {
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

TileSites tile_sites(const TileInput& in) {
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
  std::int64_t box[4];
  if (integer_bounds(t.points, box)) {
    t.x0 = box[0];
    t.y0 = box[1];
    t.x1 = box[2];
    t.y1 = box[3];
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

Raster make_raster(const TileInput& in, const TileSites& t, int resolution) {
  LD bx0 = static_cast<LD>(t.x0), by0 = static_cast<LD>(t.y0), bx1 = static_cast<LD>(t.x1), by1 = static_cast<LD>(t.y1);
  if (in.has_focus) {  // the focus, where it holds sites
    bx0 = std::max(bx0, static_cast<LD>(in.focus[0]));
    by0 = std::max(by0, static_cast<LD>(in.focus[1]));
    bx1 = std::min(bx1, static_cast<LD>(in.focus[2]));
    by1 = std::min(by1, static_cast<LD>(in.focus[3]));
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
std::vector<gpu::IdRenderer::Site> draw_list(const TileSites& t, const Raster& r) {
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
Status render_ids(gpu::IdRenderer& renderer, const std::vector<gpu::IdRenderer::Site>& sites, const Raster& r,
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
    const LD on = 1e-10L + 1e-13L * r + 1e-17L * mag;
    const LD amb = 1e-8L + 1e-10L * r + 1e-15L * mag;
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
      why.reason = "a near tie at a Voronoi vertex near (" + fmt(sol.q.x) + ", " + fmt(sol.q.y) + ")";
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
        why.reason = "no canonical circle for the " + std::to_string(key.size()) + " sites of a vertex near (" +
                     fmt(sol.q.x) + ", " + fmt(sol.q.y) + ")";
      return false;
    }
    if (key.size() > 3) {
      // The core places this vertex from all its sites: that position must
      // touch them all too, or the core's geometry would not be this vertex.
      const LD tol = 1e-8L + 1e-10L * canon.r + 1e-15L * (std::fabs(canon.q.x) + std::fabs(canon.q.y));
      for (SiteId id : key)
        if (!(std::fabs(site_distance(site_shape(*t_.sites, id), canon.q) - canon.r) <= tol)) {
          if (!why)
            why.reason = "the " + std::to_string(key.size()) + " sites of the vertex near (" + fmt(sol.q.x) + ", " +
                         fmt(sol.q.y) + ") give an ill-conditioned canonical position";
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
    const Sites& s = *t_.sites;
    const LPoint q = v.at.q;
    auto unit = [](LD x, LD y) {
      const LD n = std::hypot(x, y);
      return LPoint{x / n, y / n};
    };
    auto push = [&](SiteId a, SiteId b, LPoint d) { out.push_back({vi, std::min(a, b), std::max(a, b), d}); };
    if (v.at.r == 0) {
      // A corner P: its segments by direction; between two of them either
      // their bisector (a gap below 180 degrees) or P's own cell with the
      // perpendiculars of both.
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
        why.reason = "a corner vertex near (" + fmt(q.x) + ", " + fmt(q.y) + ") without its point";
        return false;
      }
      std::sort(dirs.begin(), dirs.end(), [](const Dir& x, const Dir& y) { return x.angle < y.angle; });
      for (std::size_t i = 0; i < dirs.size(); ++i) {
        const Dir& d0 = dirs[i];
        const Dir& d1 = dirs[(i + 1) % dirs.size()];
        const Int128 cross = Int128{d0.d.x} * d1.d.y - Int128{d0.d.y} * d1.d.x;
        const Int128 dot = Int128{d0.d.x} * d1.d.x + Int128{d0.d.y} * d1.d.y;
        if (cross == 0 && dot > 0) {
          why.reason = "two segments in one direction from (" + fmt(q.x) + ", " + fmt(q.y) + ")";
          return false;
        }
        const bool below_half = cross > 0;  // the ccw gap from d0 to d1 is below 180 degrees
        const LPoint u0 = unit(static_cast<LD>(d0.d.x), static_cast<LD>(d0.d.y));
        const LPoint u1 = unit(static_cast<LD>(d1.d.x), static_cast<LD>(d1.d.y));
        if (below_half) {
          push(d0.id, d1.id, unit(u0.x + u1.x, u0.y + u1.y));
        } else {
          push(d0.id, point, {-u0.y, u0.x});  // d0 turned +90 degrees, into the gap
          push(point, d1.id, {u1.y, -u1.x});  // d1 turned -90 degrees
        }
      }
      return true;
    }
    struct Touch {
      LD angle;
      SiteId id;
      LPoint at;
    };
    std::vector<Touch> touch;
    for (SiteId id : v.key) {
      const SiteShape sh = site_shape(s, id);
      const LPoint c = closest_point(sh, q);
      touch.push_back({std::atan2(c.y - q.y, c.x - q.x), id, c});
    }
    std::sort(touch.begin(), touch.end(), [](const Touch& x, const Touch& y) { return x.angle < y.angle; });
    // Ties: segments touching at their common endpoint P, with P itself.
    // Going counter-clockwise: the segments that run clockwise from P, then
    // P's own cell, then those that run counter-clockwise.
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
            why.reason = "two sites touch a vertex near (" + fmt(q.x) + ", " + fmt(q.y) + ") at one point";
            return false;
          }
      }
      i = j;
    }
    const std::size_t n = touch.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Touch& x = touch[i];
      const Touch& y = touch[(i + 1) % n];
      LD a0 = x.angle, a1 = y.angle;
      if (i + 1 == n) a1 += 2 * std::numbers::pi_v<LD>;
      const LD mid = (a0 + a1) / 2;
      push(x.id, y.id, {std::cos(mid), std::sin(mid)});
    }
    return true;
  }

 private:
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

bool is_point_pair(SiteId a, SiteId b) { return !is_segment_site(a) && !is_segment_site(b); }

bool is_secondary(const Sites& s, SiteId a, SiteId b) {
  if (is_segment_site(a) == is_segment_site(b)) return false;
  const SiteId seg = is_segment_site(a) ? a : b, pt = is_segment_site(a) ? b : a;
  const SiteSegment& sg = s.segments[site_index(seg)];
  return sg.a == site_index(pt) || sg.b == site_index(pt);
}

// ---------------------------------------------------------------------------
// The backend.

/// "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6,
/// surfaceless" or the reason there is no device.
std::string device_description() {
  gpu::GlDeviceInfo info;
  const Status s = gpu::gl_device(&info);
  if (!s.ok()) return s.message();
  return info.renderer + ", OpenGL " + info.version + ", " + info.platform;
}

class GpuBackend final : public Backend {
 public:
  explicit GpuBackend(const GpuOptions& o) : options_(o), fallback_(make_boost_backend()) {}
  std::string_view name() const override { return "gpu"; }

  BackendReport report() const override {
    BackendReport r;
    const std::string device = device_description();
    r.headline = "gpu (" + device + ", " + std::to_string(options_.resolution) + " px)";
    r.fallback = "boost";
    r.fields = {{"device", device},
                {"resolution", static_cast<std::int64_t>(options_.resolution)},
                {"calls", counters_.calls.load()},
                {"fallbacks", counters_.fallbacks.load()},
                {"completions", counters_.completions.load()},
                {"candidates", counters_.candidates.load()},
                {"pixels", counters_.pixels.load()}};
    static constexpr const char* kPhases[5] = {"draw", "readback", "extraction", "validation", "fallback"};
    for (int i = 0; i < 5; ++i)
      r.seconds.emplace_back(kPhases[i], static_cast<double>(counters_.nanos[i].load()) * 1e-9);
    return r;
  }

  Status build(const TileInput& in, Diagram& out) const override {
    ++counters_.calls;
    Unproven why;
    Diagram d;
    TECM_RETURN_IF_ERROR(build_gpu(in, d, why));
    if (!why) {
      out = std::move(d);
      return {};
    }
    const auto t0 = Clock::now();
    ++counters_.fallbacks;
    TECM_RETURN_IF_ERROR(fallback_->build(in, out));
    out.fallback = true;
    out.fallback_reason = why.reason;
    counters_.nanos[4] += nanos_since(t0);
    return {};
  }

 private:
  Status build_gpu(const TileInput& in, Diagram& out, Unproven& why) const;
  bool assemble(const TileInput& in, const TileSites& t, SiteGrid& grid, const Raster& r,
                const std::vector<std::uint32_t>& ids, Diagram& out, Unproven& why) const;

  GpuOptions options_;
  std::unique_ptr<Backend> fallback_;
  mutable gpu::ContextPool pool_;
  mutable GpuCounters counters_;
};

Status GpuBackend::build_gpu(const TileInput& in, Diagram& out, Unproven& why) const {
  const TileSites t = tile_sites(in);
  if (t.ids.size() < 3) {
    why.reason = "fewer than three sites";
    return {};
  }
  const Raster r = make_raster(in, t, options_.resolution);
  auto t0 = Clock::now();
  const std::vector<gpu::IdRenderer::Site> draw = draw_list(t, r);
  counters_.nanos[0] += nanos_since(t0);
  std::vector<std::uint32_t> ids;
  {
    std::unique_ptr<gpu::ContextPool::Lease> lease;
    TECM_RETURN_IF_ERROR(pool_.acquire(lease));
    gpu::IdRenderer& renderer = (*lease)->renderer();
    TECM_RETURN_IF_ERROR(renderer.resize(r.width, r.height));
    TECM_RETURN_IF_ERROR(render_ids(renderer, draw, r, ids, counters_));
  }
  counters_.pixels += ids.size();
  SiteGrid grid(t);
  assemble(in, t, grid, r, ids, out, why);
  return {};
}

bool GpuBackend::assemble(const TileInput& in, const TileSites& t, SiteGrid& grid, const Raster& r,
                          const std::vector<std::uint32_t>& ids, Diagram& out, Unproven& why) const {
  const Sites& s = *in.sites;
  auto t0 = Clock::now();
  // 2. Candidates: 2x2 blocks of three or more sites.
  struct Key4 {
    std::array<std::uint32_t, 4> v;
    bool operator==(const Key4&) const = default;
  };
  struct Key4Hash {
    std::size_t operator()(const Key4& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (std::uint32_t x : k.v) h = (h ^ x) * 1099511628211ull;
      return static_cast<std::size_t>(h);
    }
  };
  std::unordered_map<Key4, std::pair<int, int>, Key4Hash> blocks;
  const int W = r.width, H = r.height;
  for (int j = 0; j + 1 < H; ++j) {
    const std::uint32_t* row0 = ids.data() + static_cast<std::size_t>(j) * W;
    const std::uint32_t* row1 = row0 + W;
    for (int i = 0; i + 1 < W; ++i) {
      std::uint32_t a = row0[i], b = row0[i + 1], c = row1[i], d = row1[i + 1];
      if (a == b && c == d && a == c) continue;
      if (a == 0 || b == 0 || c == 0 || d == 0) continue;  // not drawn: left to completion
      std::array<std::uint32_t, 4> v{a, b, c, d};
      std::sort(v.begin(), v.end());
      const auto end = std::unique(v.begin(), v.end());
      const int n = static_cast<int>(end - v.begin());
      if (n < 3) continue;
      for (auto it = end; it != v.end(); ++it) *it = 0;
      blocks.try_emplace(Key4{v}, i + 1, j + 1);
    }
  }
  counters_.candidates += blocks.size();
  counters_.nanos[2] += nanos_since(t0);
  t0 = Clock::now();
  struct Done {
    GpuCounters& c;
    Clock::time_point t0;
    ~Done() { c.nanos[3] += nanos_since(t0); }
  } done{counters_, t0};

  // 3. Vertices.
  Validator val(t, grid);
  std::vector<Vertex> verts;
  std::unordered_map<std::string, std::vector<std::uint32_t>> by_key;
  auto key_string = [](const std::vector<SiteId>& k) {
    return std::string(reinterpret_cast<const char*>(k.data()), k.size() * sizeof(SiteId));
  };
  // Adds v unless it is there (same key, within the collapse distance).
  auto add_vertex = [&](Vertex&& v) -> std::uint32_t {
    auto& list = by_key[key_string(v.key)];
    for (std::uint32_t i : list) {
      const LD dx = verts[i].at.q.x - v.at.q.x, dy = verts[i].at.q.y - v.at.q.y;
      if (dx * dx + dy * dy <= 1e-14L) return i;
    }
    list.push_back(static_cast<std::uint32_t>(verts.size()));
    verts.push_back(std::move(v));
    return static_cast<std::uint32_t>(verts.size() - 1);
  };
  const LD near = 4 * r.step * std::numbers::sqrt2_v<LD> + 1e-9L;
  NodeSolution sols[16];
  for (const auto& [k4, pix] : blocks) {
    std::vector<SiteId> sset;
    for (std::uint32_t x : k4.v)
      if (x) sset.push_back(x - 1);
    const LPoint hint = r.grid(pix.first, pix.second);
    const std::size_t n = sset.size();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        for (std::size_t k = j + 1; k < n; ++k) {
          const SiteId tri[3] = {sset[i], sset[j], sset[k]};
          // The circle the pixel's hint picks first; every circle only when
          // that one is not near the block.
          int m = 0;
          if (solve_node(s, tri, {static_cast<double>(hint.x), static_cast<double>(hint.y)}, sols[0]) &&
              std::hypot(sols[0].q.x - hint.x, sols[0].q.y - hint.y) <= near && touches_inside(s, tri, sols[0].q))
            m = 1;
          else
            m = std::min(16, solve_node_all(s, tri, sols, 16));
          for (int q = 0; q < m; ++q) {
            if (std::hypot(sols[q].q.x - hint.x, sols[q].q.y - hint.y) > near) continue;
            Vertex v;
            if (val.vertex(sols[q], v, why)) add_vertex(std::move(v));
            if (why) return false;
          }
        }
  }
  if (verts.empty()) {
    why.reason = "no Voronoi vertex in the pixels";
    return false;
  }

  // Edges: stars paired along their curves; ends without a partner are rays
  // or are completed by search.
  struct Group {
    Curve curve;
    std::vector<std::pair<LD, std::uint32_t>> ends;  // (t, half-edge)
  };
  std::vector<HalfEdge> halves;
  std::vector<int> half_sign;
  std::vector<LD> half_t;
  std::vector<std::uint32_t> half_group;
  struct GroupKey {
    SiteId a, b;
    std::uint8_t sides;
    bool operator==(const GroupKey&) const = default;
  };
  struct GroupKeyHash {
    std::size_t operator()(const GroupKey& k) const {
      return static_cast<std::size_t>((std::uint64_t{k.a} * 0x9e3779b97f4a7c15ull) ^ (std::uint64_t{k.b} << 2) ^
                                      k.sides);
    }
  };
  std::unordered_map<GroupKey, std::uint32_t, GroupKeyHash> group_of;
  std::vector<Group> groups;
  std::uint32_t starred = 0;
  auto add_stars = [&]() -> bool {
    for (; starred < verts.size(); ++starred) {
      const std::size_t first = halves.size();
      if (!val.star(starred, verts[starred], halves, why)) return false;
      for (std::size_t h = first; h < halves.size(); ++h) {
        const HalfEdge& he = halves[h];
        const LPoint q = verts[he.v].at.q;
        const LPoint on = verts[he.v].at.r == 0 ? LPoint{q.x + he.dir.x, q.y + he.dir.y} : q;
        Curve c{make_bisector(s, he.a, he.b, on)};
        if (c.c.kind == Bisector::Kind::none) {
          why.reason = "no bisector for two sites of the vertex near (" + fmt(q.x) + ", " + fmt(q.y) + ")";
          return false;
        }
        const int sg = c.sign(he.dir);
        if (sg == 0) {
          why.reason = "an edge across its own bisector at (" + fmt(q.x) + ", " + fmt(q.y) + ")";
          return false;
        }
        auto [it, fresh] =
            group_of.try_emplace(GroupKey{he.a, he.b, c.c.sides}, static_cast<std::uint32_t>(groups.size()));
        if (fresh) groups.push_back({c, {}});
        const LD tt = bisector_param(groups[it->second].curve.c, q);
        groups[it->second].ends.push_back({tt, static_cast<std::uint32_t>(h)});
        half_sign.push_back(sg);
        half_t.push_back(tt);
        half_group.push_back(it->second);
      }
    }
    return true;
  };
  if (!add_stars()) return false;

  // Every point site, for the exact ray tests.
  auto ray_is_clear = [&](const HalfEdge& he, const Curve& c, int sg) -> bool {
    if (c.c.kind != Bisector::Kind::line) return false;
    const bool pp = is_point_pair(he.a, he.b);
    const bool sec = is_secondary(s, he.a, he.b);
    if (!pp && !sec) return false;
    // The half-plane the disks grow into: beyond the line of the two points
    // (or of the segment), on the ray's side.
    IPoint base, along;
    if (pp) {
      base = s.points[site_index(he.a)];
      const IPoint b = s.points[site_index(he.b)];
      along = {b.x - base.x, b.y - base.y};
    } else {
      const SiteId seg = is_segment_site(he.a) ? he.a : he.b, pt = is_segment_site(he.a) ? he.b : he.a;
      const SiteSegment& sgm = s.segments[site_index(seg)];
      base = s.points[site_index(pt)];
      const IPoint o = s.points[sgm.a == site_index(pt) ? sgm.b : sgm.a];
      along = {o.x - base.x, o.y - base.y};
    }
    const LD rx = sg * c.c.d.x, ry = sg * c.c.d.y;
    const LD ray_side = static_cast<LD>(along.x) * ry - static_cast<LD>(along.y) * rx;
    const int want = ray_side > 0 ? 1 : -1;
    for (const IPoint& p : t.points) {
      const Int128 cr = Int128{along.x} * (p.y - base.y) - Int128{along.y} * (p.x - base.x);
      if ((cr > 0 ? 1 : (cr < 0 ? -1 : 0)) == want) return false;
    }
    return true;
  };
  // The next vertex along the curve of `he` from its vertex, direction sg:
  // the first circle ahead through the edge's two sites and a third, among
  // the sites of a box around the start; the box grows until it holds the
  // swept region of the piece up to that circle (every site that could touch
  // the piece earlier is within its largest radius of it).
  const LD tile_span = static_cast<LD>(std::max(t.x1 - t.x0, t.y1 - t.y0)) + 1;
  // 0: failed (why says so), 1: a new vertex, 2: one already there.
  auto complete = [&](const HalfEdge& he, const Curve& c, int sg, LD t_from) -> int {
    ++counters_.completions;
    LD best = std::numeric_limits<LD>::infinity();
    NodeSolution found;
    const LD eps = 1e-12L * (1 + std::fabs(t_from));
    const NodeSolution& from = verts[he.v].at;
    LD grow = 8 * r.step + 1;
    std::vector<std::uint32_t> cands;
    for (;;) {
      const LD half = from.r + grow;
      const LD bx0 = from.q.x - half, by0 = from.q.y - half, bx1 = from.q.x + half, by1 = from.q.y + half;
      const bool everything = bx0 <= static_cast<LD>(t.x0) && by0 <= static_cast<LD>(t.y0) &&
                              bx1 >= static_cast<LD>(t.x1) && by1 >= static_cast<LD>(t.y1);
      cands.clear();
      grid.query(bx0, by0, bx1, by1, [&](std::uint32_t k) { cands.push_back(k); });
      best = std::numeric_limits<LD>::infinity();
      for (std::uint32_t k : cands) {
        const SiteId cid = t.ids[k];
        if (cid == he.a || cid == he.b) continue;
        SiteId tri[3] = {he.a, he.b, cid};
        std::sort(tri, tri + 3);
        const int m = std::min(16, solve_node_all(s, tri, sols, 16));
        for (int q = 0; q < m; ++q) {
          if (!touches_inside(s, tri, sols[q].q)) continue;
          if (sols[q].r > 0 && c.c.kind == Bisector::Kind::line && is_segment_site(he.a) && is_segment_site(he.b)) {
            const Bisector other = make_bisector(s, he.a, he.b, sols[q].q);
            if (other.sides != c.c.sides) continue;
          }
          const LD tt = bisector_param(c.c, sols[q].q);
          const LD ahead = sg * (tt - t_from);
          if (ahead > eps && ahead < best) {
            best = ahead;
            found = sols[q];
          }
        }
      }
      if (everything) break;
      if (!std::isfinite(best)) {
        grow *= 4;
        continue;
      }
      // The swept region up to `found`: the piece's box grown by the larger radius.
      LPoint lo, hi;
      c.piece_box(t_from, bisector_param(c.c, found.q), std::max(from.r, found.r) * (1 + 1e-12L) + 1e-6L, lo, hi);
      if (lo.x >= bx0 && lo.y >= by0 && hi.x <= bx1 && hi.y <= by1) break;
      const LD need = std::max({bx0 - lo.x, by0 - lo.y, hi.x - bx1, hi.y - by1});
      grow += std::max(need, grow) + 1;
      if (grow > 4 * tile_span + half) grow = 4 * tile_span + half;
    }
    if (!std::isfinite(best)) {
      why.reason =
          "an edge of the vertex near (" + fmt(verts[he.v].at.q.x) + ", " + fmt(verts[he.v].at.q.y) + ") has no end";
      return 0;
    }
    Vertex v;
    const bool valid = val.vertex(found, v, why);
    if (!valid) {
      if (!why)
        why.reason =
            "the vertex found beyond (" + fmt(verts[he.v].at.q.x) + ", " + fmt(verts[he.v].at.q.y) + ") is not empty";
      return 0;
    }
    if (!std::binary_search(v.key.begin(), v.key.end(), he.a) ||
        !std::binary_search(v.key.begin(), v.key.end(), he.b)) {
      why.reason = "the vertex found beyond (" + fmt(verts[he.v].at.q.x) + ", " + fmt(verts[he.v].at.q.y) +
                   ") does not end its edge";
      return 0;
    }
    const std::size_t before = verts.size();
    add_vertex(std::move(v));
    return verts.size() == before ? 2 : 1;
  };

  // Every edge proven: parabolas and lines of two segments site by site
  // (two points, or a segment and its endpoint: by the disk pencil).
  auto edge_ok = [&](const Diagram::Edge& e) -> bool {
    if (e.v0 == Diagram::kNone || e.v1 == Diagram::kNone) return true;
    if (is_point_pair(e.a, e.b) || e.secondary) return true;
    const Vertex& u = verts[e.v0];
    const Vertex& z = verts[e.v1];
    const SiteShape sa = site_shape(s, e.a), sb = site_shape(s, e.b);
    Curve c{make_bisector(s, e.a, e.b, piece_midpoint(sa, sb, u.at.q, z.at.q))};
    LD t_u = bisector_param(c.c, u.at.q), t_z = bisector_param(c.c, z.at.q);
    // The piece's box grown by its largest radius (the clearance along these
    // pieces is convex, so largest at an end): every site that could come as
    // near as the two meets it.
    const LD R = std::max(u.at.r, z.at.r) + 1e-9L;
    LPoint lo, hi;
    c.piece_box(t_u, t_z, 0, lo, hi);
    bool ok = true;
    std::vector<std::uint32_t> near_sites;
    grid.query(lo.x - R, lo.y - R, hi.x + R, hi.y + R, [&](std::uint32_t k) { near_sites.push_back(k); });
    const LPoint pm = c.point((t_u + t_z) / 2);
    const LD eps = 1e-9L * std::fabs(t_z - t_u);
    // A site farther than R from the piece's box never comes as near as the
    // two (cheap; most of the query's sites).
    auto box_distance = [&](const SiteShape& sh) -> LD {
      auto point_box = [&](LD x, LD y) {
        const LD dx = std::max<LD>({lo.x - x, 0, x - hi.x}), dy = std::max<LD>({lo.y - y, 0, y - hi.y});
        return std::hypot(dx, dy);
      };
      LD d = std::min(point_box(static_cast<LD>(sh.p.x), static_cast<LD>(sh.p.y)),
                      point_box(static_cast<LD>(sh.q.x), static_cast<LD>(sh.q.y)));
      if (!sh.segment || d == 0) return d;
      const LPoint corners[4] = {{lo.x, lo.y}, {hi.x, lo.y}, {lo.x, hi.y}, {hi.x, hi.y}};
      for (const LPoint& c4 : corners) d = std::min(d, site_distance(sh, c4));
      // A segment crossing the box without an end or a corner near it.
      const LPoint centre{(lo.x + hi.x) / 2, (lo.y + hi.y) / 2};
      if (site_distance(sh, centre) <= std::hypot(hi.x - lo.x, hi.y - lo.y) / 2) d = std::min<LD>(d, 0);
      return d;
    };
    for (std::uint32_t k : near_sites) {
      const SiteId cid = t.ids[k];
      if (cid == e.a || cid == e.b) continue;
      const SiteShape& sc = t.shape[k];
      if (box_distance(sc) > R) continue;
      const bool at_u = std::binary_search(u.key.begin(), u.key.end(), cid);
      const bool at_z = std::binary_search(z.key.begin(), z.key.end(), cid);
      // h(t) = dist(c, x(t)) - r(x(t)) must be positive inside the piece.
      // Its zeros there are circles touching a, b and c centred on the piece:
      // every such circle of the canonical equations (all sides, all roots).
      // With none strictly inside, h keeps the sign of the piece's middle.
      SiteId tri[3] = {e.a, e.b, cid};
      std::sort(tri, tri + 3);
      const int m = std::min(16, solve_node_all(s, tri, sols, 16));
      for (int q = 0; q < m && ok; ++q) {
        const Bisector on = make_bisector(s, e.a, e.b, sols[q].q);
        if (on.kind != c.c.kind || on.sides != c.c.sides) continue;
        const LD tt = bisector_param(c.c, sols[q].q);
        const LD from_u = (tt - t_u) * (t_z > t_u ? 1 : -1), from_z = (t_z - tt) * (t_z > t_u ? 1 : -1);
        if (from_u < -eps || from_z < -eps) continue;                        // beyond the piece
        if (from_u <= eps && at_u) continue;                                  // the vertex u itself
        if (from_z <= eps && at_z) continue;                                  // the vertex z itself
        // A circle on the piece through c: only where c's touch point is
        // inside c (else c's endpoint is the site there, tested on its own).
        if (!touches_inside(s, tri, sols[q].q)) continue;
        ok = false;
      }
      // The sign at the middle; a segment whose touch point there is its end
      // is its endpoint there, and the endpoint is tested on its own.
      const bool clamped = sc.segment && beyond_ends(sc, pm) >= 0;
      if (ok && !clamped) {
        const LD h = site_distance(sc, pm) - site_distance(sa, pm);
        const LD mag = std::fabs(pm.x) + std::fabs(pm.y);
        if (!(h > 1e-10L + 1e-13L * std::max(u.at.r, z.at.r) + 1e-16L * mag)) {
          ok = false;
        }
      }
      if (!ok) {
        why.reason = "a site comes near the edge between (" + fmt(u.at.q.x) + ", " + fmt(u.at.q.y) + ") and (" +
                     fmt(z.at.q.x) + ", " + fmt(z.at.q.y) + ")";
        return false;
      }
    }
    return true;
  };


  // Each pass pairs every group and completes every end without a partner;
  // passes repeat until all ends pair (or a pass finds nothing new).
  const std::size_t max_completions = std::max<std::size_t>(1024, verts.size());
  std::size_t completions = 0;
  std::vector<Diagram::Edge> edges;
  std::vector<std::uint32_t> edge_start;  // the half-edge a finite edge was paired from
  for (;;) {
    if (!add_stars()) return false;
    edges.clear();
    edge_start.clear();
    bool pending = false, grew = false;
    auto finish = [&](const HalfEdge& he, const Curve& c, int sg, LD from) -> bool {
      pending = true;
      if (++completions > max_completions) {
        why.reason = "more than " + std::to_string(max_completions) +
                     " vertices missing from the pixels (features below the resolution)";
        return false;
      }
      const int got = complete(he, c, sg, from);
      if (got == 0) return false;
      grew = grew || got == 1;
      return true;
    };
    for (Group& g : groups) {
      std::sort(g.ends.begin(), g.ends.end(), [&](const auto& x, const auto& y) {
        if (x.first != y.first) return x.first < y.first;
        return half_sign[x.second] < half_sign[y.second];  // an edge ends before the next begins
      });
      std::uint32_t open = ~0u;
      const std::size_t n = g.ends.size();
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t h = g.ends[i].second;
        const HalfEdge& he = halves[h];
        const int sg = half_sign[h];
        const bool secondary = is_secondary(s, he.a, he.b);
        if (sg > 0) {
          // Two starts in a row: a vertex between them is missing.
          if (open != ~0u && !finish(halves[open], g.curve, 1, half_t[open])) return false;
          open = h;
          if (i + 1 == n) {  // the last start: a ray, or a vertex beyond
            if (ray_is_clear(he, g.curve, 1)) edges.push_back({he.a, he.b, he.v, Diagram::kNone, secondary});
            else if (!finish(he, g.curve, 1, half_t[h])) return false;
            open = ~0u;
          }
        } else if (open != ~0u) {
          edges.push_back({he.a, he.b, halves[open].v, he.v, secondary});
          edge_start.resize(edges.size(), ~0u);
          edge_start.back() = open;
          open = ~0u;
        } else if (i == 0 && ray_is_clear(he, g.curve, -1)) {
          edges.push_back({he.a, he.b, Diagram::kNone, he.v, secondary});
        } else if (!finish(he, g.curve, -1, half_t[h])) {
          return false;
        }
      }
    }
    if (!pending) {
      // A site nearer than the two of an edge somewhere along it: vertices
      // between its ends are missing; complete from its start.
      edge_start.resize(edges.size(), ~0u);
      for (std::size_t i = 0; i < edges.size(); ++i) {
        if (edge_ok(edges[i])) continue;
        const std::uint32_t h = edge_start[i];
        if (h == ~0u) return false;
        why = {};
        if (!finish(halves[h], groups[half_group[h]].curve, half_sign[h], half_t[h])) return false;
      }
    }
    if (!pending) break;
    if (!grew) {
      why.reason = "edges that do not pair up along their bisectors (" + std::to_string(completions) + " completions)";
      return false;
    }
  }

  Diagram d;
  d.vertex_offset.reserve(verts.size() + 1);
  for (const Vertex& v : verts) {
    d.vertex_sites.insert(d.vertex_sites.end(), v.key.begin(), v.key.end());
    d.vertex_offset.push_back(static_cast<std::uint32_t>(d.vertex_sites.size()));
    d.vertex_hint.push_back({static_cast<double>(v.hint.x), static_cast<double>(v.hint.y)});
  }
  d.edges = std::move(edges);
  out = std::move(d);
  return true;
}

}  // namespace

std::unique_ptr<Backend> make_gpu_backend(const GpuOptions& options, Status& error) {
  gpu::GlDeviceInfo info;
  if (Status s = gpu::gl_device(&info); !s.ok()) {
    error = s;
    return nullptr;
  }
  if (options.resolution < 16 || options.resolution > info.max_renderbuffer) {
    error =
        Status::usage("--gpu-resolution " + std::to_string(options.resolution) + " is outside 16 .. " +
                      std::to_string(info.max_renderbuffer) + " (the largest renderbuffer of " + info.renderer + ")");
    return nullptr;
  }
  return std::make_unique<GpuBackend>(options);
}

}  // namespace tecm
