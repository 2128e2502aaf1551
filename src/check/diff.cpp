#include "tiled_ecm/src/check/diff.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <tuple>

#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {

/// A site named by its coordinates, the same in any file of the same scene.
using SiteKey = std::tuple<int, double, double, double, double>;

SiteKey site_key(const EcmFile& f, SiteId id) {
  if (!is_segment_site(id)) {
    const Vec2 p = f.site_points[site_index(id)];
    return {0, p.x, p.y, p.x, p.y};
  }
  Vec2 p = f.site_points[f.segment_ends[2 * site_index(id)]], q = f.site_points[f.segment_ends[2 * site_index(id) + 1]];
  if (std::tie(q.x, q.y) < std::tie(p.x, p.y)) std::swap(p, q);
  return {1, p.x, p.y, q.x, q.y};
}

using VertexKey = std::vector<SiteKey>;

VertexKey vertex_key(const EcmFile& f, std::uint32_t v) {
  const EcmVertex& x = f.ecm.vertices[v];
  VertexKey k;
  for (std::uint32_t i = 0; i < x.site_count; ++i) k.push_back(site_key(f, f.ecm.vertex_sites[x.site_offset + i]));
  std::sort(k.begin(), k.end());
  return k;
}

/// Edge identity: its end vertices and the site pairs along it, direction-free.
std::vector<SiteKey> edge_key(const EcmFile& f, const EcmEdge& e) {
  std::vector<SiteKey> k;
  VertexKey first = vertex_key(f, e.v0), second = vertex_key(f, e.v1);
  if (second < first) std::swap(first, second);
  k.insert(k.end(), first.begin(), first.end());
  k.push_back({9, 0, 0, 0, 0});
  k.insert(k.end(), second.begin(), second.end());
  std::vector<std::pair<SiteKey, SiteKey>> pairs;
  for (std::uint32_t i = 0; i + 1 < e.node_count; ++i) {
    const EcmNode& n = f.ecm.nodes[e.node_offset + i];
    pairs.push_back(std::minmax(site_key(f, n.left_site), site_key(f, n.right_site)));
  }
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [x, y] : pairs) {
    k.push_back(x);
    k.push_back(y);
  }
  return k;
}

}  // namespace

DiffReport diff_ecms(const EcmFile& a, const EcmFile& b, double tolerance, std::string_view name_a,
                     std::string_view name_b) {
  const double extent = std::max(a.info.bbox[2] - a.info.bbox[0], a.info.bbox[3] - a.info.bbox[1]);
  const double tol = tolerance * extent;
  DiffReport r;
  r.tolerance_world = tol;
  auto differ = [&r](const std::string& what) {
    if (r.first.size() < DiffReport::kKept) r.first.push_back(what);
    ++r.count;
  };
  // Vertices by key (several with one key, as two circles through the same sites, by position).
  std::multimap<VertexKey, std::uint32_t> in_b;
  for (std::uint32_t v = 0; v < b.ecm.vertices.size(); ++v) in_b.emplace(vertex_key(b, v), v);
  for (std::uint32_t v = 0; v < a.ecm.vertices.size(); ++v) {
    const EcmVertex& x = a.ecm.vertices[v];
    auto [lo, hi] = in_b.equal_range(vertex_key(a, v));
    auto best = hi;
    double best_d = 1e300;
    for (auto it = lo; it != hi; ++it) {
      const EcmVertex& y = b.ecm.vertices[it->second];
      const double d = std::hypot(x.x - y.x, x.y - y.y);
      if (d < best_d) {
        best_d = d;
        best = it;
      }
    }
    const std::string name = fmt::format("vertex at ({}, {})", format_double(x.x), format_double(x.y));
    if (best == hi) {
      differ(name + " of " + std::string(name_a) + " is not in " + std::string(name_b));
      continue;
    }
    const EcmVertex& y = b.ecm.vertices[best->second];
    if (best_d > tol || std::fabs(x.clearance - y.clearance) > tol)
      differ(fmt::format("{} moved by {} (clearance {} vs {})", name, format_double(best_d), format_double(x.clearance),
                         format_double(y.clearance)));
    if (x.degree != y.degree) differ(fmt::format("{}: degree {} vs {}", name, x.degree, y.degree));
    in_b.erase(best);
  }
  for (const auto& [key, v] : in_b)
    differ(fmt::format("vertex at ({}, {}) of {} is not in {}", format_double(b.ecm.vertices[v].x),
                       format_double(b.ecm.vertices[v].y), name_b, name_a));
  // Edges by key, with their nodes' positions.
  std::multimap<std::vector<SiteKey>, std::uint32_t> edges_b;
  for (std::uint32_t i = 0; i < b.ecm.edges.size(); ++i) edges_b.emplace(edge_key(b, b.ecm.edges[i]), i);
  for (std::uint32_t i = 0; i < a.ecm.edges.size(); ++i) {
    const EcmEdge& e = a.ecm.edges[i];
    auto it = edges_b.find(edge_key(a, e));
    if (it == edges_b.end()) {
      differ(fmt::format("edge {} of {} is not in {}", i, name_a, name_b));
      continue;
    }
    const EcmEdge& f = b.ecm.edges[it->second];
    if (e.node_count != f.node_count) {
      differ(fmt::format("edge {}: {} vs {} nodes", i, e.node_count, f.node_count));
    } else {
      const bool same_way = std::hypot(a.ecm.nodes[e.node_offset].x - b.ecm.nodes[f.node_offset].x,
                                       a.ecm.nodes[e.node_offset].y - b.ecm.nodes[f.node_offset].y) <= tol;
      for (std::uint32_t k = 0; k < e.node_count; ++k) {
        const EcmNode& p = a.ecm.nodes[e.node_offset + k];
        const EcmNode& q = b.ecm.nodes[f.node_offset + (same_way ? k : e.node_count - 1 - k)];
        if (std::hypot(p.x - q.x, p.y - q.y) > tol) {
          differ(fmt::format("edge {} node {} moved by {}", i, k, format_double(std::hypot(p.x - q.x, p.y - q.y))));
          break;
        }
      }
    }
    edges_b.erase(it);
  }
  for (const auto& [key, i] : edges_b) differ(fmt::format("edge {} of {} is not in {}", i, name_b, name_a));
  return r;
}

std::string first_bitwise_difference(const Ecm& a, const Ecm& b) {
  if (a.vertices.size() != b.vertices.size())
    return fmt::format("vertices {} vs {}", a.vertices.size(), b.vertices.size());
  if (a.edges.size() != b.edges.size()) return fmt::format("edges {} vs {}", a.edges.size(), b.edges.size());
  if (a.nodes.size() != b.nodes.size()) return fmt::format("nodes {} vs {}", a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i)
    if (!(a.vertices[i] == b.vertices[i])) return fmt::format("vertex {}", i);
  for (std::size_t i = 0; i < a.edges.size(); ++i)
    if (!(a.edges[i] == b.edges[i])) return fmt::format("edge {}", i);
  for (std::size_t i = 0; i < a.nodes.size(); ++i)
    if (!(a.nodes[i] == b.nodes[i])) return fmt::format("node {}", i);
  return a == b ? "" : "components or sites";
}

}  // namespace tecm
