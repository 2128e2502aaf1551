#include "tiled_ecm/backends/validate.h"

#include <fmt/format.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tiled_ecm/backends/one_point.h"
#include "tiled_ecm/src/kernel/kernel.h"
#include "tiled_ecm/src/kernel/multiprecision.h"
#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {

using LD = long double;

/// A bounding-volume hierarchy over the input's sites, for "is any site
/// nearer to q than d?" in about log n, however large d (a plaza's vertices
/// have huge empty circles that a uniform grid would scan cell by cell).
class SiteTree {
 public:
  SiteTree(const TileInput& in) {
    const Sites& s = *in.sites;
    for (std::uint32_t i : in.points) items_.push_back(make(s, point_site(i)));
    for (std::uint32_t j : in.segments) items_.push_back(make(s, segment_site(j)));
    if (!items_.empty()) build(0, items_.size());
  }

  enum class Answer { no, yes, unknown };
  /// Whether some site lies nearer to q than d and `beyond(shape, id, d2)`
  /// (its squared distance d2 < d^2) says it is nearer beyond what rounding explains,
  /// looking at no more than `budget` tree nodes: unknown when that was not
  /// enough (a vertex at the middle of a dense circle has every one of its
  /// sites just outside its own circle, and no box around an arc of them stays
  /// out).
  template <class Beyond>
  Answer nearer(const LPoint& q, LD d, int budget, const Beyond& beyond) const {
    if (nodes_.empty() || d <= 0) return Answer::no;
    // Boxes are pruned in double with a unit of slack (integer corners, exact
    // in double); sites are decided in long double, on squares.
    const double qx = static_cast<double>(q.x), qy = static_cast<double>(q.y);
    const double prune = (static_cast<double>(d) + 1) * (static_cast<double>(d) + 1);
    const LD d2 = d * d;
    std::uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (--budget < 0) return Answer::unknown;
      const double dx = std::max({n.box[0] - qx, qx - n.box[2], 0.0}),
                   dy = std::max({n.box[1] - qy, qy - n.box[3], 0.0});
      if (dx * dx + dy * dy >= prune) continue;
      if (n.count > 0) {
        for (std::uint32_t k = n.first; k < n.first + n.count; ++k) {
          const Item& it = items_[k];
          const double ex = std::max({it.box[0] - qx, qx - it.box[2], 0.0}),
                       ey = std::max({it.box[1] - qy, qy - it.box[3], 0.0});
          if (ex * ex + ey * ey >= prune) continue;
          const LD e2 = distance2(it.shape, q);
          if (e2 < d2 && beyond(it.shape, it.id, e2)) return Answer::yes;
        }
        continue;
      }
      if (top + 2 > 128) return Answer::unknown;  // cannot happen for a balanced tree
      stack[top++] = n.first;
      stack[top++] = n.second;
    }
    return Answer::no;
  }

 private:
  struct Item {
    SiteShape shape;
    SiteId id;
    double box[4];
  };
  struct Node {
    double box[4];
    std::uint32_t first = 0, count = 0;  ///< leaf: items [first, first + count); inner: children first and second
    std::uint32_t second = 0;
  };

  static Item make(const Sites& s, SiteId id) {
    Item it{site_shape(s, id), id, {}};
    it.box[0] = static_cast<double>(std::min(it.shape.p.x, it.shape.q.x));
    it.box[1] = static_cast<double>(std::min(it.shape.p.y, it.shape.q.y));
    it.box[2] = static_cast<double>(std::max(it.shape.p.x, it.shape.q.x));
    it.box[3] = static_cast<double>(std::max(it.shape.p.y, it.shape.q.y));
    return it;
  }
  /// Squared distance from q to a site (a segment clamped to its ends).
  static LD distance2(const SiteShape& s, const LPoint& q) {
    const LD px = static_cast<LD>(s.p.x), py = static_cast<LD>(s.p.y);
    LD fx = q.x - px, fy = q.y - py;
    if (s.segment) {
      const LD dx = static_cast<LD>(s.q.x - s.p.x), dy = static_cast<LD>(s.q.y - s.p.y);
      const LD t = std::clamp<LD>((fx * dx + fy * dy) / (dx * dx + dy * dy), 0, 1);
      fx -= t * dx;
      fy -= t * dy;
    }
    return fx * fx + fy * fy;
  }

  std::uint32_t build(std::size_t lo, std::size_t hi) {
    const auto id = static_cast<std::uint32_t>(nodes_.size());
    nodes_.emplace_back();
    Node n;
    std::copy(items_[lo].box, items_[lo].box + 4, n.box);
    for (std::size_t k = lo; k < hi; ++k)
      for (int c = 0; c < 4; ++c)
        n.box[c] = c < 2 ? std::min(n.box[c], items_[k].box[c]) : std::max(n.box[c], items_[k].box[c]);
    if (hi - lo <= 4) {
      n.first = static_cast<std::uint32_t>(lo);
      n.count = static_cast<std::uint32_t>(hi - lo);
      nodes_[id] = n;
      return id;
    }
    const int axis = n.box[2] - n.box[0] >= n.box[3] - n.box[1] ? 0 : 1;
    const std::size_t mid = lo + (hi - lo) / 2;
    std::nth_element(
        items_.begin() + static_cast<std::ptrdiff_t>(lo), items_.begin() + static_cast<std::ptrdiff_t>(mid),
        items_.begin() + static_cast<std::ptrdiff_t>(hi),
        [axis](const Item& a, const Item& b) { return a.box[axis] + a.box[axis + 2] < b.box[axis] + b.box[axis + 2]; });
    n.first = build(lo, mid);
    n.second = build(mid, hi);
    nodes_[id] = n;
    return id;
  }

  std::vector<Item> items_;
  std::vector<Node> nodes_;
};

