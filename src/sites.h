// The normalized scene (DESIGN.md §4): integer point and segment sites whose
// union is the boundary of free space F, meeting only at shared endpoints.
// Every later stage reads this; nothing after normalization sees a float
// coordinate of the input again.
#pragma once

#include <compare>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/grid.h"

namespace tecm {

/// How free space lies around a segment site.
enum class SegmentSide : std::uint8_t {
  left = 1,  ///< free space on the left of a -> b only: an edge of an obstacle or of the boundary
  both = 2,  ///< free on both sides: a thin wall (polyline, segment, zero-area polygon)
};

/// The most points a normalized scene may have: a segment's second end and
/// its side share 32 bits (8 bytes a segment instead of 12).
inline constexpr std::uint64_t kMaxSitePoints = std::uint64_t{1} << 30;

struct SiteSegment {
  SiteSegment() = default;
  /// `end` must be below kMaxSitePoints.
  SiteSegment(std::uint32_t start, std::uint32_t end, SegmentSide free = SegmentSide::left)
      : a(start), b(end & (kMaxSitePoints - 1)), side(free) {}
  std::uint32_t a = 0;       ///< index into Sites::points: the start
  std::uint32_t b : 30 = 0;  ///< ... the end (a -> b)
  SegmentSide side : 2 = SegmentSide::left;
  friend bool operator==(const SiteSegment&, const SiteSegment&) = default;
};
static_assert(sizeof(SiteSegment) == 8);

/// The sites' points, 8 bytes each (PackedPoint), read as IPoint: the
/// largest array of a big build (at 100M segments, 800 MB instead of 1.6 GB).
/// Normalization and the file reader keep every point within int32, the
/// precondition of every function here that stores one.  Iterators give
/// points by value.
class SitePoints {
 public:
  using value_type = IPoint;
  using size_type = std::size_t;

  class const_iterator {
   public:
    using iterator_category = std::random_access_iterator_tag;
    using value_type = IPoint;
    using difference_type = std::ptrdiff_t;
    using pointer = void;
    using reference = IPoint;
    const_iterator() = default;
    explicit const_iterator(const PackedPoint* p) : p_(p) {}
    IPoint operator*() const { return *p_; }
    IPoint operator[](difference_type n) const { return p_[n]; }
    const_iterator& operator++() { return ++p_, *this; }
    const_iterator& operator--() { return --p_, *this; }
    const_iterator operator++(int) { return const_iterator(p_++); }
    const_iterator operator--(int) { return const_iterator(p_--); }
    const_iterator& operator+=(difference_type n) { return p_ += n, *this; }
    const_iterator& operator-=(difference_type n) { return p_ -= n, *this; }
    friend const_iterator operator+(const_iterator i, difference_type n) { return i += n; }
    friend const_iterator operator+(difference_type n, const_iterator i) { return i += n; }
    friend const_iterator operator-(const_iterator i, difference_type n) { return i -= n; }
    friend difference_type operator-(const_iterator a, const_iterator b) { return a.p_ - b.p_; }
    friend bool operator==(const_iterator a, const_iterator b) { return a.p_ == b.p_; }
    friend auto operator<=>(const_iterator a, const_iterator b) { return a.p_ <=> b.p_; }

   private:
    const PackedPoint* p_ = nullptr;
  };
  using iterator = const_iterator;

  SitePoints() = default;
  SitePoints(std::initializer_list<IPoint> points) { *this = points; }
  SitePoints& operator=(std::initializer_list<IPoint> points) {
    p_.clear();
    for (const IPoint& p : points) p_.emplace_back(p);
    return *this;
  }

  std::size_t size() const { return p_.size(); }
  bool empty() const { return p_.empty(); }
  IPoint operator[](std::size_t i) const { return p_[i]; }
  IPoint front() const { return p_.front(); }
  IPoint back() const { return p_.back(); }
  const_iterator begin() const { return const_iterator(p_.data()); }
  const_iterator end() const { return const_iterator(p_.data() + p_.size()); }

