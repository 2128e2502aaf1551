#include "tiled_ecm/tiler/inside_index.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <string>

namespace tecm {
namespace {

struct Edge {
  Vec2 a, b;
  std::uint32_t ring;  ///< index over every obstacle's rings
};

/// The winding number of each ring around q, for the rings a ray crossed.
using Windings = std::vector<std::pair<std::uint32_t, int>>;

/// Counts a crossing of edge e right of q: +1 upward, -1 downward.
void add_crossing(Windings& w, const Edge& e) {
  const int dir = e.b.y > e.a.y ? 1 : -1;
  for (auto& [ring, count] : w)
    if (ring == e.ring) {
      count += dir;
      return;
    }
  w.emplace_back(e.ring, dir);
}

/// -1 no crossing, 1 crossing (the edge is right of q on q's horizontal
/// line, half-open in y), 0 q lies on the edge.
int crossing(const Edge& e, const Vec2& q) {
  const long double cross = (static_cast<long double>(e.b.x) - e.a.x) * (static_cast<long double>(q.y) - e.a.y) -
                            (static_cast<long double>(e.b.y) - e.a.y) * (static_cast<long double>(q.x) - e.a.x);
  if (cross == 0 && std::min(e.a.x, e.b.x) <= q.x && q.x <= std::max(e.a.x, e.b.x) && std::min(e.a.y, e.b.y) <= q.y &&
      q.y <= std::max(e.a.y, e.b.y))
    return 0;
  if ((e.a.y > q.y) == (e.b.y > q.y)) return -1;
  return (e.b.y > e.a.y ? cross > 0 : cross < 0) ? 1 : -1;
}

/// What a query collects from the filter.
struct Query {
  RTCIntersectContext context;  // first: Embree hands this pointer back
  const std::vector<Edge>* edges;
  Vec2 q;
  std::vector<std::uint32_t> seen;  // edges decided already (a quad is two triangles)
  Windings windings;
  bool on_edge = false;
};

void filter(const RTCFilterFunctionNArguments* args) {
  auto* query = reinterpret_cast<Query*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    args->valid[i] = 0;  // reject: keep traversing
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    if (std::find(query->seen.begin(), query->seen.end(), prim) != query->seen.end()) continue;
    query->seen.push_back(prim);
    const Edge& e = (*query->edges)[prim];
    const int c = crossing(e, query->q);
    if (c == 0) query->on_edge = true;
    if (c == 1) add_crossing(query->windings, e);
  }
}

}  // namespace