/// The tolerance of "equidistant" at radius r, grid units.
LD slack(LD r) { return 1e-9L * r + 1e-6L; }

/// The sites an element of the diagram touches, seen from its position q:
/// their contact points and distances (at most kOwn of a vertex's sites: any
/// one of them is evidence enough, see beyond_rounding).
struct Own {
  static constexpr int kOwn = 8;
  LPoint q;
  int n = 0;
  LPoint contact[kOwn];
  LD dist[kOwn];
  LD max_dist = 0;

  /// The radius within which a site can be nearer beyond rounding (its
  /// tolerance is at least kRounding * r + 1e-6): the search radius.
  LD reach() const;

  /// The radius within which a site ties with the own ones: as near as
  /// they are within the widest tolerance.
  LD band() const;
  /// Whether a site at squared distance e2, not nearer beyond rounding, is
  /// as near as the own sites within their tolerance, and not simply as near
  /// as one of the key's points because its nearest point is that point
  /// (a segment from a corner of the key).
  bool ties(const SiteShape& s, LD e2, std::span<const SiteId> key, const Sites& sites) const;

  void add(const SiteShape& s) {
    if (n == kOwn) return;
    contact[n] = closest_point(s, q);
    const LD dx = q.x - contact[n].x, dy = q.y - contact[n].y;
    dist[n] = std::sqrt(dx * dx + dy * dy);  // hypotl is several times slower
    max_dist = std::max(max_dist, dist[n]);
    ++n;
  }
};

/// Whether a site s at squared distance e2 from q is nearer to q than one of
/// q's own sites by more than q's error can explain.  q is the canonical
/// position of a vertex, or a sample on an edge, within about kPosition * r of
/// the true point (r its clearance).  Moving q by delta changes d_s - d_a by
/// (u_s - u_a) . delta, u the unit vectors from the contact points to q: so
/// the tolerance is |u_s - u_a| kPosition r, plus the rounding of the two
/// distances.  Far from sites that lie close together (a circle of radius
/// 1e13 through three sites a few million apart) |u_s - u_a| is tiny, and a
/// flat tolerance of 1e-9 r would accept a diagram whose cells of two such
/// sites are swapped: their distances differ there by a few grid units in
/// 1e13.
constexpr LD kPosition = 1e-9L;
constexpr LD kRounding = 1e-17L;
LD Own::reach() const { return max_dist - (kRounding * max_dist + 1e-6L); }
LD Own::band() const { return max_dist + (2 * kPosition * max_dist + kRounding * max_dist + 1e-6L); }
bool Own::ties(const SiteShape& s, LD e2, std::span<const SiteId> key, const Sites& sites) const {
  if (!(std::sqrt(e2) < band())) return false;
  if (!s.segment) return true;
  // A segment whose nearest point is clearly one of its ends, an end that
  // is a point of the key: exactly as near as that point.
  const LD dx = static_cast<LD>(s.q.x - s.p.x), dy = static_cast<LD>(s.q.y - s.p.y);
  const LD t = ((q.x - static_cast<LD>(s.p.x)) * dx + (q.y - static_cast<LD>(s.p.y)) * dy) / (dx * dx + dy * dy);
  constexpr LD kClear = 1e-12L;
  for (SiteId k : key) {
    if (is_segment_site(k)) continue;
    const IPoint& p = sites.points[site_index(k)];
    if ((t < -kClear && p == s.p) || (t > 1 + kClear && p == s.q)) return false;
  }
  return true;
}

