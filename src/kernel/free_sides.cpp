#include "tiled_ecm/src/kernel/free_sides.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace tecm {

double FreeSides::angle(std::uint32_t h) const {
  const SiteSegment& seg = sites_.segments[h >> 1];
  const IPoint a = sites_.points[(h & 1u) ? seg.b : seg.a], b = sites_.points[(h & 1u) ? seg.a : seg.b];
  return std::atan2(static_cast<double>(b.y - a.y), static_cast<double>(b.x - a.x));
}

FreeSides::FreeSides(const Sites& s) : sites_(s), offset_(s.points.size() + 1, 0) {
  for (const SiteSegment& seg : s.segments) {
    ++offset_[seg.a + 1];
    ++offset_[seg.b + 1];
  }
  for (std::size_t i = 0; i < s.points.size(); ++i) offset_[i + 1] += offset_[i];
  rays_.resize(offset_.back());
  {
    std::vector<std::uint32_t> fill(offset_.begin(), offset_.end() - 1);
    for (std::uint32_t j = 0; j < s.segments.size(); ++j) {
      const SiteSegment& seg = s.segments[j];
      rays_[fill[seg.a]++] = 2 * j;
      rays_[fill[seg.b]++] = 2 * j + 1;
    }
  }
  // By angle, recomputed in each comparison (most points have two rays): the
  // comparisons the sort of stored angles made, so the same order.
  for (std::size_t i = 0; i < s.points.size(); ++i)
    std::sort(rays_.begin() + offset_[i], rays_.begin() + offset_[i + 1],
              [this](std::uint32_t x, std::uint32_t y) { return angle(x) < angle(y); });
  trace_faces();
}

const std::uint32_t* FreeSides::ray_clockwise_of(std::uint32_t pt, const LPoint& m) const {
  const std::uint32_t *first = rays_.data() + offset_[pt], *last = rays_.data() + offset_[pt + 1];
  if (first == last) return nullptr;
  const IPoint p = sites_.points[pt];
  const double theta = std::atan2(static_cast<double>(m.y - p.y), static_cast<double>(m.x - p.x));
  const std::uint32_t* it =
      std::upper_bound(first, last, theta, [this](double t, std::uint32_t h) { return t < angle(h); });
  return it == first ? last - 1 : it - 1;
}

std::uint32_t FreeSides::cluster_at(std::uint32_t pt, const LPoint& m) const {
  const std::uint32_t* cw = ray_clockwise_of(pt, m);
  if (!cw) return 0;
  // The face left of the ray just clockwise of m, named by its first ray here.
  const auto k = static_cast<std::uint32_t>(cw - rays_.data());
  return label_[k] == kWideLabel ? wide_label_.at(k) : label_[k];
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
  const std::uint32_t* cw = ray_clockwise_of(site_index(site), m);
  if (!cw) return true;  // an isolated point
  if (sites_.segments[*cw >> 1].side == SegmentSide::both) return true;
  return (*cw & 1u) == 0;  // the segment starts at this point
}

std::uint32_t FreeSides::position_of(std::uint32_t h) const {
  const SiteSegment& seg = sites_.segments[h >> 1];
  const std::uint32_t pt = (h & 1u) ? seg.b : seg.a;
  const std::uint32_t *first = rays_.data() + offset_[pt], *last = rays_.data() + offset_[pt + 1];
  // By angle where there are many: rays whose angles tie (directions closer
  // than a double resolves) are a run, searched for h.
  const std::uint32_t* it = first;
  if (last - first > 8) {
    const double t = angle(h);
    it = std::lower_bound(first, last, t, [this](std::uint32_t x, double v) { return angle(x) < v; });
  }
  while (*it != h) ++it;
  return static_cast<std::uint32_t>(it - rays_.data());
}

// Boundary cycles of the faces: next(h) leaves h's head just clockwise of h's
// twin, keeping the face on the left.  Each cycle gets an id for the moment;
// what stays is, for each ray, the first ray of its point on the same cycle.
void FreeSides::trace_faces() {
  const auto nh = static_cast<std::uint32_t>(rays_.size());
  auto head = [&](std::uint32_t h) {
    const SiteSegment& seg = sites_.segments[h >> 1];
    return (h & 1u) ? seg.a : seg.b;
  };
  auto next = [&](std::uint32_t k) {  // ray positions
    const std::uint32_t h = rays_[k], pt = head(h), p = position_of(h ^ 1u);
    return p == offset_[pt] ? offset_[pt + 1] - 1 : p - 1;
  };
  std::vector<std::uint32_t> cycle(nh, ~0u);
  std::uint32_t cycles = 0;
  for (std::uint32_t k0 = 0; k0 < nh; ++k0) {
    if (cycle[k0] != ~0u) continue;
    for (std::uint32_t k = k0; cycle[k] == ~0u; k = next(k)) cycle[k] = cycles;
    ++cycles;
  }
  label_.resize(nh);
  std::unordered_map<std::uint32_t, std::uint32_t> first;  // a busy point's cycles: their first ray
  for (std::size_t pt = 0; pt + 1 < offset_.size(); ++pt) {
    const std::uint32_t o = offset_[pt], e = offset_[pt + 1];
    if (e - o > 8) first.clear();
    for (std::uint32_t k = o; k < e; ++k) {
      std::uint32_t local = 0;
      if (e - o <= 8) {
        while (cycle[o + local] != cycle[k]) ++local;
      } else {
        local = first.try_emplace(cycle[k], k - o).first->second;
      }
      if (local < kWideLabel) {
        label_[k] = static_cast<std::uint8_t>(local);
      } else {
        label_[k] = kWideLabel;
        wide_label_[k] = local;
      }
    }
  }
}

}  // namespace tecm
