#include "tiled_ecm/src/normalize.h"

#include "tiled_ecm/src/memory.h"

#include <fmt/format.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

#include "tiled_ecm/src/areal_store.h"
#include "tiled_ecm/src/normalize_steps.h"
#include "tiled_ecm/src/point_location.h"
#include "tiled_ecm/src/region.h"
#include "tiled_ecm/src/snap_round.h"
#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {

using namespace normalize_steps;

using Ring = std::vector<IPoint>;

std::string point_text(const Vec2& p) { return fmt::format("({}, {})", format_double(p.x), format_double(p.y)); }

/// Removes repeated consecutive vertices (and a last vertex equal to the first).
std::uint64_t drop_repeats(Ring& r) {
  const std::size_t before = r.size();
  r.erase(std::unique(r.begin(), r.end()), r.end());
  while (r.size() > 1 && r.front() == r.back()) r.pop_back();
  return before - r.size();
}

/// A pair of edges (i, j) of a ring that meet where they should not, if any.
/// Uses a uniform grid over the ring's box so that large rings stay fast.
std::optional<std::pair<std::size_t, std::size_t>> self_intersection(const Ring& r) {
  const std::size_t n = r.size();
  auto bad_pair = [&](std::size_t i, std::size_t j) {
    if (i > j) std::swap(i, j);
    const IPoint &a = r[i], &b = r[(i + 1) % n], &c = r[j], &d = r[(j + 1) % n];
    const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
    if (!adjacent) return segments_intersect(a, b, c, d);
    const IPoint& shared = j == i + 1 ? b : a;
    const IPoint& p = j == i + 1 ? a : b;
    const IPoint& q = j == i + 1 ? d : c;
    if (orient(p, shared, q) != 0) return false;
    const Int128 dot =
        static_cast<Int128>(p.x - shared.x) * (q.x - shared.x) + static_cast<Int128>(p.y - shared.y) * (q.y - shared.y);
    return dot > 0;  // folds back onto itself
  };
  if (n <= 64) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        if (bad_pair(i, j)) return std::make_pair(i, j);
    return std::nullopt;
  }
  // Fast acceptance, about O(n log n): no vertex repeats, and no two edges
  // meet but neighbours at their shared vertex (exact, src/snap_round.h).
  // Only a ring that fails looks for the pair to report.
  {
    Ring sorted = r;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end()) {
      std::vector<SnapSegment> edges(n);
      for (std::size_t i = 0; i < n; ++i) edges[i] = {r[i], r[(i + 1) % n], static_cast<std::uint32_t>(i)};
      if (!find_improper_pair(edges)) return std::nullopt;
    }
  }
  // Named, not a structured binding: clang 14 (the fuzz preset) cannot
  // capture one in the lambdas below.
  const IBox bounds = integer_bounds(r).value_or(IBox{});
  const std::int64_t x0 = bounds.x0, y0 = bounds.y0, x1 = bounds.x1, y1 = bounds.y1;
  const auto cells = static_cast<std::int64_t>(std::ceil(std::sqrt(static_cast<double>(n))));
  const double cw = std::max(1.0, static_cast<double>(x1 - x0 + 1) / static_cast<double>(cells));
  const double ch = std::max(1.0, static_cast<double>(y1 - y0 + 1) / static_cast<double>(cells));
  auto cx = [&](std::int64_t x) {
    return std::min(cells - 1, static_cast<std::int64_t>(static_cast<double>(x - x0) / cw));
  };
  auto cy = [&](std::int64_t y) {
    return std::min(cells - 1, static_cast<std::int64_t>(static_cast<double>(y - y0) / ch));
  };
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(cells * cells));
  for (std::size_t i = 0; i < n; ++i) {
    const IPoint &a = r[i], &b = r[(i + 1) % n];
    for (std::int64_t gx = cx(std::min(a.x, b.x)); gx <= cx(std::max(a.x, b.x)); ++gx)
      for (std::int64_t gy = cy(std::min(a.y, b.y)); gy <= cy(std::max(a.y, b.y)); ++gy)
        grid[static_cast<std::size_t>(gy * cells + gx)].push_back(static_cast<std::uint32_t>(i));
  }
  for (const auto& cell : grid)
    for (std::size_t u = 0; u < cell.size(); ++u)
      for (std::size_t v = u + 1; v < cell.size(); ++v)
        if (bad_pair(cell[u], cell[v])) return std::make_pair<std::size_t, std::size_t>(cell[u], cell[v]);
  for (std::size_t i = 0; i + 1 < n; ++i)  // a vertex repeated far along the ring
    if (r[i] == r[i + 1]) return std::make_pair(i, i + 1);
  return std::nullopt;
}