/// Sites that tie with an element's own within the tolerance (the first
/// kTies of them), for an exact test.
struct TieList {
  static constexpr int kTies = 8;
  SiteId id[kTies];
  int n = 0;
  void add(SiteId s) {
    if (n < kTies) id[n++] = s;
  }
};

/// A vertex's ties: decided exactly where the vertex's point can be
/// computed (one_point.h).
struct Ties : TieList {
  bool nearer(const Sites& sites, std::span<const SiteId> key, const Vec2& hint) const {
    KeyPoint verdict;
    const std::optional<ExactVertex> x = ExactVertex::of(sites, key, hint, verdict);
    if (!x) return false;
    for (int k = 0; k < n; ++k)
      if (x->compare(sites, id[k]) < 0) return true;
    return false;
  }
};
bool beyond_rounding(const Own& own, const SiteShape& s, LD e2) {
  const LD ds = std::sqrt(e2);
  const LPoint cs = closest_point(s, own.q);
  for (int k = 0; k < own.n; ++k) {
    const LD da = own.dist[k];
    if (!(ds < da)) continue;
    LD grad = 2;
    if (ds > 0 && da > 0) {
      const LD ux = (own.q.x - cs.x) / ds - (own.q.x - own.contact[k].x) / da;
      const LD uy = (own.q.y - cs.y) / ds - (own.q.y - own.contact[k].y) / da;
      grad = std::min<LD>(2, std::sqrt(ux * ux + uy * uy));
    }
    if (ds < da - (kPosition * da * grad + kRounding * da + 1e-6L)) return true;
  }
  return false;
}

/// A point and its distance to a site in Mp, with the unit vector from the
/// site's nearest point (a segment clamped to its ends).
struct MpDistance {
  Mp d, ux, uy;
};
MpDistance mp_distance(const SiteShape& s, const Mp& x, const Mp& y) {
  Mp cx{static_cast<long long>(s.p.x)}, cy{static_cast<long long>(s.p.y)};
  if (s.segment) {
    const Mp dx{static_cast<long long>(s.q.x - s.p.x)}, dy{static_cast<long long>(s.q.y - s.p.y)};
    Mp t = ((x - cx) * dx + (y - cy) * dy) / (dx * dx + dy * dy);
    if (t < 0) t = Mp(0);
    if (t > 1) t = Mp(1);
    cx = cx + t * dx;
    cy = cy + t * dy;
  }
  MpDistance out;
  const Mp ex = x - cx, ey = y - cy;
  out.d = sqrt(ex * ex + ey * ey);
  if (!out.d.zero()) {
    out.ux = ex / out.d;
    out.uy = ey / out.d;
  }
  return out;
}

