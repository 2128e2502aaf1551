#include "tiled_ecm/src/normalize_steps.h"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <limits>

#include <fmt/format.h>

#include "tiled_ecm/src/point_location.h"

namespace tecm::normalize_steps {
namespace {

/// Pieces per parallel work item.
constexpr std::size_t kGrain = 8192;

}  // namespace

/// Appends the piece a -> b, or says that it does not fit in int32.
Status add_piece(const IPoint& a, const IPoint& b, SegmentSide side, std::vector<Piece>& kept) {
  if (!PackedPoint::fits(a) || !PackedPoint::fits(b))
    return Status::internal("normalization produced a coordinate outside int32");
  kept.push_back({PackedPoint(a), PackedPoint(b), side});
  return {};
}

/// Removes duplicate pieces (an obstacle edge wins over a thin wall on it).
void dedupe(std::vector<Piece>& pieces) {
  auto key = [](const Piece& p) { return p.a < p.b ? std::make_pair(p.a, p.b) : std::make_pair(p.b, p.a); };
  // A total order (left before both, then direction), so that any sort keeps
  // the same piece of a duplicate group.
  tbb::parallel_sort(pieces.begin(), pieces.end(), [&](const Piece& p, const Piece& q) {
    if (key(p) != key(q)) return key(p) < key(q);
    if (p.side != q.side) return p.side < q.side;
    return p.a < q.a;
  });
  pieces.erase(
      std::unique(pieces.begin(), pieces.end(), [&](const Piece& p, const Piece& q) { return key(p) == key(q); }),
      pieces.end());
}

/// Merges pairs of collinear pieces that meet at a vertex of degree two,
/// visiting vertices in increasing order.
///
/// A vertex's pieces are a run of a table of (vertex, piece) for every end,
/// sorted by vertex and then by the piece that first had that end (a merged
/// piece takes over the far end of the one it absorbs, keeping its place in
/// the run).  The table is built a slab of vertices (by x) at a time, from
/// the pieces as the earlier slabs left them: at 100M segments the whole
/// table would be 2.4 GB beside the pieces' 2 GB.
void merge_collinear(std::vector<Piece>& pieces, const std::vector<IPoint>& keep, std::size_t slab_ends,
                     NormalizeReport& report) {
  struct End {
    PackedPoint at;
    std::uint32_t first_piece;  // the piece this end first belonged to: the order of a run
    std::uint32_t piece;        // the piece that has it now
    auto key() const { return std::make_pair(at, first_piece); }
  };
  const std::size_t n = pieces.size();
  if (n == 0) return;
  std::vector<std::array<std::uint32_t, 2>> first_of(n);  // per piece, of its ends a and b
  for (std::size_t i = 0; i < n; ++i) first_of[i] = {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i)};
  std::vector<bool> dead(n, false);
  // Slab bounds in x: quantiles of a sample of the ends, so that each slab's
  // table is about slab_ends ends (4M, 64 MB, unless told).
  if (slab_ends == 0) slab_ends = std::size_t{1} << 22;
  const std::size_t slabs = std::max<std::size_t>(1, (2 * n + slab_ends - 1) / slab_ends);
  std::vector<std::int32_t> bounds;  // slab s is x in [bounds[s - 1], bounds[s]), open at both ends
  if (slabs > 1) {
    std::vector<std::int32_t> sample;
    const std::size_t stride = std::max<std::size_t>(1, n / (64 * slabs));
    for (std::size_t i = 0; i < n; i += stride) sample.push_back(pieces[i].a.x);
    std::sort(sample.begin(), sample.end());
    for (std::size_t s = 1; s < slabs; ++s) bounds.push_back(sample[s * sample.size() / slabs]);
    bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());
  }
  // One table, as large as the fullest slab (merges only take ends away).
  std::vector<std::size_t> in_slab_count(bounds.size() + 1, 0);
  auto slab_of = [&](const PackedPoint& q) {
    return static_cast<std::size_t>(std::upper_bound(bounds.begin(), bounds.end(), q.x) - bounds.begin());
  };
  for (const Piece& p : pieces) {
    ++in_slab_count[slab_of(p.a)];
    ++in_slab_count[slab_of(p.b)];
  }
  std::vector<End> at;
  at.reserve(*std::max_element(in_slab_count.begin(), in_slab_count.end()));
  for (std::size_t s = 0; s <= bounds.size(); ++s) {
    const std::int64_t lo = s == 0 ? std::numeric_limits<std::int64_t>::min() : bounds[s - 1];
    const std::int64_t hi = s == bounds.size() ? std::numeric_limits<std::int64_t>::max() : bounds[s];
    auto in_slab = [&](const PackedPoint& q) { return q.x >= lo && q.x < hi; };
    at.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (dead[i]) continue;
      const Piece& p = pieces[i];
      if (in_slab(p.a)) at.push_back({p.a, first_of[i][0], static_cast<std::uint32_t>(i)});
      if (in_slab(p.b)) at.push_back({p.b, first_of[i][1], static_cast<std::uint32_t>(i)});
    }
    tbb::parallel_sort(at.begin(), at.end(), [](const End& x, const End& y) { return x.key() < y.key(); });
    for (std::size_t lo_run = 0; lo_run < at.size();) {
      std::size_t hi_run = lo_run + 1;
      while (hi_run < at.size() && at[hi_run].at == at[lo_run].at) ++hi_run;
      const IPoint v = at[lo_run].at;
      const std::size_t count = hi_run - lo_run;
      const std::size_t first = lo_run;
      lo_run = hi_run;
      if (count != 2 || std::binary_search(keep.begin(), keep.end(), v)) continue;
      const std::uint32_t i0 = at[first].piece, i1 = at[first + 1].piece;
      Piece& p = pieces[i0];
      Piece& q = pieces[i1];
      if (p.side != q.side) continue;
      const IPoint u = p.a == v ? p.b : p.a, w = q.a == v ? q.b : q.a;
      if (orient(u, v, w) != 0) continue;
      const Int128 dot = static_cast<Int128>(u.x - v.x) * (w.x - v.x) + static_cast<Int128>(u.y - v.y) * (w.y - v.y);
      if (dot >= 0) continue;
      // The first pieces of the merged piece's ends: u is p's, w is q's.
      const std::uint32_t first_u = first_of[i0][p.a == v ? 1 : 0], first_w = first_of[i1][q.a == v ? 1 : 0];
      // Directed pieces must run through v the same way: one in, one out.
      Piece merged{PackedPoint(u), PackedPoint(w), p.side};
      std::array<std::uint32_t, 2> merged_first = {first_u, first_w};
      if (p.side == SegmentSide::left) {
        if ((p.b == v) == (q.b == v)) continue;
        const bool p_in = p.b == v;
        const Piece& in = p_in ? p : q;
        const Piece& out_piece = p_in ? q : p;
        merged = {in.a, out_piece.b, p.side};
        merged_first = p_in ? std::array{first_u, first_w} : std::array{first_w, first_u};
      }
      p = merged;
      first_of[i0] = merged_first;
      dead[i1] = true;
      // The far end w now belongs to piece i0 instead of i1 (its run keeps its place).
      auto range = std::equal_range(at.begin(), at.end(), End{PackedPoint(w), 0, 0},
                                    [](const End& x, const End& y) { return x.at < y.at; });
      for (auto it = range.first; it != range.second; ++it)
        if (it->piece == i1) it->piece = i0;
      ++report.collinear_vertices;
    }
  }
  at = {};
  first_of = {};
  std::size_t live = 0;  // compacted in place: no second copy of the pieces
  for (std::size_t i = 0; i < n; ++i)
    if (!dead[i]) pieces[live++] = pieces[i];
  pieces.resize(live);
}
/// Point obstacles: only where they are in F and on no other site.
std::vector<IPoint> point_obstacles(std::vector<IPoint>& points, const std::vector<Piece>& kept,
                                    const std::vector<DirectedEdge>& free_edges, NormalizeReport& report) {
  std::vector<IPoint> isolated;
  if (points.empty()) return isolated;
  std::vector<IPoint> ends(2 * kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    ends[2 * i] = kept[i].a;
    ends[2 * i + 1] = kept[i].b;
  }
  tbb::parallel_sort(ends.begin(), ends.end());
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  std::vector<DirectedEdge> segments(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) segments[i] = {kept[i].a, kept[i].b};
  const SegmentGrid on_site(segments);
  const EdgeRows free_rows(free_edges);
  std::sort(points.begin(), points.end());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const IPoint& q = points[i];
    if (i > 0 && points[i - 1] == q) {
      ++report.duplicate_points;
      continue;
    }
    const bool hidden =
        std::binary_search(ends.begin(), ends.end(), q) || free_rows.classify(q) <= 0 || on_site.on_a_segment(q);
    if (hidden) {
      ++report.hidden_points;
      continue;
    }
    isolated.push_back(q);
  }
  return isolated;
}

