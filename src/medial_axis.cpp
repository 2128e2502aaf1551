#include "src/medial_axis.h"

#include <algorithm>
#include <array>
#include <map>
#include <cmath>
#include <numeric>

#include "src/node_geometry.h"

namespace tecm {
namespace {

using LD = long double;

/// Collapse threshold for zero-length edges, in grid units.  Nodes are exact
/// to about 1e-10 grid units; distinct nodes of integer sites below 2^31 lie
/// much further apart than 1e-7 in all but pathological near-degenerate input.
constexpr LD kCollapse = 1e-7L;

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

/// The free sectors around each point site (DESIGN.md §1: F is left of every
/// boundary segment, on both sides of a wall).
class FreeSides {
 public:
  explicit FreeSides(const Sites& s) : sites_(s), rays_(s.points.size()) {
    for (std::uint32_t j = 0; j < s.segments.size(); ++j) {
      const SiteSegment& seg = s.segments[j];
      rays_[seg.a].push_back({angle(seg.a, seg.b), j, true});
      rays_[seg.b].push_back({angle(seg.b, seg.a), j, false});
    }
    for (auto& r : rays_) std::sort(r.begin(), r.end(), [](const Ray& x, const Ray& y) { return x.angle < y.angle; });
  }

  /// The cluster of free sectors around point `pt` that contains the direction
  /// to m: sectors separated only by thin walls form one cluster (so the dead
  /// ends of walls meeting at a point join there), sectors separated by an
  /// obstacle do not (two rooms touching at a corner stay apart).
  std::uint32_t cluster_at(std::uint32_t pt, const LPoint& m) const {
    const auto& rays = rays_[pt];
    if (rays.empty()) return 0;
    const IPoint p = sites_.points[pt];
    const LD theta = std::atan2(m.y - p.y, m.x - p.x);
    auto it = std::upper_bound(rays.begin(), rays.end(), theta, [](LD t, const Ray& r) { return t < r.angle; });
    std::size_t k = it == rays.begin() ? rays.size() - 1 : static_cast<std::size_t>(it - rays.begin()) - 1;
    // Walk clockwise to the ray that opens this cluster: the first obstacle edge.
    for (std::size_t steps = 0; steps < rays.size(); ++steps) {
      if (sites_.segments[rays[k].segment].side != SegmentSide::both) return static_cast<std::uint32_t>(k);
      k = k == 0 ? rays.size() - 1 : k - 1;
    }
    return 0;  // only thin walls meet here: one cluster
  }

  /// Whether m, whose nearest site is `site`, lies in F.
  bool free_at(SiteId site, const LPoint& m) const {
    if (is_segment_site(site)) {
      const SiteSegment& seg = sites_.segments[site_index(site)];
      if (seg.side == SegmentSide::both) return true;
      const IPoint a = sites_.points[seg.a], b = sites_.points[seg.b];
      const LD cross = static_cast<LD>(b.x - a.x) * (m.y - a.y) - static_cast<LD>(b.y - a.y) * (m.x - a.x);
      return cross > 0;
    }
    const auto& rays = rays_[site_index(site)];
    if (rays.empty()) return true;  // an isolated point
    const IPoint p = sites_.points[site_index(site)];
    const LD theta = std::atan2(m.y - p.y, m.x - p.x);
    // The ray just clockwise of the direction to m bounds m's sector from below.
    auto it = std::upper_bound(rays.begin(), rays.end(), theta, [](LD t, const Ray& r) { return t < r.angle; });
    const Ray& cw = it == rays.begin() ? rays.back() : *(it - 1);
    if (sites_.segments[cw.segment].side == SegmentSide::both) return true;
    return cw.outward;
  }