/// Whether one of `ties` is nearer than sites a and b to their bisector near
/// m, at 256 bits: m is moved onto the bisector by Newton steps on d_a - d_b
/// (its gradient u_a - u_b is tiny far from sites close together, where
/// long double leaves the test undecided: fuzz seed 312 scene 184, an edge
/// 1.3e15 steps out whose midpoint a third point is 0.011 steps nearer to
/// than its own two), then every tie's distance is compared with theirs.
/// False when the steps do not settle near m (no answer: the long double
/// verdict stands).
bool nearer_on_bisector(const Sites& sites, SiteId a, SiteId b, const LPoint& m, const TieList& ties) {
  const MpPrecision precision(256);
  const SiteShape sa = site_shape(sites, a), sb = site_shape(sites, b);
  const Mp x0{m.x}, y0{m.y};
  Mp x = x0, y = y0;
  MpDistance da, db;
  const Mp settled = Mp::pow2(-160);
  bool on_curve = false;
  for (int step = 0; step < 8; ++step) {
    da = mp_distance(sa, x, y);
    db = mp_distance(sb, x, y);
    const Mp f = da.d - db.d, gx = da.ux - db.ux, gy = da.uy - db.uy, gg = gx * gx + gy * gy;
    if (fabs(f) <= settled * (da.d + 1)) {
      on_curve = true;
      break;
    }
    if (!(gg > Mp::pow2(-120))) return false;
    x = x - f * gx / gg;
    y = y - f * gy / gg;
  }
  if (!on_curve) return false;
  // Still the edge's sample: moved by no more than its position's error.
  const LD moved = std::hypot(static_cast<LD>(x - x0), static_cast<LD>(y - y0));
  const LD r = static_cast<LD>(da.d);
  if (!(moved <= kPosition * r + 1)) return false;
  const Mp own = da.d < db.d ? da.d : db.d, margin = Mp::pow2(-128) * (own + 1);
  for (int k = 0; k < ties.n; ++k)
    if (mp_distance(site_shape(sites, ties.id[k]), x, y).d < own - margin) return true;
  return false;
}

/// Whether a finite edge's midpoint lies inside it beyond its ends' error
/// (kPosition of r, the larger of their radii, and a step): a tie there is
/// then a site nearer on one side of it.  Two vertices of four cocircular
/// sites, one point, have an edge of no length between them, whose sample
/// ties with the sites of both.
bool interior(const LPoint& u, const LPoint& w, LD r) {
  const LD length = std::hypot(u.x - w.x, u.y - w.y);
  return length > 4 * (kPosition * r + 1);
}

std::string where(const Sites& s, const LPoint& q) {
  const Vec2 w{s.grid.origin.x + static_cast<double>(q.x) * s.grid.step,
               s.grid.origin.y + static_cast<double>(q.y) * s.grid.step};
  return fmt::format("({}, {})", format_double(w.x), format_double(w.y));
}

bool in_key(std::span<const SiteId> key, SiteId s) { return std::binary_search(key.begin(), key.end(), s); }

/// Vertices or edges per parallel work item.
constexpr std::size_t kGrain = 1024;

/// Tree nodes visited per emptiness test before it turns local.
constexpr int kBudget = 256;

/// The sites of the vertices around v (v's and its neighbours' keys): where a
/// misplaced circle event's missing site is (the one the sweep misjudged
/// beside it).  The emptiness test falls back to these when the tree needs
/// more than kBudget sites.
class Neighbourhood {
 public:
  explicit Neighbourhood(const Diagram& d) : d_(d), offset_(d.vertex_count() + 1, 0) {
    for (const Diagram::Edge& e : d.edges)
      if (e.v0 != Diagram::kNone && e.v1 != Diagram::kNone) {
        ++offset_[e.v0 + 1];
        ++offset_[e.v1 + 1];
      }
    for (std::size_t v = 0; v < d.vertex_count(); ++v) offset_[v + 1] += offset_[v];
    adj_.resize(offset_.back());
    std::vector<std::uint32_t> fill(offset_.begin(), offset_.end() - 1);
    for (const Diagram::Edge& e : d.edges)
      if (e.v0 != Diagram::kNone && e.v1 != Diagram::kNone) {
        adj_[fill[e.v0]++] = e.v1;
        adj_[fill[e.v1]++] = e.v0;
      }
  }
  /// Whether a site of v's neighbourhood is nearer to own.q than own's
  /// sites beyond rounding.
  bool nearer(const Sites& sites, std::uint32_t v, const Own& own) const {
    for (std::uint32_t k = offset_[v]; k < offset_[v + 1]; ++k)
      for (SiteId s : d_.sites_of(adj_[k])) {
        const SiteShape sh = site_shape(sites, s);
        const LD ds = site_distance(sh, own.q);
        if (ds < own.reach() && beyond_rounding(own, sh, ds * ds)) return true;
      }
    return false;
  }

 private:
  const Diagram& d_;
  std::vector<std::uint32_t> offset_, adj_;
};

}  // namespace

