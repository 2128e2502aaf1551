#include "tiled_ecm/src/snap_round.h"

#include <fmt/format.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace tecm {
namespace {

/// Segments per parallel work item.
constexpr std::size_t kGrain = 1024;

Int128 cross(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by) {
  return static_cast<Int128>(ax) * by - static_cast<Int128>(ay) * bx;
}

/// floor(n / d) for d > 0.
Int128 floor_div(Int128 n, Int128 d) {
  Int128 q = n / d;
  if ((n % d != 0) && (n < 0)) --q;
  return q;
}

/// The grid point nearest to the crossing of two properly crossing segments
/// (halves round up): exact.
IPoint rounded_crossing(const SnapSegment& s, const SnapSegment& t) {
  const std::int64_t rx = s.b.x - s.a.x, ry = s.b.y - s.a.y, qx = t.b.x - t.a.x, qy = t.b.y - t.a.y;
  Int128 den = cross(rx, ry, qx, qy);
  Int128 num = cross(t.a.x - s.a.x, t.a.y - s.a.y, qx, qy);  // parameter along s = num / den
  if (den < 0) {
    den = -den;
    num = -num;
  }
  // x = a.x + rx * num / den, rounded to nearest: floor((2 rx num + den) / (2 den)).
  const Int128 fx = floor_div(2 * static_cast<Int128>(rx) * num + den, 2 * den);
  const Int128 fy = floor_div(2 * static_cast<Int128>(ry) * num + den, 2 * den);
  return {s.a.x + static_cast<std::int64_t>(fx), s.a.y + static_cast<std::int64_t>(fy)};
}

bool crosses_properly(const SnapSegment& s, const SnapSegment& t) {
  const int o1 = orient(s.a, s.b, t.a), o2 = orient(s.a, s.b, t.b);
  const int o3 = orient(t.a, t.b, s.a), o4 = orient(t.a, t.b, s.b);
  return o1 * o2 < 0 && o3 * o4 < 0;
}

/// A parameter t = n / d along a segment, d > 0.
struct Param {
  Int128 n, d;
};
bool param_less(const Param& a, const Param& b) { return a.n * b.d < b.n * a.d; }

/// Whether the segment meets the half-open unit square [x - 1/2, x + 1/2) x
/// [y - 1/2, y + 1/2) around h: the pixel of snap rounding.  Half-open, so
/// that a point on a pixel's corner belongs to one pixel only (closed pixels
/// let two unit diagonals reroute each other forever).  Exact: the segment is
/// clipped to the closed square by rational parameters (doubled coordinates
/// keep the square's sides integers), and the piece it keeps must not lie
/// wholly on the square's open sides.
bool meets_pixel(const SnapSegment& s, const IPoint& h) {
  const std::int64_t ax = 2 * s.a.x, ay = 2 * s.a.y, dx = 2 * (s.b.x - s.a.x), dy = 2 * (s.b.y - s.a.y);
  const std::int64_t x0 = 2 * h.x - 1, x1 = 2 * h.x + 1, y0 = 2 * h.y - 1, y1 = 2 * h.y + 1;
  Param lo{0, 1}, hi{1, 1};
  auto slab = [&](std::int64_t a, std::int64_t d, std::int64_t e0, std::int64_t e1) {
    if (d == 0) return e0 <= a && a <= e1;
    Param p{e0 - a, d}, q{e1 - a, d};
    if (d < 0) {
      p = {a - e0, -d};
      q = {a - e1, -d};
      std::swap(p, q);
    }
    if (param_less(lo, p)) lo = p;
    if (param_less(q, hi)) hi = q;
    return true;
  };
  if (!slab(ax, dx, x0, x1) || !slab(ay, dy, y0, y1) || param_less(hi, lo)) return false;
  if (param_less(lo, hi)) return !(dx == 0 && ax == x1) && !(dy == 0 && ay == y1);
  // One point: it must not be on the right or top side.
  const bool on_right = static_cast<Int128>(ax) * lo.d + lo.n * dx == static_cast<Int128>(x1) * lo.d;
  const bool on_top = static_cast<Int128>(ay) * lo.d + lo.n * dy == static_cast<Int128>(y1) * lo.d;
  return !on_right && !on_top;
}

/// A hierarchy of uniform grids over the segments: a segment lives at the
/// first level whose cells are at least 1/16 of its length, in the cells its
/// path crosses, so that a few long segments (a boundary) next to many short
/// ones (a dense circle) cost neither quadratic pairs nor huge covers.
class SegmentGrid {
 public:
  explicit SegmentGrid(std::span<const SnapSegment> segs) : segs_(segs) {
    if (segs.empty()) return;
    std::int64_t box[4] = {segs[0].a.x, segs[0].a.y, segs[0].a.x, segs[0].a.y};
    std::vector<double> lengths(segs.size());
    for (std::size_t i = 0; i < segs.size(); ++i) {
      for (const IPoint& p : {segs[i].a, segs[i].b}) {
        box[0] = std::min(box[0], p.x);
        box[1] = std::min(box[1], p.y);
        box[2] = std::max(box[2], p.x);
        box[3] = std::max(box[3], p.y);
      }
      lengths[i] =
          std::hypot(static_cast<double>(segs[i].b.x - segs[i].a.x), static_cast<double>(segs[i].b.y - segs[i].a.y));
    }
    x0_ = box[0] - 2;
    y0_ = box[1] - 2;
    std::vector<double> sorted = lengths;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    cell0_ = std::max(16.0, 2 * sorted[sorted.size() / 2]);
    std::vector<std::pair<std::uint64_t, std::uint32_t>> entries;
    entries.reserve(segs.size() * 4);
    level_.resize(segs.size());
    for (std::size_t i = 0; i < segs.size(); ++i) {
      int level = 0;
      while (level < kLevels - 1 && lengths[i] > 16 * cell(level)) ++level;
      level_[i] = static_cast<std::uint8_t>(level);
      cover(segs[i].a, segs[i].b, level, 1.0,
            [&](std::uint64_t key) { entries.emplace_back(key, static_cast<std::uint32_t>(i)); });
    }
    tbb::parallel_sort(entries.begin(), entries.end());
    entries.erase(std::unique(entries.begin(), entries.end()), entries.end());
    keys_.resize(entries.size());
    ids_.resize(entries.size());
    for (std::size_t k = 0; k < entries.size(); ++k) {
      keys_[k] = entries[k].first;
      ids_[k] = entries[k].second;
    }
  }

