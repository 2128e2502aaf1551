// The query library (query/ecm_query.h): hand-worked scenes whose answers are
// computed here by hand, and properties on every generator family checked by
// brute force against the file's obstacles (every site), not against the ECM.
#include "tiled_ecm/query/ecm_query.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <set>
#include <thread>

#include "tests/io/h5_poke.h"
#include "tests/test_util.h"
#include "tiled_ecm/io/ecm_tiles.h"
#include "tiled_ecm/src/pipeline/ecm_file.h"
#include "tiled_ecm/src/pipeline/pipeline.h"

namespace tecm {
namespace {

EcmQuery query_of(const Scene& scene, double tile = 0) {
  BuildOptions options;
  options.tile = tile;
  BuildResult result;
  const Status s = build(scene, options, result);
  EXPECT_TRUE(s.ok()) << s.to_string();
  EcmQuery q;
  const Status o = q.open(ecm_file(std::move(result)));
  EXPECT_TRUE(o.ok()) << o.to_string();
  return q;
}

EcmQuery query_of(const std::string& pri) { return query_of(test::parsed(pri)); }

constexpr double kTol = 1e-9;

/// `count` start and goal pairs drawn uniformly in the file's box.
std::vector<std::pair<Vec2, Vec2>> random_pairs(const EcmFile& f, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(f.info.bbox[0], f.info.bbox[2]), uy(f.info.bbox[1], f.info.bbox[3]);
  std::vector<std::pair<Vec2, Vec2>> pairs;
  for (int i = 0; i < count; ++i) pairs.push_back({{ux(rng), uy(rng)}, {ux(rng), uy(rng)}});
  return pairs;
}

/// The tile-major file of `scene` at `tile` world units, written in `dir`.
std::string tile_major_file(const test::TempDir& dir, const Scene& scene, double tile, const std::string& name,
                            BuildResult* result = nullptr) {
  BuildOptions options;
  options.tile = tile;
  BuildResult built;
  const std::string path = dir.file(name);
  const Status s = build_tile_major(scene, options, {path, {}, "scene", "boost", 64}, built);
  EXPECT_TRUE(s.ok()) << s.to_string();
  if (result) *result = std::move(built);
  return path;
}

/// Four threads routing the pairs on one open query get the lengths one thread gets.
void expect_threads_answer_as_one(const EcmQuery& q, const std::vector<std::pair<Vec2, Vec2>>& pairs) {
  std::vector<double> alone(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) alone[i] = q.route(pairs[i].first, pairs[i].second, 0.25).length;
  std::vector<double> shared(pairs.size(), -1);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = static_cast<std::size_t>(t); i < pairs.size(); i += 4)
        shared[i] = q.route(pairs[i].first, pairs[i].second, 0.25).length;
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(shared, alone);
  EXPECT_GT(std::count_if(alone.begin(), alone.end(), [](double l) { return l > 0; }), 50);
}

// A room 100 x 60 with a 20 x 20 square in its middle.
constexpr const char* kRoom = "pri 1\nboundary 0 0 100 0 100 60 0 60\nrect 40 20 60 40\n";

TEST(Query, NearestAndRetractionInARoomAreThoseWorkedByHand) {
  const EcmQuery q = query_of(kRoom);
  // Left of the square: the wall x = 0 is nearest; the medial axis between it
  // and the square's side x = 40 is x = 20.
  Nearest n = q.nearest({10, 30});
  ASSERT_EQ(n.where, Nearest::Where::free);
  EXPECT_NEAR(n.clearance, 10, kTol);
  EXPECT_NEAR(n.obstacle_point.x, 0, kTol);
  EXPECT_NEAR(n.obstacle_point.y, 30, kTol);
  EXPECT_NEAR(n.retracted.x, 20, kTol);
  EXPECT_NEAR(n.retracted.y, 30, kTol);
  EXPECT_NEAR(n.retracted_clearance, 20, kTol);
  // A rounding's width off the wall (a pair clamped to the box in a city
  // once retracted along the wall from here): on the boundary, not free.
  EXPECT_EQ(q.nearest({1e-13, 30}).where, Nearest::Where::boundary);
  EXPECT_EQ(q.nearest({1e-13, 1e-13}).where, Nearest::Where::boundary);
  EXPECT_EQ(q.nearest({1e-3, 30}).where, Nearest::Where::free);
  // Below the square, nearer the floor: retracts up to y = 10.
  n = q.nearest({50, 3});
  ASSERT_EQ(n.where, Nearest::Where::free);
  EXPECT_NEAR(n.obstacle_point.y, 0, kTol);
  EXPECT_NEAR(n.retracted.x, 50, kTol);
  EXPECT_NEAR(n.retracted.y, 10, kTol);
  // Near the square's corner (40, 20), diagonally out: the corner is nearest,
  // and the point moves away from it along the diagonal until it is as far
  // from the floor y = 0 as from the corner: t = 20 / (1 + 1/sqrt 2) along
  // (-1, -1) / sqrt 2.
  n = q.nearest({38, 18});
  ASSERT_EQ(n.where, Nearest::Where::free);
  EXPECT_NEAR(n.obstacle_point.x, 40, kTol);
  EXPECT_NEAR(n.obstacle_point.y, 20, kTol);
  EXPECT_FALSE(is_segment_site(n.site)) << "a point site (the corner)";
  const double t = 20 / (1 + 1 / std::sqrt(2.0));
  EXPECT_NEAR(n.retracted_clearance, t, 1e-9);
  EXPECT_NEAR(n.retracted.x, 40 - t / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(n.retracted.y, 20 - t / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(n.retracted.y, n.retracted_clearance, 1e-9) << "as far from the floor as from the corner";
  // Inside the square, outside the boundary, on the square's side.
  EXPECT_EQ(q.nearest({50, 30}).where, Nearest::Where::obstacle);
  EXPECT_EQ(q.nearest({-5, 30}).where, Nearest::Where::obstacle);
  EXPECT_EQ(q.nearest({100.5, 70}).where, Nearest::Where::obstacle);
  EXPECT_EQ(q.nearest({40, 30}).where, Nearest::Where::boundary);
  EXPECT_EQ(q.nearest({NAN, 30}).where, Nearest::Where::obstacle);
}

TEST(Query, RouteAroundTheSquareUsesTheWiderSideAndKnowsItsLength) {
  const EcmQuery q = query_of(kRoom);
  const Route r = q.route({10, 30}, {90, 30}, 0);
  ASSERT_EQ(r.outcome, Route::Outcome::found);
  EXPECT_EQ(r.points.front().x, 10);
  EXPECT_EQ(r.points.back().x, 90);
  // The route: 10 to the retraction, then along the medial axis around one
  // side of the square (both sides are alike), 10 back to the goal.  Its ECM
  // part is at least the straight line between the retractions (60) plus the
  // detour to the corridor y = 10 or 50.
  EXPECT_NEAR(r.length - r.ecm_length, 20, kTol);
  EXPECT_GT(r.ecm_length, 60 + 2 * 10);
  for (const Vec2& p : r.points) EXPECT_TRUE(q.nearest(p).where == Nearest::Where::free) << p.x << " " << p.y;
  // The corridors beside the square are 20 wide: a disk of radius 9.5 passes,
  // one of 10.5 does not fit at the start (its clearance is 10).
  EXPECT_EQ(q.route({20, 30}, {80, 30}, 9.5).outcome, Route::Outcome::found);
  EXPECT_EQ(q.route({20, 30}, {80, 30}, 10.5).outcome, Route::Outcome::no_path);
  EXPECT_EQ(q.route({10, 30}, {80, 30}, 10.5).outcome, Route::Outcome::start_too_close);
  EXPECT_EQ(q.route({20, 30}, {95, 30}, 10.5).outcome, Route::Outcome::goal_too_close);
  EXPECT_EQ(q.route({50, 30}, {80, 30}, 0).outcome, Route::Outcome::start_not_free);
  EXPECT_EQ(q.route({10, 30}, {50, 30}, 0).outcome, Route::Outcome::goal_not_free);
}

TEST(Query, ADoorNarrowerThanTheDiskIsNoPathAndAWiderOneIsAPath) {
  // Two rooms joined by a door 10 wide (y 45..55) in a wall 10 thick.
  const EcmQuery q = query_of("pri 1\nboundary 0 0 200 0 200 100 0 100\nrect 95 0 105 45\nrect 95 55 105 100\n");
  const Route wide = q.route({50, 50}, {150, 50}, 4.9);
  ASSERT_EQ(wide.outcome, Route::Outcome::found);
  bool through = false;
  for (const Vec2& p : wide.points) through |= p.x >= 95 && p.x <= 105 && p.y > 45 && p.y < 55;
  EXPECT_TRUE(through) << "the route goes through the door";
  EXPECT_EQ(q.route({50, 50}, {150, 50}, 5.1).outcome, Route::Outcome::no_path);
  // Within one room the wide disk still finds its way.
  EXPECT_EQ(q.route({30, 50}, {70, 50}, 20).outcome, Route::Outcome::found);
}

TEST(Query, APartOfAnEdgeThroughAGapNarrowerThanTheDiskIsNotUsed) {
  // Two point obstacles 8 apart.  Start and goal retract onto their
  // bisector, the edge between them, either side of the gap (from A,
  // through (40, 49.9), to y = 50 at clearance about 11): that part of the
  // edge has no node, and its least clearance, 4, lies between its ends.
  const EcmQuery q = query_of("pri 1\nboundary 0 0 100 0 100 100 0 100\npoint 50 46\npoint 50 54\n");
  const Vec2 s{40, 49.9}, g{60, 49.9};
  ASSERT_EQ(q.nearest(s).where, Nearest::Where::free);
  EXPECT_EQ(q.nearest(s).edge, q.nearest(g).edge) << "both on the edge between the points";
  EXPECT_GT(q.nearest(s).retracted_clearance, 10.9);
  // A disk of radius 3 passes the gap (8 >= 6): straight through.
  const Route narrow = q.route(s, g, 3);
  ASSERT_EQ(narrow.outcome, Route::Outcome::found);
  EXPECT_LT(narrow.length, 25);
  // One of radius 5 does not (8 < 10): around a point, at least 5 from both.
  const Route wide = q.route(s, g, 5);
  ASSERT_EQ(wide.outcome, Route::Outcome::found);
  EXPECT_GT(wide.length, 30);
  ShortestPath sp;
  ASSERT_TRUE(shortest_path(wide, sp).ok());
  for (const Vec2& p : sp.points)
    for (const Vec2& o : {Vec2{50, 46}, Vec2{50, 54}})
      EXPECT_GE(std::hypot(p.x - o.x, p.y - o.y), 5 - 1e-9) << "at (" << p.x << ", " << p.y << ")";
  for (std::size_t k = 1; k < sp.points.size(); ++k)
    EXPECT_FALSE(sp.points[k - 1].x < 50 && sp.points[k].x >= 50 && std::abs(sp.points[k].y - 50) < 4)
        << "through the gap";
}

TEST(Query, TwoComponentsHaveNoPathBetweenThem) {
  // A thick ring: the free space inside its hole is a component of its own.
  const EcmQuery q = query_of(
      "pri 1\nboundary 0 0 200 0 200 100 0 100\npolygon 40 10 160 10 160 90 40 90\nhole 60 30 140 30 140 70 60 70\n");
  EXPECT_EQ(q.nearest({50, 50}).where, Nearest::Where::obstacle) << "the ring itself";
  EXPECT_EQ(q.nearest({100, 50}).where, Nearest::Where::free) << "its hole";
  EXPECT_EQ(q.route({20, 50}, {100, 50}, 0).outcome, Route::Outcome::no_path);
  EXPECT_EQ(q.route({80, 50}, {120, 50}, 0).outcome, Route::Outcome::found);
  EXPECT_EQ(q.route({20, 50}, {180, 50}, 0).outcome, Route::Outcome::found);
}

TEST(Query, LandmarksInTheLargerComponentLeaveTheOtherOneItsRoutes) {
  // The landmarks lie around the outside; the hole has none and keeps the
  // straight heuristic, and a way between the two is no path at once.
  EcmQuery q = query_of(
      "pri 1\nboundary 0 0 200 0 200 100 0 100\npolygon 40 10 160 10 160 90 40 90\nhole 60 30 140 30 140 70 60 70\n");
  const Route inside = q.route({80, 50}, {120, 50}, 0), around = q.route({20, 50}, {180, 50}, 0);
  q.prepare_landmarks(8, 2);
  EXPECT_GE(q.landmarks(), 4u);
  const Route out_in = q.route({20, 50}, {100, 50}, 0), in_out = q.route({100, 50}, {20, 50}, 0);
  EXPECT_EQ(out_in.outcome, Route::Outcome::no_path);
  EXPECT_EQ(in_out.outcome, Route::Outcome::no_path);
  EXPECT_EQ(in_out.searched, 0u) << "the hole's vertices cannot reach the goal: none is searched";
  const Route inside2 = q.route({80, 50}, {120, 50}, 0), around2 = q.route({20, 50}, {180, 50}, 0);
  ASSERT_EQ(inside2.outcome, Route::Outcome::found);
  ASSERT_EQ(around2.outcome, Route::Outcome::found);
  EXPECT_EQ(inside2.length, inside.length);
  EXPECT_EQ(around2.length, around.length);
  EXPECT_LE(around2.searched, around.searched);
  q.prepare_landmarks(0);
  EXPECT_EQ(q.landmarks(), 0u);
  EXPECT_EQ(q.route({20, 50}, {180, 50}, 0).searched, around.searched);
}

TEST(Query, ShortestPathsForAPointAreThoseWorkedByHand) {
  ShortestPath sp;
  // An empty room: the straight line.
  const EcmQuery empty = query_of("pri 1\nboundary 0 0 100 0 100 60 0 60\n");
  ASSERT_TRUE(shortest_path(empty.route({10, 10}, {90, 50}, 0), sp).ok());
  ASSERT_EQ(sp.points.size(), 2u);
  EXPECT_NEAR(sp.length, std::hypot(80.0, 40.0), kTol);
  // Around the square: tangent to its two near corners.
  const EcmQuery room = query_of(kRoom);
  ASSERT_TRUE(shortest_path(room.route({10, 30}, {90, 30}, 0), sp).ok());
  EXPECT_NEAR(sp.length, 2 * std::sqrt(30.0 * 30 + 10 * 10) + 20, kTol);
  ASSERT_EQ(sp.points.size(), 4u);
  EXPECT_NEAR(std::abs(sp.points[1].y - 30), 10, kTol) << "a corner of the square";
  // Through a door: straight where the line passes it, else by its corners.
  const EcmQuery door = query_of("pri 1\nboundary 0 0 200 0 200 100 0 100\nrect 95 0 105 45\nrect 95 55 105 100\n");
  ASSERT_TRUE(shortest_path(door.route({10, 10}, {190, 90}, 0), sp).ok());
  EXPECT_NEAR(sp.length, std::hypot(180.0, 80.0), kTol) << "the line passes the door";
  ASSERT_TRUE(shortest_path(door.route({10, 10}, {190, 10}, 0), sp).ok());
  EXPECT_NEAR(sp.length, 2 * std::hypot(85.0, 35.0) + 10, kTol);
  ASSERT_EQ(sp.points.size(), 4u);
  EXPECT_NEAR(sp.points[1].x, 95, kTol);
  EXPECT_NEAR(sp.points[1].y, 45, kTol);
  EXPECT_NEAR(sp.points[2].x, 105, kTol);
  EXPECT_NEAR(sp.points[2].y, 45, kTol);
  // A route that was not found has no shortest path.
  EXPECT_FALSE(shortest_path(door.route({10, 10}, {190, 10}, 6), sp).ok());
}

/// A path's pieces, for failure messages.
std::string describe(const ShortestPath& sp) {
  std::string t;
  for (const ShortestPath::Piece& p : sp.pieces)
    t += (p.kind == ShortestPath::Piece::Kind::arc ? "\n  arc " : "\n  segment ") + std::to_string(p.from.x) + " " +
         std::to_string(p.from.y) + " -> " + std::to_string(p.to.x) + " " + std::to_string(p.to.y) +
         (p.kind == ShortestPath::Piece::Kind::arc
              ? " around " + std::to_string(p.center.x) + " " + std::to_string(p.center.y) + (p.ccw ? " ccw" : " cw")
              : std::string()) +
         ", length " + std::to_string(p.length);
  return t;
}

/// The point j/n of the way along a piece of a disk's path (arcs of the
/// given radius around their centre).
Vec2 along(const ShortestPath::Piece& piece, double radius, int j, int n) {
  if (piece.kind == ShortestPath::Piece::Kind::segment)
    return {piece.from.x + (piece.to.x - piece.from.x) * j / n, piece.from.y + (piece.to.y - piece.from.y) * j / n};
  const double a0 = std::atan2(piece.from.y - piece.center.y, piece.from.x - piece.center.x);
  const double a = a0 + (piece.ccw ? 1 : -1) * (piece.length / radius) * j / n;
  return {piece.center.x + radius * std::cos(a), piece.center.y + radius * std::sin(a)};
}

/// A route's corridor, for failure messages.
std::string portals(const Route& rt) {
  std::string t;
  for (const auto& pp : rt.corridor)
    t += "\n  portal " + std::to_string(pp.at.x) + " " + std::to_string(pp.at.y) + " L " + std::to_string(pp.left.x) +
         " " + std::to_string(pp.left.y) + " R " + std::to_string(pp.right.x) + " " + std::to_string(pp.right.y) +
         (pp.left_corner ? " Lc" : "") + (pp.right_corner ? " Rc" : "");
  return t;
}

TEST(Query, ShortestPathsForADiskAreThoseWorkedByHand) {
  ShortestPath sp;
  const double r = 5;
  // An empty room: the straight line, no arc.
  const EcmQuery empty = query_of("pri 1\nboundary 0 0 100 0 100 60 0 60\n");
  ASSERT_TRUE(shortest_path(empty.route({10, 10}, {90, 50}, r), sp).ok());
  ASSERT_EQ(sp.pieces.size(), 1u);
  EXPECT_NEAR(sp.length, std::hypot(80.0, 40.0), kTol);
  // Past the square from (10, 30) to (90, 30): a tangent to the circle of
  // radius 5 around a near corner, an arc, 20 along the side at distance 5,
  // an arc, a tangent.  The tangent from S to a circle of radius r at
  // distance d is sqrt(d^2 - r^2) long and turns asin(r / d) from the line
  // to the centre; the arc turns back by that whole angle.
  const EcmQuery room = query_of(kRoom);
  ASSERT_TRUE(shortest_path(room.route({10, 30}, {90, 30}, r), sp).ok());
  const double d = std::sqrt(30.0 * 30 + 10 * 10), turn = std::atan2(10.0, 30.0) + std::asin(r / d);
  EXPECT_NEAR(sp.length, 2 * (std::sqrt(d * d - r * r) + r * turn) + 20, 1e-9)
      << describe(sp) << portals(room.route({10, 30}, {90, 30}, r));
  ASSERT_EQ(sp.pieces.size(), 5u);
  EXPECT_EQ(sp.pieces[1].kind, ShortestPath::Piece::Kind::arc);
  EXPECT_NEAR(std::abs(sp.pieces[1].center.y - 30), 10, kTol) << "around a corner of the square";
  EXPECT_NEAR(sp.pieces[2].length, 20, 1e-9);
  EXPECT_NEAR(std::abs(sp.pieces[2].from.y - 30), 15, 1e-9) << "along the side at distance r";
  // One corner only: from below left to above right of the square's
  // lower right corner (60, 20), the obstacle on the path's left.
  ASSERT_TRUE(shortest_path(room.route({30, 5}, {75, 45}, r), sp).ok());
  ASSERT_EQ(sp.pieces.size(), 3u) << "two tangent segments and an arc";
  EXPECT_TRUE(sp.pieces[1].ccw);
  EXPECT_NEAR(sp.pieces[1].center.x, 60, kTol);
  EXPECT_NEAR(sp.pieces[1].center.y, 20, kTol);
  const Vec2 s{30, 5}, g{75, 45}, c{60, 20};
  const double ds = std::hypot(c.x - s.x, c.y - s.y), dg = std::hypot(c.x - g.x, c.y - g.y);
  // The arc: the angle between the two tangent points as seen from c.
  const double to_s = std::atan2(s.y - c.y, s.x - c.x), to_g = std::atan2(g.y - c.y, g.x - c.x);
  const double at_s = to_s + std::acos(r / ds), at_g = to_g - std::acos(r / dg);  // tangent points, ccw from s
  double sweep = at_g - at_s;
  while (sweep < 0) sweep += 2 * M_PI;
  EXPECT_NEAR(sp.length, std::sqrt(ds * ds - r * r) + r * sweep + std::sqrt(dg * dg - r * r), 1e-9);
  // Through a door of width 10 for a disk of radius 4: by its corners.
  const EcmQuery door = query_of("pri 1\nboundary 0 0 200 0 200 100 0 100\nrect 95 0 105 45\nrect 95 55 105 100\n");
  ASSERT_TRUE(shortest_path(door.route({10, 10}, {190, 10}, 4), sp).ok());
  EXPECT_LT(sp.length, door.route({10, 10}, {190, 10}, 4).length);
  for (const Vec2& q : sp.points) EXPECT_LE(q.y, 51) << "below the door's top at 55, less the radius";
  // A door exactly as wide as the disk (10 = 2 x 5): straight through its
  // middle, touching both sides (the polygon around the corners must not
  // close it).
  ASSERT_TRUE(shortest_path(door.route({50, 50}, {150, 50}, 5), sp).ok());
  EXPECT_NEAR(sp.length, 100, 1e-9) << describe(sp);
  for (const Vec2& q : sp.points) EXPECT_NEAR(q.y, 50, 1e-9);
  // From below the door's middle to above it on the other side: around
  // both door corners it passes, 5 from each.
  ASSERT_TRUE(shortest_path(door.route({50, 20}, {150, 80}, 5), sp).ok());
  for (const ShortestPath::Piece& p : sp.pieces) {
    if (p.kind != ShortestPath::Piece::Kind::arc) continue;
    EXPECT_EQ(std::abs(p.center.x - 100), 5) << describe(sp);
  }
  EXPECT_LT(sp.length, door.route({50, 20}, {150, 80}, 5).length);
  // Just under the end of a thin wall hanging from the top (x = 50, down to
  // y = 9), at y = 8: the disk of radius 2 must dip to pass 2 below it.  The
  // legs from the wall's end turn half a turn there (from the event point at
  // (41, 9) to the one at (59, 9), with no node between), one way going
  // east, the other going west: the circle's points must go round its
  // bottom, not over its top.  Tangents from both ends to that circle and an
  // arc of twice the angle each tangent makes with the horizontal.
  const EcmQuery wall = query_of("pri 1\nboundary 0 0 100 0 100 60 0 60\nsegment 50 9 50 60\n");
  const double to_end = std::hypot(40.0, 1.0), tilt = std::asin(2 / to_end) - std::atan2(1.0, 40.0);
  for (const auto& [from, to] : {std::pair{Vec2{10, 8}, Vec2{90, 8}}, std::pair{Vec2{90, 8}, Vec2{10, 8}}}) {
    const Route rt = wall.route(from, to, 2);
    ASSERT_EQ(rt.outcome, Route::Outcome::found);
    ASSERT_TRUE(shortest_path(rt, sp).ok());
    EXPECT_NEAR(sp.length, 2 * std::sqrt(to_end * to_end - 4) + 2 * 2 * tilt, 1e-9) << describe(sp) << portals(rt);
    ASSERT_EQ(sp.pieces.size(), 3u) << describe(sp);
    EXPECT_EQ(sp.pieces[1].center.x, 50);
    EXPECT_EQ(sp.pieces[1].center.y, 9);
    EXPECT_EQ(sp.pieces[1].ccw, from.x < to.x) << "the wall's end on the left going east";
  }
}

/// Whether segments pq and ab cross properly (each strictly on both sides of the other).
bool crosses(Vec2 p, Vec2 q, Vec2 a, Vec2 b, double eps) {
  auto orient = [](Vec2 o, Vec2 u, Vec2 v) { return (u.x - o.x) * (v.y - o.y) - (u.y - o.y) * (v.x - o.x); };
  const double d1 = orient(p, q, a), d2 = orient(p, q, b), d3 = orient(a, b, p), d4 = orient(a, b, q);
  return ((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps));
}

/// Every site's closest point to p, by brute force over the file's obstacles.
std::vector<std::pair<double, Vec2>> all_site_distances(const EcmFile& f, Vec2 p) {
  std::vector<std::pair<double, Vec2>> out;
  for (std::size_t k = 0; k < f.segment_sides.size(); ++k) {
    const Vec2 a = f.site_points[f.segment_ends[2 * k]], b = f.site_points[f.segment_ends[2 * k + 1]];
    const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
    const double t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
    const Vec2 c{a.x + t * dx, a.y + t * dy};
    out.push_back({std::hypot(p.x - c.x, p.y - c.y), c});
  }
  for (const std::uint32_t v : f.isolated) {
    const Vec2 c = f.site_points[v];
    out.push_back({std::hypot(p.x - c.x, p.y - c.y), c});
  }
  return out;
}

class QueryFamily : public ::testing::TestWithParam<gen::GenConfig> {};

TEST_P(QueryFamily, RetractionsLandOnTheMedialAxisAndRoutesKeepTheirClearance) {
  const Scene scene = test::generated(GetParam());
  const EcmQuery q = query_of(scene);
  const EcmFile& f = q.file();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(f.info.bbox[0], f.info.bbox[2]), uy(f.info.bbox[1], f.info.bbox[3]);
  const double extent = std::max(f.info.bbox[2] - f.info.bbox[0], f.info.bbox[3] - f.info.bbox[1]);
  const double tol = 1e-9 * extent;
  std::vector<Vec2> free_points;
  int checked = 0;
  for (int i = 0; i < 300 && checked < 60; ++i) {
    const Vec2 p{ux(rng), uy(rng)};
    const Nearest n = q.nearest(p);
    const auto all = all_site_distances(f, p);
    double least = HUGE_VAL;
    for (const auto& [d, c] : all) least = std::min(least, d);
    ASSERT_NEAR(n.clearance, least, tol) << "the nearest obstacle point, by brute force";
    if (n.where != Nearest::Where::free) continue;
    ++checked;
    free_points.push_back(p);
    // On the ray from the obstacle point through p, beyond p.
    const double along = std::hypot(n.retracted.x - n.obstacle_point.x, n.retracted.y - n.obstacle_point.y);
    EXPECT_NEAR(along, n.retracted_clearance, tol);
    EXPECT_GE(n.retracted_clearance, n.clearance - tol);
    const double cross = (p.x - n.obstacle_point.x) * (n.retracted.y - n.obstacle_point.y) -
                         (p.y - n.obstacle_point.y) * (n.retracted.x - n.obstacle_point.x);
    EXPECT_LE(std::abs(cross), 1e-7 * extent * extent);
    // On the medial axis: no site nearer than its clearance, and two
    // different closest points at that distance.
    const auto at = all_site_distances(f, n.retracted);
    int closest_points = 0;
    std::vector<Vec2> seen;
    for (const auto& [d, c] : at) {
      EXPECT_GE(d, n.retracted_clearance - 1e-7 * extent) << "a site nearer than the retraction's clearance";
      if (std::abs(d - n.retracted_clearance) > 1e-7 * extent) continue;
      bool dup = false;
      for (const Vec2& s : seen) dup |= std::hypot(s.x - c.x, s.y - c.y) <= 1e-7 * extent;
      if (!dup) seen.push_back(c), ++closest_points;
    }
    EXPECT_GE(closest_points, 2) << "retraction of (" << p.x << ", " << p.y << ") at (" << n.retracted.x << ", "
                                 << n.retracted.y << ")";
    // Its edge and offset: the edge's ends bound the offset.
    ASSERT_LT(n.edge, f.ecm.edges.size());
    EXPECT_GE(n.offset, 0);
    EXPECT_LE(n.offset, f.ecm.edges[n.edge].length * (1 + 1e-9));
  }
  EXPECT_GT(checked, 5) << "enough free points";
  // Routes between the free points: the points in free space and, away from
  // the two straight ends, at least the radius from every site.
  for (const double radius : {0.0, 0.002 * extent}) {
    for (std::size_t i = 0; i + 1 < free_points.size() && i < 20; ++i) {
      const Route r = q.route(free_points[i], free_points[i + 1], radius);
      if (r.outcome != Route::Outcome::found) {
        if (radius == 0 && r.outcome != Route::Outcome::no_path) ADD_FAILURE() << to_string(r.outcome);
        continue;
      }
      EXPECT_GE(r.length,
                std::hypot(free_points[i].x - free_points[i + 1].x, free_points[i].y - free_points[i + 1].y) - tol);
      if (radius == 0) {
        // The shortest path in the corridor: from start to goal, no longer
        // than the route, no shorter than the straight line, and crossing no
        // obstacle segment (by brute force over all of them).
        ShortestPath sp;
        ASSERT_TRUE(shortest_path(r, sp).ok());
        EXPECT_EQ(sp.points.front().x, free_points[i].x);
        EXPECT_EQ(sp.points.back().y, free_points[i + 1].y);
        EXPECT_LE(sp.length, r.length + tol) << describe(sp) << portals(r);
        EXPECT_GE(sp.length,
                  std::hypot(free_points[i].x - free_points[i + 1].x, free_points[i].y - free_points[i + 1].y) - tol);
        const double eps = 1e-9 * extent * extent;
        for (std::size_t k = 1; k < sp.points.size(); ++k)
          for (std::size_t e = 0; e < f.segment_sides.size(); ++e)
            ASSERT_FALSE(crosses(sp.points[k - 1], sp.points[k], f.site_points[f.segment_ends[2 * e]],
                                 f.site_points[f.segment_ends[2 * e + 1]], eps))
                << "leg " << k << " of the shortest path crosses obstacle segment " << e;
      }
      for (std::size_t k = 1; k + 1 < r.points.size(); ++k) {
        double least = HUGE_VAL;
        for (const auto& [d, c] : all_site_distances(f, r.points[k])) least = std::min(least, d);
        EXPECT_GE(least, radius - 1e-7 * extent) << "route point " << k << " of " << r.points.size();
      }
      if (radius > 0) {
        // The shortest path for the disk: start and goal reached exactly, no
        // longer than the route, and never nearer than the radius to any
        // site (pieces sampled every 1/20 of the radius, against every site).
        ShortestPath sp;
        ASSERT_TRUE(shortest_path(r, sp).ok());
        EXPECT_TRUE(sp.points.front().x == free_points[i].x && sp.points.front().y == free_points[i].y);
        EXPECT_TRUE(sp.points.back().x == free_points[i + 1].x && sp.points.back().y == free_points[i + 1].y);
        EXPECT_LE(sp.length, r.length + tol);
        for (std::size_t k = 0; k < sp.pieces.size(); ++k) {
          const ShortestPath::Piece& piece = sp.pieces[k];
          const int n = std::max(2, static_cast<int>(std::ceil(piece.length / (radius / 20))));
          for (int j = 0; j <= n; ++j) {
            const Vec2 x = along(piece, radius, j, n);
            double least = HUGE_VAL;
            Vec2 nearest;
            for (const auto& [d, c] : all_site_distances(f, x))
              if (d < least) least = d, nearest = c;
            ASSERT_GE(least, radius * (1 - 1e-6) - 1e-7 * extent)
                << "piece " << k << " of " << sp.pieces.size() << " at (" << x.x << ", " << x.y << "), the site at ("
                << nearest.x << ", " << nearest.y << ")" << describe(sp) << portals(r);
          }
        }
      }
    }
  }
}

TEST_P(QueryFamily, DiskPathsNeverComeNearerThanTheRadiusToAnySite) {
  const EcmQuery q = query_of(test::generated(GetParam()));
  const EcmFile& f = q.file();
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> ux(f.info.bbox[0], f.info.bbox[2]), uy(f.info.bbox[1], f.info.bbox[3]);
  const double extent = std::max(f.info.bbox[2] - f.info.bbox[0], f.info.bbox[3] - f.info.bbox[1]);
  int found = 0, bent = 0;
  for (const double share : {0.001, 0.004, 0.01}) {
    const double radius = share * extent;
    for (int i = 0; i < 40; ++i) {
      const Vec2 a{ux(rng), uy(rng)}, b{ux(rng), uy(rng)};
      const Route r = q.route(a, b, radius);
      if (r.outcome != Route::Outcome::found) continue;
      ++found;
      ShortestPath sp;
      ASSERT_TRUE(shortest_path(r, sp).ok());
      EXPECT_LE(sp.length, r.length * (1 + 1e-12) + 1e-9 * extent);
      EXPECT_GE(sp.length, std::hypot(a.x - b.x, a.y - b.y) - 1e-9 * extent);
      double sum = 0;
      for (const ShortestPath::Piece& piece : sp.pieces) {
        sum += piece.length;
        bent += piece.kind == ShortestPath::Piece::Kind::arc;
        const int n = std::max(2, static_cast<int>(std::ceil(piece.length / (radius / 8))));
        for (int j = 0; j <= n; ++j) {
          const Vec2 x = along(piece, radius, j, n);
          double least = HUGE_VAL;
          for (const auto& [d, c] : all_site_distances(f, x)) least = std::min(least, d);
          ASSERT_GE(least, radius * (1 - 1e-6) - 1e-7 * extent)
              << "radius " << radius << ", pair " << i << ", at (" << x.x << ", " << x.y << ")" << describe(sp)
              << portals(r);
        }
      }
      EXPECT_NEAR(sum, sp.length, 1e-9 * extent);
      // The pieces join up: each starts where the one before ends.
      for (std::size_t k = 1; k < sp.pieces.size(); ++k)
        EXPECT_LE(std::hypot(sp.pieces[k].from.x - sp.pieces[k - 1].to.x, sp.pieces[k].from.y - sp.pieces[k - 1].to.y),
                  1e-9 * extent);
    }
  }
  EXPECT_GT(found, 0);
  RecordProperty("disk_paths", found);
  RecordProperty("arcs", bent);
}

TEST_P(QueryFamily, LandmarksChangeNoRouteAndSearchLess) {
  // The same queries without and with landmarks: the same outcome and
  // length (A* with a consistent bound), and fewer vertices searched.
  EcmQuery q = query_of(test::generated(GetParam()));
  const EcmFile& f = q.file();
  const double extent = std::max(f.info.bbox[2] - f.info.bbox[0], f.info.bbox[3] - f.info.bbox[1]);
  const std::vector<std::pair<Vec2, Vec2>> pairs = random_pairs(f, 150, 17);
  const std::vector<double> radii{0.0, 0.002 * extent, 0.01 * extent};
  std::vector<Route> plain;
  for (const double r : radii)
    for (const auto& [a, b] : pairs) plain.push_back(q.route(a, b, r));
  q.prepare_landmarks(8);
  ASSERT_GT(q.landmarks(), 0u);
  std::uint64_t before = 0, after = 0, found = 0;
  std::size_t i = 0;
  for (const double r : radii)
    for (const auto& [a, b] : pairs) {
      const Route& want = plain[i++];
      const Route got = q.route(a, b, r);
      ASSERT_EQ(got.outcome, want.outcome) << a.x << " " << a.y << " -> " << b.x << " " << b.y << " radius " << r;
      EXPECT_NEAR(got.length, want.length, 1e-9 * std::max(1.0, want.length));
      before += want.searched, after += got.searched, found += got.outcome == Route::Outcome::found;
    }
  EXPECT_GT(found, 50u);
  EXPECT_LT(after, before);
}

TEST_P(QueryFamily, TileByTileAnswersAsTheJoinedFile) {
  // One tile-major file of about 6 x 6 tiles, read whole (joined at open)
  // and tile by tile through a cache of a quarter of what the queries read: the same
  // places and lengths, routes through the same nodes (but where another
  // way has the same length) and the same shortest paths, from fragments
  // joined only as the search reaches them.
  test::TempDir dir;
  const Scene scene = test::generated(GetParam());
  BuildResult built;
  const std::string path = tile_major_file(dir, scene, scene.bbox().extent() / 6, "t.ecm.h5", &built);
  ASSERT_GT(built.tiles_x * built.tiles_y, 9u);
  EcmQuery whole, tiled;
  ASSERT_TRUE(whole.open(path).ok());
  ASSERT_FALSE(whole.tile_by_tile());
  const EcmFile& f = whole.file();
  const double extent = std::max(f.info.bbox[2] - f.info.bbox[0], f.info.bbox[3] - f.info.bbox[1]);
  const std::vector<std::pair<Vec2, Vec2>> pairs = random_pairs(f, 60, 29);
  const std::vector<double> radii{0.0, 0.004 * extent};
  // What the queries read with a cache that keeps everything; then a cache of a quarter of that.
  std::uint64_t limit = 0;
  {
    EcmQuery all;
    ASSERT_TRUE(all.open(path, {std::uint64_t{1} << 40}).ok());
    for (const double radius : radii)
      for (const auto& [a, b] : pairs) all.route(a, b, radius);
    limit = all.tile_cache().most_bytes / 4;
  }
  ASSERT_GT(limit, 0u);
  const Status o = tiled.open(path, {limit});
  ASSERT_TRUE(o.ok()) << o.to_string();
  ASSERT_TRUE(tiled.tile_by_tile());
  EXPECT_TRUE(tiled.file().ecm.edges.empty()) << "tile by tile, the ECM is not joined";
  // One nearest() reads only the tiles at the retraction.
  {
    Nearest n;
    for (std::size_t i = 0; i < pairs.size() && n.where != Nearest::Where::free; ++i) n = tiled.nearest(pairs[i].first);
    ASSERT_EQ(n.where, Nearest::Where::free);
    EXPECT_LE(tiled.tile_cache().loads, 4u);
    EXPECT_LT(tiled.tile_cache().loads, tiled.tile_cache().tiles);
  }
  std::set<std::pair<double, double>> nodes;
  for (const EcmNode& n : f.ecm.nodes) nodes.insert({n.x, n.y});
  int found = 0, ties = 0;
  for (const double radius : radii)
    for (const auto& [a, b] : pairs) {
      const Nearest na = whole.nearest(a), nb = tiled.nearest(a);
      ASSERT_EQ(na.where, nb.where) << a.x << " " << a.y;
      EXPECT_EQ(na.retracted.x, nb.retracted.x);
      EXPECT_EQ(na.retracted.y, nb.retracted.y);
      if (nb.where == Nearest::Where::free) {
        EXPECT_NE(nb.tile, kNoTile);
      }
      const Route rw = whole.route(a, b, radius), rt = tiled.route(a, b, radius);
      const std::string what = fmt::format("({}, {}) -> ({}, {}) radius {}", a.x, a.y, b.x, b.y, radius);
      ASSERT_EQ(rw.outcome, rt.outcome) << what << ": " << rt.error;
      if (rw.outcome != Route::Outcome::found) continue;
      ++found;
      EXPECT_NEAR(rt.length, rw.length, 1e-9 * std::max(1.0, rw.length)) << what;
      // Every point the route passes is a node of the joined ECM.
      for (std::size_t k = 2; k + 2 < rt.points.size(); ++k)
        EXPECT_TRUE(nodes.count({rt.points[k].x, rt.points[k].y})) << what << " point " << k;
      bool same = rt.points.size() == rw.points.size();
      for (std::size_t k = 0; same && k < rw.points.size(); ++k)
        same = std::abs(rt.points[k].x - rw.points[k].x) <= 1e-9 * extent &&
               std::abs(rt.points[k].y - rw.points[k].y) <= 1e-9 * extent;
      if (!same) {  // another way of the same length (a grid of equal streets)
        ++ties;
        continue;
      }
      ShortestPath sw, st;
      ASSERT_TRUE(shortest_path(rw, sw).ok());
      ASSERT_TRUE(shortest_path(rt, st).ok());
      EXPECT_NEAR(st.length, sw.length, 1e-9 * std::max(1.0, sw.length)) << what;
    }
  EXPECT_GT(found, 12);
  EXPECT_LE(ties, found / 2) << "routes through other nodes than the joined file's";
  const TileCacheStats c = tiled.tile_cache();
  EXPECT_GT(c.loads, c.resident) << "tiles were evicted and read again";
  EXPECT_GT(c.hits, 0u);
  // The cache keeps at most its limit, or the one tile it just read.
  EXPECT_TRUE(c.bytes <= limit || c.resident == 1) << c.bytes << " bytes in " << c.resident << " tiles";
  RecordProperty("tile_loads", static_cast<int>(c.loads));
}

INSTANTIATE_TEST_SUITE_P(Families, QueryFamily, ::testing::ValuesIn(test::tiling_families()),
                         [](const auto& param) { return test::family_test_name(param.param, param.index); });

TEST(Query, ThreadsSharingOneOpenFileAnswerAsOneThreadDoes) {
  const EcmQuery q = query_of(test::generated(test::config(gen::Family::city, 60, 4)));
  expect_threads_answer_as_one(q, random_pairs(q.file(), 400, 11));
}

TEST(Query, TileMajorAndSingleTileFilesAnswerAlike) {
  test::TempDir dir;
  const Scene scene = test::generated(test::config(gen::Family::city, 60, 3));
  BuildOptions options;
  options.tile = 64;
  BuildResult whole;
  ASSERT_TRUE(build(scene, options, whole).ok());
  const std::string f1 = dir.file("a.ecm.h5"), f2 = dir.file("b.ecm.h5");
  ASSERT_TRUE(write_ecm_h5(f1, ecm_file(std::move(whole))).ok());
  BuildResult streamed;
  ASSERT_TRUE(build_tile_major(scene, options, {f2, {}, "city", "boost", 64}, streamed).ok());
  EcmQuery a, b;
  ASSERT_TRUE(a.open(f1).ok());
  ASSERT_TRUE(b.open(f2).ok());
  std::mt19937_64 rng(3);
  const EcmFile& f = a.file();
  std::uniform_real_distribution<double> ux(f.info.bbox[0], f.info.bbox[2]), uy(f.info.bbox[1], f.info.bbox[3]);
  int found = 0;
  for (int i = 0; i < 200; ++i) {
    const Vec2 p{ux(rng), uy(rng)}, g{ux(rng), uy(rng)};
    const Nearest na = a.nearest(p), nb = b.nearest(p);
    EXPECT_EQ(na.where, nb.where);
    EXPECT_EQ(na.retracted.x, nb.retracted.x);
    EXPECT_EQ(na.edge, nb.edge);
    const Route ra = a.route(p, g, 0.5), rb = b.route(p, g, 0.5);
    EXPECT_EQ(ra.outcome, rb.outcome);
    EXPECT_EQ(ra.length, rb.length);
    EXPECT_EQ(ra.edges, rb.edges);
    found += ra.outcome == Route::Outcome::found;
  }
  EXPECT_GT(found, 20);
}

TEST(Query, ThreadsSharingOneFileReadTileByTileAnswerAsOneThreadDoes) {
  // Four threads on one file read tile by tile through a cache of a few
  // tiles: they read, evict and re-read tiles under one another.
  test::TempDir dir;
  const std::string path =
      tile_major_file(dir, test::generated(test::config(gen::Family::city, 200, 4)), 40, "t.ecm.h5");
  EcmQuery q;
  ASSERT_TRUE(q.open(path, {64 * 1024}).ok());
  expect_threads_answer_as_one(q, random_pairs(q.file(), 200, 13));
  const TileCacheStats c = q.tile_cache();
  EXPECT_GT(c.loads, c.tiles_read) << "tiles were evicted and read again";
}

TEST(Query, ADamagedTileIsAnErrorWhenASearchReachesIt) {
  // Tile by tile, a tile is checked when it is read: every query whose
  // search reaches the damaged one says so (`unreadable`, the file named);
  // the others answer as the undamaged file does.  Nothing crashes.
  test::TempDir dir;
  const std::string good =
      tile_major_file(dir, test::generated(test::config(gen::Family::city, 200, 2)), 40, "good.ecm.h5");
  EcmQuery reference;
  ASSERT_TRUE(reference.open(good).ok());
  const std::vector<std::pair<Vec2, Vec2>> pairs = random_pairs(reference.file(), 60, 5);
  struct Damage {
    const char* dataset;
    const char* field;
    std::uint32_t value;
  };
  // A fragment's site, a fragment's end, a node's sites, a portal's link
  // (to another portal of the right tile: at another point).
  for (const Damage& d : {Damage{"/ecm/fragments", "a", 0xfffffff0u}, Damage{"/ecm/fragments", "end1", 0xfffffff0u},
                          Damage{"/ecm/nodes", "site_count", 0xfffffff0u}, Damage{"/ecm/portals", "link_index", 0}}) {
    const std::string bad = dir.file("bad.ecm.h5");
    std::filesystem::copy_file(good, bad, std::filesystem::copy_options::overwrite_existing);
    // The first portal row that does not already link to portal 0.
    TileMajorReader reader;
    ASSERT_TRUE(reader.open(good).ok());
    hsize_t row = 0;
    if (std::string(d.dataset) == "/ecm/portals") {
      bool done = false;
      for (std::uint32_t t = 0; t < reader.tile_count() && !done; ++t) {
        TileMajorReader::Tile tile;
        ASSERT_TRUE(reader.read_tile(t, tile).ok());
        for (std::size_t k = 0; k < tile.portals.size() && !done; ++k)
          if (tile.portals[k].kind == Portal::seam && tile.portals[k].link_index != 0)
            row = reader.index(t).portal_first + k, done = true;
      }
      ASSERT_TRUE(done);
    }
    test::poke_u32(bad, d.dataset, d.field, row, d.value);
    EcmQuery q;
    ASSERT_TRUE(q.open(bad, {1u << 20}).ok()) << "a tile is read only when a query reaches it";
    int unreadable = 0;
    for (const auto& [a, b] : pairs) {
      const Route got = q.route(a, b, 0);
      if (got.outcome == Route::Outcome::unreadable) {
        ++unreadable;
        EXPECT_NE(got.error.find(bad), std::string::npos) << got.error;
        continue;
      }
      const Route want = reference.route(a, b, 0);
      ASSERT_EQ(got.outcome, want.outcome) << d.dataset << " " << d.field;
      EXPECT_NEAR(got.length, want.length, 1e-9 * std::max(1.0, want.length));
    }
    EXPECT_GT(unreadable, 0) << d.dataset << " " << d.field;
  }
}

}  // namespace
}  // namespace tecm
