#include "tiled_ecm/import/free_region.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

namespace tecm {
namespace {

Int128 cross(const IPoint& a, const IPoint& b) {
  return static_cast<Int128>(a.x) * b.y - static_cast<Int128>(a.y) * b.x;
}

/// Which part of the turn clockwise from `r` direction `d` lies in: 0 for
/// (0, pi), 1 for pi, 2 for (pi, 2 pi), 3 for r itself.
int half(const IPoint& r, const IPoint& d) {
  const Int128 c = cross(r, d);
  if (c < 0) return 0;
  if (c > 0) return 2;
  const Int128 dot = static_cast<Int128>(r.x) * d.x + static_cast<Int128>(r.y) * d.y;
  return dot < 0 ? 1 : 3;
}

/// d1 comes before d2 turning clockwise from r.
bool clockwise_before(const IPoint& r, const IPoint& d1, const IPoint& d2) {
  const int h1 = half(r, d1), h2 = half(r, d2);
  if (h1 != h2) return h1 < h2;
  return cross(d1, d2) < 0;
}

}  // namespace

std::vector<std::vector<IPoint>> chain_rings(std::span<const DirectedEdge> boundary) {
  // Pieces leaving each vertex, in one sorted array: [first, last) per vertex.
  std::vector<DirectedEdge> out(boundary.begin(), boundary.end());
  std::sort(out.begin(), out.end());
  std::vector<char> used(out.size(), 0);
  auto leaving = [&](const IPoint& v) {
    const auto lo =
        std::lower_bound(out.begin(), out.end(), v, [](const DirectedEdge& e, const IPoint& p) { return e.a < p; });
    auto hi = lo;
    while (hi != out.end() && hi->a == v) ++hi;
    return std::make_pair(static_cast<std::size_t>(lo - out.begin()), static_cast<std::size_t>(hi - out.begin()));
  };
  std::vector<std::vector<IPoint>> rings;
  for (std::size_t start = 0; start < out.size(); ++start) {
    if (used[start]) continue;
    std::vector<IPoint> ring;
    std::size_t e = start;
    while (true) {
      used[e] = 1;
      ring.push_back(out[e].a);
      const IPoint v = out[e].b;
      const IPoint back{out[e].a.x - v.x, out[e].a.y - v.y};
      const auto [lo, hi] = leaving(v);
      std::size_t next = out.size();
      for (std::size_t k = lo; k < hi; ++k) {
        if (used[k]) continue;
        const IPoint d{out[k].b.x - v.x, out[k].b.y - v.y};
        if (next == out.size() || clockwise_before(back, d, IPoint{out[next].b.x - v.x, out[next].b.y - v.y})) next = k;
      }
      if (next == out.size()) break;  // back at the start (a region's boundary closes)
      e = next;
    }
    rings.push_back(std::move(ring));
  }
  return rings;
}

namespace {

/// The part of a polygon inside a box (Sutherland-Hodgman, one side at a
/// time); empty when none is.
void clip_polygon(std::span<const Vec2> ring, const Bbox& box, std::vector<Vec2>& out) {
  std::vector<Vec2> in(ring.begin(), ring.end()), next;
  auto side = [&](auto inside, auto cross) {
    next.clear();
    for (std::size_t i = 0; i < in.size(); ++i) {
      const Vec2 a = in[i], b = in[(i + 1) % in.size()];
      const bool ia = inside(a), ib = inside(b);
      if (ia) next.push_back(a);
      if (ia != ib) next.push_back(cross(a, b));
    }
    in.swap(next);
  };
  auto at_x = [](Vec2 a, Vec2 b, double x) { return Vec2{x, a.y + (b.y - a.y) * ((x - a.x) / (b.x - a.x))}; };
  auto at_y = [](Vec2 a, Vec2 b, double y) { return Vec2{a.x + (b.x - a.x) * ((y - a.y) / (b.y - a.y)), y}; };
  side([&](Vec2 p) { return p.x >= box.xmin; }, [&](Vec2 a, Vec2 b) { return at_x(a, b, box.xmin); });
  side([&](Vec2 p) { return p.x <= box.xmax; }, [&](Vec2 a, Vec2 b) { return at_x(a, b, box.xmax); });
  side([&](Vec2 p) { return p.y >= box.ymin; }, [&](Vec2 a, Vec2 b) { return at_y(a, b, box.ymin); });
  side([&](Vec2 p) { return p.y <= box.ymax; }, [&](Vec2 a, Vec2 b) { return at_y(a, b, box.ymax); });
  out = std::move(in);
}

/// The part of a segment inside a box (Liang-Barsky); false when none is.
bool clip_segment(Vec2& a, Vec2& b, const Bbox& box) {
  double t0 = 0, t1 = 1;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {a.x - box.xmin, box.xmax - a.x, a.y - box.ymin, box.ymax - a.y};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] < 0) return false;
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  const Vec2 a0 = a;
  if (t1 < 1) b = {a0.x + t1 * dx, a0.y + t1 * dy};
  if (t0 > 0) a = {a0.x + t0 * dx, a0.y + t0 * dy};
  return true;
}

}  // namespace

