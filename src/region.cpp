#include "tiled_ecm/src/region.h"

#include <algorithm>
#include <array>
#include <iterator>
#include <set>

#include "tiled_ecm/src/snap_round.h"

namespace tecm {
namespace {

/// A piece of the arrangement, from its lexicographically smaller end lo to
/// hi; delta is the winding on its left minus that on its right, per channel
/// (left is above for a piece running to the right, -x for a vertical one).
struct Piece {
  IPoint lo, hi;
  std::array<std::int64_t, 2> delta{0, 0};
  std::array<std::int64_t, 2> right{0, 0};  ///< winding on its right (below), from the sweep
  bool wall = false;                        ///< a wall covers it
  bool vertical() const { return lo.x == hi.x; }
};

/// The order of the sweep line just right of x: by height at x, then by slope.
/// Pieces do not cross, so the order of those alive over (x, next x) never
/// changes.  A probe index stands for the point (x, probe_y) raised
/// infinitesimally: above every piece through it.
class SweepOrder {
 public:
  static constexpr std::uint32_t kProbe = ~0u;
  SweepOrder(const std::vector<Piece>& pieces, const std::int64_t& x, const std::int64_t& probe_y)
      : p_(&pieces), x_(&x), probe_y_(&probe_y) {}

  bool operator()(std::uint32_t i, std::uint32_t j) const {
    if (i == j) return false;
    if (i == kProbe) return !at_or_below_probe(j);
    if (j == kProbe) return at_or_below_probe(i);
    const Piece &a = (*p_)[i], &b = (*p_)[j];
    const Int128 da = a.hi.x - a.lo.x, db = b.hi.x - b.lo.x;
    const Int128 ya = num(a), yb = num(b);
    if (const Int128 l = ya * db, r = yb * da; l != r) return l < r;
    const Int128 sa = static_cast<Int128>(a.hi.y - a.lo.y) * db, sb = static_cast<Int128>(b.hi.y - b.lo.y) * da;
    if (sa != sb) return sa < sb;
    return i < j;  // not reached: such pieces would overlap
  }

 private:
  /// Height at x times the piece's dx.
  Int128 num(const Piece& a) const {
    return static_cast<Int128>(a.lo.y) * (a.hi.x - a.lo.x) + static_cast<Int128>(*x_ - a.lo.x) * (a.hi.y - a.lo.y);
  }
  bool at_or_below_probe(std::uint32_t i) const {
    const Piece& a = (*p_)[i];
    return num(a) <= static_cast<Int128>(*probe_y_) * (a.hi.x - a.lo.x);
  }
  const std::vector<Piece>* p_;
  const std::int64_t* x_;
  const std::int64_t* probe_y_;
};

}  // namespace

namespace {

/// The snapped fragments as pieces, identical ones one piece with their
/// windings added; sorted by (lo, hi).
std::vector<Piece> merged_pieces(std::span<const ChannelEdge> edges, const std::vector<SnapSegment>& segs) {
  std::vector<Piece> pieces;
  pieces.reserve(segs.size());
  for (const SnapSegment& s : segs) {
    Piece p;
    const bool forward = s.a < s.b;
    p.lo = forward ? s.a : s.b;
    p.hi = forward ? s.b : s.a;
    const std::uint8_t channel = edges[s.tag].channel;
    if (channel == kWall) p.wall = true;
    else p.delta[channel] = forward ? 1 : -1;
    pieces.push_back(p);
  }
  std::sort(pieces.begin(), pieces.end(), [](const Piece& x, const Piece& y) {
    return std::tie(x.lo, x.hi) < std::tie(y.lo, y.hi);
  });
  std::size_t n = 0;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    if (n > 0 && pieces[n - 1].lo == pieces[i].lo && pieces[n - 1].hi == pieces[i].hi) {
      pieces[n - 1].delta[0] += pieces[i].delta[0];
      pieces[n - 1].delta[1] += pieces[i].delta[1];
      pieces[n - 1].wall = pieces[n - 1].wall || pieces[i].wall;
    } else {
      pieces[n++] = pieces[i];
    }
  }
  pieces.resize(n);
  return pieces;
}

/// The windings above a piece, given those to its right (below it).
std::array<std::int64_t, 2> winding_above(const Piece& p) { return {p.right[0] + p.delta[0], p.right[1] + p.delta[1]}; }

/// Fills each piece's windings to its right by a sweep over x.
void sweep_windings(std::vector<Piece>& pieces) {
  // The sweep.  Events at each x: pieces ending there leave (by handle, no
  // comparison), pieces starting there enter from the lowest, each taking the
  // winding above the piece just below it; then vertical pieces there look up
  // the piece just below their lower end, raised.
  const auto n = static_cast<std::uint32_t>(pieces.size());
  std::vector<std::uint32_t> starts, ends, verticals;
  for (std::uint32_t i = 0; i < n; ++i) (pieces[i].vertical() ? verticals : starts).push_back(i);
  ends = starts;
  std::int64_t sweep_x = 0, probe_y = 0;
  const SweepOrder order(pieces, sweep_x, probe_y);
  std::sort(starts.begin(), starts.end(), [&](std::uint32_t i, std::uint32_t j) {
    const Piece &a = pieces[i], &b = pieces[j];
    if (a.lo.x != b.lo.x) return a.lo.x < b.lo.x;
    sweep_x = a.lo.x;
    return order(i, j);
  });
  std::sort(ends.begin(), ends.end(),
            [&](std::uint32_t i, std::uint32_t j) { return pieces[i].hi.x < pieces[j].hi.x; });
  std::sort(verticals.begin(), verticals.end(),
            [&](std::uint32_t i, std::uint32_t j) { return pieces[i].lo < pieces[j].lo; });
  std::set<std::uint32_t, SweepOrder> active(order);
  std::vector<std::set<std::uint32_t, SweepOrder>::iterator> handle(n, active.end());
  auto above = [&](std::uint32_t i) { return winding_above(pieces[i]); };
  std::size_t si = 0, ei = 0, vi = 0;
  while (si < starts.size() || ei < ends.size() || vi < verticals.size()) {
    std::int64_t x = INT64_MAX;
    if (si < starts.size()) x = std::min(x, pieces[starts[si]].lo.x);
    if (ei < ends.size()) x = std::min(x, pieces[ends[ei]].hi.x);
    if (vi < verticals.size()) x = std::min(x, pieces[verticals[vi]].lo.x);
    sweep_x = x;
    for (; ei < ends.size() && pieces[ends[ei]].hi.x == x; ++ei) active.erase(handle[ends[ei]]);
    for (; si < starts.size() && pieces[starts[si]].lo.x == x; ++si) {
      const std::uint32_t i = starts[si];
      const auto it = active.insert(i).first;
      handle[i] = it;
      pieces[i].right = it == active.begin() ? std::array<std::int64_t, 2>{0, 0} : above(*std::prev(it));
    }
    for (; vi < verticals.size() && pieces[verticals[vi]].lo.x == x; ++vi) {
      Piece& v = pieces[verticals[vi]];
      probe_y = v.lo.y;
      const auto it = active.upper_bound(SweepOrder::kProbe);
      v.right = it == active.begin() ? std::array<std::int64_t, 2>{0, 0} : above(*std::prev(it));
    }
  }
}

}  // namespace

