#include "tiled_ecm/tiler/tile_build.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <tuple>

#include "tiled_ecm/backends/one_point.h"
#include "tiled_ecm/src/kernel/kernel.h"
#include "tiled_ecm/tiler/finality.h"

namespace tecm {
namespace {

using LD = long double;

/// The core's boundary lines that are seams (shared with another tile); the
/// outer sides of the grid are not: the tiles there own up to the sites' box
/// (closed) beyond them.  MA(F) lies in that box (F is bounded by sites), and
/// what a tile's diagram has beyond it is not MA(F): a window cut down to the
/// sites near its core (proven_window) leaves out the boundary there, and its
/// diagram has vertices 10^12 steps beyond it, on pieces that cross the seam
/// lines extended, where no neighbour has them.
struct Sides {
  bool active[4];  // x0, x1, y0, y1
  IBox bounds;     // the sites' box
};

/// Whether q is inside the sites' box on every outer side (seams aside).
bool within_outer_sides(const Sides& sides, const LPoint& q) {
  const IBox& b = sides.bounds;
  return (sides.active[0] || q.x >= b.x0) && (sides.active[1] || q.x <= b.x1) && (sides.active[2] || q.y >= b.y0) &&
         (sides.active[3] || q.y <= b.y1);
}

bool owns(const IBox& core, const Sides& sides, const LPoint& q) {
  return (!sides.active[0] || q.x >= core.x0) && (!sides.active[1] || q.x < core.x1) &&
         (!sides.active[2] || q.y >= core.y0) && (!sides.active[3] || q.y < core.y1) && within_outer_sides(sides, q);
}

std::int64_t floor_ld(LD v) { return static_cast<std::int64_t>(std::floor(v)); }
std::int64_t ceil_ld(LD v) { return static_cast<std::int64_t>(std::ceil(v)); }

/// Clips the pieces of one tile's MA graph to its core, one at a time.
class CoreClipper {
 public:
  CoreClipper(const Sites& sites, const MaGraph& g, const IBox& core, const bool seam[4], const IBox& bounds,
              TileOutput& out)
      : sites_(sites),
        g_(g),
        core_(core),
        sides_{{seam[0], seam[1], seam[2], seam[3]}, bounds},
        out_(out),
        end_of_(g.nodes.size(), FragmentEnd{FragmentEnd::ref, ~0u}),
        radius_(g.nodes.size(), -1) {
    const std::vector<std::uint32_t> degree = degrees(g);
    // Each node once: owned by this tile, referred to, or not needed.
    for (std::uint32_t i = 0; i < g.nodes.size(); ++i) {
      const MaNode& n = g.nodes[i];
      if (n.key_count == 0) continue;  // virtual far nodes (no sites) are nobody's
      radius_[i] = site_distance(site_shape(sites, g.key(n)[0]), n.q);
      if (owns(n.q)) {
        end_of_[i] = {FragmentEnd::owned, out.owned.add_node(g.key(n), n.q)};
        out.degree.push_back(degree[i]);
      }
    }
  }

  /// Each node's pieces in the graph, counted as form_ecm counts them (a
  /// piece repeated with the same nodes and sites once).
  static std::vector<std::uint32_t> degrees(const MaGraph& g) {
    std::vector<MaPiece> pieces;
    pieces.reserve(g.pieces.size());
    for (const MaPiece& p : g.pieces)
      if (p.n0 != p.n1) pieces.push_back({std::min(p.n0, p.n1), std::max(p.n0, p.n1), p.a, p.b});
    auto tie = [](const MaPiece& x) { return std::tie(x.n0, x.n1, x.a, x.b); };
    std::sort(pieces.begin(), pieces.end(), [&](const MaPiece& x, const MaPiece& y) { return tie(x) < tie(y); });
    pieces.erase(
        std::unique(pieces.begin(), pieces.end(), [&](const MaPiece& x, const MaPiece& y) { return tie(x) == tie(y); }),
        pieces.end());
    std::vector<std::uint32_t> degree(g.nodes.size(), 0);
    for (const MaPiece& p : pieces) {
      ++degree[p.n0];
      ++degree[p.n1];
    }
    return degree;
  }

  Status clip(const MaPiece& p) {
    if (placed_without_crossings(p)) return {};
    return clip_crossing(p);
  }
  /// A piece of MA(F) in the core that runs to infinity, if one was met.
  const std::string& problem() const { return problem_; }

 private:
  struct Break {
    LD t;
    SeamKey key;
    LPoint q;
  };

