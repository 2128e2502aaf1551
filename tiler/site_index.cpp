#include "tiled_ecm/tiler/site_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace tecm {

IBox site_bounds(const Sites& sites) {
  return integer_bounds(sites.points).value_or(IBox{});
}

bool segment_meets_box(const IPoint& a, const IPoint& b, const IBox& box) {
  if (std::max(a.x, b.x) < box.x0 || std::min(a.x, b.x) > box.x1 || std::max(a.y, b.y) < box.y0 ||
      std::min(a.y, b.y) > box.y1)
    return false;
  // Separating axis: the segment's normal.  The box lies strictly on one side
  // of the segment's line iff all four corners do.
  const IPoint corners[4] = {{box.x0, box.y0}, {box.x1, box.y0}, {box.x1, box.y1}, {box.x0, box.y1}};
  int pos = 0, neg = 0;
  for (const IPoint& c : corners) {
    const Int128 o = Int128{b.x - a.x} * (c.y - a.y) - Int128{b.y - a.y} * (c.x - a.x);
    pos += o > 0;
    neg += o < 0;
  }
  return !(pos == 4 || neg == 4);
}

namespace {

bool point_in(const IPoint& p, const IBox& w) { return p.x >= w.x0 && p.x <= w.x1 && p.y >= w.y0 && p.y <= w.y1; }

}  // namespace

std::int64_t SiteIndex::cell_x(std::int64_t x) const {
  return std::clamp<std::int64_t>((x - bounds_.x0) / cell_, 0, nx_ - 1);
}
std::int64_t SiteIndex::cell_y(std::int64_t y) const {
  return std::clamp<std::int64_t>((y - bounds_.y0) / cell_, 0, ny_ - 1);
}

SiteIndex::SiteIndex(const Sites& sites, std::int64_t cell)
    : sites_(sites), bounds_(site_bounds(sites)), cell_(std::max<std::int64_t>(cell, 1)) {
  nx_ = (bounds_.x1 - bounds_.x0) / cell_ + 1;
  ny_ = (bounds_.y1 - bounds_.y0) / cell_ + 1;
  const std::size_t ncell = static_cast<std::size_t>(nx_ * ny_);
  // The cells a segment passes through, column by column (a superset: the
  // gather test is exact).
  auto for_cells = [&](const SiteSegment& s, auto&& visit) {
    IPoint a = sites.points[s.a], b = sites.points[s.b];
    if (b.x < a.x) std::swap(a, b);
    const std::int64_t c0 = cell_x(a.x), c1 = cell_x(b.x);
    for (std::int64_t cx = c0; cx <= c1; ++cx) {
      std::int64_t ylo = std::min(a.y, b.y), yhi = std::max(a.y, b.y);
      if (c0 != c1) {
        const long double xs = std::max<long double>(a.x, bounds_.x0 + static_cast<long double>(cx) * cell_);
        const long double xe = std::min<long double>(b.x, bounds_.x0 + static_cast<long double>(cx + 1) * cell_);
        const long double slope = static_cast<long double>(b.y - a.y) / static_cast<long double>(b.x - a.x);
        const long double ys = a.y + slope * (xs - a.x), ye = a.y + slope * (xe - a.x);
        ylo = std::max(ylo, static_cast<std::int64_t>(std::floor(std::min(ys, ye))) - 1);
        yhi = std::min(yhi, static_cast<std::int64_t>(std::ceil(std::max(ys, ye))) + 1);
      }
      for (std::int64_t cy = cell_y(ylo); cy <= cell_y(yhi); ++cy) visit(static_cast<std::size_t>(cy * nx_ + cx));
    }
  };
  seg_offset_.assign(ncell + 1, 0);
  for (const SiteSegment& s : sites.segments) for_cells(s, [&](std::size_t c) { ++seg_offset_[c + 1]; });
  for (std::size_t c = 0; c < ncell; ++c) seg_offset_[c + 1] += seg_offset_[c];
  seg_cells_.resize(seg_offset_.back());
  {
    std::vector<std::uint64_t> fill(seg_offset_.begin(), seg_offset_.end() - 1);
    for (std::uint32_t j = 0; j < sites.segments.size(); ++j)
      for_cells(sites.segments[j], [&](std::size_t c) { seg_cells_[fill[c]++] = j; });
  }
  pt_offset_.assign(ncell + 1, 0);
  auto pt_cell = [&](std::uint32_t i) {
    const IPoint p = sites.points[i];
    return static_cast<std::size_t>(cell_y(p.y) * nx_ + cell_x(p.x));
  };
  for (std::uint32_t i : sites.isolated) ++pt_offset_[pt_cell(i) + 1];
  for (std::size_t c = 0; c < ncell; ++c) pt_offset_[c + 1] += pt_offset_[c];
  pt_cells_.resize(pt_offset_.back());
  {
    std::vector<std::uint64_t> fill(pt_offset_.begin(), pt_offset_.end() - 1);
    for (std::uint32_t i : sites.isolated) pt_cells_[fill[pt_cell(i)]++] = i;
  }
  build_pyramid();
}

