// Where integer points lie against edges of the grid, exactly: the even-odd
// test against a region's boundary (points doubled, so that midpoints of
// integer points are exact), and the same for many points through grids of
// the edges, so that normalization does not test every point against every
// edge.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/region.h"

namespace tecm {

/// One edge's share of classify_doubled: false if q2 lies on the edge; else
/// flips `inside` when the edge crosses the horizontal line through q2 right
/// of it.
bool even_odd_step(const DirectedEdge& e, const IPoint& q2, bool& inside);

/// Even-odd position of q (given doubled) against the boundary edges of a
/// region: +1 inside, -1 outside, 0 on an edge.
int classify_doubled(const IPoint& q2, std::span<const DirectedEdge> edges);

/// classify_doubled for many points against one set of edges: the edges by
/// the rows of a uniform grid their y-ranges meet.  Only an edge whose
/// closed y-range holds q can hold q or cross the horizontal ray from it, so
/// the answer is classify_doubled's exactly.  An edge spanning more than
/// kMaxRows rows is looked at for every point instead.
class EdgeRows {
 public:
  explicit EdgeRows(std::span<const DirectedEdge> edges) : edges_(edges) {
    if (edges.empty()) return;
    std::int64_t y0 = edges[0].a.y, y1 = y0;
    for (const DirectedEdge& e : edges) y0 = std::min({y0, e.a.y, e.b.y}), y1 = std::max({y1, e.a.y, e.b.y});
    y0_ = y0;
    const auto rows = static_cast<std::int64_t>(std::clamp(std::sqrt(static_cast<double>(edges.size())), 1.0, 65536.0));
    h_ = std::max<std::int64_t>(1, (y1 - y0) / rows + 1);
    n_ = (y1 - y0) / h_ + 1;
    std::vector<std::pair<std::int64_t, std::uint32_t>> entries;  // (row, edge)
    for (std::uint32_t i = 0; i < edges.size(); ++i) {
      const std::int64_t r0 = (std::min(edges[i].a.y, edges[i].b.y) - y0_) / h_;
      const std::int64_t r1 = (std::max(edges[i].a.y, edges[i].b.y) - y0_) / h_;
      if (r1 - r0 + 1 > kMaxRows) {
        long_.push_back(i);
        continue;
      }
      for (std::int64_t r = r0; r <= r1; ++r) entries.push_back({r, i});
    }
    std::sort(entries.begin(), entries.end());
    offset_.assign(static_cast<std::size_t>(n_) + 1, 0);
    for (const auto& e : entries) ++offset_[static_cast<std::size_t>(e.first) + 1];
    for (std::size_t i = 1; i < offset_.size(); ++i) offset_[i] += offset_[i - 1];
    for (const auto& e : entries) items_.push_back(e.second);
  }

  /// classify_doubled({2 q.x, 2 q.y}, edges): +1 inside, -1 outside, 0 on an edge.
  int classify(const IPoint& q) const {
    const IPoint q2{2 * q.x, 2 * q.y};
    bool inside = false;
    auto look = [&](std::uint32_t i) { return even_odd_step(edges_[i], q2, inside); };  // false: q is on edge i
    for (std::uint32_t i : long_)
      if (!look(i)) return 0;
    if (!offset_.empty() && q.y >= y0_ && (q.y - y0_) / h_ < n_) {
      const auto row = static_cast<std::size_t>((q.y - y0_) / h_);
      for (std::uint32_t k = offset_[row]; k < offset_[row + 1]; ++k)
        if (!look(items_[k])) return 0;
    }
    return inside ? 1 : -1;
  }

 private:
  static constexpr std::int64_t kMaxRows = 64;
  std::span<const DirectedEdge> edges_;
  std::int64_t y0_ = 0, h_ = 1, n_ = 0;
  std::vector<std::uint32_t> offset_, items_, long_;
};

/// Segments by the cells of a uniform grid their boxes meet, for "does q
/// lie on a segment?" (exact) without testing every segment for every point.
/// A segment whose box covers more than kMaxCells cells is tested for every
/// point instead.
class SegmentGrid {
 public:
  explicit SegmentGrid(std::span<const DirectedEdge> pieces) : pieces_(pieces) {
    if (pieces.empty()) return;
    std::int64_t x0 = pieces[0].a.x, y0 = pieces[0].a.y, x1 = x0, y1 = y0;
    for (const DirectedEdge& p : pieces)
      for (const IPoint& q : {p.a, p.b}) {
        x0 = std::min(x0, q.x), x1 = std::max(x1, q.x);
        y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
      }
    x0_ = x0, y0_ = y0;
    const auto side = static_cast<std::int64_t>(std::clamp(std::sqrt(static_cast<double>(pieces.size())), 1.0, 4096.0));
    cw_ = std::max<std::int64_t>(1, (x1 - x0) / side + 1);
    ch_ = std::max<std::int64_t>(1, (y1 - y0) / side + 1);
    nx_ = (x1 - x0) / cw_ + 1;
    ny_ = (y1 - y0) / ch_ + 1;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> entries;  // (cell, piece)
    for (std::uint32_t i = 0; i < pieces.size(); ++i) {
      const DirectedEdge& p = pieces[i];
      const std::int64_t c0 = cx(std::min(p.a.x, p.b.x)), c1 = cx(std::max(p.a.x, p.b.x));
      const std::int64_t r0 = cy(std::min(p.a.y, p.b.y)), r1 = cy(std::max(p.a.y, p.b.y));
      if ((c1 - c0 + 1) * (r1 - r0 + 1) > kMaxCells) {
        long_.push_back(i);
        continue;
      }
      for (std::int64_t r = r0; r <= r1; ++r)
        for (std::int64_t c = c0; c <= c1; ++c) entries.push_back({static_cast<std::uint64_t>(r * nx_ + c), i});
    }
    std::sort(entries.begin(), entries.end());
    offset_.assign(static_cast<std::size_t>(nx_ * ny_) + 1, 0);
    for (const auto& e : entries) ++offset_[e.first + 1];
    for (std::size_t i = 1; i < offset_.size(); ++i) offset_[i] += offset_[i - 1];
    items_.reserve(entries.size());
    for (const auto& e : entries) items_.push_back(e.second);
  }

  bool on_a_segment(const IPoint& q) const {
    for (std::uint32_t i : long_)
      if (segments_intersect(pieces_[i].a, pieces_[i].b, q, q)) return true;
    if (offset_.empty() || q.x < x0_ || q.y < y0_ || cx(q.x) >= nx_ || cy(q.y) >= ny_) return false;
    const auto cell = static_cast<std::size_t>(cy(q.y) * nx_ + cx(q.x));
    for (std::uint32_t k = offset_[cell]; k < offset_[cell + 1]; ++k)
      if (segments_intersect(pieces_[items_[k]].a, pieces_[items_[k]].b, q, q)) return true;
    return false;
  }

 private:
  static constexpr std::int64_t kMaxCells = 64;
  std::int64_t cx(std::int64_t x) const { return (x - x0_) / cw_; }
  std::int64_t cy(std::int64_t y) const { return (y - y0_) / ch_; }
  std::span<const DirectedEdge> pieces_;
  std::int64_t x0_ = 0, y0_ = 0, cw_ = 1, ch_ = 1, nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> offset_, items_, long_;
};

}  // namespace tecm