FreeRegion::FreeRegion(const GridSpec& grid, const Bbox& free_box) : snap_(grid) {
  // A margin of an eighth of the box and a few steps: the clipped corners
  // lie outside the free area by far more than rounding moves them.
  const double m = std::max(free_box.xmax - free_box.xmin, free_box.ymax - free_box.ymin) / 8 + 4 * grid.step;
  clip_ = free_box;
  clip_.add(free_box.xmin - m, free_box.ymin - m);
  clip_.add(free_box.xmax + m, free_box.ymax + m);
}

Int128 FreeRegion::snapped(std::span<const Vec2> ring) {
  scratch_.clear();
  for (const Vec2& p : ring) {
    const IPoint q = snap_(p.x, p.y);
    if (scratch_.empty() || !(scratch_.back() == q)) scratch_.push_back(q);
  }
  while (scratch_.size() > 1 && scratch_.front() == scratch_.back()) scratch_.pop_back();
  return scratch_.size() < 3 ? 0 : twice_signed_area(scratch_);
}

void FreeRegion::add_snapped(std::uint8_t channel, bool clockwise) {
  const Int128 area = twice_signed_area(scratch_);
  // Counter-clockwise: +1 inside; a hole's ring winds -1 around its inside.
  if ((area < 0) != clockwise) std::reverse(scratch_.begin(), scratch_.end());
  for (std::size_t i = 0; i < scratch_.size(); ++i)
    edges_.push_back({scratch_[i], scratch_[(i + 1) % scratch_.size()], channel});
}

void FreeRegion::add_free_ring(std::span<const Vec2> ring, bool hole) {
  if (snapped(ring) != 0) add_snapped(0, hole);  // a ring that snaps to no area frees nothing
}

void FreeRegion::add_blocking_ring(std::span<const Vec2> ring) {
  clip_polygon(ring, clip_, clipped_);
  if (clipped_.size() < 2) return;
  if (snapped(clipped_) != 0) {
    add_snapped(1, false);
    return;
  }
  for (std::size_t k = 0; k < clipped_.size(); ++k) add_wall(clipped_[k], clipped_[(k + 1) % clipped_.size()]);
}

void FreeRegion::add_wall(Vec2 a, Vec2 b) {
  if (!clip_segment(a, b, clip_)) return;
  const IPoint p = snap_(a.x, a.y), q = snap_(b.x, b.y);
  if (!(p == q)) edges_.push_back({p, q, kWall});
}

Status FreeRegion::emit(SceneSink& sink, const std::string& source, FreeRegionCounts& counts) const {
  counts = {};
  RegionResult region;
  TECM_RETURN_IF_ERROR(region_boundary(
      edges_, [](std::int64_t w0, std::int64_t w1) { return w0 > 0 && w1 <= 0; }, region));
  if (region.boundary.empty())
    return Status::bad_input("no free space: nothing walkable is left once the blocking areas are taken out",
                             SourceLocation{source});
  IBox box{region.boundary[0].a.x, region.boundary[0].a.y, region.boundary[0].a.x, region.boundary[0].a.y};
  for (const DirectedEdge& e : region.boundary) {
    box.x0 = std::min(box.x0, e.a.x);
    box.y0 = std::min(box.y0, e.a.y);
    box.x1 = std::max(box.x1, e.a.x);
    box.y1 = std::max(box.y1, e.a.y);
  }
  std::vector<double> values;
  auto put = [&](const IPoint& p) {
    const Vec2 w = snap_.world(p);
    values.push_back(w.x);
    values.push_back(w.y);
  };
  auto add = [&](Kind kind) {
    const Status s = sink.add(kind, values, 0);
    values.clear();
    return s;
  };
  const IPoint corners[4] = {{box.x0, box.y0}, {box.x1, box.y0}, {box.x1, box.y1}, {box.x0, box.y1}};
  for (const IPoint& c : corners) put(c);
  TECM_RETURN_IF_ERROR(add(Kind::boundary));
  const std::vector<std::vector<IPoint>> rings = chain_rings(region.boundary);
  std::vector<const std::vector<IPoint>*> outer, inner;
  for (const std::vector<IPoint>& r : rings) (twice_signed_area(r) > 0 ? outer : inner).push_back(&r);
  // The box is obstacle but for the free area's outer rings, its holes;
  // nothing when one ring fills the box.
  const Int128 box_area = 2 * static_cast<Int128>(box.x1 - box.x0) * (box.y1 - box.y0);
  if (outer.size() != 1 || twice_signed_area(*outer[0]) != box_area) {
    for (const IPoint& c : corners) put(c);
    TECM_RETURN_IF_ERROR(add(Kind::polygon));
    for (const std::vector<IPoint>* r : outer) {
      for (const IPoint& p : *r) put(p);
      TECM_RETURN_IF_ERROR(add(Kind::hole));
    }
  }
  for (const std::vector<IPoint>* r : inner) {
    for (const IPoint& p : *r) put(p);
    TECM_RETURN_IF_ERROR(add(Kind::polygon));
  }
  // Walls in the free area; pieces whose windings cancel (the edge two
  // floor triangles share) are free on both sides and no wall.
  for (std::size_t i = 0; i < region.inside.size(); ++i) {
    if (!region.inside_wall[i]) continue;
    put(region.inside[i].a);
    put(region.inside[i].b);
    TECM_RETURN_IF_ERROR(add(Kind::segment));
    ++counts.walls;
  }
  counts.outer_rings = outer.size();
  counts.inner_rings = inner.size();
  return {};
}

}  // namespace tecm
