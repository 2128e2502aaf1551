#include "tiled_ecm/backends/gpu/assemble.h"

#include <fmt/format.h>
#include <limits>
#include <string>

namespace tecm::gpu_parts {
namespace {

/// Up to four distinct site ids (plus one: 0 is "none") of a 2x2 pixel block.
struct Key4 {
  std::array<std::uint32_t, 4> v;
  bool operator==(const Key4&) const = default;
};
struct Key4Hash {
  std::size_t operator()(const Key4& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::uint32_t x : k.v) h = (h ^ x) * 1099511628211ull;
    return static_cast<std::size_t>(h);
  }
};
/// Candidate blocks and a pixel of each.
using Blocks = std::unordered_map<Key4, std::pair<int, int>, Key4Hash>;

/// 2. Candidates: 2x2 blocks of three or more sites.
Blocks candidates(const Raster& r, const std::vector<std::uint32_t>& ids) {
  Blocks blocks;
  const int W = r.width, H = r.height;
  for (int j = 0; j + 1 < H; ++j) {
    const std::uint32_t* row0 = ids.data() + static_cast<std::size_t>(j) * W;
    const std::uint32_t* row1 = row0 + W;
    for (int i = 0; i + 1 < W; ++i) {
      std::uint32_t a = row0[i], b = row0[i + 1], c = row1[i], d = row1[i + 1];
      if (a == b && c == d && a == c) continue;
      if (a == 0 || b == 0 || c == 0 || d == 0) continue;  // not drawn: left to completion
      std::array<std::uint32_t, 4> v{a, b, c, d};
      std::sort(v.begin(), v.end());
      const auto end = std::unique(v.begin(), v.end());
      const int n = static_cast<int>(end - v.begin());
      if (n < 3) continue;
      for (auto it = end; it != v.end(); ++it) *it = 0;
      blocks.try_emplace(Key4{v}, i + 1, j + 1);
    }
  }
  return blocks;
}

/// 3-4. Vertices from the candidates, their stars paired along the
/// bisectors into edges, missing vertices completed by search, and every
/// edge proven.  Any failure leaves `why` set.
class Assembler {
 public:
  Assembler(const TileInput& in, const TileSites& t, SiteGrid& grid, const Raster& r, GpuCounters& counters,
            Unproven& why)
      : s_(*in.sites), t_(t), grid_(grid), r_(r), counters_(counters), why_(why), val_(t, grid),
        tile_span_(static_cast<LD>(std::max(t.x1 - t.x0, t.y1 - t.y0)) + 1) {}

  bool vertices(const Blocks& blocks);
  bool edges(std::vector<Diagram::Edge>& edges);
  void output(std::vector<Diagram::Edge>&& edges, Diagram& out) const;

 private:
  struct Group {
    Curve curve;
    std::vector<std::pair<LD, std::uint32_t>> ends;  // (t, half-edge)
  };
  struct GroupKey {
    SiteId a, b;
    std::uint8_t sides;
    bool operator==(const GroupKey&) const = default;
  };
  struct GroupKeyHash {
    std::size_t operator()(const GroupKey& k) const {
      return static_cast<std::size_t>((std::uint64_t{k.a} * 0x9e3779b97f4a7c15ull) ^ (std::uint64_t{k.b} << 2) ^
                                      k.sides);
    }
  };

  std::uint32_t add_vertex(Vertex&& v);
  bool add_stars();
  bool ray_is_clear(const HalfEdge& he, const Curve& c, int sg) const;
  int complete(const HalfEdge& he, const Curve& c, int sg, LD t_from);
  LD box_distance(const SiteShape& sh, const LPoint& lo, const LPoint& hi) const;
  bool edge_ok(const Diagram::Edge& e);
  bool finish(const HalfEdge& he, const Curve& c, int sg, LD from);
  bool pair_group(Group& g, std::vector<Diagram::Edge>& edges, std::vector<std::uint32_t>& edge_start);

