#include "tiled_ecm/backends/backend.h"
#include "tiled_ecm/src/medial_axis.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tiled_ecm/io/pri_reader.h"
#include "tiled_ecm/src/kernel/node_geometry.h"
#include "tiled_ecm/src/pipeline/pipeline.h"
#include "tests/test_util.h"

namespace tecm {
namespace {

Ecm build(const std::string& text, BuildResult* result_out = nullptr) {
  Scene scene;
  EXPECT_TRUE(read_pri_text(text, "t.pri", scene).ok());
  BuildResult r;
  BuildOptions o;
  const Status s = build_single_tile(scene, o, r);
  EXPECT_TRUE(s.ok()) << s.to_string();
  EXPECT_EQ(r.ecm.validate(), "");
  if (result_out) *result_out = r;
  return r.ecm;
}

/// The scene normalized into `sites`, and Boost's diagram of them.
Diagram boost_diagram(const Scene& scene, Sites& sites) {
  NormalizeReport report;
  EXPECT_TRUE(normalize(scene, {}, sites, report).ok());
  Status error;
  Diagram d;
  EXPECT_TRUE(make_backend("boost", error)->build(TileInput::whole(sites), d).ok());
  return d;
}

std::vector<const EcmVertex*> with_degree(const Ecm& e, std::uint32_t degree) {
  std::vector<const EcmVertex*> out;
  for (const EcmVertex& v : e.vertices)
    if (v.degree == degree) out.push_back(&v);
  return out;
}

// A channel one grid step wide far from the origin: the circle touching its
// two walls and its floor is centred half a step above the floor.  CGAL's
// double-precision position there came out 2.5 steps *below* it (found by
// fuzzing), which picked the mirror-image root; the solver must still find the
// circle that touches the segments themselves, not just their lines.
TEST(NodeGeometry, ACoarseHintStillGivesTheCircleThatTouchesTheSegments) {
  const std::int64_t X = -103803596, Y = -495545517;
  Sites sites;
  sites.points = {{X, Y}, {X, Y + 123}, {X + 1, Y}, {X + 1, Y + 123}};
  sites.segments = {{1, 0, SegmentSide::left}, {0, 2, SegmentSide::left}, {2, 3, SegmentSide::left}};
  const SiteId ids[3] = {segment_site(0), segment_site(1), segment_site(2)};
  for (const Vec2 hint : {Vec2{X + 0.5, Y + 0.5}, Vec2{X + 0.5041, Y - 2.4959}, Vec2{X + 0.5, Y - 40.0}}) {
    NodeSolution sol;
    ASSERT_TRUE(solve_node(sites, ids, hint, sol));
    EXPECT_EQ(sol.q.x, static_cast<long double>(X) + 0.5L) << "hint y - Y = " << hint.y - Y;
    EXPECT_EQ(sol.q.y, static_cast<long double>(Y) + 0.5L) << "hint y - Y = " << hint.y - Y;
    EXPECT_EQ(sol.r, 0.5L);
  }
}

TEST(MedialAxis, SquareRoomWithASquareObstacle) {
  // Room [0,10]^2, obstacle [4,6]^2.  On paper: a dead end (degree 1,
  // clearance 0) in each room corner; a degree-3 vertex on each diagonal at
  // t = 8 - 4 sqrt(2) from the corner, equidistant to two walls and the
  // obstacle's corner; two event points on each side where the obstacle
  // side's perpendiculars at its ends cross the MA, e.g. (2, 4) and (2, 6).
  const Ecm e = build("boundary 0 0 10 0 10 10 0 10\nrect 4 4 6 6\n");
  ASSERT_EQ(e.components.size(), 1u);
  const auto ends = with_degree(e, 1);
  const auto joints = with_degree(e, 3);
  ASSERT_EQ(ends.size(), 4u);
  ASSERT_EQ(joints.size(), 4u);
  ASSERT_EQ(e.vertices.size(), 8u);
  EXPECT_EQ(e.edges.size(), 8u);
  EXPECT_EQ(e.event_points, 8u);
  for (const EcmVertex* v : ends) {
    EXPECT_TRUE((v->x == 0 || v->x == 10) && (v->y == 0 || v->y == 10)) << v->x << " " << v->y;
    EXPECT_EQ(v->clearance, 0);
  }
  const double t = 8 - 4 * std::sqrt(2.0);
  for (const EcmVertex* v : joints) {
    const double dx = std::min(v->x, 10 - v->x), dy = std::min(v->y, 10 - v->y);
    EXPECT_NEAR(dx, t, 1e-12);
    EXPECT_NEAR(dy, t, 1e-12);
    EXPECT_NEAR(v->clearance, t, 1e-12);
  }
  // The event points, each with clearance 2.
  std::vector<std::pair<double, double>> events;
  for (const EcmEdge& edge : e.edges)
    for (std::uint32_t k = 1; k + 1 < edge.node_count; ++k) {
      const EcmNode& n = e.nodes[edge.node_offset + k];
      events.push_back({std::round(n.x * 1e9) / 1e9, std::round(n.y * 1e9) / 1e9});
      EXPECT_NEAR(n.clearance, 2, 1e-12);
    }
  std::sort(events.begin(), events.end());
  const std::vector<std::pair<double, double>> expected{{2, 4}, {2, 6}, {4, 2}, {4, 8}, {6, 2}, {6, 8}, {8, 4}, {8, 6}};
  EXPECT_EQ(events, expected);
}


TEST(MedialAxis, CorridorRoom) {
  // A 100 x 10 room: the midline y = 5 between two degree-3 vertices at
  // clearance 5, and four dead ends in the corners.  No event points.
  const Ecm e = build("boundary 0 0 100 0 100 10 0 10\n");
  ASSERT_EQ(with_degree(e, 1).size(), 4u);
  const auto joints = with_degree(e, 3);
  ASSERT_EQ(joints.size(), 2u);
  EXPECT_EQ(e.edges.size(), 5u);
  EXPECT_EQ(e.event_points, 0u);
  for (const EcmVertex* v : joints) {
    EXPECT_NEAR(v->y, 5, 1e-12);
    EXPECT_NEAR(std::min(v->x, 100 - v->x), 5, 1e-12);
    EXPECT_NEAR(v->clearance, 5, 1e-12);
  }
  const auto middle = std::find_if(e.edges.begin(), e.edges.end(), [&](const EcmEdge& x) {
    return e.vertices[x.v0].degree == 3 && e.vertices[x.v1].degree == 3;
  });
  ASSERT_NE(middle, e.edges.end());
  EXPECT_NEAR(middle->length, 90, 1e-9);
  EXPECT_NEAR(middle->min_clearance, 5, 1e-12);
  // Closest points: the two walls, on the correct sides of the direction of travel.
  const EcmNode& n = e.nodes[middle->node_offset];
  const bool eastward = e.vertices[middle->v1].x > e.vertices[middle->v0].x;
  EXPECT_NEAR(n.left_y, eastward ? 10 : 0, 1e-12);
  EXPECT_NEAR(n.right_y, eastward ? 0 : 10, 1e-12);
}

TEST(MedialAxis, LShapedRoomHasDeadEndsInItsConvexCorners) {
  // Arms 10 wide.  Dead ends in the five convex corners; the reflex corner
  // (10, 10) bends the axis: a vertex on the diagonal at t = 10 (2 - sqrt 2),
  // parabolas to event points (10, 5) and (5, 10), then the arms' midlines to
  // vertices (15, 5) and (5, 15).
  const Ecm e = build("boundary 0 0 20 0 20 10 10 10 10 20 0 20\n");
  const auto ends = with_degree(e, 1);
  ASSERT_EQ(ends.size(), 5u);
  for (const EcmVertex* v : ends) EXPECT_EQ(v->clearance, 0);
  const auto joints = with_degree(e, 3);
  ASSERT_EQ(joints.size(), 3u);
  EXPECT_EQ(e.edges.size(), 7u);
  EXPECT_EQ(e.event_points, 2u);
  const double t = 10 * (2 - std::sqrt(2.0));
  int diagonal = 0, arms = 0;
  for (const EcmVertex* v : joints) {
    if (std::fabs(v->x - t) < 1e-12 && std::fabs(v->y - t) < 1e-12) ++diagonal;
    if ((std::fabs(v->x - 15) < 1e-12 && std::fabs(v->y - 5) < 1e-12) ||
        (std::fabs(v->x - 5) < 1e-12 && std::fabs(v->y - 15) < 1e-12))
      ++arms;
  }
  EXPECT_EQ(diagonal, 1);
  EXPECT_EQ(arms, 2);
}

TEST(MedialAxis, TwoRoomsJoinedByADoor) {
  // A wall at x = 10 with a door from y = 4 to 6: one component, and the axis
  // passes through the door's middle with the door's half width as clearance.
  const Ecm e = build("boundary 0 0 20 0 20 10 0 10\nsegment 10 0 10 4\nsegment 10 6 10 10\n");
  EXPECT_EQ(e.components.size(), 1u);
  bool through = false;
  for (const EcmEdge& edge : e.edges)
    for (std::uint32_t k = 0; k + 1 < edge.node_count; ++k) {
      const EcmNode &a = e.nodes[edge.node_offset + k], &b = e.nodes[edge.node_offset + k + 1];
      if ((a.x - 10) * (b.x - 10) <= 0 && std::fabs(a.y - 5) < 1e-12 && std::fabs(b.y - 5) < 1e-12) {
        through = true;
        EXPECT_NEAR(edge.min_clearance, 1, 1e-12);
      }
    }
  EXPECT_TRUE(through);
}

Ecm build_family(gen::Family f, std::uint64_t n, std::uint64_t seed = 1) {
  const Scene scene = test::generated(test::config(f, n, seed));
  BuildResult r;
  const Status s = build_single_tile(scene, {}, r);
  EXPECT_TRUE(s.ok()) << s.to_string();
  EXPECT_EQ(r.ecm.validate(), "");
  return r.ecm;
}

TEST(MedialAxis, CoCircularPointsGiveOneVertexAtTheCentre) {
  for (std::uint64_t n : {4u, 5u, 16u, 64u, 512u}) {
    const Ecm e = build_family(gen::Family::degpoints, n);
    const gen::LatticeCircle c = gen::lattice_circle(n);
    int at_centre = 0;
    for (const EcmVertex& v : e.vertices)
      if (std::hypot(v.x, v.y) < 1e-9 * static_cast<double>(c.radius)) {
        ++at_centre;
        EXPECT_EQ(v.degree, n);
        EXPECT_NEAR(v.clearance, static_cast<double>(c.radius), 1e-9 * static_cast<double>(c.radius));
      }
    EXPECT_EQ(at_centre, 1) << "n = " << n << ": one vertex, no flower";
    for (const EcmVertex& v : e.vertices)  // nothing else near the centre: no weave
      if (std::hypot(v.x, v.y) >= 1e-9 * static_cast<double>(c.radius)) {
        EXPECT_GT(std::hypot(v.x, v.y), 0.5 * static_cast<double>(c.radius)) << "n = " << n;
      }
  }
}

TEST(MedialAxis, SegmentsMeetingAtOnePointGiveOneVertexThere) {
  for (std::uint64_t n : {4u, 16u, 100u, 512u}) {
    const Ecm e = build_family(gen::Family::degsegments, n);
    int at_centre = 0;
    for (const EcmVertex& v : e.vertices)
      if (v.x == 0 && v.y == 0) {
        ++at_centre;
        EXPECT_EQ(v.degree, n);
        EXPECT_EQ(v.clearance, 0);
      }
    EXPECT_EQ(at_centre, 1) << "n = " << n;
  }
}

TEST(MedialAxis, SquareJunctionsAreSingleDegreeFourVertices) {
  const std::uint64_t n = 6;
  const Ecm e = build_family(gen::Family::aa, n);
  int junctions = 0;
  for (const EcmVertex& v : e.vertices)
    if (v.degree == 4) {
      ++junctions;
      EXPECT_EQ(std::fmod(v.x, 16.0), 0);
      EXPECT_EQ(std::fmod(v.y, 16.0), 0);
      EXPECT_NEAR(v.clearance, 4 * std::sqrt(2.0), 1e-12);
    }
  EXPECT_EQ(junctions, static_cast<int>((n - 1) * (n - 1)));
  EXPECT_EQ(e.components.size(), 1u);
}

TEST(MedialAxis, OneComponentPerFreeSpaceComponent) {
  for (std::uint64_t k : {1u, 2u, 3u}) {
    const Ecm e = build_family(gen::Family::mccmp, k);
    EXPECT_EQ(e.components.size(), k * k + 3) << "k = " << k << ": two triangles touching at a vertex stay apart";
  }
}

TEST(MedialAxis, TouchingSquaresGiveTheSameEcmAsTheirUnion) {
  const Ecm grid =
      build("boundary -5 -5 25 -5 25 25 -5 25\nrect 0 0 10 10\nrect 10 0 20 10\nrect 0 10 10 20\nrect 10 10 20 20\n");
  const Ecm whole = build("boundary -5 -5 25 -5 25 25 -5 25\npolygon 0 0 20 0 20 20 0 20\n");
  EXPECT_TRUE(grid == whole);
}

TEST(MedialAxis, TranslationAndScalingKeepTheTopology) {
  const Scene base = test::generated(test::config(gen::Family::city, 40, 9));
  BuildResult a, b;
  ASSERT_TRUE(build_single_tile(base, {}, a).ok());
  Scene moved;
  TransformSink t(moved, 4, {3 << 20, -(5 << 20)});
  ASSERT_TRUE(replay(base, t).ok());
  ASSERT_TRUE(build_single_tile(moved, {}, b).ok());
  const Ecm &x = a.ecm, &y = b.ecm;
  ASSERT_EQ(x.vertices.size(), y.vertices.size());
  ASSERT_EQ(x.edges.size(), y.edges.size());
  EXPECT_EQ(x.event_points, y.event_points);
  EXPECT_EQ(x.vertex_sites, y.vertex_sites);
  for (std::size_t i = 0; i < x.vertices.size(); ++i) {
    EXPECT_EQ(x.vertices[i].degree, y.vertices[i].degree);
    EXPECT_NEAR(x.vertices[i].x * 4 + (3 << 20), y.vertices[i].x, 1e-6);
    EXPECT_NEAR(x.vertices[i].clearance * 4, y.vertices[i].clearance, 1e-6);
  }
  for (std::size_t i = 0; i < x.edges.size(); ++i) {
    EXPECT_EQ(x.edges[i].v0, y.edges[i].v0);
    EXPECT_EQ(x.edges[i].node_count, y.edges[i].node_count);
  }
}

TEST(MedialAxis, EveryFamilyBuildsAConsistentEcm) {
  using gen::Family;
  const std::pair<Family, std::uint64_t> cases[] = {{Family::city, 80},   {Family::overlap, 60}, {Family::random, 300},
                                                    {Family::plaza, 1536}, {Family::huge, 3000}};
  for (const auto& [f, n] : cases) {
    const Ecm e = build_family(f, n, 4);
    EXPECT_FALSE(e.edges.empty());
    EXPECT_GE(e.components.size(), 1u);
  }
}

}  // namespace
}  // namespace tecm

