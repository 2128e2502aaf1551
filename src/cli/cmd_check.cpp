// `tiled_ecm check SCENE.pri FILE.ecm.h5` (src/check/checker.h) and
// `tiled_ecm diff A.ecm.h5 B.ecm.h5`: the ECM against its scene, and two ECMs
// against each other by their defining-site keys.
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>

#include "io/ecm_h5.h"
#include "io/pri_reader.h"
#include "src/check/checker.h"
#include "src/cli/commands.h"
#include "src/text.h"

namespace tecm::cli {
namespace {

struct CheckCommand {
  std::string scene, file;
  double tolerance = 1e-9;
};

Status run_check(const CheckCommand& o) {
  Scene scene;
  TECM_RETURN_IF_ERROR(read_pri_file(o.scene, scene));
  EcmFile file;
  TECM_RETURN_IF_ERROR(read_ecm_h5(o.file, file, /*validate=*/false));
  CheckOptions options;
  options.tolerance = o.tolerance;
  CheckReport r;
  TECM_RETURN_IF_ERROR(check_ecm(scene, file, options, r));
  std::printf("check %s against %s (tolerance %s world units):\n", o.file.c_str(), o.scene.c_str(),
              format_double(r.tolerance_world).c_str());
  std::printf("  %llu nodes and %llu samples along edges, %llu vertices checked\n",
              static_cast<unsigned long long>(r.nodes), static_cast<unsigned long long>(r.samples),
              static_cast<unsigned long long>(r.vertices));
  std::printf("  components: %llu in the ECM, %llu in free space\n", static_cast<unsigned long long>(r.ecm_components),
              static_cast<unsigned long long>(r.free_components));
  std::printf("  Held imprecision (exact, GMP): mean %.3g, max %.3g\n", r.held_mean, r.held_max);
  std::printf("  floor (exact nodes rounded to doubles, MPFR): mean %.3g, max %.3g over %llu nodes (the stored: mean %.3g there)\n",
              r.floor_mean, r.floor_max, static_cast<unsigned long long>(r.floor_nodes), r.floor_held_mean);
  for (const std::string& f : r.failures) std::printf("  FAIL %s\n", f.c_str());
  if (r.failure_count > r.failures.size())
    std::printf("  ... and %llu more failures\n", static_cast<unsigned long long>(r.failure_count - r.failures.size()));
  if (!r.ok())
    return Status::internal(std::to_string(r.failure_count) + " check(s) failed for " + o.file);
  std::printf("OK\n");
  return {};
}

struct DiffCommand {
  std::string a, b;
  double tolerance = 1e-9;
};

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

Status run_diff(const DiffCommand& o) {
  EcmFile a, b;
  TECM_RETURN_IF_ERROR(read_ecm_h5(o.a, a));
  TECM_RETURN_IF_ERROR(read_ecm_h5(o.b, b));
  const double extent = std::max(a.info.bbox[2] - a.info.bbox[0], a.info.bbox[3] - a.info.bbox[1]);
  const double tol = o.tolerance * extent;
  std::vector<std::string> diffs;
  std::uint64_t count = 0;
  auto differ = [&](const std::string& what) {
    if (diffs.size() < 10) diffs.push_back(what);
    ++count;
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
    const std::string name = "vertex at (" + format_double(x.x) + ", " + format_double(x.y) + ")";
    if (best == hi) {
      differ(name + " of " + o.a + " is not in " + o.b);
      continue;
    }
    const EcmVertex& y = b.ecm.vertices[best->second];
    if (best_d > tol || std::fabs(x.clearance - y.clearance) > tol)
      differ(name + " moved by " + format_double(best_d) + " (clearance " + format_double(x.clearance) + " vs " +
             format_double(y.clearance) + ")");
    if (x.degree != y.degree) differ(name + ": degree " + std::to_string(x.degree) + " vs " + std::to_string(y.degree));
    in_b.erase(best);
  }
  for (const auto& [key, v] : in_b)
    differ("vertex at (" + format_double(b.ecm.vertices[v].x) + ", " + format_double(b.ecm.vertices[v].y) + ") of " +
           o.b + " is not in " + o.a);
  // Edges by key, with their nodes' positions.
  std::multimap<std::vector<SiteKey>, std::uint32_t> edges_b;
  for (std::uint32_t i = 0; i < b.ecm.edges.size(); ++i) edges_b.emplace(edge_key(b, b.ecm.edges[i]), i);
  for (std::uint32_t i = 0; i < a.ecm.edges.size(); ++i) {
    const EcmEdge& e = a.ecm.edges[i];
    auto it = edges_b.find(edge_key(a, e));
    if (it == edges_b.end()) {
      differ("edge " + std::to_string(i) + " of " + o.a + " is not in " + o.b);
      continue;
    }
    const EcmEdge& f = b.ecm.edges[it->second];
    if (e.node_count != f.node_count) {
      differ("edge " + std::to_string(i) + ": " + std::to_string(e.node_count) + " vs " + std::to_string(f.node_count) + " nodes");
    } else {
      const bool same_way = std::hypot(a.ecm.nodes[e.node_offset].x - b.ecm.nodes[f.node_offset].x,
                                       a.ecm.nodes[e.node_offset].y - b.ecm.nodes[f.node_offset].y) <= tol;
      for (std::uint32_t k = 0; k < e.node_count; ++k) {
        const EcmNode& p = a.ecm.nodes[e.node_offset + k];
        const EcmNode& q = b.ecm.nodes[f.node_offset + (same_way ? k : e.node_count - 1 - k)];
        if (std::hypot(p.x - q.x, p.y - q.y) > tol) {
          differ("edge " + std::to_string(i) + " node " + std::to_string(k) + " moved by " +
                 format_double(std::hypot(p.x - q.x, p.y - q.y)));
          break;
        }
      }
    }
    edges_b.erase(it);
  }
  for (const auto& [key, i] : edges_b) differ("edge " + std::to_string(i) + " of " + o.b + " is not in " + o.a);
  if (count == 0) {
    std::printf("same ECM: %zu vertices, %zu edges, %llu event points (tolerance %s world units)\n", a.ecm.vertices.size(),
                a.ecm.edges.size(), static_cast<unsigned long long>(a.ecm.event_points), format_double(tol).c_str());
    return {};
  }
  for (const std::string& d : diffs) std::printf("%s\n", d.c_str());
  if (count > diffs.size()) std::printf("... and %llu more differences\n", static_cast<unsigned long long>(count - diffs.size()));
  return Status::internal(std::to_string(count) + " difference(s) between " + o.a + " and " + o.b);
}

}  // namespace

void add_check_command(CLI::App& app, std::function<Status()>& run) {
  auto o = std::make_shared<CheckCommand>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Verify an ECM against its scene without trusting the builder: the file's obstacles must be the scene's sites "
      "(normalized again here), every node and sample along every edge equidistant to its sites, nearest to them, "
      "left and right on the correct sides, in free space; lengths and least clearances measured again; branches and "
      "components counted.  Exit 0 if every check holds, 1 if the ECM is wrong for this scene (any failed check or "
      "inconsistency in the file), 2 if the scene or the file cannot be read (not a .ecm.h5 of this format, a missing "
      "dataset, a bad .pri)");
  cmd->add_option("scene", o->scene, "The scene the ECM was built from")->required()->type_name("SCENE.pri");
  cmd->add_option("file", o->file, "The ECM")->required()->type_name("FILE.ecm.h5");
  cmd->add_option("--tolerance", o->tolerance, "Distances must agree to this fraction of the scene's extent")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([o, &run] { run = [o] { return run_check(*o); }; });
}

void add_diff_command(CLI::App& app, std::function<Status()>& run) {
  auto o = std::make_shared<DiffCommand>();
  CLI::App* cmd = app.add_subcommand("diff", "Compare two ECMs by their defining sites; exit 0 iff they have the same "
                                             "topology and positions within the tolerance");
  cmd->add_option("a", o->a, "The first ECM")->required()->type_name("A.ecm.h5");
  cmd->add_option("b", o->b, "The second ECM")->required()->type_name("B.ecm.h5");
  cmd->add_option("--tol", o->tolerance, "Positions must agree to this fraction of the scene's extent")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([o, &run] { run = [o] { return run_diff(*o); }; });
}

}  // namespace tecm::cli