  void push_back(const IPoint& p) { p_.emplace_back(p); }
  void set(std::size_t i, const IPoint& p) { p_[i] = PackedPoint(p); }
  void reserve(std::size_t n) { p_.reserve(n); }
  void clear() { p_.clear(); }
  /// The stored array, to fill, sort or send as it is.
  std::vector<PackedPoint>& packed() { return p_; }
  const std::vector<PackedPoint>& packed() const { return p_; }

  friend bool operator==(const SitePoints&, const SitePoints&) = default;

 private:
  std::vector<PackedPoint> p_;
};

/// The bounding box of the sites' points (closed); none for no points.
std::optional<IBox> integer_bounds(const SitePoints& points);

/// What normalization changed, for the report and for tests.
struct NormalizeReport {
  std::uint64_t obstacles_in = 0;          ///< obstacle primitives read
  std::uint64_t degenerate_polygons = 0;   ///< zero-area after snapping: kept as thin walls
  std::uint64_t duplicate_points = 0;      ///< repeated consecutive vertices removed
  std::uint64_t zero_length_segments = 0;  ///< dropped
  std::uint64_t collinear_vertices = 0;    ///< vertices between collinear segments removed
  std::uint64_t split_pieces = 0;          ///< extra pieces made by splitting at crossings
  std::uint64_t snap_rounds = 0;           ///< snap-rounding passes until no two pieces crossed (0: none crossed)
  std::uint64_t outside_boundary = 0;      ///< obstacles entirely outside the boundary: dropped
  std::uint64_t clipped = 0;               ///< obstacles crossing the boundary: clipped
  std::uint64_t holes_merged = 0;          ///< polygons whose holes overlapped or nested: their union taken out
  std::uint64_t holes_clipped = 0;         ///< polygons with a hole reaching outside them: clipped to the polygon
  std::uint64_t hidden_walls = 0;          ///< thin-wall pieces inside obstacles or outside the boundary
  std::uint64_t hidden_points = 0;         ///< point obstacles on other sites, inside obstacles or outside
  std::uint64_t rings_repaired = 0;        ///< rings that cross or touch themselves: their nonzero-winding region taken
  std::uint64_t self_crossing_rings = 0;   ///< of rings_repaired, those found crossing themselves
  std::uint64_t self_touching_rings = 0;   ///< the others: a vertex or edge on another part of the ring, a fold
  std::uint64_t repeated_rings = 0;        ///< of rings_repaired, those going round the same vertices more than once
  std::uint64_t duplicate_rings = 0;       ///< obstacles whose ring an earlier obstacle had (any start, either way)
  std::uint64_t zero_width_parts = 0;      ///< zero-width pieces of repaired rings (spikes) kept as walls
  std::vector<std::uint64_t> repaired_lines;    ///< the first source lines of rings_repaired
  std::vector<std::uint64_t> crossing_lines;    ///< ... of self_crossing_rings
  std::vector<std::uint64_t> touching_lines;    ///< ... of self_touching_rings
  std::vector<std::uint64_t> repeated_lines;    ///< ... of repeated_rings
  std::vector<std::uint64_t> duplicate_lines;   ///< ... of duplicate_rings
  std::vector<std::uint64_t> zero_width_lines;  ///< the first source lines with zero_width_parts
  std::vector<std::uint64_t> degenerate_lines;  ///< the first source lines of degenerate_polygons
  std::vector<std::string> warnings;       ///< one line each, for the user
};

/// The sites of a normalized scene, in canonical order: points sorted by (x, y),
/// segments by their (smaller, larger) endpoint indices.
struct Sites {
  GridSpec grid;
  SitePoints points;                   ///< every segment endpoint and every isolated point, unique, sorted
  std::vector<SiteSegment> segments;   ///< pairwise non-crossing, meeting only at endpoints
  std::vector<std::uint32_t> isolated; ///< indices of points that are point obstacles (not segment ends)

  /// World coordinates of an integer point.
  Vec2 world(const IPoint& p) const {
    return {grid.origin.x + static_cast<double>(p.x) * grid.step, grid.origin.y + static_cast<double>(p.y) * grid.step};
  }
  /// Checks the invariants above; returns what is wrong or "".
  std::string validate() const;
};

}  // namespace tecm