/// The obstacles and walls of the scene, snapped.
struct Snapped {
  Ring boundary;                             ///< as written, snapped (its edges below are what counts)
  std::vector<DirectedEdge> boundary_edges;  ///< the walkable region's boundary, inside on the left
  bool boundary_repaired = false;
  /// Per areal obstacle, its boundary with the obstacle on the left.
  ArealStore areal;
  /// Each hole's region with its polygon's index in `areal` (subtract_holes
  /// takes them out), in the order of their polygons.
  std::vector<std::pair<std::size_t, std::vector<DirectedEdge>>> holes;
  std::vector<char> had_holes;       ///< per areal obstacle
  std::vector<std::uint64_t> lines;  ///< per areal obstacle, its source line
  std::vector<std::pair<IPoint, IPoint>> walls;
  std::vector<IPoint> points;
};

/// A simple ring's edges, counter-clockwise (its inside on their left).
std::vector<DirectedEdge> ccw_edges(const Ring& r) {
  std::vector<DirectedEdge> out;
  const bool reverse = twice_signed_area(r) < 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const IPoint a = r[i], b = r[(i + 1) % r.size()];
    out.push_back(reverse ? DirectedEdge{b, a} : DirectedEdge{a, b});
  }
  return out;
}

Bbox box_of(std::span<const DirectedEdge> edges) {
  Bbox box;
  for (const DirectedEdge& e : edges) box.add(static_cast<double>(e.a.x), static_cast<double>(e.a.y));
  return box;
}

Status snap_ring(const Snapper& snap, std::span<const double> v, Ring& out) {
  out.clear();
  for (std::size_t i = 0; i + 1 < v.size(); i += 2) out.push_back(snap(v[i], v[i + 1]));
  return {};
}

Status self_intersection_error(const Snapper& snap, const Ring& r, std::pair<std::size_t, std::size_t> e,
                               std::string_view what, const SourceLocation& where) {
  const std::size_t n = r.size();
  return Status::bad_input(std::string(what) + " intersects itself: its edge " + point_text(snap.world(r[e.first])) +
                               "-" + point_text(snap.world(r[(e.first + 1) % n])) + " meets its edge " +
                               point_text(snap.world(r[e.second])) + "-" +
                               point_text(snap.world(r[(e.second + 1) % n])) +
                               " (after snapping to the grid); obstacles and holes must be simple polygons: split it",
                           where);
}

/// A ring that crosses or touches itself (DESIGN.md §4): the region it winds
/// around a nonzero number of times, and its zero-width parts (a spike, a
/// stretch that doubles back) outside that region and inside it.
Status repair_ring(const Ring& ring, RegionResult& out) {
  std::vector<ChannelEdge> edges;
  add_ring_edges(ring, 0, false, edges);
  return region_boundary(
      edges, [](std::int64_t w0, std::int64_t) { return w0 != 0; }, out);
}

/// Whether the edges i and j of a ring cross at a point inside both.
bool crosses_properly(const Ring& r, std::pair<std::size_t, std::size_t> e) {
  const std::size_t n = r.size();
  const IPoint &a = r[e.first], &b = r[(e.first + 1) % n], &c = r[e.second], &d = r[(e.second + 1) % n];
  return orient(a, b, c) * orient(a, b, d) < 0 && orient(c, d, a) * orient(c, d, b) < 0;
}

/// Whether a ring goes round the same vertices more than once (a ring drawn
/// twice in one line): its nonzero-winding region is the ring drawn once.
bool goes_round_again(const Ring& r) {
  const std::size_t n = r.size();
  for (std::size_t m = 1; m <= n / 2; ++m) {
    if (n % m != 0) continue;
    bool same = true;
    for (std::size_t i = m; i < n && same; ++i) same = r[i] == r[i - m];
    if (same) return true;
  }
  return false;
}