/// The canonical sites of the pieces and points: points sorted and unique,
/// segments by their endpoints' indices, checked against Sites' contract.
Status canonical_sites(const GridSpec& grid, const std::vector<Piece>& kept, const std::vector<IPoint>& isolated,
                       Sites& sites) {
  sites.grid = grid;
  // The pieces' starts, and then the ends and points that are no start (none
  // where the pieces close up into rings): not every end twice over, which
  // at 100M segments would be 1.6 GB beside the pieces.
  std::vector<PackedPoint>& points = sites.points.packed();
  points.reserve(kept.size());
  for (const Piece& p : kept) points.push_back(p.a);
  tbb::parallel_sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  tbb::enumerable_thread_specific<std::vector<PackedPoint>> no_start;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kept.size(), kGrain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        if (!std::binary_search(points.begin(), points.end(), kept[i].b))
                          no_start.local().push_back(kept[i].b);
                    });
  std::vector<PackedPoint> extra;
  for (const std::vector<PackedPoint>& v : no_start) extra.insert(extra.end(), v.begin(), v.end());
  no_start.clear();
  for (const IPoint& q : isolated) {
    if (!PackedPoint::fits(q)) return Status::internal("normalization produced a coordinate outside int32");
    extra.emplace_back(q);
  }
  if (!extra.empty()) {
    tbb::parallel_sort(extra.begin(), extra.end());
    std::vector<PackedPoint> all;
    all.reserve(points.size() + extra.size());
    std::set_union(points.begin(), points.end(), extra.begin(), extra.end(), std::back_inserter(all));
    all.erase(std::unique(all.begin(), all.end()), all.end());
    points = std::move(all);
  }
  // Most starts are distinct: copied smaller only when much is left over.
  if (points.size() < points.capacity() - points.capacity() / 16) points.shrink_to_fit();
  if (points.size() > kMaxSitePoints || kept.size() > (std::uint64_t{1} << 31))
    return Status::bad_input(
        fmt::format("the normalized scene has {} distinct points and {} segments; at most 2^30 "
                    "points and 2^31 segments are supported: split the world",
                    points.size(), kept.size()));
  // Most endpoints are shared by two pieces: without this, half the array
  // (160 MB at 10M segments) would stay allocated through the whole build.
  points.shrink_to_fit();
  auto index = [&](const PackedPoint& q) {
    return static_cast<std::uint32_t>(std::lower_bound(points.begin(), points.end(), q) - points.begin());
  };
  sites.segments.resize(kept.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kept.size(), kGrain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        sites.segments[i] = {index(kept[i].a), index(kept[i].b), kept[i].side};
                    });
  // Distinct endpoint pairs (dedupe): a total order.
  tbb::parallel_sort(sites.segments.begin(), sites.segments.end(), [](const SiteSegment& x, const SiteSegment& y) {
    return std::minmax(x.a, x.b) < std::minmax(y.a, y.b);
  });
  sites.isolated.reserve(isolated.size());
  for (const IPoint& q : isolated) sites.isolated.push_back(index(PackedPoint(q)));
  if (const std::string why = sites.validate(); !why.empty())
    return Status::internal("normalization broke its own contract (" + why + "): a bug, please report the scene");
  return {};
}

}  // namespace tecm::normalize_steps