void SiteIndex::build_pyramid() {
  Level base;
  base.nx = nx_;
  base.ny = ny_;
  base.occupied.resize(static_cast<std::size_t>(nx_ * ny_));
  for (std::size_t c = 0; c < base.occupied.size(); ++c) base.occupied[c] = !cell_empty(c);
  pyramid_.push_back(std::move(base));
  while (pyramid_.back().nx > 1 || pyramid_.back().ny > 1) {
    const Level& below = pyramid_.back();
    Level up;
    up.nx = (below.nx + 1) / 2;
    up.ny = (below.ny + 1) / 2;
    up.occupied.assign(static_cast<std::size_t>(up.nx * up.ny), 0);
    for (std::int64_t y = 0; y < below.ny; ++y)
      for (std::int64_t x = 0; x < below.nx; ++x)
        if (below.occupied[static_cast<std::size_t>(y * below.nx + x)])
          up.occupied[static_cast<std::size_t>((y / 2) * up.nx + x / 2)] = 1;
    pyramid_.push_back(std::move(up));
  }
}

template <typename Visit>
bool SiteIndex::for_cells_in(const IBox& w, Visit&& visit) const {
  const std::int64_t cx0 = cell_x(w.x0), cx1 = cell_x(w.x1), cy0 = cell_y(w.y0), cy1 = cell_y(w.y1);
  if ((cx1 - cx0 + 1) * (cy1 - cy0 + 1) <= 64) {
    for (std::int64_t cy = cy0; cy <= cy1; ++cy)
      for (std::int64_t cx = cx0; cx <= cx1; ++cx)
        if (const std::size_t c = static_cast<std::size_t>(cy * nx_ + cx); !cell_empty(c) && visit(c)) return true;
    return false;
  }
  // A large window: only the occupied blocks of the pyramid that meet it.
  struct Block {
    std::uint32_t level;
    std::int64_t x, y;
  };
  std::vector<Block> stack{{static_cast<std::uint32_t>(pyramid_.size() - 1), 0, 0}};
  while (!stack.empty()) {
    const Block b = stack.back();
    stack.pop_back();
    const Level& l = pyramid_[b.level];
    if (!l.occupied[static_cast<std::size_t>(b.y * l.nx + b.x)]) continue;
    const std::int64_t shift = b.level;
    if ((cx0 >> shift) > b.x || (cx1 >> shift) < b.x || (cy0 >> shift) > b.y || (cy1 >> shift) < b.y) continue;
    if (b.level == 0) {
      if (visit(static_cast<std::size_t>(b.y * nx_ + b.x))) return true;
      continue;
    }
    const Level& below = pyramid_[b.level - 1];
    for (std::int64_t y = std::min(2 * b.y + 1, below.ny - 1); y >= 2 * b.y; --y)
      for (std::int64_t x = std::min(2 * b.x + 1, below.nx - 1); x >= 2 * b.x; --x)
        stack.push_back({b.level - 1, x, y});
  }
  return false;
}

bool SiteIndex::meets(const IBox& w) const {
  if (w.x1 < bounds_.x0 || w.x0 > bounds_.x1 || w.y1 < bounds_.y0 || w.y0 > bounds_.y1) return false;
  return for_cells_in(w, [&](std::size_t c) {
    for (std::uint64_t k = seg_offset_[c]; k < seg_offset_[c + 1]; ++k) {
      const SiteSegment& s = sites_.segments[seg_cells_[k]];
      if (segment_meets_box(sites_.points[s.a], sites_.points[s.b], w)) return true;
    }
    for (std::uint64_t k = pt_offset_[c]; k < pt_offset_[c + 1]; ++k)
      if (point_in(sites_.points[pt_cells_[k]], w)) return true;
    return false;
  });
}

