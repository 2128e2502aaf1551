#include "tiled_ecm/backends/cgal/cgal_backend.h"

#include "tiled_ecm/src/kernel/node_geometry.h"

#include <CGAL/Segment_Delaunay_graph_2.h>
#include <CGAL/Segment_Delaunay_graph_filtered_traits_2.h>
#include <CGAL/Segment_Delaunay_graph_traits_2.h>
#include <CGAL/Gmpq.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <unordered_map>

namespace tecm {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Gt = CGAL::Segment_Delaunay_graph_filtered_traits_without_intersections_2<K>;
using SDG = CGAL::Segment_Delaunay_graph_2<Gt>;
/// The Voronoi vertex's place, as CGAL's filtered traits construct it (in
/// intervals, else exactly) but, where the exact ring evaluation's
/// denominator comes out zero, in doubles: its conversion to a point divided
/// by zero in GMP, raising SIGFPE, for two nearly collinear walls sharing an
/// end and a point 10^7 steps off (fuzz seed 4104 scene 665).  In doubles it
/// is at worst an inaccurate hint, which the canonical routine and the
/// validation are built to take.  A wide interval (certain: the vertex
/// is in it) is returned as its box, for the caller to find the vertex in
/// (fuzz seed 2036 scene 1921: its midpoint was 10^8 steps off).  Doubles
/// instead of the intervals chose wrong sides (fuzz seed 4201 scene 70
/// failed check), and instead of the exact kernel too (seed 4302 scene 534:
/// a hint 13 steps off among features 2 steps wide).
class VertexPlace {
 public:
  struct Place {
    K::Point_2 at;
    bool boxed = false;  ///< the vertex is within [x0, x1] x [y0, y1]; `at` is the box's middle
    double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  };
  Place operator()(const SDG::Site_2& a, const SDG::Site_2& b, const SDG::Site_2& c) const {
    {
      CGAL::Protect_FPU_rounding<true> rounding;
      try {
        const IK::Point_2 p = in_intervals_(interval_site(a), interval_site(b), interval_site(c));
        Place place{{CGAL::to_double(p.x()), CGAL::to_double(p.y())}};
        if (!narrow(p.x()) || !narrow(p.y())) {
          place.boxed = true;
          place.x0 = p.x().inf();
          place.x1 = p.x().sup();
          place.y0 = p.y().inf();
          place.y1 = p.y().sup();
        }
        return place;
      } catch (CGAL::Uncertain_conversion_exception&) {
      }
    }
    // Exactly, as the filtered traits would, but refusing a zero
    // denominator (the evaluation of its square roots in doubles can cancel
    // to it); in doubles there.
    const ExactVertex v(exact_site(a), exact_site(b), exact_site(c));
    if (v.is_degenerate_Voronoi_circle()) {
      const ExactTraits::Point_2 p = v.point();  // its reference point: no division
      return {{CGAL::to_double(p.x()), CGAL::to_double(p.y())}};
    }
    const CGAL::Gmpq w = v.hw();
    if (w == 0) return {in_doubles_(a, b, c)};
    return {{CGAL::to_double(v.hx() / w), CGAL::to_double(v.hy() / w)}};
  }

 private:
  using IK = CGAL::Simple_cartesian<CGAL::Interval_nt<false>>;
  using IntervalTraits = CGAL::Segment_Delaunay_graph_traits_without_intersections_2<IK, CGAL::Field_with_sqrt_tag>;
  using DoubleTraits = CGAL::Segment_Delaunay_graph_traits_without_intersections_2<K, CGAL::Field_with_sqrt_tag>;
  using ExactTraits =
      CGAL::Segment_Delaunay_graph_traits_without_intersections_2<CGAL::Simple_cartesian<CGAL::Gmpq>,
                                                                  CGAL::Integral_domain_without_division_tag>;
  using ExactVertex =
      CGAL::SegmentDelaunayGraph_2::Voronoi_vertex_C2<ExactTraits::Kernel, CGAL::Integral_domain_without_division_tag>;
  static ExactTraits::Point_2 exact_point(const K::Point_2& p) { return {CGAL::Gmpq(p.x()), CGAL::Gmpq(p.y())}; }
  static ExactTraits::Site_2 exact_site(const SDG::Site_2& s) {
    if (s.is_point()) return ExactTraits::Site_2::construct_site_2(exact_point(s.point()));
    return ExactTraits::Site_2::construct_site_2(exact_point(s.source()), exact_point(s.target()));
  }

