#include "tiler/tile_build.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "src/kernel/kernel.h"
#include "tiler/finality.h"

namespace tecm {
namespace {

using LD = long double;

/// The core's boundary lines that are seams (shared with another tile); the
/// outer sides of the grid are not, and the tiles there own all beyond them.
struct Sides {
  bool active[4];  // x0, x1, y0, y1
};

bool owns(const IBox& core, const Sides& sides, const LPoint& q) {
  return (!sides.active[0] || q.x >= core.x0) && (!sides.active[1] || q.x < core.x1) &&
         (!sides.active[2] || q.y >= core.y0) && (!sides.active[3] || q.y < core.y1);
}

std::int64_t floor_ld(LD v) { return static_cast<std::int64_t>(std::floor(v)); }
std::int64_t ceil_ld(LD v) { return static_cast<std::int64_t>(std::ceil(v)); }

}  // namespace

Status clip_to_core(const Sites& sites, const MaGraph& g, const IBox& core, const bool seam[4], TileOutput& out) {
  const Sides sides{{seam[0], seam[1], seam[2], seam[3]}};
  auto owns = [&](const LPoint& q) { return tecm::owns(core, sides, q); };
  // Each node once: owned by this tile, referred to, or not needed (-1).
  std::vector<FragmentEnd> end_of(g.nodes.size(), FragmentEnd{FragmentEnd::ref, ~0u});
  std::vector<LD> radius(g.nodes.size(), -1);  // clearance; -1 for virtual far nodes
  for (std::uint32_t i = 0; i < g.nodes.size(); ++i) {
    const MaNode& n = g.nodes[i];
    if (n.key_count == 0) continue;  // virtual far nodes (no sites) are nobody's
    radius[i] = site_distance(site_shape(sites, g.key(n)[0]), n.q);
    if (owns(n.q)) end_of[i] = {FragmentEnd::owned, out.owned.add_node(g.key(n), n.q)};
  }
  std::string problem;
  auto node_end = [&](std::uint32_t n) {
    if (g.nodes[n].key_count == 0 && problem.empty())
      problem = "a piece of MA(F) in the core runs to infinity near (" +
                std::to_string(static_cast<double>(g.nodes[n].q.x)) + ", " +
                std::to_string(static_cast<double>(g.nodes[n].q.y)) + ")";
    if (end_of[n].index == ~0u) end_of[n] = {FragmentEnd::ref, out.refs.add_node(g.key(g.nodes[n]), g.nodes[n].q)};
    return end_of[n];
  };
  const std::int64_t lines[4] = {core.x0, core.x1, core.y0, core.y1};
  struct Break {
    LD t;
    SeamKey key;
    LPoint q;
  };
  std::vector<Break> breaks;
  for (const MaPiece& p : g.pieces) {
    std::uint32_t n0 = p.n0, n1 = p.n1;
    LPoint q0 = g.nodes[n0].q, q1 = g.nodes[n1].q;
    // The piece lies in the hull of its end disks: when their box is strictly
    // inside the core, or misses it, nothing crosses a seam.
    if (radius[n0] >= 0 && radius[n1] >= 0) {
      const LD bx0 = std::min(q0.x - radius[n0], q1.x - radius[n1]),
               bx1 = std::max(q0.x + radius[n0], q1.x + radius[n1]);
      const LD by0 = std::min(q0.y - radius[n0], q1.y - radius[n1]),
               by1 = std::max(q0.y + radius[n0], q1.y + radius[n1]);
      const bool inside = (!sides.active[0] || bx0 > core.x0) && (!sides.active[1] || bx1 < core.x1) &&
                          (!sides.active[2] || by0 > core.y0) && (!sides.active[3] || by1 < core.y1);
      if (inside) {
        out.fragments.push_back({{node_end(n0), node_end(n1)}, p.a, p.b});
        continue;
      }
      const bool apart = (sides.active[0] && bx1 < core.x0) || (sides.active[1] && bx0 > core.x1) ||
                         (sides.active[2] && by1 < core.y0) || (sides.active[3] && by0 > core.y1);
      if (apart) continue;
    }
    const SiteShape sa = site_shape(sites, p.a), sb = site_shape(sites, p.b);
    const Bisector c = make_bisector(sites, p.a, p.b, piece_midpoint(sa, sb, q0, q1));
    if (c.kind == Bisector::Kind::none)
      return Status::internal("no bisector curve for the piece of sites " + std::to_string(p.a) + " and " +
                              std::to_string(p.b));
    LD t0 = bisector_param(c, q0), t1 = bisector_param(c, q1);
    if (t1 < t0) {
      std::swap(t0, t1);
      std::swap(n0, n1);
      std::swap(q0, q1);
    }
    Crossing roots[4][2];
    int nroots[4];
    breaks.clear();
    for (int l = 0; l < 4; ++l) {
      nroots[l] = sides.active[l] ? bisector_crossings(c, l / 2, lines[l], roots[l]) : 0;
      for (int k = 0; k < nroots[l]; ++k)
        if (roots[l][k].t >= t0 && roots[l][k].t <= t1)
          breaks.push_back(
              {roots[l][k].t,
               SeamKey{c.a, c.b, c.sides, static_cast<std::uint8_t>(l / 2), static_cast<std::uint8_t>(k), lines[l]},
               roots[l][k].q});
    }
    const bool own0 = owns(q0), own1 = owns(q1);
    std::sort(breaks.begin(), breaks.end(), [](const Break& x, const Break& y) {
      if (x.t != y.t) return x.t < y.t;
      return x.key < y.key;
    });
    // Which side of each seam line a stretch is on, by counting crossings:
    // the same answer in both tiles of the seam, however close to the line.
    auto stretch_in = [&](LD ta, LD tb) {
      const LD t = ta + (tb - ta) / 2;
      for (int l = 0; l < 4; ++l)
        if (sides.active[l] && bisector_side(c, l / 2, lines[l], roots[l], nroots[l], t) != (l % 2 == 0 ? 1 : -1))
          return false;
      return true;
    };
    // Points P0 .. P(k+1) (ends and breaks) alternate with stretches S0 .. Sk.
    const std::size_t npts = breaks.size() + 2;
    auto point_t = [&](std::size_t i) { return i == 0 ? t0 : (i == npts - 1 ? t1 : breaks[i - 1].t); };
    auto point_in = [&](std::size_t i) { return i == 0 ? own0 : (i == npts - 1 ? own1 : owns(breaks[i - 1].q)); };
    auto point_end = [&](std::size_t i) -> FragmentEnd {
      if (i == 0) return node_end(n0);
      if (i == npts - 1) return node_end(n1);
      out.seams.push_back({breaks[i - 1].key, breaks[i - 1].q});
      return {FragmentEnd::seam, static_cast<std::uint32_t>(out.seams.size() - 1)};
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
        out.fragments.push_back({{point_end(start), point_end(s)}, c.a, c.b});
        open = false;
      }
      if (open && in && s + 1 < npts - 1 && !point_in(s + 1)) {
        out.fragments.push_back({{point_end(start), point_end(s + 1)}, c.a, c.b});
        open = false;
      }
    }
    if (open) out.fragments.push_back({{point_end(start), point_end(npts - 1)}, c.a, c.b});
  }
  if (!problem.empty()) return Status::internal(problem);
  return {};
}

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
  for (std::uint32_t it = 1;; ++it) {
    const bool complete = window.contains(all);
    const TileInput input = ctx.index->gather(window);
    lap(0);
    Diagram diagram;
    if (Status s = ctx.backend->build(input, diagram); !s.ok())
      return Status::internal(tile_name(ctx.grid, id) + ", window [" + std::to_string(window.x0) + ", " +
                              std::to_string(window.x1) + "] x [" + std::to_string(window.y0) + ", " +
                              std::to_string(window.y1) + "]: " + s.message());
    lap(1);
    out.fallback = diagram.fallback;
    out.fallback_reason = diagram.fallback_reason;
    DiagramPlacement placement;
    graph = {};
    if (Status s = extract_ma(fs, diagram, graph, nullptr, nullptr, &placement); !s.ok())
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
    // Never past the whole scene (plus a step).
    const IBox cap = all.grown(1);
    window = {std::max(next.x0, std::min(cap.x0, window.x0)), std::max(next.y0, std::min(cap.y0, window.y0)),
              std::min(next.x1, std::max(cap.x1, window.x1)), std::min(next.y1, std::max(cap.y1, window.y1))};
  }
  const std::uint32_t ix = id % ctx.grid.nx, iy = id / ctx.grid.nx;
  const bool seam[4] = {ix > 0, ix + 1 < ctx.grid.nx, iy > 0, iy + 1 < ctx.grid.ny};
  lap_start = std::chrono::steady_clock::now();
  TECM_RETURN_IF_ERROR(clip_to_core(sites, graph, core, seam, out));
  lap(4);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {};
}

}  // namespace tecm