long double SiteIndex::nearest_distance(const LPoint& q) const {
  using LD = long double;
  LD best = std::numeric_limits<LD>::infinity();
  // Best first over the pyramid: a block's key is the distance from q to its
  // box, a lower bound for every site listed in its cells (a segment is
  // listed in every cell it passes through, so its nearest point to q lies in
  // one of them).
  struct Block {
    LD bound;
    std::uint32_t level;
    std::int64_t x, y;
    bool operator>(const Block& o) const { return bound > o.bound; }
  };
  auto bound_of = [&](std::uint32_t level, std::int64_t bx, std::int64_t by) {
    const LD side = static_cast<LD>(cell_) * static_cast<LD>(std::int64_t{1} << level);
    const LD x0 = static_cast<LD>(bounds_.x0) + static_cast<LD>(bx) * side, x1 = x0 + side;
    const LD y0 = static_cast<LD>(bounds_.y0) + static_cast<LD>(by) * side, y1 = y0 + side;
    const LD dx = q.x < x0 ? x0 - q.x : (q.x > x1 ? q.x - x1 : 0);
    const LD dy = q.y < y0 ? y0 - q.y : (q.y > y1 ? q.y - y1 : 0);
    return std::hypot(dx, dy);
  };
  std::priority_queue<Block, std::vector<Block>, std::greater<Block>> queue;
  const std::uint32_t top = static_cast<std::uint32_t>(pyramid_.size() - 1);
  if (pyramid_[top].occupied[0]) queue.push({bound_of(top, 0, 0), top, 0, 0});
  while (!queue.empty() && queue.top().bound < best) {
    const Block b = queue.top();
    queue.pop();
    if (b.level == 0) {
      const std::size_t c = static_cast<std::size_t>(b.y * nx_ + b.x);
      for (std::uint64_t k = seg_offset_[c]; k < seg_offset_[c + 1]; ++k)
        best = std::min(best, site_distance(site_shape(sites_, segment_site(seg_cells_[k])), q));
      for (std::uint64_t k = pt_offset_[c]; k < pt_offset_[c + 1]; ++k)
        best = std::min(best, site_distance(site_shape(sites_, point_site(pt_cells_[k])), q));
      continue;
    }
    const Level& below = pyramid_[b.level - 1];
    for (std::int64_t y = 2 * b.y; y <= std::min(2 * b.y + 1, below.ny - 1); ++y)
      for (std::int64_t x = 2 * b.x; x <= std::min(2 * b.x + 1, below.nx - 1); ++x)
        if (below.occupied[static_cast<std::size_t>(y * below.nx + x)])
          queue.push({bound_of(b.level - 1, x, y), b.level - 1, x, y});
  }
  return best;
}

bool SiteIndex::free_at(std::int64_t x, std::int64_t y) const {
  if (y < bounds_.y0 || y >= bounds_.y1 || x >= bounds_.x1) return false;  // outside every ring
  // The ray's crossing with segment a-b (a.y <= y < b.y or the reverse) is at
  // x = num / den, den = 2 (b.y - a.y) > 0 after the sign is moved to num.
  struct Crossing {
    Int128 num = 0, den = 0;
    std::uint32_t segment = 0;
  };
  bool found = false;
  Crossing first;
  const std::int64_t cy = cell_y(y);
  for (std::int64_t cx = cell_x(std::max(x, bounds_.x0)); cx < nx_; ++cx) {
    const std::size_t c = static_cast<std::size_t>(cy * nx_ + cx);
    for (std::uint64_t k = seg_offset_[c]; k < seg_offset_[c + 1]; ++k) {
      const SiteSegment& s = sites_.segments[seg_cells_[k]];
      const IPoint a = sites_.points[s.a], b = sites_.points[s.b];
      if ((a.y <= y) == (b.y <= y)) continue;
      Int128 den = 2 * Int128{b.y - a.y};
      Int128 num = Int128{2 * a.x} * (b.y - a.y) + Int128{2 * (y - a.y) + 1} * (b.x - a.x);
      if (den < 0) {
        den = -den;
        num = -num;
      }
      if (num <= Int128{x} * den) continue;  // left of the ray's start (the start is on no segment)
      if (!found || num * first.den < first.num * den) {
        first = {num, den, seg_cells_[k]};
        found = true;
      }
    }
    // A crossing inside this column's cells is listed here: once the nearest
    // one found is no farther than the column's right side, no later column
    // can hold a nearer one.
    const std::int64_t right = bounds_.x0 + (cx + 1) * cell_;
    if (found && first.num <= Int128{right} * first.den) break;
  }
  if (!found) return false;
  const SiteSegment& s = sites_.segments[first.segment];
  return s.side == SegmentSide::both || sites_.points[s.b].y > sites_.points[s.a].y;
}

TileInput SiteIndex::gather(const IBox& w) const {
  TileInput in;
  in.sites = &sites_;
  in.has_focus = true;
  in.focus = w;
  if (w.x1 < bounds_.x0 || w.x0 > bounds_.x1 || w.y1 < bounds_.y0 || w.y0 > bounds_.y1) return in;
  if (w.contains(bounds_)) return TileInput::whole(sites_);
  for_cells_in(w, [&](std::size_t c) {
    for (std::uint64_t k = seg_offset_[c]; k < seg_offset_[c + 1]; ++k) in.segments.push_back(seg_cells_[k]);
    for (std::uint64_t k = pt_offset_[c]; k < pt_offset_[c + 1]; ++k)
      if (point_in(sites_.points[pt_cells_[k]], w)) in.points.push_back(pt_cells_[k]);
    return false;  // every cell
  });
  std::sort(in.segments.begin(), in.segments.end());
  in.segments.erase(std::unique(in.segments.begin(), in.segments.end()), in.segments.end());
  std::erase_if(in.segments, [&](std::uint32_t j) {
    return !segment_meets_box(sites_.points[sites_.segments[j].a], sites_.points[sites_.segments[j].b], w);
  });
  std::sort(in.points.begin(), in.points.end());
  return in;
}

}  // namespace tecm