 private:
  struct Ray {
    LD angle;
    std::uint32_t segment;
    bool outward;  // the segment starts at this point
  };
  LD angle(std::uint32_t from, std::uint32_t to) const {
    const IPoint a = sites_.points[from], b = sites_.points[to];
    return std::atan2(static_cast<LD>(b.y - a.y), static_cast<LD>(b.x - a.x));
  }
  const Sites& sites_;
  std::vector<std::vector<Ray>> rays_;
};

/// A node of MA(F) after collapsing: its sites and canonical position.
struct Node {
  std::vector<SiteId> key;
  LPoint q;
  std::vector<std::uint32_t> pieces;  // incident pieces
};

struct PieceRec {
  std::uint32_t n0, n1;  // node indices
  SiteId a, b;
};

bool key_less(const Node& x, const Node& y) {
  if (x.key != y.key) return x.key < y.key;
  if (x.q.x != y.q.x) return x.q.x < y.q.x;
  return x.q.y < y.q.y;
}

double to_world(LD v, double origin, double step) { return static_cast<double>(static_cast<LD>(origin) + static_cast<LD>(step) * v); }

}  // namespace

Status build_ecm(const Sites& sites, const Diagram& d, Ecm& out, MedialAxisStats* stats) {
  MedialAxisStats st;
  st.diagram_vertices = d.vertex_count();
  st.diagram_edges = d.edges.size();
  const FreeSides free_sides(sites);

  // 1-2. Edges of MA(F), with their vertices placed canonically.
  std::vector<NodeSolution> place(d.vertex_count());
  std::vector<char> placed(d.vertex_count(), 0);
  auto node_of = [&](std::uint32_t v) -> Status {
    if (placed[v]) return {};
    if (!solve_node(sites, d.sites_of(v), d.vertex_hint[v], place[v]))
      return Status::internal("cannot place the Voronoi vertex near (" + std::to_string(d.vertex_hint[v].x) + ", " +
                              std::to_string(d.vertex_hint[v].y) + ") from its " +
                              std::to_string(d.sites_of(v).size()) + " sites");
    placed[v] = 1;
    return {};
  };
  std::vector<std::uint32_t> kept;
  for (std::uint32_t i = 0; i < d.edges.size(); ++i) {
    const Diagram::Edge& e = d.edges[i];
    if (e.secondary || e.v0 == Diagram::kNone || e.v1 == Diagram::kNone) continue;
    TECM_RETURN_IF_ERROR(node_of(e.v0));
    TECM_RETURN_IF_ERROR(node_of(e.v1));
    const SiteShape a = site_shape(sites, e.a), b = site_shape(sites, e.b);
    const LPoint m = piece_midpoint(a, b, place[e.v0].q, place[e.v1].q);
    if (free_sides.free_at(e.a, m)) kept.push_back(i);
  }
  st.kept_edges = kept.size();

  // Ends of kept edges.  A node of clearance 0 sits on a point site p (a
  // corner of F); its edges there are grouped by the cluster of free sectors
  // they leave p through, so that free regions touching only at p stay apart
  // whichever way the backend grouped its vertices.
  const std::uint32_t nv = static_cast<std::uint32_t>(d.vertex_count());
  std::vector<std::vector<SiteId>> extra_keys;
  std::vector<LPoint> extra_place;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> corners;
  std::vector<std::array<std::uint32_t, 2>> ends(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const Diagram::Edge& e = d.edges[kept[k]];
    const SiteShape a = site_shape(sites, e.a), b = site_shape(sites, e.b);
    const LPoint m = piece_midpoint(a, b, place[e.v0].q, place[e.v1].q);
    for (int side = 0; side < 2; ++side) {
      const std::uint32_t v = side == 0 ? e.v0 : e.v1;
      ends[k][side] = v;
      if (place[v].r != 0) continue;
      // The point site there: a point of the key, or an endpoint of its segments.
      std::uint32_t pt = Diagram::kNone;
      for (SiteId id : d.sites_of(v)) {
        const std::uint32_t cands[2] = {is_segment_site(id) ? sites.segments[site_index(id)].a : site_index(id),
                                        is_segment_site(id) ? sites.segments[site_index(id)].b : site_index(id)};
        for (std::uint32_t c : cands) {
          const IPoint q = sites.points[c];
          if (static_cast<LD>(q.x) == place[v].q.x && static_cast<LD>(q.y) == place[v].q.y) pt = c;
        }
      }
      if (pt == Diagram::kNone) continue;
      const auto key = std::make_pair(pt, free_sides.cluster_at(pt, m));
      auto [it, fresh] = corners.try_emplace(key, nv + static_cast<std::uint32_t>(extra_keys.size()));
      if (fresh) {
        extra_keys.push_back({point_site(pt)});
        extra_place.push_back(place[v].q);
      }
      auto& sk = extra_keys[it->second - nv];
      sk.push_back(e.a);
      sk.push_back(e.b);
      ends[k][side] = it->second;
    }
  }
  const std::uint32_t total = nv + static_cast<std::uint32_t>(extra_keys.size());
  auto position = [&](std::uint32_t v) { return v < nv ? place[v].q : extra_place[v - nv]; };

  // 3. Collapse zero-length edges.
  UnionFind uf(total);
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const LPoint p = position(ends[k][0]), q = position(ends[k][1]);
    if (std::hypot(p.x - q.x, p.y - q.y) <= kCollapse) {
      uf.join(ends[k][0], ends[k][1]);
      ++st.collapsed_edges;
    }
  }
  std::vector<std::uint32_t> node_index(total, Diagram::kNone);
  std::vector<Node> nodes;
  std::vector<std::uint32_t> representative;  // a member vertex of each node
  for (std::size_t k = 0; k < kept.size(); ++k)
    for (std::uint32_t v : ends[k]) {
      const std::uint32_t r = uf.find(v);
      if (node_index[r] == Diagram::kNone) {
        node_index[r] = static_cast<std::uint32_t>(nodes.size());
        nodes.push_back({});
        representative.push_back(r);
      }
    }
  std::vector<char> member_seen(total, 0);
  for (std::size_t k = 0; k < kept.size(); ++k)
    for (std::uint32_t v : ends[k]) {
      if (member_seen[v]) continue;
      member_seen[v] = 1;
      Node& n = nodes[node_index[uf.find(v)]];
      if (v < nv) {
        const auto sv = d.sites_of(v);
        n.key.insert(n.key.end(), sv.begin(), sv.end());
      } else {
        n.key.insert(n.key.end(), extra_keys[v - nv].begin(), extra_keys[v - nv].end());
      }
    }
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    Node& n = nodes[i];
    std::sort(n.key.begin(), n.key.end());
    n.key.erase(std::unique(n.key.begin(), n.key.end()), n.key.end());
    const std::uint32_t r = representative[i];
    const LPoint at = position(r);
    if (r >= nv) {
      n.q = at;
      continue;
    }
    // Place merged nodes from all their sites; single ones keep their solution.
    NodeSolution sol = place[r];
    if (n.key.size() != d.sites_of(r).size() &&
        !solve_node(sites, n.key, {static_cast<double>(at.x), static_cast<double>(at.y)}, sol))
      return Status::internal("cannot place a collapsed node of " + std::to_string(n.key.size()) + " sites");
    n.q = sol.q;
  }

  // Canonical node order.
  std::vector<std::uint32_t> order(nodes.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) { return key_less(nodes[x], nodes[y]); });
  std::vector<std::uint32_t> rank(nodes.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) rank[order[i]] = i;
  std::vector<Node> sorted(nodes.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) sorted[i] = std::move(nodes[order[i]]);
  nodes = std::move(sorted);

  std::vector<PieceRec> pieces;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const Diagram::Edge& e = d.edges[kept[k]];
    const std::uint32_t n0 = rank[node_index[uf.find(ends[k][0])]], n1 = rank[node_index[uf.find(ends[k][1])]];
    if (n0 == n1) continue;
    pieces.push_back({std::min(n0, n1), std::max(n0, n1), std::min(e.a, e.b), std::max(e.a, e.b)});
  }
  std::sort(pieces.begin(), pieces.end(), [](const PieceRec& x, const PieceRec& y) {
    return std::tie(x.n0, x.n1, x.a, x.b) < std::tie(y.n0, y.n1, y.a, y.b);
  });
  pieces.erase(std::unique(pieces.begin(), pieces.end(),
                           [](const PieceRec& x, const PieceRec& y) {
                             return std::tie(x.n0, x.n1, x.a, x.b) == std::tie(y.n0, y.n1, y.a, y.b);
                           }),
               pieces.end());
  for (std::uint32_t i = 0; i < pieces.size(); ++i) {
    nodes[pieces[i].n0].pieces.push_back(i);
    nodes[pieces[i].n1].pieces.push_back(i);
  }

  // 4. Vertices and edges.
  const GridSpec& g = sites.grid;
  auto wx = [&](LD v) { return to_world(v, g.origin.x, g.step); };
  auto wy = [&](LD v) { return to_world(v, g.origin.y, g.step); };
  auto clearance_of = [&](const Node& n) { return static_cast<double>(site_distance(site_shape(sites, n.key[0]), n.q) * g.step); };

  std::vector<char> is_vertex(nodes.size(), 0);
  for (std::uint32_t i = 0; i < nodes.size(); ++i) is_vertex[i] = nodes[i].pieces.size() != 2;
  std::vector<char> used(pieces.size(), 0);
  struct Chain {
    std::vector<std::uint32_t> nodes, pieces;
  };
  std::vector<Chain> chains;
  auto walk = [&](std::uint32_t start, std::uint32_t first_piece) {
    Chain c;
    c.nodes.push_back(start);
    std::uint32_t at = start, via = first_piece;
    for (;;) {
      used[via] = 1;
      c.pieces.push_back(via);
      const PieceRec& p = pieces[via];
      at = p.n0 == at ? p.n1 : p.n0;
      c.nodes.push_back(at);
      if (is_vertex[at]) break;
      const auto& inc = nodes[at].pieces;
      via = inc[0] == via ? inc[1] : inc[0];
      if (used[via]) break;
    }
    chains.push_back(std::move(c));
  };
  for (std::uint32_t v = 0; v < nodes.size(); ++v)
    if (is_vertex[v])
      for (std::uint32_t p : nodes[v].pieces)
        if (!used[p]) walk(v, p);
  for (std::uint32_t v = 0; v < nodes.size(); ++v)  // closed chains of event points
    if (!is_vertex[v] && !used[nodes[v].pieces[0]]) {
      is_vertex[v] = 1;
      walk(v, nodes[v].pieces[0]);
    }

  // Canonical direction (from the smaller vertex) and order of edges.
  for (Chain& c : chains) {
    const bool flip = c.nodes.front() > c.nodes.back() ||
                      (c.nodes.front() == c.nodes.back() && c.nodes.size() > 2 && c.nodes[1] > c.nodes[c.nodes.size() - 2]);
    if (flip) {
      std::reverse(c.nodes.begin(), c.nodes.end());
      std::reverse(c.pieces.begin(), c.pieces.end());
    }
  }
  std::sort(chains.begin(), chains.end(), [](const Chain& x, const Chain& y) {
    if (x.nodes.front() != y.nodes.front()) return x.nodes.front() < y.nodes.front();
    if (x.nodes.back() != y.nodes.back()) return x.nodes.back() < y.nodes.back();
    return x.nodes < y.nodes;
  });

  Ecm ecm;
  std::vector<std::uint32_t> vertex_id(nodes.size(), Diagram::kNone);
  for (std::uint32_t v = 0; v < nodes.size(); ++v) {
    if (!is_vertex[v]) continue;
    vertex_id[v] = static_cast<std::uint32_t>(ecm.vertices.size());
    EcmVertex ev;
    ev.x = wx(nodes[v].q.x);
    ev.y = wy(nodes[v].q.y);
    ev.clearance = clearance_of(nodes[v]);
    ev.degree = static_cast<std::uint32_t>(nodes[v].pieces.size());
    ev.site_offset = static_cast<std::uint32_t>(ecm.vertex_sites.size());
    ev.site_count = static_cast<std::uint32_t>(nodes[v].key.size());
    ecm.vertex_sites.insert(ecm.vertex_sites.end(), nodes[v].key.begin(), nodes[v].key.end());
    ecm.vertices.push_back(ev);
  }
  UnionFind comp(ecm.vertices.size());
  for (const Chain& c : chains) {
    EcmEdge e;
    e.v0 = vertex_id[c.nodes.front()];
    e.v1 = vertex_id[c.nodes.back()];
    comp.join(e.v0, e.v1);
    e.node_offset = static_cast<std::uint32_t>(ecm.nodes.size());
    e.node_count = static_cast<std::uint32_t>(c.nodes.size());
    LD length = 0, min_clear = 1e300L;
    for (std::size_t k = 0; k < c.nodes.size(); ++k) {
      const std::size_t piece_k = k + 1 < c.nodes.size() ? k : k - 1;
      const PieceRec& p = pieces[c.pieces[piece_k]];
      const LPoint u = nodes[c.nodes[piece_k]].q, w = nodes[c.nodes[piece_k + 1]].q;
      const SiteShape sa = site_shape(sites, p.a), sb = site_shape(sites, p.b);
      const LPoint m = piece_midpoint(sa, sb, u, w);
      const LPoint ca = closest_point(sa, m);
      const bool a_left = (w.x - u.x) * (ca.y - m.y) - (w.y - u.y) * (ca.x - m.x) > 0;
      const SiteId left = a_left ? p.a : p.b, right = a_left ? p.b : p.a;
      const Node& n = nodes[c.nodes[k]];
      const LPoint cl = closest_point(site_shape(sites, left), n.q), cr = closest_point(site_shape(sites, right), n.q);
      ecm.nodes.push_back({wx(n.q.x), wy(n.q.y), clearance_of(n), wx(cl.x), wy(cl.y), wx(cr.x), wy(cr.y), left, right});
      if (k + 1 < c.nodes.size()) {
        LD len = 0, mc = 0;
        piece_measure(sa, sb, u, w, len, mc);
        length += len;
        min_clear = std::min(min_clear, mc);
      }
    }
    e.length = static_cast<double>(length * g.step);
    e.min_clearance = static_cast<double>(min_clear * g.step);
    ecm.edges.push_back(e);
  }
  ecm.event_points = ecm.nodes.size() - 2 * ecm.edges.size();
  // Components, numbered in vertex order.
  std::vector<std::uint32_t> comp_id(ecm.vertices.size(), Diagram::kNone);
  for (std::uint32_t v = 0; v < ecm.vertices.size(); ++v) {
    const std::uint32_t r = comp.find(v);
    if (comp_id[r] == Diagram::kNone) {
      comp_id[r] = static_cast<std::uint32_t>(ecm.components.size());
      ecm.components.push_back({});
    }
    ecm.vertices[v].component = comp_id[r];
    ++ecm.components[comp_id[r]].vertices;
  }
  for (const EcmEdge& e : ecm.edges) ++ecm.components[ecm.vertices[e.v0].component].edges;

  if (stats) *stats = st;
  std::string problem = ecm.validate();
  if (!problem.empty()) return Status::internal("the ECM is inconsistent: " + problem);
  out = std::move(ecm);
  return {};
}

