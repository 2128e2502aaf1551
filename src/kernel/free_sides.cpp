#include "tiled_ecm/src/kernel/free_sides.h"

#include <algorithm>
#include <cmath>

namespace tecm {

FreeSides::FreeSides(const Sites& s) : sites_(s), offset_(s.points.size() + 1, 0) {
  for (const SiteSegment& seg : s.segments) {
    ++offset_[seg.a + 1];
    ++offset_[seg.b + 1];
  }
  for (std::size_t i = 0; i < s.points.size(); ++i) offset_[i + 1] += offset_[i];
  rays_.resize(offset_.back());
  std::vector<std::uint32_t> fill(offset_.begin(), offset_.end() - 1);
  auto angle = [&](std::uint32_t from, std::uint32_t to) {
    const IPoint a = s.points[from], b = s.points[to];
    return std::atan2(static_cast<double>(b.y - a.y), static_cast<double>(b.x - a.x));
  };
  for (std::uint32_t j = 0; j < s.segments.size(); ++j) {
    const SiteSegment& seg = s.segments[j];
    rays_[fill[seg.a]++] = {angle(seg.a, seg.b), j, true};
    rays_[fill[seg.b]++] = {angle(seg.b, seg.a), j, false};
  }
  for (std::size_t i = 0; i < s.points.size(); ++i)
    std::sort(rays_.begin() + offset_[i], rays_.begin() + offset_[i + 1],
              [](const Ray& x, const Ray& y) { return x.angle < y.angle; });
  trace_faces();
}

const FreeSides::Ray* FreeSides::ray_clockwise_of(std::uint32_t pt, const LPoint& m) const {
  const Ray *first = rays_.data() + offset_[pt], *last = rays_.data() + offset_[pt + 1];
  if (first == last) return nullptr;
  const IPoint p = sites_.points[pt];
  const double theta = std::atan2(static_cast<double>(m.y - p.y), static_cast<double>(m.x - p.x));
  const Ray* it = std::upper_bound(first, last, theta, [](double t, const Ray& r) { return t < r.angle; });
  return it == first ? last - 1 : it - 1;
}

std::uint32_t FreeSides::cluster_at(std::uint32_t pt, const LPoint& m) const {
  const Ray* cw = ray_clockwise_of(pt, m);
  return cw ? cycle_[half_edge(*cw)] : 0;  // the face left of the ray just clockwise of m
}

bool FreeSides::free_at(SiteId site, const LPoint& m) const {
  using LD = long double;
  if (is_segment_site(site)) {
    const SiteSegment& seg = sites_.segments[site_index(site)];
    if (seg.side == SegmentSide::both) return true;
    const IPoint a = sites_.points[seg.a], b = sites_.points[seg.b];
    const LD cross = static_cast<LD>(b.x - a.x) * (m.y - a.y) - static_cast<LD>(b.y - a.y) * (m.x - a.x);
    return cross > 0;
  }
  // The ray just clockwise of the direction to m bounds m's sector from below.
  const Ray* cw = ray_clockwise_of(site_index(site), m);
  if (!cw) return true;  // an isolated point
  if (sites_.segments[cw->segment].side == SegmentSide::both) return true;
  return cw->outward;
}

// Boundary cycles of the faces: next(h) leaves h's head just clockwise of h's
// twin, keeping the face on the left.  Half-edge 2j runs a -> b along segment
// j, 2j + 1 runs b -> a; a ray is the half-edge leaving its point.
void FreeSides::trace_faces() {
  const std::size_t nh = 2 * sites_.segments.size();
  std::vector<std::uint32_t> position(nh);
  for (std::size_t i = 0; i + 1 < offset_.size(); ++i)
    for (std::uint32_t k = offset_[i]; k < offset_[i + 1]; ++k) position[half_edge(rays_[k])] = k;
  auto head = [&](std::uint32_t h) {
    const SiteSegment& seg = sites_.segments[h >> 1];
    return (h & 1u) ? seg.a : seg.b;
  };
  auto next = [&](std::uint32_t h) {
    const std::uint32_t pt = head(h), p = position[h ^ 1u];
    return half_edge(rays_[p == offset_[pt] ? offset_[pt + 1] - 1 : p - 1]);
  };
  cycle_.assign(nh, ~0u);
  std::uint32_t cycles = 0;
  for (std::uint32_t h0 = 0; h0 < nh; ++h0) {
    if (cycle_[h0] != ~0u) continue;
    for (std::uint32_t h = h0; cycle_[h] == ~0u; h = next(h)) cycle_[h] = cycles;
    ++cycles;
  }
}

}  // namespace tecm