  const Sites& s_;
  const TileSites& t_;
  SiteGrid& grid_;
  const Raster& r_;
  GpuCounters& counters_;
  Unproven& why_;
  Validator val_;
  const LD tile_span_;
  NodeSolution sols_[16];
  std::vector<Vertex> verts_;
  std::unordered_map<std::string, std::vector<std::uint32_t>> by_key_;
  // Half-edges of the stars, with their direction's sign along their curve,
  // parameter there and group (curve).
  std::vector<HalfEdge> halves_;
  std::vector<int> half_sign_;
  std::vector<LD> half_t_;
  std::vector<std::uint32_t> half_group_;
  std::unordered_map<GroupKey, std::uint32_t, GroupKeyHash> group_of_;
  std::vector<Group> groups_;
  std::uint32_t starred_ = 0;
  // The pairing passes: completions so far and their cap, and whether the
  // current pass completed an end (pending) and found a new vertex (grew).
  std::size_t completions_ = 0, max_completions_ = 0;
  bool pending_ = false, grew_ = false;
};

/// Adds v unless it is there (same key, within the collapse distance).
std::uint32_t Assembler::add_vertex(Vertex&& v) {
  auto& list = by_key_[std::string(reinterpret_cast<const char*>(v.key.data()), v.key.size() * sizeof(SiteId))];
  for (std::uint32_t i : list) {
    const LD dx = verts_[i].at.q.x - v.at.q.x, dy = verts_[i].at.q.y - v.at.q.y;
    if (dx * dx + dy * dy <= 1e-14L) return i;
  }
  list.push_back(static_cast<std::uint32_t>(verts_.size()));
  verts_.push_back(std::move(v));
  return static_cast<std::uint32_t>(verts_.size() - 1);
}

bool Assembler::vertices(const Blocks& blocks) {
  const LD near = 4 * r_.step * std::numbers::sqrt2_v<LD> + 1e-9L;
  for (const auto& [k4, pix] : blocks) {
    std::vector<SiteId> sset;
    for (std::uint32_t x : k4.v)
      if (x) sset.push_back(x - 1);
    const LPoint hint = r_.grid(pix.first, pix.second);
    const std::size_t n = sset.size();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        for (std::size_t k = j + 1; k < n; ++k) {
          const SiteId tri[3] = {sset[i], sset[j], sset[k]};
          // The circle the pixel's hint picks first; every circle only when
          // that one is not near the block.
          int m = 0;
          if (solve_node(s_, tri, {static_cast<double>(hint.x), static_cast<double>(hint.y)}, sols_[0]) &&
              std::hypot(sols_[0].q.x - hint.x, sols_[0].q.y - hint.y) <= near && touches_inside(s_, tri, sols_[0].q))
            m = 1;
          else
            m = std::min(16, solve_node_all(s_, tri, sols_, 16));
          for (int q = 0; q < m; ++q) {
            if (std::hypot(sols_[q].q.x - hint.x, sols_[q].q.y - hint.y) > near) continue;
            Vertex v;
            if (val_.vertex(sols_[q], v, why_)) add_vertex(std::move(v));
            if (why_) return false;
          }
        }
  }
  if (verts_.empty()) {
    why_.reason = "no Voronoi vertex in the pixels";
    return false;
  }
  return true;
}

/// The stars of the vertices not starred yet, each half-edge filed under its
/// curve.
bool Assembler::add_stars() {
  for (; starred_ < verts_.size(); ++starred_) {
    const std::size_t first = halves_.size();
    if (!val_.star(starred_, verts_[starred_], halves_, why_)) return false;
    for (std::size_t h = first; h < halves_.size(); ++h) {
      const HalfEdge& he = halves_[h];
      const LPoint q = verts_[he.v].at.q;
      const LPoint on = verts_[he.v].at.r == 0 ? LPoint{q.x + he.dir.x, q.y + he.dir.y} : q;
      Curve c{make_bisector(s_, he.a, he.b, on)};
      if (c.c.kind == Bisector::Kind::none) {
        why_.reason = fmt::format("no bisector for two sites of the vertex near ({:.6g}, {:.6g})", q.x, q.y);
        return false;
      }
      const int sg = c.sign(he.dir);
      if (sg == 0) {
        why_.reason = fmt::format("an edge across its own bisector at ({:.6g}, {:.6g})", q.x, q.y);
        return false;
      }
      auto [it, fresh] =
          group_of_.try_emplace(GroupKey{he.a, he.b, c.c.sides}, static_cast<std::uint32_t>(groups_.size()));
      if (fresh) groups_.push_back({c, {}});
      const LD tt = bisector_param(groups_[it->second].curve.c, q);
      groups_[it->second].ends.push_back({tt, static_cast<std::uint32_t>(h)});
      half_sign_.push_back(sg);
      half_t_.push_back(tt);
      half_group_.push_back(it->second);
    }
  }
  return true;
}

/// Whether the ray of `he` along c (direction sg) meets no site: exact, for
/// the line of two points or the perpendicular at a segment's endpoint.
bool Assembler::ray_is_clear(const HalfEdge& he, const Curve& c, int sg) const {
  if (c.c.kind != Bisector::Kind::line) return false;
  const bool pp = is_point_pair(he.a, he.b);
  const bool sec = is_secondary(s_, he.a, he.b);
  if (!pp && !sec) return false;
  // The half-plane the disks grow into: beyond the line of the two points
  // (or of the segment), on the ray's side.
  IPoint base, along;
  if (pp) {
    base = s_.points[site_index(he.a)];
    const IPoint b = s_.points[site_index(he.b)];
    along = {b.x - base.x, b.y - base.y};
  } else {
    const SiteId seg = is_segment_site(he.a) ? he.a : he.b, pt = is_segment_site(he.a) ? he.b : he.a;
    const SiteSegment& sgm = s_.segments[site_index(seg)];
    base = s_.points[site_index(pt)];
    const IPoint o = s_.points[sgm.a == site_index(pt) ? sgm.b : sgm.a];
    along = {o.x - base.x, o.y - base.y};
  }
  const LD rx = sg * c.c.d.x, ry = sg * c.c.d.y;
  const LD ray_side = static_cast<LD>(along.x) * ry - static_cast<LD>(along.y) * rx;
  const int want = ray_side > 0 ? 1 : -1;
  for (const IPoint& p : t_.points) {
    const Int128 cr = Int128{along.x} * (p.y - base.y) - Int128{along.y} * (p.x - base.x);
    if ((cr > 0 ? 1 : (cr < 0 ? -1 : 0)) == want) return false;
  }
  return true;
}

/// The next vertex along the curve of `he` from its vertex, direction sg:
/// the first circle ahead through the edge's two sites and a third, among
/// the sites of a box around the start; the box grows until it holds the
/// swept region of the piece up to that circle (every site that could touch
/// the piece earlier is within its largest radius of it).  0: failed (why_
/// says so), 1: a new vertex, 2: one already there.
int Assembler::complete(const HalfEdge& he, const Curve& c, int sg, LD t_from) {
  ++counters_.completions;
  LD best = std::numeric_limits<LD>::infinity();
  NodeSolution found;
  const LD eps = 1e-12L * (1 + std::fabs(t_from));
  const NodeSolution from = verts_[he.v].at;
  LD grow = 8 * r_.step + 1;
  std::vector<std::uint32_t> cands;
  for (;;) {
    const LD half = from.r + grow;
    const LD bx0 = from.q.x - half, by0 = from.q.y - half, bx1 = from.q.x + half, by1 = from.q.y + half;
    const bool everything = bx0 <= static_cast<LD>(t_.x0) && by0 <= static_cast<LD>(t_.y0) &&
                            bx1 >= static_cast<LD>(t_.x1) && by1 >= static_cast<LD>(t_.y1);
    cands.clear();
    grid_.query(bx0, by0, bx1, by1, [&](std::uint32_t k) { cands.push_back(k); });
    best = std::numeric_limits<LD>::infinity();
    for (std::uint32_t k : cands) {
      const SiteId cid = t_.ids[k];
      if (cid == he.a || cid == he.b) continue;
      SiteId tri[3] = {he.a, he.b, cid};
      std::sort(tri, tri + 3);
      const int m = std::min(16, solve_node_all(s_, tri, sols_, 16));
      for (int q = 0; q < m; ++q) {
        if (!touches_inside(s_, tri, sols_[q].q)) continue;
        if (sols_[q].r > 0 && c.c.kind == Bisector::Kind::line && is_segment_site(he.a) && is_segment_site(he.b)) {
          const Bisector other = make_bisector(s_, he.a, he.b, sols_[q].q);
          if (other.sides != c.c.sides) continue;
        }
        const LD tt = bisector_param(c.c, sols_[q].q);
        const LD ahead = sg * (tt - t_from);
        if (ahead > eps && ahead < best) {
          best = ahead;
          found = sols_[q];
        }
      }
    }
    if (everything) break;
    if (!std::isfinite(best)) {
      grow *= 4;
      continue;
    }
    // The swept region up to `found`: the piece's box grown by the larger radius.
    LPoint lo, hi;
    c.piece_box(t_from, bisector_param(c.c, found.q), std::max(from.r, found.r) * (1 + 1e-12L) + 1e-6L, lo, hi);
    if (lo.x >= bx0 && lo.y >= by0 && hi.x <= bx1 && hi.y <= by1) break;
    const LD need = std::max({bx0 - lo.x, by0 - lo.y, hi.x - bx1, hi.y - by1});
    grow += std::max(need, grow) + 1;
    if (grow > 4 * tile_span_ + half) grow = 4 * tile_span_ + half;
  }
  const std::string beyond = fmt::format("({:.6g}, {:.6g})", from.q.x, from.q.y);
  if (!std::isfinite(best)) {
    why_.reason = "an edge of the vertex near " + beyond + " has no end";
    return 0;
  }
  Vertex v;
  if (!val_.vertex(found, v, why_)) {
    if (!why_) why_.reason = "the vertex found beyond " + beyond + " is not empty";
    return 0;
  }
  if (!std::binary_search(v.key.begin(), v.key.end(), he.a) || !std::binary_search(v.key.begin(), v.key.end(), he.b)) {
    why_.reason = "the vertex found beyond " + beyond + " does not end its edge";
    return 0;
  }
  const std::size_t before = verts_.size();
  add_vertex(std::move(v));
  return verts_.size() == before ? 2 : 1;
}

/// A lower bound of a site's distance to the box [lo, hi]: a site farther
/// than the piece's largest radius from its box never comes as near as the
/// piece's own two (cheap; most of a query's sites).
LD Assembler::box_distance(const SiteShape& sh, const LPoint& lo, const LPoint& hi) const {
  auto point_box = [&](LD x, LD y) {
    const LD dx = std::max<LD>({lo.x - x, 0, x - hi.x}), dy = std::max<LD>({lo.y - y, 0, y - hi.y});
    return std::hypot(dx, dy);
  };
  LD d = std::min(point_box(static_cast<LD>(sh.p.x), static_cast<LD>(sh.p.y)),
                  point_box(static_cast<LD>(sh.q.x), static_cast<LD>(sh.q.y)));
  if (!sh.segment || d == 0) return d;
  const LPoint corners[4] = {{lo.x, lo.y}, {hi.x, lo.y}, {lo.x, hi.y}, {hi.x, hi.y}};
  for (const LPoint& c4 : corners) d = std::min(d, site_distance(sh, c4));
  // A segment crossing the box without an end or a corner near it.
  const LPoint centre{(lo.x + hi.x) / 2, (lo.y + hi.y) / 2};
  if (site_distance(sh, centre) <= std::hypot(hi.x - lo.x, hi.y - lo.y) / 2) d = std::min<LD>(d, 0);
  return d;
}

/// Every edge proven: parabolas and lines of two segments site by site
/// (two points, or a segment and its endpoint: by the disk pencil).
bool Assembler::edge_ok(const Diagram::Edge& e) {
  if (e.v0 == Diagram::kNone || e.v1 == Diagram::kNone) return true;
  if (is_point_pair(e.a, e.b) || e.secondary) return true;
  const Vertex& u = verts_[e.v0];
  const Vertex& z = verts_[e.v1];
  const SiteShape sa = site_shape(s_, e.a), sb = site_shape(s_, e.b);
  Curve c{make_bisector(s_, e.a, e.b, piece_midpoint(sa, sb, u.at.q, z.at.q))};
  LD t_u = bisector_param(c.c, u.at.q), t_z = bisector_param(c.c, z.at.q);
  // The piece's box grown by its largest radius (the clearance along these
  // pieces is convex, so largest at an end): every site that could come as
  // near as the two meets it.
  const LD R = std::max(u.at.r, z.at.r) + 1e-9L;
  LPoint lo, hi;
  c.piece_box(t_u, t_z, 0, lo, hi);
  std::vector<std::uint32_t> near_sites;
  grid_.query(lo.x - R, lo.y - R, hi.x + R, hi.y + R, [&](std::uint32_t k) { near_sites.push_back(k); });
  const LPoint pm = c.point((t_u + t_z) / 2);
  const LD eps = 1e-9L * std::fabs(t_z - t_u);
  for (std::uint32_t k : near_sites) {
    const SiteId cid = t_.ids[k];
    if (cid == e.a || cid == e.b) continue;
    const SiteShape& sc = t_.shape[k];
    if (box_distance(sc, lo, hi) > R) continue;
    const bool at_u = std::binary_search(u.key.begin(), u.key.end(), cid);
    const bool at_z = std::binary_search(z.key.begin(), z.key.end(), cid);
    // h(t) = dist(c, x(t)) - r(x(t)) must be positive inside the piece.
    // Its zeros there are circles touching a, b and c centred on the piece:
    // every such circle of the canonical equations (all sides, all roots).
    // With none strictly inside, h keeps the sign of the piece's middle.
    SiteId tri[3] = {e.a, e.b, cid};
    std::sort(tri, tri + 3);
    const int m = std::min(16, solve_node_all(s_, tri, sols_, 16));
    bool ok = true;
    for (int q = 0; q < m && ok; ++q) {
      const Bisector on = make_bisector(s_, e.a, e.b, sols_[q].q);
      if (on.kind != c.c.kind || on.sides != c.c.sides) continue;
      const LD tt = bisector_param(c.c, sols_[q].q);
      const LD from_u = (tt - t_u) * (t_z > t_u ? 1 : -1), from_z = (t_z - tt) * (t_z > t_u ? 1 : -1);
      if (from_u < -eps || from_z < -eps) continue;  // beyond the piece
      if (from_u <= eps && at_u) continue;           // the vertex u itself
      if (from_z <= eps && at_z) continue;           // the vertex z itself
      // A circle on the piece through c: only where c's touch point is
      // inside c (else c's endpoint is the site there, tested on its own).
      if (!touches_inside(s_, tri, sols_[q].q)) continue;
      ok = false;
    }
    // The sign at the middle; a segment whose touch point there is its end
    // is its endpoint there, and the endpoint is tested on its own.
    const bool clamped = sc.segment && beyond_ends(sc, pm) >= 0;
    if (ok && !clamped) {
      const LD h = site_distance(sc, pm) - site_distance(sa, pm);
      const LD mag = std::fabs(pm.x) + std::fabs(pm.y);
      if (!(h > edge_margin(std::max(u.at.r, z.at.r), mag))) ok = false;
    }
    if (!ok) {
      why_.reason = fmt::format("a site comes near the edge between ({:.6g}, {:.6g}) and ({:.6g}, {:.6g})", u.at.q.x,
                                u.at.q.y, z.at.q.x, z.at.q.y);
      return false;
    }
  }
  return true;
}

/// Completes an end without a partner (at most max_completions_ in all).
bool Assembler::finish(const HalfEdge& he, const Curve& c, int sg, LD from) {
  pending_ = true;
  if (++completions_ > max_completions_) {
    why_.reason =
        fmt::format("more than {} vertices missing from the pixels (features below the resolution)", max_completions_);
    return false;
  }
  const int got = complete(he, c, sg, from);
  if (got == 0) return false;
  grew_ = grew_ || got == 1;
  return true;
}

/// Pairs the ends on one curve in parameter order: a start and the next end
/// are an edge; a lone start or end is a ray when nothing can stop it, else
/// a vertex between is missing and is completed.
bool Assembler::pair_group(Group& g, std::vector<Diagram::Edge>& edges, std::vector<std::uint32_t>& edge_start) {
  std::sort(g.ends.begin(), g.ends.end(), [&](const auto& x, const auto& y) {
    if (x.first != y.first) return x.first < y.first;
    return half_sign_[x.second] < half_sign_[y.second];  // an edge ends before the next begins
  });
  std::uint32_t open = ~0u;
  const std::size_t n = g.ends.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t h = g.ends[i].second;
    const HalfEdge& he = halves_[h];
    const int sg = half_sign_[h];
    const bool secondary = is_secondary(s_, he.a, he.b);
    if (sg > 0) {
      // Two starts in a row: a vertex between them is missing.
      if (open != ~0u && !finish(halves_[open], g.curve, 1, half_t_[open])) return false;
      open = h;
      if (i + 1 == n) {  // the last start: a ray, or a vertex beyond
        if (ray_is_clear(he, g.curve, 1)) edges.push_back({he.a, he.b, he.v, Diagram::kNone, secondary});
        else if (!finish(he, g.curve, 1, half_t_[h])) return false;
        open = ~0u;
      }
    } else if (open != ~0u) {
      edges.push_back({he.a, he.b, halves_[open].v, he.v, secondary});
      edge_start.resize(edges.size(), ~0u);
      edge_start.back() = open;
      open = ~0u;
    } else if (i == 0 && ray_is_clear(he, g.curve, -1)) {
      edges.push_back({he.a, he.b, Diagram::kNone, he.v, secondary});
    } else if (!finish(he, g.curve, -1, half_t_[h])) {
      return false;
    }
  }
  return true;
}