struct InsideIndex::Impl {
  std::vector<Edge> edges;  // walls in Embree, indexed by primitive id
  // Edges whose height is below the pad: a wall that thin could round to a
  // plane the ray runs in, so they are tested directly (sorted by lower y).
  // Exactly horizontal edges never cross a horizontal ray: left out.
  std::vector<Edge> flat;
  std::vector<Edge> all;    // every edge, for the brute-force reference
  std::vector<std::uint32_t> ring_obstacle;  // per ring: its obstacle
  std::vector<char> ring_hole;               // per ring: a hole (not the outer ring)
  /// Nonzero winding, holes subtracting: q is in an obstacle when some
  /// obstacle's outer ring winds around it and none of that obstacle's holes do.
  bool inside_of(const Windings& w) const {
    for (const auto& [ring, count] : w) {
      if (count == 0 || ring_hole[ring]) continue;
      const std::uint32_t o = ring_obstacle[ring];
      bool in_hole = false;
      for (const auto& [other, c] : w) in_hole = in_hole || (c != 0 && ring_hole[other] && ring_obstacle[other] == o);
      if (!in_hole) return true;
    }
    return false;
  }
  std::vector<Edge> horizontal;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Vec2 origin;
  double pad = 0;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

InsideIndex::InsideIndex(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
InsideIndex::~InsideIndex() = default;

Status InsideIndex::build(const std::vector<ObstacleRings>& obstacles, int threads, std::unique_ptr<InsideIndex>& out) {
  auto impl = std::make_unique<Impl>();
  Bbox box;
  for (std::uint32_t o = 0; o < obstacles.size(); ++o)
    for (std::size_t k = 0; k < obstacles[o].size(); ++k) {
      const auto& ring = obstacles[o][k];
      const auto r = static_cast<std::uint32_t>(impl->ring_obstacle.size());
      impl->ring_obstacle.push_back(o);
      impl->ring_hole.push_back(k > 0);
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Vec2 a = ring[i], b = ring[(i + 1) % ring.size()];
        if (a == b) continue;
        impl->all.push_back({a, b, r});
        box.add(a.x, a.y);
      }
    }
  impl->origin = box.empty() ? Vec2{0, 0} : Vec2{0.5 * (box.xmin + box.xmax), 0.5 * (box.ymin + box.ymax)};
  // Far above float error (about 1e-7 of the extent), far below any feature we test.
  impl->pad = 1e-5 * std::max(1.0, box.extent());
  for (const Edge& e : impl->all) {
    if (e.a.y == e.b.y) {
      impl->horizontal.push_back(e);
      continue;
    }
    (std::fabs(e.b.y - e.a.y) < impl->pad ? impl->flat : impl->edges).push_back(e);
  }
  std::sort(impl->horizontal.begin(), impl->horizontal.end(),
            [](const Edge& x, const Edge& y) { return x.a.y < y.a.y; });
  std::sort(impl->flat.begin(), impl->flat.end(),
            [](const Edge& x, const Edge& y) { return std::min(x.a.y, x.b.y) < std::min(y.a.y, y.b.y); });
  const std::string config = fmt::format("threads={}", std::max(0, threads));
  impl->device = rtcNewDevice(config.c_str());
  if (!impl->device) return Status::internal("Embree: cannot create a device");
  impl->scene = rtcNewScene(impl->device);
  rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl->scene, RTC_BUILD_QUALITY_MEDIUM);
  if (!impl->edges.empty()) {
    RTCGeometry geom = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_QUAD);
    const std::size_t n = impl->edges.size();
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * n));
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 4 * sizeof(unsigned), n));
    if (!v || !idx) {
      rtcReleaseGeometry(geom);
      return Status::internal(fmt::format("Embree: cannot allocate {} walls", n));
    }
    for (std::size_t i = 0; i < n; ++i) {
      const Edge& e = impl->edges[i];
      const double len = std::hypot(e.b.x - e.a.x, e.b.y - e.a.y);
      const double dx = (e.b.x - e.a.x) / len * impl->pad, dy = (e.b.y - e.a.y) / len * impl->pad;
      const double x0 = e.a.x - dx - impl->origin.x, y0 = e.a.y - dy - impl->origin.y;
      const double x1 = e.b.x + dx - impl->origin.x, y1 = e.b.y + dy - impl->origin.y;
      const float quad[12] = {static_cast<float>(x0), static_cast<float>(y0), 0.f, static_cast<float>(x1),
                              static_cast<float>(y1), 0.f, static_cast<float>(x1), static_cast<float>(y1), 1.f,
                              static_cast<float>(x0), static_cast<float>(y0), 1.f};
      std::copy(quad, quad + 12, v + 12 * i);
      for (unsigned k = 0; k < 4; ++k) idx[4 * i + k] = static_cast<unsigned>(4 * i + k);
    }
    rtcSetGeometryIntersectFilterFunction(geom, filter);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl->scene);
  const RTCError err = rtcGetDeviceError(impl->device);
  if (err != RTC_ERROR_NONE)
    return Status::internal(fmt::format("Embree: scene build failed, error {}", static_cast<int>(err)));
  out.reset(new InsideIndex(std::move(impl)));
  return {};
}

bool InsideIndex::inside(const Vec2& q) const {
  const Impl& m = *impl_;
  if (m.all.empty()) return false;
  Query query;
  rtcInitIntersectContext(&query.context);
  query.edges = &m.edges;
  query.q = q;
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(q.x - m.origin.x - 2 * m.pad);
  rh.ray.org_y = static_cast<float>(q.y - m.origin.y);
  rh.ray.org_z = 0.5f;
  rh.ray.dir_x = 1;
  rh.ray.tnear = 0;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = ~0u;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  if (!m.edges.empty()) rtcIntersect1(m.scene, &query.context, &rh);
  // Thin edges near q's height, directly.
  auto it = std::lower_bound(m.flat.begin(), m.flat.end(), q.y - 2 * m.pad,
                             [](const Edge& e, double y) { return std::min(e.a.y, e.b.y) < y; });
  for (; it != m.flat.end() && std::min(it->a.y, it->b.y) <= q.y; ++it) {
    const int c = crossing(*it, q);
    if (c == 0) query.on_edge = true;
    if (c == 1) add_crossing(query.windings, *it);
  }
  if (query.on_edge) return true;
  // A point on an exactly horizontal edge is on the boundary too.
  return m.inside_of(query.windings) || on_horizontal_edge(q);
}

bool InsideIndex::on_horizontal_edge(const Vec2& q) const {
  const auto& h = impl_->horizontal;
  auto it = std::lower_bound(h.begin(), h.end(), q.y, [](const Edge& e, double y) { return e.a.y < y; });
  for (; it != h.end() && it->a.y == q.y; ++it)
    if (std::min(it->a.x, it->b.x) <= q.x && q.x <= std::max(it->a.x, it->b.x)) return true;
  return false;
}

bool InsideIndex::inside_brute_force(const Vec2& q) const {
  Windings w;
  for (const Edge& e : impl_->all) {
    const int c = crossing(e, q);
    if (c == 0) return true;
    if (c == 1) add_crossing(w, e);
  }
  return impl_->inside_of(w);
}

}  // namespace tecm
