#include "tiler/site_index.h"

#include <algorithm>
#include <cmath>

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
}

TileInput SiteIndex::gather(const IBox& w) const {
  TileInput in;
  in.sites = &sites_;
  in.has_focus = true;
  in.focus = w;
  if (w.x1 < bounds_.x0 || w.x0 > bounds_.x1 || w.y1 < bounds_.y0 || w.y0 > bounds_.y1) return in;
  if (w.contains(bounds_)) return TileInput::whole(sites_);
  const std::int64_t cx0 = cell_x(w.x0), cx1 = cell_x(w.x1), cy0 = cell_y(w.y0), cy1 = cell_y(w.y1);
  for (std::int64_t cy = cy0; cy <= cy1; ++cy)
    for (std::int64_t cx = cx0; cx <= cx1; ++cx) {
      const std::size_t c = static_cast<std::size_t>(cy * nx_ + cx);
      for (std::uint64_t k = seg_offset_[c]; k < seg_offset_[c + 1]; ++k) in.segments.push_back(seg_cells_[k]);
      for (std::uint64_t k = pt_offset_[c]; k < pt_offset_[c + 1]; ++k) {
        const IPoint p = sites_.points[pt_cells_[k]];
        if (p.x >= w.x0 && p.x <= w.x1 && p.y >= w.y0 && p.y <= w.y1) in.points.push_back(pt_cells_[k]);
      }
    }
  std::sort(in.segments.begin(), in.segments.end());
  in.segments.erase(std::unique(in.segments.begin(), in.segments.end()), in.segments.end());
  std::erase_if(in.segments, [&](std::uint32_t j) {
    return !segment_meets_box(sites_.points[sites_.segments[j].a], sites_.points[sites_.segments[j].b], w);
  });
  std::sort(in.points.begin(), in.points.end());
  return in;
}

}  // namespace tecm