  bool owns(const LPoint& q) const { return tecm::owns(core_, sides_, q); }

  FragmentEnd node_end(std::uint32_t n) {
    const MaNode& node = g_.nodes[n];
    if (node.key_count == 0 && problem_.empty())
      problem_ = fmt::format("a piece of MA(F) in the core runs to infinity near ({:f}, {:f})",
                             static_cast<double>(node.q.x), static_cast<double>(node.q.y));
    if (end_of_[n].index == ~0u) end_of_[n] = {FragmentEnd::ref, out_.refs.add_node(g_.key(node), node.q)};
    return end_of_[n];
  }

  /// The piece lies in the hull of its end disks: when their box is strictly
  /// inside the core, or misses it, nothing crosses a seam (the piece is then
  /// one fragment, or none).
  bool placed_without_crossings(const MaPiece& p) {
    const std::uint32_t n0 = p.n0, n1 = p.n1;
    if (radius_[n0] < 0 || radius_[n1] < 0) return false;
    const LPoint q0 = g_.nodes[n0].q, q1 = g_.nodes[n1].q;
    const LD r0 = radius_[n0], r1 = radius_[n1];
    const LD bx0 = std::min(q0.x - r0, q1.x - r1), bx1 = std::max(q0.x + r0, q1.x + r1);
    const LD by0 = std::min(q0.y - r0, q1.y - r1), by1 = std::max(q0.y + r0, q1.y + r1);
    const bool* active = sides_.active;
    const bool inside = (!active[0] || bx0 > core_.x0) && (!active[1] || bx1 < core_.x1) &&
                        (!active[2] || by0 > core_.y0) && (!active[3] || by1 < core_.y1) &&
                        within_outer_sides(sides_, q0) && within_outer_sides(sides_, q1);
    if (inside) {
      out_.fragments.push_back({{node_end(n0), node_end(n1)}, p.a, p.b});
      return true;
    }
    return (active[0] && bx1 < core_.x0) || (active[1] && bx0 > core_.x1) || (active[2] && by1 < core_.y0) ||
           (active[3] && by0 > core_.y1);
  }

  /// A piece that may cross the core's seams: cut at its crossings (seam
  /// points), keeping the stretches inside.
  Status clip_crossing(const MaPiece& p) {
    std::uint32_t n0 = p.n0, n1 = p.n1;
    LPoint q0 = g_.nodes[n0].q, q1 = g_.nodes[n1].q;
    const SiteShape sa = site_shape(sites_, p.a), sb = site_shape(sites_, p.b);
    const Bisector c = make_bisector(sites_, p.a, p.b, piece_midpoint(sa, sb, q0, q1));
    if (c.kind == Bisector::Kind::none)
      return Status::internal(fmt::format("no bisector curve for the piece of sites {} and {}", p.a, p.b));
    LD t0 = bisector_param(c, q0), t1 = bisector_param(c, q1);
    if (t1 < t0) {
      std::swap(t0, t1);
      std::swap(n0, n1);
      std::swap(q0, q1);
    }
    const std::int64_t lines[4] = {core_.x0, core_.x1, core_.y0, core_.y1};
    Crossing roots[4][2];
    int nroots[4];
    breaks_.clear();
    for (int l = 0; l < 4; ++l) {
      nroots[l] = sides_.active[l] ? bisector_crossings(c, l / 2, lines[l], roots[l]) : 0;
      for (int k = 0; k < nroots[l]; ++k)
        if (roots[l][k].t >= t0 && roots[l][k].t <= t1)
          breaks_.push_back(
              {roots[l][k].t,
               SeamKey{c.a, c.b, c.sides, static_cast<std::uint8_t>(l / 2), static_cast<std::uint8_t>(k), lines[l]},
               roots[l][k].q});
    }
    const bool own0 = owns(q0), own1 = owns(q1);
    std::sort(breaks_.begin(), breaks_.end(), [](const Break& x, const Break& y) {
      if (x.t != y.t) return x.t < y.t;
      return x.key < y.key;
    });
    // Which side of each seam line a stretch is on, by counting crossings:
    // the same answer in both tiles of the seam, however close to the line.
    // Beyond an outer side, a stretch is in only inside the sites' box (a
    // piece of MA(F) never leaves it, so the stretch's middle tells).
    auto stretch_in = [&](LD ta, LD tb) {
      const LD t = ta + (tb - ta) / 2;
      for (int l = 0; l < 4; ++l)
        if (sides_.active[l] && bisector_side(c, l / 2, lines[l], roots[l], nroots[l], t) != (l % 2 == 0 ? 1 : -1))
          return false;
      return within_outer_sides(sides_, bisector_point(c, t));
    };
    // Points P0 .. P(k+1) (ends and breaks) alternate with stretches S0 .. Sk.
    const std::size_t npts = breaks_.size() + 2;
    auto point_t = [&](std::size_t i) { return i == 0 ? t0 : (i == npts - 1 ? t1 : breaks_[i - 1].t); };
    auto point_in = [&](std::size_t i) { return i == 0 ? own0 : (i == npts - 1 ? own1 : owns(breaks_[i - 1].q)); };
    auto point_end = [&](std::size_t i) -> FragmentEnd {
      if (i == 0) return node_end(n0);
      if (i == npts - 1) return node_end(n1);
      out_.seams.push_back({breaks_[i - 1].key, breaks_[i - 1].q});
      return {FragmentEnd::seam, static_cast<std::uint32_t>(out_.seams.size() - 1)};
    };
    // A run of elements in the core that holds a stretch is a fragment; its
    // ends are the points that bound it (inside the core or not).  A point
    // outside the core splits a run even between two stretches inside.
    std::size_t start = 0;
    bool open = false;
    for (std::size_t s = 0; s + 1 < npts; ++s) {
      const bool in = stretch_in(point_t(s), point_t(s + 1));
      if (in && !open) {
        start = s;
        open = true;
      } else if (!in && open) {
        out_.fragments.push_back({{point_end(start), point_end(s)}, c.a, c.b});
        open = false;
      }
      if (open && in && s + 1 < npts - 1 && !point_in(s + 1)) {
        out_.fragments.push_back({{point_end(start), point_end(s + 1)}, c.a, c.b});
        open = false;
      }
    }
    if (open) out_.fragments.push_back({{point_end(start), point_end(npts - 1)}, c.a, c.b});
    return {};
  }

