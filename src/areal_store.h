// The snapped areal obstacles of normalization (src/normalize.cpp), each as
// its boundary with the obstacle on the left, in one compact store.  A large
// scene is millions of small rings: a vector of edges each (32 bytes an edge
// and about 70 an obstacle beside) made them the peak of normalizing it.
// Here a simple ring whose points fit int32 (the usual case: the walkable
// region spans at most 2^30 steps) is its vertices, 8 bytes each, in one
// array; a repaired region, an obstacle with its holes taken out, or a ring
// reaching outside int32 keeps its edges.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/region.h"

namespace tecm {

class ArealStore {
 public:
  std::size_t size() const { return items_.size(); }
  /// Room for `rings` simple rings of `vertices` in all (no regrowing: a
  /// vector that doubles holds both sizes for a moment).
  void reserve(std::size_t rings, std::size_t vertices) {
    items_.reserve(rings);
    points_.reserve(vertices);
  }

  /// Adds a simple ring: its edges ring[i] -> ring[i + 1] (and the last
  /// back to the first), each turned round if `reversed` (so a clockwise
  /// ring gives the counter-clockwise edges, in the same order).
  void add_ring(std::span<const IPoint> ring, bool reversed) {
    bool fits = true;
    for (const IPoint& p : ring) fits = fits && PackedPoint::fits(p);
    if (!fits) {
      std::vector<DirectedEdge> edges;
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const IPoint a = ring[i], b = ring[(i + 1) % ring.size()];
        edges.push_back(reversed ? DirectedEdge{b, a} : DirectedEdge{a, b});
      }
      add_edges(std::move(edges));
      return;
    }
    items_.push_back({points_.size(), static_cast<std::uint32_t>(ring.size()), reversed ? kReversed : kRing});
    for (const IPoint& p : ring) points_.emplace_back(p);
  }

  /// Adds an obstacle given by its edges.
  void add_edges(std::vector<DirectedEdge> edges) {
    items_.push_back({wide_.size(), static_cast<std::uint32_t>(edges.size()), kEdges});
    wide_.push_back(std::move(edges));
  }

  /// Obstacle i becomes `edges` (its holes taken out).
  void replace(std::size_t i, std::vector<DirectedEdge> edges) {
    items_[i] = {wide_.size(), static_cast<std::uint32_t>(edges.size()), kEdges};
    wide_.push_back(std::move(edges));
  }

  std::size_t edge_count(std::size_t i) const { return items_[i].count; }

  /// Calls f(a, b) for each edge a -> b of obstacle i, in order.
  template <class F>
  void for_each_edge(std::size_t i, F&& f) const {
    const Item& it = items_[i];
    if (it.kind == kEdges) {
      for (const DirectedEdge& e : wide_[it.first]) f(e.a, e.b);
      return;
    }
    const PackedPoint* r = points_.data() + it.first;
    for (std::uint32_t k = 0; k < it.count; ++k) {
      const IPoint a = r[k], b = r[k + 1 == it.count ? 0 : k + 1];
      if (it.kind == kReversed)
        f(b, a);
      else
        f(a, b);
    }
  }

  /// The box of obstacle i's edges' start points (its vertices).
  Bbox box(std::size_t i) const {
    Bbox b;
    for_each_edge(i,
                  [&](const IPoint& a, const IPoint&) { b.add(static_cast<double>(a.x), static_cast<double>(a.y)); });
    return b;
  }

  void clear() { *this = ArealStore{}; }

 private:
  enum Kind : std::uint32_t { kRing, kReversed, kEdges };
  struct Item {
    std::uint64_t first;  ///< kRing, kReversed: in points_; kEdges: in wide_
    std::uint32_t count;  ///< edges
    Kind kind;
  };
  std::vector<PackedPoint> points_;
  std::vector<Item> items_;
  std::vector<std::vector<DirectedEdge>> wide_;
};

}  // namespace tecm