#include "tiled_ecm/tiler/inside_index.h"

namespace tecm {
namespace {

/// The medial axis decides "in F" exactly from the free side of each edge's
/// nearest site.  Independently, the Embree inside-obstacle index on the scene
/// as written must agree at every sample point not within snapping distance
/// of an obstacle.
TEST(MedialAxis, FreeSpaceTestAgreesWithEmbreeInsideQueries) {
  using gen::Family;
  for (const auto& [family, size] : {std::pair{Family::city, 300u}, {Family::overlap, 120u}, {Family::mccmp, 3u},
                                     {Family::random, 500u}, {Family::aa, 16u}}) {
    const Scene scene = test::generated(test::config(family, size, 6));
    Sites sites;
    const Diagram d = boost_diagram(scene, sites);
    Ecm ecm;
    std::vector<EdgeSample> samples;
    ASSERT_TRUE(build_ecm(sites, d, ecm, nullptr, &samples).ok());

    const SceneRings rings = scene_rings(scene);
    const auto& obstacles = rings.obstacles;
    const auto& boundary = rings.boundary;
    std::unique_ptr<InsideIndex> index;
    ASSERT_TRUE(InsideIndex::build(obstacles, 1, index).ok());
    std::size_t compared = 0, in_f = 0;
    for (const EdgeSample& s : samples) {
      if (s.clearance <= 4 * sites.grid.step) continue;  // snapping decides there
      const bool embree_free = point_in_ring(s.m, boundary) && !index->inside(s.m);
      EXPECT_EQ(s.in_free_space, embree_free)
          << gen::family_info(family).name << " at (" << s.m.x << ", " << s.m.y << ")";
      ++compared;
      in_f += s.in_free_space;
    }
    EXPECT_GT(compared, 100u);
    EXPECT_GT(in_f, 0u);
    EXPECT_LT(in_f, compared) << "some diagram edges lie inside obstacles";
  }
}

}  // namespace
}  // namespace tecm