std::string Ecm::validate() const {
  std::vector<std::uint32_t> ends(vertices.size(), 0);
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const EcmEdge& e = edges[i];
    if (e.v0 >= vertices.size() || e.v1 >= vertices.size()) return "edge " + std::to_string(i) + " has a bad vertex";
    if (e.node_count < 2 || std::uint64_t{e.node_offset} + e.node_count > nodes.size())
      return "edge " + std::to_string(i) + " has bad nodes";
    const EcmNode &first = nodes[e.node_offset], &last = nodes[e.node_offset + e.node_count - 1];
    if (first.x != vertices[e.v0].x || first.y != vertices[e.v0].y || last.x != vertices[e.v1].x ||
        last.y != vertices[e.v1].y)
      return "edge " + std::to_string(i) + " does not start and end at its vertices";
    ++ends[e.v0];
    ++ends[e.v1];
  }
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    if (ends[v] != vertices[v].degree) return "vertex " + std::to_string(v) + " degree mismatch";
    if (vertices[v].component >= components.size()) return "vertex " + std::to_string(v) + " has a bad component";
    if (std::uint64_t{vertices[v].site_offset} + vertices[v].site_count > vertex_sites.size())
      return "vertex " + std::to_string(v) + " has bad sites";
  }
  return "";
}

}  // namespace tecm