/// Edges: stars paired along their curves; ends without a partner are rays
/// or are completed by search.  Each pass pairs every group and completes
/// every end without a partner; passes repeat until all ends pair (or a pass
/// finds nothing new).
bool Assembler::edges(std::vector<Diagram::Edge>& edges) {
  if (!add_stars()) return false;
  max_completions_ = std::max<std::size_t>(1024, verts_.size());
  std::vector<std::uint32_t> edge_start;  // the half-edge a finite edge was paired from
  for (;;) {
    if (!add_stars()) return false;
    edges.clear();
    edge_start.clear();
    pending_ = grew_ = false;
    for (Group& g : groups_)
      if (!pair_group(g, edges, edge_start)) return false;
    if (!pending_) {
      // A site nearer than the two of an edge somewhere along it: vertices
      // between its ends are missing; complete from its start.
      edge_start.resize(edges.size(), ~0u);
      for (std::size_t i = 0; i < edges.size(); ++i) {
        if (edge_ok(edges[i])) continue;
        const std::uint32_t h = edge_start[i];
        if (h == ~0u) return false;
        why_ = {};
        if (!finish(halves_[h], groups_[half_group_[h]].curve, half_sign_[h], half_t_[h])) return false;
      }
    }
    if (!pending_) return true;
    if (!grew_) {
      why_.reason = fmt::format("edges that do not pair up along their bisectors ({} completions)", completions_);
      return false;
    }
  }
}