  /// Calls f(j) for every segment j in a cell that the path from a to b
  /// (grown by pad) crosses, at every level (j may repeat).
  template <typename F>
  void candidates(const IPoint& a, const IPoint& b, double pad, F&& f) const {
    for (int level = 0; level < kLevels; ++level)
      cover(a, b, level, pad, [&](std::uint64_t key) {
        auto lo = std::lower_bound(keys_.begin(), keys_.end(), key);
        for (auto it = lo; it != keys_.end() && *it == key; ++it) f(ids_[static_cast<std::size_t>(it - keys_.begin())]);
      });
  }

  int level(std::size_t i) const { return level_[i]; }

  /// Every pair (i < j) of segments that share a cell: each once, sorted.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs() const {
    std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> parts(segs_.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, segs_.size(), kGrain),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        std::vector<std::uint32_t> found;
                        for (std::size_t i = r.begin(); i != r.end(); ++i) {
                          found.clear();
                          // Same level and coarser: each pair is found from its finer (or, at
                          // one level, its smaller) member.
                          for (int level = level_[i]; level < kLevels; ++level)
                            cover(segs_[i].a, segs_[i].b, level, 1.0, [&](std::uint64_t key) {
                              auto lo = std::lower_bound(keys_.begin(), keys_.end(), key);
                              for (auto it = lo; it != keys_.end() && *it == key; ++it) {
                                const std::uint32_t j = ids_[static_cast<std::size_t>(it - keys_.begin())];
                                if (j != i && (level_[j] > level_[i] || (level_[j] == level_[i] && j > i)))
                                  found.push_back(j);
                              }
                            });
                          std::sort(found.begin(), found.end());
                          found.erase(std::unique(found.begin(), found.end()), found.end());
                          for (std::uint32_t j : found)
                            parts[i].emplace_back(static_cast<std::uint32_t>(std::min<std::size_t>(i, j)),
                                                  static_cast<std::uint32_t>(std::max<std::size_t>(i, j)));
                        }
                      });
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (auto& p : parts) out.insert(out.end(), p.begin(), p.end());
    tbb::parallel_sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

 private:
  static constexpr int kLevels = 8;
  double cell(int level) const { return cell0_ * std::pow(16.0, level); }

  template <typename F>
  void cover(const IPoint& a, const IPoint& b, int level, double pad, F&& f) const {
    const double c = cell(level);
    const double ax = static_cast<double>(a.x - x0_), ay = static_cast<double>(a.y - y0_);
    const double bx = static_cast<double>(b.x - x0_), by = static_cast<double>(b.y - y0_);
    const double xlo = std::min(ax, bx) - pad, xhi = std::max(ax, bx) + pad;
    const double ylo = std::min(ay, by) - pad, yhi = std::max(ay, by) + pad;
    const auto gx0 = static_cast<std::int64_t>(std::floor(std::max(0.0, xlo) / c));
    const auto gx1 = static_cast<std::int64_t>(std::floor(std::max(0.0, xhi) / c));
    const double slope = ax == bx ? 0 : (by - ay) / (bx - ax);
    for (std::int64_t gx = gx0; gx <= gx1; ++gx) {
      double lo = ylo, hi = yhi;
      if (ax != bx) {
        const double s0 = std::clamp(static_cast<double>(gx) * c, std::min(ax, bx), std::max(ax, bx));
        const double s1 = std::clamp(static_cast<double>(gx + 1) * c, std::min(ax, bx), std::max(ax, bx));
        const double y0 = ay + (s0 - ax) * slope, y1 = ay + (s1 - ax) * slope;
        // Slack for the rounding of the line's height (far below a unit).
        lo = std::max(ylo, std::min(y0, y1) - pad - 1);
        hi = std::min(yhi, std::max(y0, y1) + pad + 1);
      }
      const auto gy0 = static_cast<std::int64_t>(std::floor(std::max(0.0, lo) / c));
      const auto gy1 = static_cast<std::int64_t>(std::floor(std::max(0.0, hi) / c));
      for (std::int64_t gy = gy0; gy <= gy1; ++gy)
        f((static_cast<std::uint64_t>(level) << 60) | (static_cast<std::uint64_t>(gx) << 30) |
          static_cast<std::uint64_t>(gy));
    }
  }

  std::span<const SnapSegment> segs_;
  std::int64_t x0_ = 0, y0_ = 0;
  double cell0_ = 16;
  std::vector<std::uint8_t> level_;
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> ids_;
};

