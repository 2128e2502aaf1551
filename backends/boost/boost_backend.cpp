#include "tiled_ecm/backends/boost/boost_backend.h"

#include <boost/polygon/polygon.hpp>
#include <boost/polygon/voronoi.hpp>

#include <algorithm>

namespace tecm {
namespace {

namespace bp = boost::polygon;
using BPoint = bp::point_data<int>;
using BSegment = bp::segment_data<int>;
using VD = bp::voronoi_diagram<double>;

class BoostBackend final : public Backend {
 public:
  std::string_view name() const override { return "boost"; }

  Status build(const TileInput& in, Diagram& out) const override {
    const Sites& s = *in.sites;
    std::vector<BPoint> points;
    points.reserve(in.points.size());
    for (std::uint32_t i : in.points)
      points.emplace_back(static_cast<int>(s.points[i].x), static_cast<int>(s.points[i].y));
    std::vector<BSegment> segments;
    segments.reserve(in.segments.size());
    for (std::uint32_t j : in.segments) {
      const IPoint a = s.points[s.segments[j].a], b = s.points[s.segments[j].b];
      segments.emplace_back(BPoint(static_cast<int>(a.x), static_cast<int>(a.y)),
                            BPoint(static_cast<int>(b.x), static_cast<int>(b.y)));
    }
    VD vd;
    try {
      bp::construct_voronoi(points.begin(), points.end(), segments.begin(), segments.end(), &vd);
    } catch (const std::exception& e) {
      return Status::internal(std::string("Boost.Polygon construct_voronoi failed: ") + e.what());
    }

    const std::size_t np = points.size();
    auto site_of = [&](const VD::cell_type& c) -> SiteId {
      const std::size_t k = c.source_index();
      if (k < np) return point_site(in.points[k]);
      const SiteSegment& seg = s.segments[in.segments[k - np]];
      switch (c.source_category()) {
        case bp::SOURCE_CATEGORY_SEGMENT_START_POINT: return point_site(seg.a);
        case bp::SOURCE_CATEGORY_SEGMENT_END_POINT: return point_site(seg.b);
        default: return segment_site(in.segments[k - np]);
      }
    };

    Diagram d;
    d.vertex_offset.reserve(vd.num_vertices() + 1);
    d.vertex_sites.reserve(3 * vd.num_vertices() + 16);
    d.vertex_hint.reserve(vd.num_vertices());
    d.edges.reserve(vd.num_edges() / 2);
    const VD::vertex_type* first = vd.vertices().empty() ? nullptr : &vd.vertices()[0];
    std::vector<SiteId> around;
    for (const auto& v : vd.vertices()) {
      around.clear();
      const VD::edge_type* e = v.incident_edge();
      do {
        around.push_back(site_of(*e->cell()));
        e = e->rot_next();
      } while (e != v.incident_edge());
      std::sort(around.begin(), around.end());
      around.erase(std::unique(around.begin(), around.end()), around.end());
      d.vertex_sites.insert(d.vertex_sites.end(), around.begin(), around.end());
      d.vertex_offset.push_back(static_cast<std::uint32_t>(d.vertex_sites.size()));
      d.vertex_hint.push_back({v.x(), v.y()});
    }
    auto index = [&](const VD::vertex_type* v) {
      return v ? static_cast<std::uint32_t>(v - first) : Diagram::kNone;
    };
    for (const auto& e : vd.edges()) {
      if (e.twin() < &e) continue;  // each edge once
      d.edges.push_back({site_of(*e.cell()), site_of(*e.twin()->cell()), index(e.vertex0()), index(e.vertex1()),
                         e.is_secondary()});
    }
    out = std::move(d);
    return {};
  }
};

}  // namespace

std::unique_ptr<Backend> make_boost_backend() { return std::make_unique<BoostBackend>(); }

}  // namespace tecm