/// An obstacle ring's identity, to report one given again (the union takes
/// it once): two 64-bit hashes of its canonical form, the vertex sequence
/// from its smallest vertex (its first occurrence) in the direction whose
/// next vertex is smaller, so any start vertex and either direction give the
/// same key (a ring through its smallest vertex twice may be missed, never
/// a different ring taken for it but by a collision of both hashes); and
/// the line, to name the repeats.
struct RingKey {
  std::uint64_t h1 = 0, h2 = 0, line = 0;
  friend bool operator<(const RingKey& a, const RingKey& b) {
    return std::tie(a.h1, a.h2, a.line) < std::tie(b.h1, b.h2, b.line);
  }
};

RingKey ring_key(const Ring& r, std::uint64_t line) {
  const std::size_t n = r.size();
  const std::size_t start = static_cast<std::size_t>(std::min_element(r.begin(), r.end()) - r.begin());
  const bool forward = r[(start + 1) % n] < r[(start + n - 1) % n];
  std::uint64_t h1 = 0xcbf29ce484222325ull ^ n, h2 = 0x9e3779b97f4a7c15ull + n;
  const auto add = [&](const IPoint& v) {
    for (std::int64_t c : {v.x, v.y}) {
      h1 = (h1 ^ static_cast<std::uint64_t>(c)) * 0x100000001b3ull;
      h2 = (h2 + static_cast<std::uint64_t>(c)) * 0xbf58476d1ce4e5b9ull;
      h2 ^= h2 >> 29;
    }
  };
  if (forward) {
    for (std::size_t k = start; k < n; ++k) add(r[k]);
    for (std::size_t k = 0; k < start; ++k) add(r[k]);
  } else {
    for (std::size_t k = start + 1; k-- > 0;) add(r[k]);
    for (std::size_t k = n; k-- > start + 1;) add(r[k]);
  }
  return {h1, h2, line};
}

void note_line(std::vector<std::uint64_t>& lines, std::uint64_t line);

/// Counts the rings whose key an earlier one had.
void report_duplicates(std::vector<RingKey>& keys, NormalizeReport& report) {
  tbb::parallel_sort(keys.begin(), keys.end());
  std::vector<std::uint64_t> lines;
  for (std::size_t k = 1; k < keys.size(); ++k)
    if (keys[k].h1 == keys[k - 1].h1 && keys[k].h2 == keys[k - 1].h2) {
      ++report.duplicate_rings;
      lines.push_back(keys[k].line);
    }
  std::sort(lines.begin(), lines.end());
  for (std::uint64_t l : lines) note_line(report.duplicate_lines, l);
}

void note_line(std::vector<std::uint64_t>& lines, std::uint64_t line) {
  constexpr std::size_t kLinesNamed = 8;
  if (line > 0 && lines.size() < kLinesNamed && (lines.empty() || lines.back() != line)) lines.push_back(line);
}

/// The ring of an areal primitive (a rect, a circle's polygon, a polygon,
/// a hole or the boundary), snapped.
Status snap_areal(Kind kind, std::span<const double> v, const Snapper& snap, Ring& ring) {
  if (kind == Kind::rect) {
    ring = {snap(v[0], v[1]), snap(v[2], v[1]), snap(v[2], v[3]), snap(v[0], v[3])};
  } else if (kind == Kind::circle) {
    ring.clear();
    for (const Vec2& q : circle_polygon(v[0], v[1], v[2], static_cast<int>(v[3]))) ring.push_back(snap(q.x, q.y));
  } else {
    TECM_RETURN_IF_ERROR(snap_ring(snap, v, ring));
  }
  return {};
}

/// A polygon of zero area after snapping: its edges kept as thin walls,
/// counted and warned about.
void keep_as_walls(const Ring& ring, const std::string& what, std::uint64_t line, Snapped& out,
                   NormalizeReport& report) {
  ++report.degenerate_polygons;
  note_line(report.degenerate_lines, line);
  report.warnings.push_back(what + " has zero area after snapping: kept as thin walls");
  for (std::size_t i = 0; i + 1 < ring.size() || (ring.size() > 2 && i < ring.size()); ++i)
    out.walls.push_back({ring[i], ring[(i + 1) % ring.size()]});
}

/// The default boundary: the obstacles' box grown by 5%, snapped.
Status default_boundary_ring(const Scene& scene, const Snapper& snap, const std::string& source, Snapped& out) {
  const Bbox b = default_boundary(scene.obstacle_bbox());
  out.boundary = {snap(b.xmin, b.ymin), snap(b.xmax, b.ymin), snap(b.xmax, b.ymax), snap(b.xmin, b.ymax)};
  drop_repeats(out.boundary);
  // A grid coarsened by far-reaching holes can collapse it.
  if (out.boundary.size() < 3 || twice_signed_area(out.boundary) == 0)
    return Status::bad_input(
        fmt::format("the default boundary (the obstacles' box grown by 5%) has zero area after snapping to the grid "
                    "of {} world units per step; add a `boundary` line or give a finer --grid",
                    format_double(snap.step())),
        SourceLocation{source});
  out.boundary_edges = ccw_edges(out.boundary);
  return {};
}