  const Sites& sites_;
  const MaGraph& g_;
  IBox core_;
  Sides sides_;
  TileOutput& out_;
  std::vector<FragmentEnd> end_of_;
  std::vector<LD> radius_;  ///< clearance; -1 for virtual far nodes
  std::vector<Break> breaks_;
  std::string problem_;
};

}  // namespace

Status clip_to_core(const Sites& sites, const MaGraph& g, const IBox& core, const bool seam[4], const IBox& bounds,
                    TileOutput& out) {
  CoreClipper clipper(sites, g, core, seam, bounds, out);
  for (const MaPiece& p : g.pieces) TECM_RETURN_IF_ERROR(clipper.clip(p));
  if (!clipper.problem().empty()) return Status::internal(clipper.problem());
  return {};
}

ProvenWindow proven_window(const SiteIndex& index, const IBox& core) {
  ProvenWindow p;
  p.centre = {(static_cast<LD>(core.x0) + static_cast<LD>(core.x1)) / 2,
              (static_cast<LD>(core.y0) + static_cast<LD>(core.y1)) / 2};
  const LD half_diagonal = std::hypot(static_cast<LD>(core.width()), static_cast<LD>(core.height())) / 2;
  const LD d = index.nearest_distance(p.centre);
  // Beyond the scene's span the whole scene is the window anyway.
  const LD cap = 4 * static_cast<LD>(std::max(index.bounds().width(), index.bounds().height())) + 4;
  p.halo = ceil_ld(std::min(d + half_diagonal, cap)) + 4;
  p.keep = d + 2 * half_diagonal + 8;
  return p;
}

namespace {

/// Drops the sites of `input` farther than `keep` from `centre`.
void keep_near(const Sites& sites, const LPoint& centre, long double keep, TileInput& input) {
  std::erase_if(input.segments,
                [&](std::uint32_t j) { return site_distance(site_shape(sites, segment_site(j)), centre) > keep; });
  std::erase_if(input.points,
                [&](std::uint32_t i) { return site_distance(site_shape(sites, point_site(i)), centre) > keep; });
}

/// The window never reaches more than a step past the whole scene on a side
/// where it did not already.
IBox capped(const IBox& next, const IBox& window, const IBox& all) {
  const IBox cap = all.grown(1);
  return {std::max(next.x0, std::min(cap.x0, window.x0)), std::max(next.y0, std::min(cap.y0, window.y0)),
          std::min(next.x1, std::max(cap.x1, window.x1)), std::min(next.y1, std::max(cap.y1, window.y1))};
}

}  // namespace

Status run_tile(const TileContext& ctx, std::uint32_t id, TileOutput& out) {
  const auto start = std::chrono::steady_clock::now();
  const FreeSides& fs = *ctx.free_sides;
  const Sites& sites = fs.sites();
  const IBox core = ctx.grid.core(id % ctx.grid.nx, id / ctx.grid.nx);
  const std::int64_t first_halo = ctx.learn ? ctx.learn->first_halo() : ctx.halo;
  IBox window = core.grown(first_halo);
  const IBox& all = ctx.index->bounds();
  out = TileOutput{};
  out.id = id;
  out.core = core;
  MaGraph graph;
  auto lap_start = std::chrono::steady_clock::now();
  auto lap = [&](int phase) {
    const auto now = std::chrono::steady_clock::now();
    out.phase_seconds[phase] += std::chrono::duration<double>(now - lap_start).count();
    lap_start = now;
  };
  // A core that no site meets lies in one face of the sites; when that face
  // is not free space, no part of MA(F) is in the core (nor beyond its outer
  // sides, which lie outside every site).
  if (ctx.skip_outside_free_space && !ctx.index->meets(core) &&
      !ctx.index->free_at(core.x0 + core.width() / 2, core.y0 + core.height() / 2)) {
    out.skipped = true;
    out.window = core;
    lap(0);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return {};
  }
  bool proven = false;  // the window holds every clearance disk of the core
  for (std::uint32_t it = 1;; ++it) {
    bool complete = window.contains(all);
    TileInput input = ctx.index->gather(window);
    if (!complete && !proven && input.points.size() + input.segments.size() < ctx.sparse_sites) {
      // Few sites: growing by halves would take many windows; the nearest
      // site bounds every clearance disk of the core at once.
      proven = true;
      const ProvenWindow p = proven_window(*ctx.index, core);
      if (p.halo > first_halo) {
        window = capped(core.grown(p.halo), window, all);
        input = ctx.index->gather(window);
        complete = window.contains(all);
        if (!complete) keep_near(sites, p.centre, p.keep, input);
      }
    }
    lap(0);
    Diagram diagram;
    if (Status s = ctx.backend->build(input, diagram); !s.ok())
      return Status::internal(fmt::format("{}, window [{}, {}] x [{}, {}]: {}", tile_name(ctx.grid, id), window.x0,
                                          window.x1, window.y0, window.y1, s.message()));
    lap(1);
    out.fallback = diagram.fallback;
    out.fallback_reason = diagram.fallback_reason;
    DiagramPlacement placement;
    graph = {};
    if (Status s = extract_ma(fs, diagram, graph, nullptr, nullptr, &placement, meet_at_one_point); !s.ok())
      return Status::internal(tile_name(ctx.grid, id) + ": " + s.message());
    lap(2);
    out.iterations = it;
    out.sites = input.points.size() + input.segments.size();
    out.window = window;
    if (complete) {
      // The whole scene: nothing is missing, so the sites of every edge agree.
      if (placement.undecided > 0) return Status::internal(tile_name(ctx.grid, id) + ": " + placement.first_undecided);
      break;
    }
    const FinalityReport f = check_finality(fs, input, diagram, placement, core, window);
    lap(3);
    if (f.final) {
      if (ctx.learn) ctx.learn->tile_done(f.reach);
      break;
    }
    if (it >= ctx.max_iterations) {
      window = all.grown(1);  // the last resort: the whole scene
      continue;
    }
    // Grow over the failed disks, plus the halo again; at least double an
    // unbounded one.
    IBox next = window;
    if (f.failed > 0) {
      next.x0 = std::min(next.x0, floor_ld(f.need_x0) - ctx.halo);
      next.y0 = std::min(next.y0, floor_ld(f.need_y0) - ctx.halo);
      next.x1 = std::max(next.x1, ceil_ld(f.need_x1) + ctx.halo);
      next.y1 = std::max(next.y1, ceil_ld(f.need_y1) + ctx.halo);
    }
    if (f.unbounded || next == window)
      next = window.grown(std::max<std::int64_t>(window.width(), window.height()) / 2 + 1);
    window = capped(next, window, all);
  }
  const std::uint32_t ix = id % ctx.grid.nx, iy = id / ctx.grid.nx;
  const bool seam[4] = {ix > 0, ix + 1 < ctx.grid.nx, iy > 0, iy + 1 < ctx.grid.ny};
  lap_start = std::chrono::steady_clock::now();
  TECM_RETURN_IF_ERROR(clip_to_core(sites, graph, core, seam, all, out));
  lap(4);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {};
}

}  // namespace tecm