  static IK::Point_2 interval_point(const K::Point_2& p) { return {p.x(), p.y()}; }
  /// An interval that places its vertex: a width within 1e-6 of its size
  /// (seed 2036 scene 1921's was 10^8 steps off its midpoint and certain).
  static bool narrow(const CGAL::Interval_nt<false>& v) {
    return std::isfinite(v.inf()) && std::isfinite(v.sup()) &&
           v.sup() - v.inf() <= 1e-6 * (1 + std::max(std::fabs(v.inf()), std::fabs(v.sup())));
  }
  /// Input sites only (the traits take no intersections).
  static IntervalTraits::Site_2 interval_site(const SDG::Site_2& s) {
    if (s.is_point()) return IntervalTraits::Site_2::construct_site_2(interval_point(s.point()));
    return IntervalTraits::Site_2::construct_site_2(interval_point(s.source()), interval_point(s.target()));
  }

  IntervalTraits::Construct_svd_vertex_2 in_intervals_;
  DoubleTraits::Construct_svd_vertex_2 in_doubles_;
};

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

  /// A wide interval's vertex: the one circle touching its sites (the
  /// canonical routine's candidates) that lies in the box; the box's middle
  /// where none or several do.
  static Vec2 within_box(const Sites& s, const LocalPoints& lp, const std::vector<SiteId>& ids,
                         const VertexPlace::Place& box, const Vec2& middle) {
    NodeSolution sols[16];
    const int n = std::min(16, solve_node_all(s, ids, sols, 16));
    Vec2 at = middle;
    int inside = 0;
    for (int k = 0; k < n; ++k) {
      const double x = static_cast<double>(sols[k].q.x - static_cast<long double>(lp.ox));
      const double y = static_cast<double>(sols[k].q.y - static_cast<long double>(lp.oy));
      const double slack = 1e-9 * (1 + std::fabs(x) + std::fabs(y));
      if (x >= box.x0 - slack && x <= box.x1 + slack && y >= box.y0 - slack && y <= box.y1 + slack && ++inside == 1)
        at = {static_cast<double>(sols[k].q.x), static_cast<double>(sols[k].q.y)};
    }
    return inside == 1 ? at : middle;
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
    const VertexPlace vertex_place;
    std::unordered_map<const void*, std::uint32_t> face_index;
    std::vector<SiteId> three;
    for (auto f = sdg.finite_faces_begin(); f != sdg.finite_faces_end(); ++f) {
      face_index.emplace(&*f, static_cast<std::uint32_t>(d.vertex_hint.size()));
      three = {site_of(f->vertex(0)), site_of(f->vertex(1)), site_of(f->vertex(2))};
      std::sort(three.begin(), three.end());
      three.erase(std::unique(three.begin(), three.end()), three.end());
      d.vertex_sites.insert(d.vertex_sites.end(), three.begin(), three.end());
      d.vertex_offset.push_back(static_cast<std::uint32_t>(d.vertex_sites.size()));
      const VertexPlace::Place c = vertex_place(f->vertex(0)->site(), f->vertex(1)->site(), f->vertex(2)->site());
      Vec2 hint{c.at.x() + static_cast<double>(lp.ox), c.at.y() + static_cast<double>(lp.oy)};
      if (c.boxed && three.size() >= 3) hint = within_box(s, lp, three, c, hint);
      d.vertex_hint.push_back(hint);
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