#include <random>

namespace tecm {
namespace {

// Two ECM edges can share every node (a lens between two vertices: a point
// obstacle near a wall gives many).  Their order must still be canonical,
// by their pieces' sites, or the arrays change from run to run (parallel_sort
// is not stable): found on a city with 20000 random points, where two runs
// of the same binary wrote different files.
TEST(MedialAxis, EdgesThroughTheSameNodesAreOrderedByTheirSites) {
  Scene scene = test::generated(test::config(gen::Family::city, 3000, 4));
  BuildResult probe;
  ASSERT_TRUE(build_single_tile(scene, {}, probe).ok());
  const Bbox box = [&] {
    Bbox b;
    for (const IPoint& p : probe.sites.points) {
      const Vec2 w = probe.sites.world(p);
      b.add(w.x, w.y);
    }
    return b;
  }();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(box.xmin, box.xmax), uy(box.ymin, box.ymax);
  for (int i = 0; i < 6000; ++i) {
    const double p[2] = {ux(rng), uy(rng)};
    ASSERT_TRUE(scene.add(Kind::point, p).ok());
  }
  BuildResult one, two;
  BuildOptions o1;
  o1.threads = 1;
  ASSERT_TRUE(build_single_tile(scene, o1, one).ok());
  ASSERT_TRUE(build_single_tile(scene, {}, two).ok());
  EXPECT_TRUE(one.ecm == two.ecm) << "one thread and two differ";
  const Ecm& e = one.ecm;
  auto nodes_equal = [&](const EcmEdge& x, const EcmEdge& y) {
    if (x.v0 != y.v0 || x.v1 != y.v1 || x.node_count != y.node_count) return false;
    for (std::uint32_t k = 0; k < x.node_count; ++k) {
      const EcmNode &p = e.nodes[x.node_offset + k], &q = e.nodes[y.node_offset + k];
      if (p.x != q.x || p.y != q.y) return false;
    }
    return true;
  };
  auto sites = [&](const EcmEdge& x) {
    std::vector<std::pair<SiteId, SiteId>> s;
    for (std::uint32_t k = 0; k + 1 < x.node_count; ++k) {
      const EcmNode& n = e.nodes[x.node_offset + k];
      s.push_back(std::minmax(n.left_site, n.right_site));
    }
    return s;
  };
  int ties = 0;
  for (std::size_t i = 0; i + 1 < e.edges.size(); ++i) {
    if (!nodes_equal(e.edges[i], e.edges[i + 1])) continue;
    ++ties;
    EXPECT_LT(sites(e.edges[i]), sites(e.edges[i + 1])) << "edges " << i << " and " << i + 1;
  }
  EXPECT_GT(ties, 10) << "the scene should hold edges through the same nodes";
}

}  // namespace
}  // namespace tecm

