#include "tiled_ecm/backends/cgal/cgal_backend.h"

#include <CGAL/Segment_Delaunay_graph_2.h>
#include <CGAL/Segment_Delaunay_graph_filtered_traits_2.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cstdint>
#include <fmt/format.h>
#include <unordered_map>

namespace tecm {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Gt = CGAL::Segment_Delaunay_graph_filtered_traits_without_intersections_2<K>;
using SDG = CGAL::Segment_Delaunay_graph_2<Gt>;

std::uint64_t pair_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return static_cast<std::uint64_t>(a) << 32 | b;
}

class CgalBackend final : public Backend {
 public:
  std::string_view name() const override { return "cgal"; }

  Status build(const TileInput& in, Diagram& out) const override {
    try {
      return build_or_throw(in, out);
    } catch (const std::exception& e) {
      return Status::internal(std::string("CGAL Segment_Delaunay_graph_2 failed: ") + e.what());
    }
  }

 private:
  /// The tile's points (segment ends and isolated points) by global index,
  /// and the shift (an exact integer, the middle of their box) that makes
  /// their coordinates small: CGAL's constructions are doubles, and the
  /// positions it reports (hints for the canonical solver) are finer near 0.
  struct LocalPoints {
    std::vector<std::uint32_t> ids;
    std::int64_t ox = 0, oy = 0;
    std::size_t local(std::uint32_t global) const {
      return static_cast<std::size_t>(std::lower_bound(ids.begin(), ids.end(), global) - ids.begin());
    }
  };

  static LocalPoints local_points(const TileInput& in) {
    const Sites& s = *in.sites;
    LocalPoints lp;
    for (std::uint32_t j : in.segments) {
      lp.ids.push_back(s.segments[j].a);
      lp.ids.push_back(s.segments[j].b);
    }
    lp.ids.insert(lp.ids.end(), in.points.begin(), in.points.end());
    std::sort(lp.ids.begin(), lp.ids.end());
    lp.ids.erase(std::unique(lp.ids.begin(), lp.ids.end()), lp.ids.end());
    if (lp.ids.empty()) return lp;
    std::int64_t xmin = INT64_MAX, xmax = INT64_MIN, ymin = INT64_MAX, ymax = INT64_MIN;
    for (std::uint32_t i : lp.ids) {
      xmin = std::min(xmin, s.points[i].x);
      xmax = std::max(xmax, s.points[i].x);
      ymin = std::min(ymin, s.points[i].y);
      ymax = std::max(ymax, s.points[i].y);
    }
    lp.ox = xmin + (xmax - xmin) / 2;
    lp.oy = ymin + (ymax - ymin) / 2;
    return lp;
  }

  /// Inserts the tile's sites; every one must become a vertex.  The study
  /// found CGAL silently dropping parts of its input; with the
  /// no-intersection traits it skips a segment that crosses another (which
  /// normalized input never has).
  static Status insert_sites(const TileInput& in, const LocalPoints& lp, SDG& sdg,
                             std::unordered_map<std::uint64_t, std::uint32_t>& segment_of) {
    const Sites& s = *in.sites;
    std::vector<Gt::Point_2> points;
    points.reserve(lp.ids.size());
    for (std::uint32_t i : lp.ids)
      points.emplace_back(static_cast<double>(s.points[i].x - lp.ox), static_cast<double>(s.points[i].y - lp.oy));
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    pairs.reserve(in.segments.size());
    for (std::uint32_t j : in.segments) {
      pairs.emplace_back(lp.local(s.segments[j].a), lp.local(s.segments[j].b));
      segment_of.emplace(pair_key(s.segments[j].a, s.segments[j].b), j);
    }
    sdg.insert_segments(points, pairs.begin(), pairs.end());
    const std::size_t expected = lp.ids.size() + in.segments.size();
    if (sdg.number_of_vertices() != expected)
      return Status::internal(
          fmt::format("CGAL Segment_Delaunay_graph_2 kept {} of the tile's {} sites ({} points, {} segments): its "
                      "input broke the backend contract (crossing segments, or a point inside a segment)",
                      sdg.number_of_vertices(), expected, lp.ids.size(), in.segments.size()));
    return {};
  }