void Assembler::output(std::vector<Diagram::Edge>&& edges, Diagram& out) const {
  Diagram d;
  d.vertex_offset.reserve(verts_.size() + 1);
  for (const Vertex& v : verts_) {
    d.vertex_sites.insert(d.vertex_sites.end(), v.key.begin(), v.key.end());
    d.vertex_offset.push_back(static_cast<std::uint32_t>(d.vertex_sites.size()));
    d.vertex_hint.push_back({static_cast<double>(v.hint.x), static_cast<double>(v.hint.y)});
  }
  d.edges = std::move(edges);
  out = std::move(d);
}

}  // namespace

bool assemble_diagram(const TileInput& in, const TileSites& t, SiteGrid& grid, const Raster& r,
                      const std::vector<std::uint32_t>& ids, GpuCounters& counters, Diagram& out, Unproven& why) {
  auto t0 = Clock::now();
  const Blocks blocks = candidates(r, ids);
  counters.candidates += blocks.size();
  counters.nanos[2] += nanos_since(t0);
  t0 = Clock::now();
  struct Done {  // validation's seconds, however it ends
    GpuCounters& c;
    Clock::time_point t0;
    ~Done() { c.nanos[3] += nanos_since(t0); }
  } done{counters, t0};
  Assembler a(in, t, grid, r, counters, why);
  std::vector<Diagram::Edge> edges;
  if (!a.vertices(blocks) || !a.edges(edges)) return false;
  a.output(std::move(edges), out);
  return true;
}

}  // namespace tecm::gpu_parts