/// Counts a repaired ring in its class (crossing itself, going round again,
/// else touching itself) and its zero-width parts, with its line.
void count_repair(const Ring& ring, std::pair<std::size_t, std::size_t> e, std::size_t thin, std::uint64_t line,
                  NormalizeReport& report) {
  ++report.rings_repaired;
  note_line(report.repaired_lines, line);
  if (crosses_properly(ring, e)) {
    ++report.self_crossing_rings;
    note_line(report.crossing_lines, line);
  } else if (goes_round_again(ring)) {
    ++report.repeated_rings;
    note_line(report.repeated_lines, line);
  } else {
    ++report.self_touching_rings;
    note_line(report.touching_lines, line);
  }
  if (thin > 0) {
    report.zero_width_parts += thin;
    note_line(report.zero_width_lines, line);
  }
}

Status snap_scene(const Scene& scene, const Snapper& snap, const NormalizeOptions& options, Snapped& out,
                  NormalizeReport& report) {
  const std::string& source = options.source;
  Ring ring;
  std::vector<RingKey> keys;
  constexpr std::size_t kNoPolygon = ~std::size_t{0};
  std::size_t open_polygon = kNoPolygon;  // index in out.areal of the polygon that takes holes
  // Obstacles entirely outside the boundary's box cannot touch F: dropped
  // before snapping (the grid is chosen without them, so they need not fit it).
  const Bbox walk = boundary_box(scene);
  // Each primitive's box is looked at only when some obstacle reaches past the boundary's.
  const bool some_outside =
      !walk.empty() && (!walk.contains(scene.obstacle_bbox()) || !walk.contains(scene.hole_bbox()));
  const SceneCounts counts = scene.counts();
  const std::uint64_t rings = counts.of(Kind::polygon) + counts.of(Kind::rect) + counts.of(Kind::circle);
  out.areal.reserve(rings, counts.vertices);
  out.lines.reserve(rings);
  keys.reserve(rings);
  const std::vector<Primitive>& primitives = scene.primitives();
  for (std::size_t k = 0; k < primitives.size(); ++k) {
    if (options.release_scene_before && k % 65536 == 0) options.release_scene_before(k);
    const Primitive& p = primitives[k];
    const auto v = scene.values(p);
    const SourceLocation where{source, p.line, 0};
    const std::string what = std::string(kind_name(p.kind)) + (p.line ? fmt::format(" at line {}", p.line) : "");
    if (p.kind != Kind::hole) open_polygon = kNoPolygon;
    if (p.kind != Kind::boundary && p.kind != Kind::hole) ++report.obstacles_in;
    if (some_outside && p.kind != Kind::boundary && !primitive_bbox(p.kind, v).intersects(walk)) {
      if (p.kind != Kind::hole) ++report.outside_boundary;  // its holes go with it (open_polygon is unset)
      continue;
    }
    switch (p.kind) {
      case Kind::boundary:
      case Kind::polygon:
      case Kind::hole:
      case Kind::rect:
      case Kind::circle: {
        TECM_RETURN_IF_ERROR(snap_areal(p.kind, v, snap, ring));
        report.duplicate_points += drop_repeats(ring);
        if (p.kind != Kind::boundary && p.kind != Kind::hole && ring.size() > 2) keys.push_back(ring_key(ring, p.line));
        // Zero area means every vertex on one line (a bowtie also sums to zero
        // area, but it is self-intersecting, not degenerate).
        bool degenerate = true;
        for (std::size_t i = 2; i < ring.size() && degenerate; ++i) degenerate = orient(ring[0], ring[1], ring[i]) == 0;
        // A ring that crosses or touches itself is repaired (or, --strict, refused).
        std::vector<DirectedEdge> region;  // a repaired ring's, or a hole's
        std::vector<DirectedEdge> thin;    // zero-width parts that become walls
        bool repaired = false;
        if (!degenerate) {
          if (auto e = self_intersection(ring)) {
            if (options.strict)
              return self_intersection_error(snap, ring, *e, p.kind == Kind::boundary ? "the boundary" : what, where);
            RegionResult rr;
            TECM_RETURN_IF_ERROR(repair_ring(ring, rr));
            region = std::move(rr.boundary);
            // Spikes out of an obstacle reach into free space; spikes into a
            // boundary or a hole lie in free space: those are walls.
            thin = p.kind == Kind::boundary || p.kind == Kind::hole ? std::move(rr.inside) : std::move(rr.outside);
            repaired = true;
            count_repair(ring, *e, thin.size(), p.line, report);
            for (const DirectedEdge& t : thin) out.walls.push_back({t.a, t.b});
            degenerate = region.empty();
          } else if (p.kind == Kind::boundary || p.kind == Kind::hole) {
            region = ccw_edges(ring);
          }
        }
        if (p.kind == Kind::boundary) {
          if (degenerate) return Status::bad_input("the boundary has zero area after snapping to the grid", where);
          out.boundary = ring;
          out.boundary_edges = std::move(region);
          out.boundary_repaired = repaired;
          break;
        }
        if (degenerate && repaired) break;  // nothing but zero-width parts: walls already
        if (degenerate) {
          if (p.kind != Kind::hole) keep_as_walls(ring, what, p.line, out, report);  // an empty hole frees nothing
          break;
        }
        if (p.kind == Kind::hole) {
          if (open_polygon != kNoPolygon) out.holes.push_back({open_polygon, std::move(region)});
          break;
        }
        if (repaired)
          out.areal.add_edges(std::move(region));
        else
          out.areal.add_ring(ring, twice_signed_area(ring) < 0);  // ccw_edges' edges, stored as the ring
        out.lines.push_back(p.line);
        if (p.kind == Kind::polygon) open_polygon = out.areal.size() - 1;
        break;
      }
      case Kind::polyline:
      case Kind::segment:
        TECM_RETURN_IF_ERROR(snap_ring(snap, v, ring));
        report.duplicate_points += drop_repeats(ring);
        if (ring.size() < 2) ++report.zero_length_segments;
        for (std::size_t i = 0; i + 1 < ring.size(); ++i) out.walls.push_back({ring[i], ring[i + 1]});
        break;
      case Kind::point:
        out.points.push_back(snap(v[0], v[1]));
        break;
    }
  }
  if (out.boundary.empty()) TECM_RETURN_IF_ERROR(default_boundary_ring(scene, snap, source, out));
  report_duplicates(keys, report);
  return {};
}