namespace tecm {
namespace {

// A single tile's medial axis lies within its sites' box (free space is
// bounded by sites), so a kept edge with an end placed beyond it is a wrong
// vertex, refused as an internal error (CGAL once placed a vertex of two
// nearly collinear walls and a point 10^13 world units out, and the ECM was
// written).  Each vertex of a room's diagram in turn is placed 10^12 steps
// away: no build that succeeds has a vertex beyond the box, and those whose
// moved vertex ends a kept edge name the box.
TEST(MedialAxis, AVertexPlacedBeyondTheSitesBoxIsRefused) {
  Scene scene;
  ASSERT_TRUE(
      read_pri_text("boundary 0 0 10 0 10 10 0 10\npolygon 4 4 6 4 6 6 4 6\npoint 2 7\n", "room.pri", scene).ok());
  Sites sites;
  Diagram d = boost_diagram(scene, sites);
  d.vertex_place.resize(d.vertex_count());
  for (std::uint32_t v = 0; v < d.vertex_count(); ++v)
    ASSERT_TRUE(solve_node(sites, d.sites_of(v), d.vertex_hint[v], d.vertex_place[v]));
  Ecm plain;
  ASSERT_TRUE(build_ecm(sites, d, plain).ok());
  const Bbox box = [&] {
    Bbox b;
    for (const IPoint& p : sites.points) {
      const Vec2 w = sites.world(p);
      b.add(w.x, w.y);
    }
    return b;
  }();
  int refused = 0;
  for (std::uint32_t v = 0; v < d.vertex_count(); ++v) {
    Diagram moved = d;
    moved.vertex_place[v].q.x += 1e12L;
    Ecm ecm;
    const Status s = build_ecm(sites, moved, ecm);
    if (!s.ok()) {
      EXPECT_EQ(s.code(), StatusCode::internal) << s.to_string();
      refused += s.to_string().find("outside the sites' box") != std::string::npos;
      continue;
    }
    for (const EcmVertex& u : ecm.vertices)
      EXPECT_TRUE(u.x >= box.xmin && u.x <= box.xmax && u.y >= box.ymin && u.y <= box.ymax)
          << "vertex " << v << " moved: an ECM vertex at (" << u.x << ", " << u.y << ")";
  }
  EXPECT_GT(refused, 4);
}

}  // namespace
}  // namespace tecm