bool same_ends(const SnapSegment& s, const SnapSegment& t) {
  return (s.a == t.a && s.b == t.b) || (s.a == t.b && s.b == t.a);
}

}  // namespace

bool improper_pair(const SnapSegment& s, const SnapSegment& t) {
  if (!segments_intersect(s.a, s.b, t.a, t.b)) return false;
  if (same_ends(s, t)) return false;
  IPoint shared, u, w;
  if (s.a == t.a || s.a == t.b) {
    shared = s.a;
    u = s.b;
    w = s.a == t.a ? t.b : t.a;
  } else if (s.b == t.a || s.b == t.b) {
    shared = s.b;
    u = s.a;
    w = s.b == t.a ? t.b : t.a;
  } else {
    return true;  // they meet, and not at a shared endpoint
  }
  // They share one endpoint: proper unless they also overlap along a line.
  if (orient(shared, u, w) != 0) return false;
  const Int128 dot =
      static_cast<Int128>(u.x - shared.x) * (w.x - shared.x) + static_cast<Int128>(u.y - shared.y) * (w.y - shared.y);
  return dot > 0;
}

std::optional<std::pair<std::size_t, std::size_t>> find_improper_pair(std::span<const SnapSegment> segments) {
  const SegmentGrid grid(segments);
  for (const auto& [i, j] : grid.pairs())
    if (improper_pair(segments[i], segments[j])) return std::make_pair<std::size_t, std::size_t>(i, j);
  return std::nullopt;
}