/// An obstacle with holes is its polygon minus the union of its holes
/// (DESIGN.md §4): holes that overlap or nest are merged, a hole reaching
/// outside its polygon is clipped to it.  Each such obstacle becomes the
/// boundary of that difference, computed exactly (src/region.h); what changed
/// is counted and named.
Status subtract_holes(Snapped& sn, NormalizeReport& report) {
  sn.had_holes.assign(sn.areal.size(), 0);
  for (std::size_t first = 0; first < sn.holes.size();) {
    const std::size_t i = sn.holes[first].first;
    std::size_t last = first;
    while (last < sn.holes.size() && sn.holes[last].first == i) ++last;
    sn.had_holes[i] = 1;
    const std::string what = fmt::format("the polygon at line {}", sn.lines[i]);
    std::vector<ChannelEdge> edges;
    sn.areal.for_each_edge(i, [&](const IPoint& a, const IPoint& b) { edges.push_back({a, b, 0}); });
    Int128 sum = 0;
    for (std::size_t k = first; k < last; ++k) {
      const std::vector<DirectedEdge>& h = sn.holes[k].second;
      for (const DirectedEdge& e : h) edges.push_back({e.a, e.b, 1});
      sum += twice_area(h);
    }
    first = last;
    // One arrangement: the union of the holes, the part of it in the
    // polygon (what was clipped shows as the difference), and the rest.
    const KeepRule rules[3] = {[](std::int64_t, std::int64_t w1) { return w1 != 0; },
                               [](std::int64_t w0, std::int64_t w1) { return w0 != 0 && w1 != 0; },
                               [](std::int64_t w0, std::int64_t w1) { return w0 != 0 && w1 == 0; }};
    std::vector<RegionResult> results;
    TECM_RETURN_IF_ERROR(region_boundaries(edges, rules, results));
    const RegionResult &united = results[0], &kept = results[1];
    RegionResult& rest = results[2];
    const Int128 united_area = twice_area(united.boundary);
    if (united_area < sum) {
      ++report.holes_merged;
      report.warnings.push_back(what + " has holes that overlap or nest: their union is taken out");
    }
    if (twice_area(kept.boundary) < united_area) {
      ++report.holes_clipped;
      report.warnings.push_back(what + " has a hole reaching outside it: clipped to the polygon");
    }
    sn.areal.replace(i, std::move(rest.boundary));
    // A sliver of the polygon that rounding with its holes closed, outside
    // every hole: obstacle of zero width, a wall.
    for (std::size_t k = 0; k < rest.outside.size(); ++k)
      if (rest.outside_windings[k][1] == 0) sn.walls.push_back({rest.outside[k].a, rest.outside[k].b});
  }
  sn.holes = {};
  return {};
}