/// What is wrong with vertex v of the diagram, or "": its sites meet at one
/// point (four or more, exactly), the canonical routine places it (into
/// `place`), and no site is nearer, beyond rounding or, for a near tie,
/// exactly.
std::string check_vertex(const Sites& sites, const SiteTree& tree, const Neighbourhood& around, const Diagram& d,
                         std::uint32_t v, NodeSolution& place, NodeSolution& at) {
  const auto key = d.sites_of(v);
  const Vec2& hint = d.vertex_hint[v];
  if (key.size() > 3 && one_point_of_key(sites, key, hint) == KeyPoint::none)
    return fmt::format("the {} sites of the vertex near {} do not meet at one point: two vertices merged", key.size(),
                       where(sites, LPoint{hint.x, hint.y}));
  if (!solve_node(sites, key, hint, place, &at))
    return fmt::format("no circle touches the sites of the vertex near ({}, {}) (grid units)", format_double(hint.x),
                       format_double(hint.y));
  // The sites' distances are tested where the solve put the vertex, before
  // the rounding step moved it (in a world whose doubles are as coarse as
  // its steps, by up to a 64th of its radius: placed fuzz seed 605 scene
  // 352, an edge whose midpoint was half a step nearer one of its sites).
  Own own;
  own.q = at.q;
  for (SiteId s : key) own.add(site_shape(sites, s));
  Ties ties;
  const LD reach = own.reach(), reach2 = reach * reach;
  const auto beyond = [&](const SiteShape& s, SiteId id, LD e2) {
    if (in_key(key, id)) return false;  // the vertex's own sites, inside the band by definition
    if (e2 < reach2 && beyond_rounding(own, s, e2)) return true;
    if (own.ties(s, e2, key, sites)) ties.add(id);
    return false;
  };
  const auto a = tree.nearer(own.q, own.band(), kBudget, beyond);
  if (a == SiteTree::Answer::yes || (a == SiteTree::Answer::unknown && around.nearer(sites, v, own)))
    return "the circle of the vertex at " + where(sites, place.q) + " holds another site";
  if (ties.n > 0 && ties.nearer(sites, key, hint))
    return "the circle of the vertex at " + where(sites, place.q) +
           " holds another site by less than long double resolves (decided exactly)";
  return {};
}