Status region_boundaries(std::span<const ChannelEdge> edges, std::span<const KeepRule> rules,
                         std::vector<RegionResult>& results) {
  results.assign(rules.size(), RegionResult{});
  std::vector<SnapSegment> segs;
  segs.reserve(edges.size());
  for (std::uint32_t i = 0; i < edges.size(); ++i)
    if (edges[i].a != edges[i].b) segs.push_back({edges[i].a, edges[i].b, i});
  SnapRoundStats st;
  TECM_RETURN_IF_ERROR(snap_round(segs, &st));

  std::vector<Piece> pieces = merged_pieces(edges, segs);
  sweep_windings(pieces);
  const auto n = static_cast<std::uint32_t>(pieces.size());

  for (std::size_t k = 0; k < rules.size(); ++k) {
    const KeepRule& keep = rules[k];
    RegionResult& out = results[k];
    out.snap_rounds = st.rounds;
    for (std::uint32_t i = 0; i < n; ++i) {
      const Piece& p = pieces[i];
      const std::array<std::int64_t, 2> left = winding_above(p);
      const bool kl = keep(left[0], left[1]), kr = keep(p.right[0], p.right[1]);
      if (kl != kr) {
        out.boundary.push_back(kl ? DirectedEdge{p.lo, p.hi} : DirectedEdge{p.hi, p.lo});
      } else if (p.wall || (p.delta[0] == 0 && p.delta[1] == 0)) {
        if (kl) {
          out.inside.push_back({p.lo, p.hi});
          out.inside_wall.push_back(p.wall ? 1 : 0);
        } else {
          out.outside.push_back({p.lo, p.hi});
          out.outside_windings.push_back(p.right);
        }
      }
    }
    // Pieces are sorted by (lo, hi) already, so the other lists are.
    std::sort(out.boundary.begin(), out.boundary.end());
  }
  return {};
}

Status region_boundary(std::span<const ChannelEdge> edges, const KeepRule& keep, RegionResult& out) {
  std::vector<RegionResult> results;
  TECM_RETURN_IF_ERROR(region_boundaries(edges, std::span<const KeepRule>(&keep, 1), results));
  out = std::move(results[0]);
  return {};
}

Int128 twice_area(std::span<const DirectedEdge> edges) {
  Int128 sum = 0;
  for (const DirectedEdge& e : edges) sum += static_cast<Int128>(e.a.x) * e.b.y - static_cast<Int128>(e.a.y) * e.b.x;
  return sum;
}

void add_ring_edges(std::span<const IPoint> ring, std::uint8_t channel, bool ccw, std::vector<ChannelEdge>& out) {
  const std::size_t n = ring.size();
  const bool reverse = ccw && twice_signed_area(ring) < 0;
  for (std::size_t i = 0; i < n; ++i) {
    const IPoint a = ring[i], b = ring[(i + 1) % n];
    out.push_back(reverse ? ChannelEdge{b, a, channel} : ChannelEdge{a, b, channel});
  }
}

}  // namespace tecm