/// Free space = boundary minus the union of the areal obstacles, exactly
/// (src/region.h), rounded together with the walls: its boundary (F on the
/// left), the wall pieces in F and those outside it.
Status free_space(Snapped& sn, const NormalizeOptions& options, NormalizeReport& report, RegionResult& region) {
  std::vector<ChannelEdge> edges;
  for (const DirectedEdge& e : sn.boundary_edges) edges.push_back({e.a, e.b, 0});
  for (std::size_t i = 0; i < sn.areal.size(); ++i)
    sn.areal.for_each_edge(i, [&](const IPoint& a, const IPoint& b) { edges.push_back({a, b, 1}); });
  for (const auto& [a, b] : sn.walls) {
    if (a == b) {
      ++report.zero_length_segments;
      continue;
    }
    edges.push_back({a, b, kWall});
  }
  TECM_RETURN_IF_ERROR(region_boundary(
      edges, [](std::int64_t w0, std::int64_t w1) { return w0 != 0 && w1 == 0; }, region));
  if (region.boundary.empty())
    return Status::bad_input("no free space: the obstacles cover the whole walkable area",
                             SourceLocation{options.source});

  // Report obstacles outside the boundary or crossing it.
  const Bbox bbox_boundary = box_of(sn.boundary_edges);
  for (std::size_t i = 0; i < sn.areal.size(); ++i) {
    if (!sn.areal.box(i).intersects(bbox_boundary)) {
      ++report.outside_boundary;
      continue;
    }
    // A vertex outside the walkable region (doubled coordinates: exact).
    bool crosses = false;
    sn.areal.for_each_edge(i, [&](const IPoint& a, const IPoint&) {
      crosses = crosses || classify_doubled({2 * a.x, 2 * a.y}, sn.boundary_edges) < 0;
    });
    if (crosses) ++report.clipped;
  }
  return {};
}

/// Whether the Boolean operations can be skipped: the boundary is an
/// axis-aligned rectangle, every areal obstacle is a hole-free polygon whose
/// box lies strictly inside it, and no two obstacle boxes meet (so no two
/// obstacles touch).  Then free space is the boundary minus each obstacle
/// as it is.  Checked exactly on integer boxes with a uniform grid.
bool disjoint_inside(const Snapped& sn) {
  const Ring& b = sn.boundary;
  if (sn.boundary_repaired || b.size() != 4) return false;
  const auto [x0, y0, x1, y1] = integer_bounds(b).value_or(IBox{});
  for (const IPoint& p : b)
    if ((p.x != x0 && p.x != x1) || (p.y != y0 && p.y != y1)) return false;
  double size = 0;
  std::vector<Bbox> boxes(sn.areal.size());
  for (std::size_t i = 0; i < sn.areal.size(); ++i) {
    if (sn.had_holes[i]) return false;
    const Bbox& q = boxes[i] = sn.areal.box(i);
    if (!(q.xmin > static_cast<double>(x0) && q.xmax < static_cast<double>(x1) && q.ymin > static_cast<double>(y0) &&
          q.ymax < static_cast<double>(y1)))
      return false;
    size = std::max({size, q.width(), q.height()});
  }
  if (sn.areal.size() < 2) return true;
  // Every cell of a grid twice the largest box that each box meets, sorted:
  // two boxes that meet share a cell, so they are in one run.
  const double cell = std::max(1.0, 2 * size);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> cells;
  cells.reserve(boxes.size());
  auto key = [](std::int64_t gx, std::int64_t gy) {
    return static_cast<std::uint64_t>(gx) * 0x9E3779B97F4A7C15ULL ^ static_cast<std::uint64_t>(gy);
  };
  for (std::uint32_t i = 0; i < boxes.size(); ++i) {
    const Bbox& q = boxes[i];
    const auto gx0 = static_cast<std::int64_t>(std::floor(q.xmin / cell)),
               gx1 = static_cast<std::int64_t>(std::floor(q.xmax / cell));
    const auto gy0 = static_cast<std::int64_t>(std::floor(q.ymin / cell)),
               gy1 = static_cast<std::int64_t>(std::floor(q.ymax / cell));
    for (std::int64_t gx = gx0; gx <= gx1; ++gx)
      for (std::int64_t gy = gy0; gy <= gy1; ++gy) cells.push_back({key(gx, gy), i});
  }
  tbb::parallel_sort(cells.begin(), cells.end());
  for (std::size_t first = 0; first < cells.size();) {
    std::size_t last = first + 1;
    while (last < cells.size() && cells[last].first == cells[first].first) ++last;
    for (std::size_t j = first; j < last; ++j)
      for (std::size_t k = first; k < j; ++k)
        if (boxes[cells[j].second].intersects(boxes[cells[k].second])) return false;
    first = last;
  }
  return true;
}