std::string validate_diagram(const TileInput& input, const Diagram& d, std::vector<NodeSolution>* placed) {
  const Sites& sites = *input.sites;
  const SiteTree tree(input);
  const Neighbourhood around(d);
  const std::size_t nv = d.vertex_count(), ne = d.edges.size();
  std::vector<NodeSolution> place(nv);  // as solve_node places them
  // Where the solve put the vertices that its rounding step then moved (few
  // but where the doubles are as coarse as the steps), by vertex: the edge
  // tests are made there too.  A full second array would add a third to a
  // single tile's peak (city 50k at --tile 0: 350 MB to 420 MB).
  struct Moved {
    std::uint32_t v;
    LPoint q;
  };
  tbb::enumerable_thread_specific<std::vector<Moved>> moved_by_thread;
  // The first failing element (vertices, then edges) and what failed: the
  // same answer whatever the schedule.
  std::vector<std::string> problem(nv + ne);
  std::atomic<std::size_t> first{nv + ne};
  auto fail = [&](std::size_t k, std::string what) {
    problem[k] = std::move(what);
    std::size_t cur = first.load();
    while (k < cur && !first.compare_exchange_weak(cur, k)) {
    }
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, kGrain), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<Moved>& moved = moved_by_thread.local();
    for (std::size_t v = r.begin(); v != r.end(); ++v) {
      NodeSolution at;
      if (std::string why = check_vertex(sites, tree, around, d, static_cast<std::uint32_t>(v), place[v], at);
          !why.empty())
        fail(v, std::move(why));
      else if (at.q.x != place[v].q.x || at.q.y != place[v].q.y)
        moved.push_back({static_cast<std::uint32_t>(v), at.q});
    }
  });
  if (first.load() < nv) return problem[first.load()];
  std::vector<Moved> moved;
  for (const std::vector<Moved>& part : moved_by_thread) moved.insert(moved.end(), part.begin(), part.end());
  std::sort(moved.begin(), moved.end(), [](const Moved& x, const Moved& y) { return x.v < y.v; });
  auto at = [&](std::uint32_t v) {
    const auto it =
        std::lower_bound(moved.begin(), moved.end(), v, [](const Moved& x, std::uint32_t w) { return x.v < w; });
    return it != moved.end() && it->v == v ? it->q : place[v].q;
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ne, kGrain), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Diagram::Edge& e = d.edges[i];
      const std::size_t k = nv + i;
      for (std::uint32_t v : {e.v0, e.v1})
        if (v != Diagram::kNone && (!in_key(d.sites_of(v), e.a) || !in_key(d.sites_of(v), e.b))) {
          fail(k,
               "an edge ends at the vertex at " + where(sites, place[v].q) + " without that vertex touching its sites");
          break;
        }
      if (!problem[k].empty() || e.secondary) continue;
      const SiteShape a = site_shape(sites, e.a), b = site_shape(sites, e.b);
      LPoint m;
      if (e.v0 != Diagram::kNone && e.v1 != Diagram::kNone) {
        m = piece_midpoint(a, b, at(e.v0), at(e.v1));
      } else {
        Bisector c;
        EdgeRay rays[2];
        if (infinite_edge_rays(sites, d, place, e, c, rays) == 0) {
          fail(k, "an infinite edge whose bisector is not a line");
          continue;
        }
        const std::uint32_t v = e.v0 != Diagram::kNone ? e.v0 : e.v1;
        if (v != Diagram::kNone) rays[0].from = at(v);  // the ray of the line from the vertex as solved
        m = ray_point(c, rays[0], v != Diagram::kNone ? place[v].r + 1 : 1);
      }
      Own own;
      own.q = m;
      own.add(a);
      own.add(b);
      const LD da = own.dist[0], db = own.dist[1];
      const std::uint32_t end = e.v0 != Diagram::kNone ? e.v0 : e.v1;
      TieList ties;
      const LD reach = own.reach(), reach2 = reach * reach;
      const SiteId pair[2] = {std::min(e.a, e.b), std::max(e.a, e.b)};
      const auto beyond = [&](const SiteShape& s, SiteId id, LD e2) {
        if (id == e.a || id == e.b) return false;
        if (e2 < reach2 && beyond_rounding(own, s, e2)) return true;
        if (own.ties(s, e2, pair, sites)) ties.add(id);
        return false;
      };
      const auto near = tree.nearer(m, own.band(), kBudget, beyond);
      if (std::fabs(da - db) > slack(da) || near == SiteTree::Answer::yes ||
          (near == SiteTree::Answer::unknown && end != Diagram::kNone && around.nearer(sites, end, own)))
        fail(k, "a site is nearer to the edge at " + where(sites, m) + " than the edge's own two");
      else if (ties.n > 0 && e.v0 != Diagram::kNone && e.v1 != Diagram::kNone &&
               interior(at(e.v0), at(e.v1), std::max(place[e.v0].r, place[e.v1].r)) &&
               nearer_on_bisector(sites, e.a, e.b, m, ties))
        fail(k, "a site is nearer to the edge at " + where(sites, m) +
                    " than the edge's own two by less than long double resolves (decided at 256 bits)");
    }
  });
  if (first.load() < nv + ne) return problem[first.load()];
  if (placed) *placed = std::move(place);
  return "";
}

Status ValidatingBackend::build(const TileInput& input, Diagram& out) const {
  TECM_RETURN_IF_ERROR(primary_.build(input, out));
  ++calls_;
  std::string why = validate_diagram(input, out, &out.vertex_place);
  if (why.empty()) return {};
  if (!exact_) {  // the primary is the exact one: kept, and counted
    ++undecided_;
    return {};
  }
  ++recomputed_;
  Diagram exact;
  TECM_RETURN_IF_ERROR(exact_->build(input, exact));
  exact.fallback = true;
  exact.fallback_reason = (out.fallback ? out.fallback_reason + "; then " : std::string()) +
                          std::string(primary_.name()) + "'s diagram failed validation (" + why + "): recomputed by " +
                          std::string(exact_->name());
  // The exact backend's predicates are exact; where its diagram fails too,
  // the long double test is what cannot decide (a near tie), and it is kept.
  if (std::string again = validate_diagram(input, exact, &exact.vertex_place); !again.empty()) {
    ++undecided_;
    exact.fallback_reason += ", whose diagram the long double test cannot confirm either (" + again + ")";
  }
  out = std::move(exact);
  return {};
}

}  // namespace tecm