Status snap_round(std::vector<SnapSegment>& segments, SnapRoundStats* stats) {
  SnapRoundStats st;
  segments.erase(std::remove_if(segments.begin(), segments.end(), [](const SnapSegment& s) { return s.a == s.b; }),
                 segments.end());
  // Cells of at least 16 units over a span below 2^32 keep cell numbers below 2^30.
  for (const SnapSegment& s : segments)
    for (const IPoint& p : {s.a, s.b})
      if (std::llabs(p.x) >= (1LL << 31) || std::llabs(p.y) >= (1LL << 31))
        return Status::internal(
            fmt::format("snap rounding: coordinate ({}, {}) is outside the grid's int32 range", p.x, p.y));
  constexpr int kMaxRounds = 32;
  for (int round = 0;; ++round) {
    const SegmentGrid grid(segments);
    const auto pairs = grid.pairs();
    // Hot pixels: every endpoint and every rounded proper crossing.
    std::vector<IPoint> hot;
    hot.reserve(2 * segments.size());
    bool clean = true;
    for (const auto& [i, j] : pairs) {
      const SnapSegment &s = segments[i], &t = segments[j];
      if (!improper_pair(s, t)) continue;
      clean = false;
      if (crosses_properly(s, t)) {
        hot.push_back(rounded_crossing(s, t));
        ++st.crossings;
      }
    }
    if (clean) break;
    if (round == kMaxRounds)
      return Status::internal(
          fmt::format("snap rounding did not converge after {} rounds (a bug: please report the scene)", kMaxRounds));
    ++st.rounds;
    for (const SnapSegment& s : segments) {
      hot.push_back(s.a);
      hot.push_back(s.b);
    }
    tbb::parallel_sort(hot.begin(), hot.end());
    hot.erase(std::unique(hot.begin(), hot.end()), hot.end());

    // Each segment's hot pixels other than its ends.
    std::vector<std::vector<IPoint>> through(segments.size());
    {
      std::vector<std::pair<std::uint32_t, IPoint>> hits;
      for (const IPoint& h : hot)
        grid.candidates(h, h, 1.0, [&](std::uint32_t j) {
          const SnapSegment& s = segments[j];
          if (h != s.a && h != s.b && meets_pixel(s, h)) hits.emplace_back(j, h);
        });
      std::sort(hits.begin(), hits.end());
      hits.erase(std::unique(hits.begin(), hits.end()), hits.end());
      for (const auto& [j, h] : hits) through[j].push_back(h);
    }
    std::vector<SnapSegment> out;
    out.reserve(segments.size() + hot.size());
    for (std::size_t j = 0; j < segments.size(); ++j) {
      const SnapSegment& s = segments[j];
      auto& pts = through[j];
      if (pts.empty()) {
        out.push_back(s);
        continue;
      }
      ++st.rerouted;
      const std::int64_t dx = s.b.x - s.a.x, dy = s.b.y - s.a.y;
      auto along = [&](const IPoint& p) {
        return static_cast<Int128>(p.x - s.a.x) * dx + static_cast<Int128>(p.y - s.a.y) * dy;
      };
      std::sort(pts.begin(), pts.end(), [&](const IPoint& p, const IPoint& q) {
        const Int128 tp = along(p), tq = along(q);
        return tp != tq ? tp < tq : p < q;
      });
      IPoint prev = s.a;
      for (const IPoint& p : pts) {
        if (p != prev) out.push_back({prev, p, s.tag});
        prev = p;
      }
      if (s.b != prev) out.push_back({prev, s.b, s.tag});
    }
    segments = std::move(out);
  }
  if (stats) *stats = st;
  return {};
}

}  // namespace tecm