/// The pieces that become segment sites: the boundary of F (F on the left,
/// side left, first) and the walls with F on both sides.
Status free_space_pieces(Snapped& sn, const NormalizeOptions& options, NormalizeReport& report,
                         std::vector<Piece>& kept) {
  // Without walls, obstacles strictly inside a rectangle and apart from each
  // other are free space's holes as they are: nothing to round or unite.
  const bool disjoint = !options.force_boolean && sn.walls.empty() && disjoint_inside(sn);
  release_free_memory();  // its boxes and grid, before the pieces
  if (disjoint) {
    std::size_t total = sn.boundary_edges.size();
    for (std::size_t i = 0; i < sn.areal.size(); ++i) total += sn.areal.edge_count(i);
    kept.reserve(total);
    for (const DirectedEdge& e : sn.boundary_edges) TECM_RETURN_IF_ERROR(add_piece(e.a, e.b, SegmentSide::left, kept));
    Status s;
    for (std::size_t i = 0; i < sn.areal.size() && s.ok(); ++i)
      sn.areal.for_each_edge(i, [&](const IPoint& a, const IPoint& b) {
        if (s.ok()) s = add_piece(b, a, SegmentSide::left, kept);
      });
    sn.areal.clear();
    return s;
  }
  // Otherwise one arrangement of every edge and wall, snap rounded together,
  // and classified after rounding: a sliver that rounding closes becomes a
  // wall, never two edges that disagree about which side is free.
  RegionResult region;
  TECM_RETURN_IF_ERROR(free_space(sn, options, report, region));
  kept.reserve(region.boundary.size() + region.inside.size());
  for (const DirectedEdge& e : region.boundary) TECM_RETURN_IF_ERROR(add_piece(e.a, e.b, SegmentSide::left, kept));
  region.boundary = {};
  for (const DirectedEdge& e : region.inside) TECM_RETURN_IF_ERROR(add_piece(e.a, e.b, SegmentSide::both, kept));
  report.hidden_walls += region.outside.size();
  report.snap_rounds = static_cast<std::uint64_t>(region.snap_rounds);
  std::size_t in = sn.boundary.size() + sn.walls.size();
  for (std::size_t i = 0; i < sn.areal.size(); ++i) in += sn.areal.edge_count(i);
  const std::size_t pieces_out = kept.size() + region.outside.size();
  if (pieces_out > in) report.split_pieces += pieces_out - in;
  return {};
}

}  // namespace