  /// The diagram: a vertex per finite face (its sites and circumcentre), an
  /// edge per finite edge of the triangulation.
  static Diagram read_diagram(const Sites& s, const LocalPoints& lp, const SDG& sdg,
                              const std::unordered_map<std::uint64_t, std::uint32_t>& segment_of) {
    auto point_id = [&](const Gt::Point_2& p) -> std::uint32_t {
      const IPoint q{static_cast<std::int64_t>(p.x()) + lp.ox, static_cast<std::int64_t>(p.y()) + lp.oy};
      return static_cast<std::uint32_t>(std::lower_bound(s.points.begin(), s.points.end(), q) - s.points.begin());
    };
    auto site_of = [&](const SDG::Vertex_handle& v) -> SiteId {
      const SDG::Site_2& site = v->site();
      if (site.is_point()) return point_site(point_id(site.point()));
      const auto it = segment_of.find(pair_key(point_id(site.source()), point_id(site.target())));
      if (it == segment_of.end()) throw std::runtime_error("a segment site that is not an input segment");
      return segment_site(it->second);
    };
    Diagram d;
    std::unordered_map<const void*, std::uint32_t> face_index;
    std::vector<SiteId> three;
    for (auto f = sdg.finite_faces_begin(); f != sdg.finite_faces_end(); ++f) {
      face_index.emplace(&*f, static_cast<std::uint32_t>(d.vertex_hint.size()));
      three = {site_of(f->vertex(0)), site_of(f->vertex(1)), site_of(f->vertex(2))};
      std::sort(three.begin(), three.end());
      three.erase(std::unique(three.begin(), three.end()), three.end());
      d.vertex_sites.insert(d.vertex_sites.end(), three.begin(), three.end());
      d.vertex_offset.push_back(static_cast<std::uint32_t>(d.vertex_sites.size()));
      const Gt::Point_2 c = sdg.circumcenter(SDG::Face_handle(f));
      d.vertex_hint.push_back({c.x() + static_cast<double>(lp.ox), c.y() + static_cast<double>(lp.oy)});
    }
    // Below dimension 2 (a window of collinear points: two isolated points,
    // say) there are no faces: each edge of the triangulation is a whole
    // bisector line, its dual infinite at both ends.
    auto vertex_of = [&](const SDG::Face_handle& f) {
      if (sdg.dimension() < 2 || sdg.is_infinite(f)) return Diagram::kNone;
      return face_index.at(&*f);
    };
    for (auto e = sdg.finite_edges_begin(); e != sdg.finite_edges_end(); ++e) {
      const SDG::Face_handle f = e->first;
      const int i = e->second;
      const SiteId a = site_of(f->vertex(SDG::ccw(i))), b = site_of(f->vertex(SDG::cw(i)));
      const SiteId seg = is_segment_site(a) ? a : b, pt = is_segment_site(a) ? b : a;
      const bool secondary =
          is_segment_site(seg) && !is_segment_site(pt) &&
          (s.segments[site_index(seg)].a == site_index(pt) || s.segments[site_index(seg)].b == site_index(pt));
      d.edges.push_back({a, b, vertex_of(f), vertex_of(f->neighbor(i)), secondary});
    }
    return d;
  }

  static Status build_or_throw(const TileInput& in, Diagram& out) {
    const LocalPoints lp = local_points(in);
    SDG sdg;
    std::unordered_map<std::uint64_t, std::uint32_t> segment_of;
    TECM_RETURN_IF_ERROR(insert_sites(in, lp, sdg, segment_of));
    out = read_diagram(*in.sites, lp, sdg, segment_of);
    return {};
  }
};

}  // namespace

std::unique_ptr<Backend> make_cgal_backend() { return std::make_unique<CgalBackend>(); }

}  // namespace tecm
