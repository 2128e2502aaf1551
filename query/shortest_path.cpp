// The shortest path for a disk inside a route's corridor (DESIGN.md §11):
// the funnel over the corridor shrunk by the disk's radius, then exact
// tangents and arcs around the corners it bends at.
#include <algorithm>
#include <cmath>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "tiled_ecm/query/ecm_query.h"

namespace tecm {

namespace {

double dist(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

/// An element of the funnel: a point the path passes with it on its left
/// (side 1) or right (side -1); the start and the goal have side 0.  A point
/// of the polygon around a corner's circle (`round`) knows the corner.
struct Bound {
  Vec2 c;
  int side = 0;
  bool round = false;
  Vec2 corner;
};

/// A circle of radius `rho` (0: a point) the path passes on `side`.
struct Disk {
  Vec2 c;
  double rho = 0;
  int side = 0;
};

Vec2 unit(Vec2 v) {
  const double l = std::hypot(v.x, v.y);
  return l > 0 ? Vec2{v.x / l, v.y / l} : Vec2{0, 0};
}
double cross(Vec2 u, Vec2 v) { return u.x * v.y - u.y * v.x; }
/// The counter-clockwise angle from direction a0 to a1 (radians), in [0, 2 pi).
double ccw_turn(double a0, double a1) {
  double t = std::fmod(a1 - a0, 2 * M_PI);
  if (t < 0) t += 2 * M_PI;
  return t < 2 * M_PI ? t : 0;
}

/// The direction u of the line from a to b that touches each circle on its
/// side: the point of a circle touched is c - side rho perp(u), perp(u) =
/// (-u.y, u.x) the left normal.  With d = b.c - a.c and h = b.side b.rho -
/// a.side a.rho, d = lambda u + h perp(u), so u = (lambda d - h perp(d)) /
/// |d|^2 with lambda = sqrt(|d|^2 - h^2).  Zero for circles with one centre.
Vec2 tangent(const Disk& a, const Disk& b) {
  const double dx = b.c.x - a.c.x, dy = b.c.y - a.c.y, l2 = dx * dx + dy * dy;
  if (!(l2 > 0)) return {0, 0};
  const double h = b.side * b.rho - a.side * a.rho;
  const double lambda = std::sqrt(std::max(0.0, l2 - h * h));
  return unit({lambda * dx + h * dy, lambda * dy - h * dx});
}
Vec2 touch(const Disk& a, Vec2 u) { return {a.c.x + a.side * a.rho * u.y, a.c.y - a.side * a.rho * u.x}; }
bool same(Vec2 a, Vec2 b) { return a.x == b.x && a.y == b.y; }

/// The funnel (Lee and Preparata) over points added side by side in
/// corridor order: a deque holding the left chain (front, outermost first),
/// the apex, and the right chain (back).  Each chain is the shortest path
/// from the apex to its last point, turning left at left points and right at
/// right ones; a point that crosses the other chain makes that chain's
/// points up to the crossing bends of the path.
class Funnel {
 public:
  /// `ahead`: a direction from the start that the corridor's rays from it
  /// lie within half a turn of, either way.
  Funnel(const Bound& start, Vec2 ahead) : e_{start}, dq_{0}, path_{0}, ref_(ahead) {}

  void add(const Bound& d) {
    if (same(d.c, e_[dq_[apex_]].c)) return;  // constrains nothing more than the apex
    if (d.side >= 0 && apex_ > 0 && same(d.c, e_[dq_.front()].c)) return;
    if (d.side < 0 && apex_ + 1 < dq_.size() && same(d.c, e_[dq_.back()].c)) return;
    e_.push_back(d);
    d.side >= 0 ? add_left(e_.size() - 1) : add_right(e_.size() - 1);
  }

  /// After the goal was added (on the left): the path's bends, start to goal.
  std::vector<Bound> path() const {
    std::vector<Bound> out;
    for (const std::size_t k : path_) out.push_back(e_[k]);
    for (std::size_t k = apex_; k-- > 0;) out.push_back(e_[dq_[k]]);
    return out;
  }

 private:
  Vec2 ray(std::size_t a, std::size_t b) const { return {e_[b].c.x - e_[a].c.x, e_[b].c.y - e_[a].c.y}; }
  /// The angle of a ray from the apex, from the way the path arrived there
  /// (from the start: from `ahead`).  Rays from the start may span more
  /// than half a turn (it lies on its portal's leg), so rays from the apex
  /// are compared by angle, not by their cross product.
  double angle(Vec2 u) const { return std::atan2(cross(ref_, u), ref_.x * u.x + ref_.y * u.y); }
  void bend(std::size_t k) {
    ref_ = ray(path_.back(), k);
    path_.push_back(k);
  }

  void add_left(std::size_t p) {
    for (;;) {
      if (apex_ > 0) {  // keep the left chain's end q when the chain turns left there toward p
        if (cross(ray(dq_[1], dq_[0]), ray(dq_[0], p)) > 0) break;
        dq_.pop_front(), --apex_;
        continue;
      }
      // p's ray from the apex must not pass right of the right chain's first ray.
      if (dq_.size() < 2 || angle(ray(dq_[0], p)) >= angle(ray(dq_[0], dq_[1]))) break;
      dq_.pop_front();  // it does: the right chain's first point is a bend of the path
      bend(dq_.front());
    }
    dq_.push_front(p), ++apex_;
  }

  void add_right(std::size_t p) {
    for (;;) {
      const std::size_t n = dq_.size();
      if (apex_ + 1 < n) {
        if (cross(ray(dq_[n - 2], dq_[n - 1]), ray(dq_[n - 1], p)) < 0) break;
        dq_.pop_back();
        continue;
      }
      if (apex_ == 0 || angle(ray(dq_[n - 1], p)) <= angle(ray(dq_[n - 1], dq_[n - 2]))) break;
      dq_.pop_back();
      bend(dq_.back());
      apex_ = dq_.size() - 1;
    }
    dq_.push_back(p);
  }

  std::vector<Bound> e_;
  std::deque<std::size_t> dq_;
  std::size_t apex_ = 0;  ///< the apex's place in dq_
  std::vector<std::size_t> path_;
  Vec2 ref_;
};

}  // namespace

Status shortest_path(const Route& route, ShortestPath& out) {
  out = {};
  if (route.outcome != Route::Outcome::found || route.points.size() < 2)
    return Status::usage(std::string("no shortest path: ") + to_string(route.outcome));
  const double r = route.radius;
  if (!(r >= 0) || !std::isfinite(r)) return Status::usage("no shortest path: the route's radius is not a number >= 0");
  out.radius = r;
  const Vec2 start = route.points.front(), goal = route.points.back();
  const std::vector<Route::Portal>& c = route.corridor;
  // The corridor shrunk by r, as a polygon the funnel of a point runs in.
  // Each portal is the two legs from its medial-axis point to its closest
  // points; shrunk, each leg ends r from its obstacle.  Between two portals
  // a side is bounded by one obstacle piece: an obstacle segment, moved out
  // by r (straight between the legs' ends), or a corner or point obstacle,
  // whose circle of radius r the polygon passes outside of, by points at
  // most 1 degree apart on the tangents (the path bends there; its bends on
  // one circle become one exact arc below).
  auto shrink = [r](Vec2 foot, Vec2 at) {
    const double d = dist(foot, at), t = d > 0 ? std::min(r, d) / d : 0;
    return Vec2{foot.x + t * (at.x - foot.x), foot.y + t * (at.y - foot.y)};
  };
  std::vector<Route::Portal> p(c);
  for (Route::Portal& q : p) q.left = shrink(q.left, q.at), q.right = shrink(q.right, q.at);
  // The portals the path crosses.  The funnel takes each portal as the
  // chord between its two shrunk ends, but the start and the goal lie on
  // legs: the corridor begins at the first chord that still lies ahead of
  // the start (on the side the corridor goes on, or on the chord) and ends
  // at the last one the goal lies beyond.  Start and goal in one clearance
  // disk (less r): a segment.
  auto chord_side = [](const Route::Portal& q, Vec2 x) {
    return (q.right.x - q.left.x) * (x.y - q.left.y) - (q.right.y - q.left.y) * (x.x - q.left.x);
  };
  auto mid = [](const Route::Portal& q) { return Vec2{(q.left.x + q.right.x) / 2, (q.left.y + q.right.y) / 2}; };
  auto holds = [r](const Route::Portal& q, Vec2 x) { return dist(q.at, x) <= dist(q.at, q.left) - r; };
  // The side of chord k the corridor goes on: that of the next chord not on
  // its line (ahead: `step` 1; behind: -1), else of `fallback`.
  auto onward = [&](std::size_t k, int step, Vec2 fallback) {
    for (std::ptrdiff_t j = static_cast<std::ptrdiff_t>(k) + step; j >= 0 && j < static_cast<std::ptrdiff_t>(p.size());
         j += step)
      if (const double sj = chord_side(p[k], mid(p[static_cast<std::size_t>(j)])); sj != 0) return sj;
    return chord_side(p[k], fallback);
  };
  std::size_t first = 0, last = p.size();
  while (first + 1 < last) {
    const double sp = chord_side(p[first], start), sn = onward(first, 1, goal);
    if (!(sp == 0 || (sp > 0) == (sn > 0))) break;
    ++first;
  }
  while (last > first + 1) {
    const double sg = chord_side(p[last - 1], goal), sn = onward(last - 1, -1, start);
    if (!(sg == 0 || (sg > 0) == (sn > 0))) break;
    --last;
  }
  for (std::size_t k = 0; k < c.size(); ++k)
    if (holds(c[k], start) && holds(c[k], goal)) first = last = 0;
  // Rays from the start are measured from the direction of travel at its
  // retraction.
  Vec2 ahead = unit({goal.x - start.x, goal.y - start.y});
  for (std::size_t k = 2; k < route.points.size(); ++k)
    if (!same(route.points[k], route.points[1])) {
      ahead = unit({route.points[k].x - route.points[1].x, route.points[k].y - route.points[1].y});
      break;
    }
  Funnel funnel({start, 0, false, {}}, ahead);
  // Portal by portal: first the points between it and the one before, both
  // sides merged by how far along their arcs they lie (the chords between
  // the two sides' last points then stay inside the polygon), then its ends.
  std::vector<std::pair<double, Bound>> between;
  for (std::size_t k = first; k < last; ++k) {
    between.clear();
    for (const int side : {1, -1}) {
      if (k == first) break;
      const Vec2 foot = side > 0 ? c[k].left : c[k].right, end = side > 0 ? p[k].left : p[k].right;
      const Vec2 foot0 = side > 0 ? c[k - 1].left : c[k - 1].right, end0 = side > 0 ? p[k - 1].left : p[k - 1].right;
      if (same(c[k].at, c[k - 1].at) && !same(foot, foot0)) {
        // At an ECM vertex the route arrives by one portal and leaves by the
        // next at the same place.  Where one side's closest point changes
        // there, another edge of the vertex leaves on that side, between the
        // two legs, and the vertex's clearance circle (less r) bounds the
        // corridor: points on that arc, at most 3 degrees apart (the chord
        // would cut off the vertex and the corridor beyond it).
        const Vec2 m = c[k].at;
        const double big = dist(m, end);
        const double a0 = std::atan2(end0.y - m.y, end0.x - m.x), a1 = std::atan2(end.y - m.y, end.x - m.x);
        // Clockwise on the left, counter-clockwise on the right.
        const double sweep = side > 0 ? ccw_turn(a1, a0) : ccw_turn(a0, a1);
        const int n = static_cast<int>(std::ceil(sweep / (M_PI / 60)));
        for (int j = 1; big > 0 && j < n; ++j) {
          const double a = a0 - side * sweep * j / n;
          between.push_back({double(j) / n, {{m.x + big * std::cos(a), m.y + big * std::sin(a)}, side, false, {}}});
        }
      } else if ((side > 0 ? c[k].left_corner : c[k].right_corner) && r > 0 && same(foot, foot0) && !same(end, end0)) {
        // Around one corner from one leg to the next: outside its circle,
        // by less than a quarter of the room the disk has there (half the
        // portals' shrunk chords, half the gap to the other side's obstacle
        // less 2r), so that the polygon never closes a passage the disk fits
        // through.  Where there is no room (a passage exactly 2r wide), on
        // the circle, at most 1/8 degree apart.
        const double a0 = std::atan2(end0.y - foot.y, end0.x - foot.x);
        double turn = ccw_turn(a0, std::atan2(end.y - foot.y, end.x - foot.x));
        if (turn > M_PI) turn -= 2 * M_PI;  // the nearer way round, in (-pi, pi]
        // Passed on the left, a corner's legs turn counter-clockwise as the
        // route goes on; on the right, clockwise (half a turn is the other
        // way round when it is the wrong way).
        if (turn * side < 0 && std::abs(turn) >= M_PI / 2) turn += side * 2 * M_PI;
        const Vec2 o = side > 0 ? c[k].right : c[k].left, o0 = side > 0 ? c[k - 1].right : c[k - 1].left;
        double gap = std::min(dist(p[k].left, p[k].right), dist(p[k - 1].left, p[k - 1].right)) / 2;
        if (same(o, o0)) {
          gap = std::min(gap, (dist(foot, o) - 2 * r) / 2);
        } else {  // an obstacle segment through both closest points
          const double len = dist(o, o0);
          gap = std::min(gap,
                         (std::abs(cross({o.x - o0.x, o.y - o0.y}, {foot.x - o0.x, foot.y - o0.y})) / len - 2 * r) / 2);
        }
        const double room = std::max(0.0, gap / 4);
        const double step = room > 0 ? std::min(M_PI / 180, 2 * std::acos(1 / (1 + room / r))) : M_PI / 1440;
        const int n = std::max(1, static_cast<int>(std::ceil(std::abs(turn) / std::max(step, M_PI / 1440))));
        const double out_r = room > 0 && step >= M_PI / 1440 ? r / std::cos(turn / (2 * n)) : r;
        for (int j = 0; j < n; ++j) {
          const double a = a0 + turn * (j + 0.5) / n;
          between.push_back(
              {(j + 0.5) / n, {{foot.x + out_r * std::cos(a), foot.y + out_r * std::sin(a)}, side, true, foot}});
        }
      }
    }
    std::stable_sort(between.begin(), between.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& [f, b] : between) funnel.add(b);
    funnel.add({p[k].left, 1, c[k].left_corner, c[k].left});
    funnel.add({p[k].right, -1, c[k].right_corner, c[k].right});
  }
  funnel.add({goal, 0, false, {}});
  // The bends on one corner's polygon become one circle of radius r around
  // the corner; the path is tangent to the circles it bends around.
  std::vector<Disk> path;
  for (const Bound& b : funnel.path()) {
    if (b.round && r > 0) {
      if (!path.empty() && path.back().rho > 0 && path.back().side == b.side && same(path.back().c, b.corner)) continue;
      path.push_back({b.corner, r, b.side});
    } else {
      path.push_back({b.c, 0, b.side});
    }
  }
  // A bend the exact circles make turn the wrong way (by rounding, or a
  // polygon point outside a circle the path only grazes) is no bend: the
  // path passes that circle on the outside of its turn.
  // Dropping one makes its neighbours' turns change: look again from the one before.
  for (std::size_t k = 1; k + 1 < path.size();) {
    if (path[k].side * cross(tangent(path[k - 1], path[k]), tangent(path[k], path[k + 1])) < 0) {
      path.erase(path.begin() + static_cast<std::ptrdiff_t>(k));
      k = std::max<std::size_t>(1, k - 1);
    } else {
      ++k;
    }
  }
  // Tangent segments between the path's elements, arcs around its circles.
  std::vector<Vec2> dir(path.size() - 1);
  for (std::size_t k = 0; k + 1 < path.size(); ++k) dir[k] = tangent(path[k], path[k + 1]);
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const Vec2 from = touch(path[k], dir[k]), to = touch(path[k + 1], dir[k]);
    if (k > 0 && path[k].rho > 0) {
      const Vec2 in = touch(path[k], dir[k - 1]);
      const double a0 = std::atan2(in.y - path[k].c.y, in.x - path[k].c.x);
      const double a1 = std::atan2(from.y - path[k].c.y, from.x - path[k].c.x);
      double sweep = path[k].side > 0 ? ccw_turn(a0, a1) : ccw_turn(a1, a0);
      if (sweep > 2 * M_PI - 1e-12) sweep = 0;  // a turn the rounding put the wrong side of zero
      if (sweep * r > 0) {
        ShortestPath::Piece arc{ShortestPath::Piece::Kind::arc, in, from, path[k].c, path[k].side > 0, sweep * r};
        out.pieces.push_back(arc);
      }
    }
    const Vec2 a = out.pieces.empty() ? from : out.pieces.back().to;
    out.pieces.push_back({ShortestPath::Piece::Kind::segment, a, to, {}, false, dist(a, to)});
  }
  out.pieces.front().from = start;
  out.pieces.front().length = dist(start, out.pieces.front().to);
  out.pieces.back().to = goal;
  out.pieces.back().length = dist(out.pieces.back().from, goal);
  // Drop empty segments (a path that arrives and leaves a circle at one point).
  std::vector<ShortestPath::Piece> kept;
  for (const ShortestPath::Piece& piece : out.pieces)
    if (piece.length > 0 || out.pieces.size() == 1) kept.push_back(piece);
  if (kept.empty()) kept.push_back(out.pieces.front());
  out.pieces = std::move(kept);
  out.points.push_back(start);
  for (const ShortestPath::Piece& piece : out.pieces) {
    out.length += piece.length;
    if (piece.kind == ShortestPath::Piece::Kind::arc) {
      const double a0 = std::atan2(piece.from.y - piece.center.y, piece.from.x - piece.center.x);
      const double sweep = piece.length / r;
      const int n = std::max(1, static_cast<int>(std::ceil(sweep / (M_PI / 36))));
      for (int j = 1; j < n; ++j) {
        const double a = a0 + (piece.ccw ? 1 : -1) * sweep * j / n;
        out.points.push_back({piece.center.x + r * std::cos(a), piece.center.y + r * std::sin(a)});
      }
    }
    out.points.push_back(piece.to);
  }
  out.points.erase(std::unique(out.points.begin(), out.points.end(), same), out.points.end());
  return {};
}

}  // namespace tecm