Status normalize(const Scene& scene, const NormalizeOptions& options, Sites& out, NormalizeReport& report) {
  report = {};
  Bbox walk;
  Status s = walkable_box(scene, walk);
  if (!s.ok()) return Status::bad_input(s.message(), SourceLocation{options.source});
  GridSpec grid;
  TECM_RETURN_IF_ERROR(choose_grid(walk, options.grid, grid));
  const Snapper snap(grid);
  Snapped sn;
  TECM_RETURN_IF_ERROR(snap_scene(scene, snap, options, sn, report));
  if (options.release_scene) {  // `scene` is not read below
    options.release_scene();
    release_free_memory();  // else its blocks stay resident beside the pieces
  }
  TECM_RETURN_IF_ERROR(subtract_holes(sn, report));
  std::vector<Piece> kept;
  TECM_RETURN_IF_ERROR(free_space_pieces(sn, options, report, kept));
  if (report.outside_boundary > 0)
    report.warnings.push_back(fmt::format("{} outside the boundary: dropped",
                                          counted(report.outside_boundary, "obstacle lies", "obstacles lie")));
  if (report.obstacles_in > 0 && report.outside_boundary == report.obstacles_in)
    report.warnings.push_back("every obstacle lies outside the boundary: the ECM is that of the empty boundary");
  std::vector<IPoint> points = std::move(sn.points);
  sn = {};  // only the pieces and the points are needed from here
  release_free_memory();
  // Free space's boundary (the pieces with F on their left only, as they
  // came), to place the point obstacles: only where there are any.
  std::vector<DirectedEdge> free_edges;
  if (!points.empty())
    for (const Piece& p : kept)
      if (p.side == SegmentSide::left) free_edges.push_back({p.a, p.b});
  dedupe(kept);
  std::vector<IPoint> isolated = point_obstacles(points, kept, free_edges, report);
  free_edges = {};
  points = {};
  merge_collinear(kept, isolated, options.collinear_slab_ends, report);
  Sites sites;
  TECM_RETURN_IF_ERROR(canonical_sites(grid, kept, isolated, sites));
  out = std::move(sites);
  return {};
}

std::string describe(const NormalizeReport& r) {
  std::string s;
  // "1 duplicate point removed", "2 duplicate points removed".
  auto item = [&](std::uint64_t n, const char* one, const char* many) {
    if (n == 0) return;
    if (!s.empty()) s += ", ";
    s += fmt::format("{} {}", n, n == 1 ? one : many);
  };
  auto lines = [&](const std::vector<std::uint64_t>& l, std::uint64_t count) {
    if (l.empty()) return;
    s += " (line";
    s += l.size() > 1 ? "s " : " ";
    for (std::size_t i = 0; i < l.size(); ++i) s += fmt::format("{}{}", (i ? ", " : ""), l[i]);
    if (count > l.size()) s += ", ...";
    s += ")";
  };
  item(r.duplicate_points, "duplicate point removed", "duplicate points removed");
  item(r.zero_length_segments, "zero-length segment removed", "zero-length segments removed");
  item(r.collinear_vertices, "collinear vertex removed", "collinear vertices removed");
  item(r.split_pieces, "piece added by splitting crossings", "pieces added by splitting crossings");
  item(r.snap_rounds, "snap-rounding pass", "snap-rounding passes");
  item(r.degenerate_polygons, "zero-area polygon kept as a wall", "zero-area polygons kept as walls");
  lines(r.degenerate_lines, r.degenerate_polygons);
  item(r.outside_boundary, "obstacle outside the boundary dropped", "obstacles outside the boundary dropped");
  item(r.clipped, "obstacle clipped at the boundary", "obstacles clipped at the boundary");
  item(r.holes_merged, "polygon whose overlapping or nested holes were merged",
       "polygons whose overlapping or nested holes were merged");
  item(r.holes_clipped, "polygon whose holes were clipped to it", "polygons whose holes were clipped to them");
  item(r.hidden_walls, "wall piece inside obstacles dropped", "wall pieces inside obstacles dropped");
  item(r.hidden_points, "point on other sites or inside obstacles dropped",
       "points on other sites or inside obstacles dropped");
  item(r.self_crossing_rings, "self-crossing ring repaired (its nonzero-winding region)",
       "self-crossing rings repaired (their nonzero-winding region)");
  lines(r.crossing_lines, r.self_crossing_rings);
  item(r.self_touching_rings, "self-touching ring repaired", "self-touching rings repaired");
  lines(r.touching_lines, r.self_touching_rings);
  item(r.repeated_rings, "ring going round more than once taken once", "rings going round more than once taken once");
  lines(r.repeated_lines, r.repeated_rings);
  item(r.duplicate_rings, "obstacle given again (the same ring) taken once",
       "obstacles given again (the same ring) taken once");
  lines(r.duplicate_lines, r.duplicate_rings);
  item(r.zero_width_parts, "zero-width part of a repaired ring kept as a wall",
       "zero-width parts of repaired rings kept as walls");
  lines(r.zero_width_lines, r.zero_width_parts);
  return s.empty() ? "nothing to change" : s;
}

}  // namespace tecm
