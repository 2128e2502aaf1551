#include "tiled_ecm/src/scene.h"

#include <array>
#include <cmath>
#include <fmt/format.h>

#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {

constexpr std::array<std::string_view, kKindCount> kNames = {
    "boundary", "polygon", "hole", "polyline", "segment", "point", "circle", "rect"};

std::string found(std::size_t n, std::string_view unit) {
  std::string word(unit);
  if (n != 1) word = word == "vertex" ? "vertices" : word + "s";
  return fmt::format("found {} {}", n, word);
}

std::optional<PrimitiveProblem> check_pairs(Kind kind, std::span<const double> v, std::size_t min_vertices) {
  const std::string name(kind_name(kind));
  if (v.size() % 2 != 0)
    return PrimitiveProblem{name + " takes x y pairs; " + found(v.size(), "number") + " (an odd count)",
                            static_cast<int>(v.size()) - 1};
  if (v.size() / 2 < min_vertices)
    return PrimitiveProblem{
        fmt::format("{} needs at least {} vertices; {}", name, min_vertices, found(v.size() / 2, "vertex"))};
  return std::nullopt;
}

std::optional<PrimitiveProblem> check_exact(Kind kind, std::span<const double> v, std::size_t n,
                                            std::string_view form) {
  if (v.size() == n) return std::nullopt;
  // Point at the first extra number, or at the keyword when numbers are missing.
  return PrimitiveProblem{fmt::format("{} takes exactly {} numbers ({}); {}", std::string(kind_name(kind)), n, form,
                                      found(v.size(), "number")),
                          v.size() > n ? static_cast<int>(n) : -1};
}

}  // namespace

std::string_view kind_name(Kind kind) { return kNames[static_cast<int>(kind)]; }

std::optional<Kind> kind_from_name(std::string_view word) {
  for (int i = 0; i < kKindCount; ++i)
    if (kNames[i] == word) return static_cast<Kind>(i);
  return std::nullopt;
}

std::optional<PrimitiveProblem> check_primitive(Kind kind, std::span<const double> v) {
  std::optional<PrimitiveProblem> shape;
  switch (kind) {
    case Kind::boundary:
    case Kind::polygon:
    case Kind::hole: shape = check_pairs(kind, v, 3); break;
    case Kind::polyline: shape = check_pairs(kind, v, 2); break;
    case Kind::segment: shape = check_exact(kind, v, 4, "x1 y1 x2 y2"); break;
    case Kind::point: shape = check_exact(kind, v, 2, "x y"); break;
    case Kind::rect: shape = check_exact(kind, v, 4, "xmin ymin xmax ymax"); break;
    case Kind::circle:
      if (v.size() != 3 && v.size() != 4)
        shape = PrimitiveProblem{"circle takes 3 or 4 numbers (cx cy r [n]); " + found(v.size(), "number"),
                                 v.size() > 4 ? 4 : -1};
      break;
  }
  if (shape) return shape;

  // Values that are coordinates (or a radius) must be finite and in range; a
  // circle's n is a count.
  const std::size_t coordinates = kind == Kind::circle ? 3 : v.size();
  for (std::size_t i = 0; i < coordinates; ++i) {
    if (!std::isfinite(v[i]))
      return PrimitiveProblem{fmt::format("value {} is not a finite number", format_double(v[i])), static_cast<int>(i)};
    if (std::fabs(v[i]) > kMaxWorldCoordinate)
      return PrimitiveProblem{
          fmt::format("value {} is beyond the representable range of +-2^52 world units", format_double(v[i])),
          static_cast<int>(i)};
  }
  if (kind == Kind::circle) {
    if (!(v[2] > 0))
      return PrimitiveProblem{fmt::format("circle radius must be > 0; found {}", format_double(v[2])), 2};
    if (v.size() == 4) {
      const double n = v[3];
      if (!(n >= 3 && n <= kMaxCircleVertices && n == std::floor(n)))
        return PrimitiveProblem{fmt::format("circle vertex count n must be an integer from 3 to {}; found {}",
                                            kMaxCircleVertices, format_double(n)),
                                3};
    }
  }
  if (kind == Kind::rect) {
    if (!(v[0] < v[2]))
      return PrimitiveProblem{
          fmt::format("rect needs xmin < xmax; found xmin {}, xmax {}", format_double(v[0]), format_double(v[2])), 2};
    if (!(v[1] < v[3]))
      return PrimitiveProblem{
          fmt::format("rect needs ymin < ymax; found ymin {}, ymax {}", format_double(v[1]), format_double(v[3])), 3};
  }
  return std::nullopt;
}

std::optional<std::string> SequenceRules::accept(Kind kind, std::uint64_t line) {
  std::optional<std::string> problem;
  if (kind == Kind::boundary && boundary_line_ != 0) {
    problem = fmt::format("a second boundary; the scene already has one (line {}), and at most one is allowed",
                          boundary_line_);
  } else if (kind == Kind::hole && previous_ != Kind::polygon && previous_ != Kind::hole) {
    problem = "hole without a polygon: a hole must come right after its polygon (or another hole of it)";
    if (previous_)
      problem.value() += fmt::format(", but the previous primitive (line {}) is a {}", previous_line_,
                                     std::string(kind_name(*previous_)));
  }
  if (problem) return problem;
  if (kind == Kind::boundary) boundary_line_ = line == 0 ? 1 : line;
  previous_ = kind;
  previous_line_ = line;
  return std::nullopt;
}

void SceneCounts::add(Kind kind, std::span<const double> v) {
  ++by_kind[static_cast<int>(kind)];
  switch (kind) {
    case Kind::boundary:
    case Kind::polygon:
    case Kind::hole:
      vertices += v.size() / 2;
      segments += v.size() / 2;
      break;
    case Kind::polyline:
      vertices += v.size() / 2;
      segments += v.size() / 2 - 1;
      break;
    case Kind::segment:
      vertices += 2;
      segments += 1;
      break;
    case Kind::point:
      vertices += 1;
      points += 1;
      break;
    case Kind::circle: {
      const auto n = static_cast<std::uint64_t>(v.size() == 4 ? v[3] : kDefaultCircleVertices);
      vertices += n;
      segments += n;
      break;
    }
    case Kind::rect:
      vertices += 4;
      segments += 4;
      break;
  }
}

void normalized_circle(std::span<const double> v, double out[4]) {
  out[0] = v[0];
  out[1] = v[1];
  out[2] = v[2];
  out[3] = v.size() == 4 ? v[3] : kDefaultCircleVertices;
}

Bbox primitive_bbox(Kind kind, std::span<const double> v) {
  Bbox b;
  if (kind == Kind::circle) {
    double c[4];
    normalized_circle(v, c);
    for (const Vec2& p : circle_polygon(c[0], c[1], c[2], static_cast<int>(c[3]))) b.add(p.x, p.y);
    return b;
  }
  for (std::size_t i = 0; i + 1 < v.size(); i += 2) b.add(v[i], v[i + 1]);
  return b;
}

Bbox default_boundary(const Bbox& obstacles) { return obstacles.grown(0.05); }

Status replay(const Scene& scene, SceneSink& sink) {
  for (const Primitive& p : scene.primitives()) TECM_RETURN_IF_ERROR(sink.add(p.kind, scene.values(p), p.line));
  return {};
}

namespace {
Status check_in_order(Kind kind, std::span<const double> v, std::uint64_t line, SequenceRules& rules) {
  const SourceLocation where{"", line, 0};
  if (auto problem = check_primitive(kind, v)) return Status::bad_input(problem->what, where);
  if (auto problem = rules.accept(kind, line)) return Status::bad_input(*problem, where);
  return {};
}
}  // namespace

Status ValidatingSink::add(Kind kind, std::span<const double> v, std::uint64_t line) {
  TECM_RETURN_IF_ERROR(check_in_order(kind, v, line, rules_));
  return next_.add(kind, v, line);
}

std::string describe_counts(const SceneCounts& c) {
  static constexpr std::string_view kPlural[kKindCount] = {"boundaries", "polygons", "holes", "polylines",
                                                           "segments",   "points",   "circles", "rects"};
  std::string out;
  for (int i = 0; i < kKindCount; ++i) {
    if (c.by_kind[i] == 0) continue;
    if (!out.empty()) out += ", ";
    out += fmt::format("{} {}", c.by_kind[i],
                       std::string(c.by_kind[i] == 1 ? kind_name(static_cast<Kind>(i)) : kPlural[i]));
  }
  if (out.empty()) return "nothing";
  out += fmt::format(" ({} vertices, {} segments)", c.vertices, c.segments);
  return out;
}

Bbox boundary_box(const Scene& scene) {
  Bbox box;
  if (scene.has_boundary())
    for (const Primitive& p : scene.primitives())
      if (p.kind == Kind::boundary) box = primitive_bbox(p.kind, scene.values(p));
  return box;
}

Status walkable_box(const Scene& scene, Bbox& out) {
  Bbox box;
  if (scene.has_boundary()) {
    const Bbox walk = boundary_box(scene);
    box = walk;
    // Every snapped coordinate fits the grid: the obstacles (and holes) that
    // meet the boundary's box; the others are dropped before snapping.
    if (!walk.contains(scene.obstacle_bbox()) || !walk.contains(scene.hole_bbox()))
      for (const Primitive& p : scene.primitives())
        if (p.kind != Kind::boundary) {
          const Bbox b = primitive_bbox(p.kind, scene.values(p));
          if (b.intersects(walk)) box.add(b);
        }
  } else {
    box = default_boundary(scene.obstacle_bbox());
    box.add(scene.obstacle_bbox());
    box.add(scene.hole_bbox());
  }
  if (box.empty()) return Status::bad_input("the scene is empty: it has no boundary and no obstacles");
  if (!(box.width() > 0) || !(box.height() > 0))
    return Status::bad_input("the scene has no area: its obstacles span zero width or height and there is no "
                             "boundary to walk in; add a `boundary` line");
  out = box;
  return {};
}

void Scene::size_hint(std::uint64_t input_bytes) {
  // Generated and hand-written scenes take about 6.5 bytes per value and 50
  // per primitive; reserving once avoids copying (and page-faulting) the
  // arrays as they grow, which otherwise costs more than the parsing.
  primitives_.reserve(primitives_.size() + input_bytes / 48);
  blocks_.reserve(blocks_.size() + input_bytes / 6 / kBlockValues + 1);
}

std::size_t Scene::release_before(std::size_t first) {
  const std::size_t end = first < primitives_.size() ? primitives_[first].offset >> 32 : blocks_.size();
  std::size_t bytes = 0;
  for (; released_ < end; ++released_) {
    bytes += blocks_[released_].capacity() * sizeof(double);
    blocks_[released_] = {};
  }
  return bytes;
}

SceneRings scene_rings(const Scene& scene) {
  SceneRings out;
  for (const Primitive& p : scene.primitives()) {
    const auto v = scene.values(p);
    std::vector<Vec2> ring;
    if (p.kind == Kind::rect) {
      ring = {{v[0], v[1]}, {v[2], v[1]}, {v[2], v[3]}, {v[0], v[3]}};
    } else if (p.kind == Kind::circle) {
      ring = circle_polygon(v[0], v[1], v[2], static_cast<int>(v[3]));
    } else if (p.kind == Kind::boundary || p.kind == Kind::polygon || p.kind == Kind::hole) {
      for (std::size_t i = 0; i + 1 < v.size(); i += 2) ring.push_back({v[i], v[i + 1]});
    } else {
      continue;
    }
    if (p.kind == Kind::boundary) {
      out.boundary = std::move(ring);
    } else if (p.kind == Kind::hole) {
      if (!out.obstacles.empty()) out.obstacles.back().push_back(std::move(ring));
    } else {
      out.obstacles.push_back({std::move(ring)});
    }
  }
  if (out.boundary.empty()) {
    const Bbox b = default_boundary(scene.obstacle_bbox());
    out.boundary = {{b.xmin, b.ymin}, {b.xmax, b.ymin}, {b.xmax, b.ymax}, {b.xmin, b.ymax}};
  }
  return out;
}

Status Scene::add(Kind kind, std::span<const double> v, std::uint64_t line) {
  TECM_RETURN_IF_ERROR(check_in_order(kind, v, line, rules_));
  double circle[4];
  if (kind == Kind::circle) {
    normalized_circle(v, circle);
    v = std::span<const double>(circle, 4);
  }
  // Blocks are reserved once and never regrown: no copy, no page faulted twice.
  if (blocks_.empty() || blocks_.back().capacity() - blocks_.back().size() < v.size()) {
    blocks_.emplace_back().reserve(std::max(kBlockValues, v.size()));
  }
  std::vector<double>& block = blocks_.back();
  primitives_.push_back({kind, static_cast<std::uint32_t>(v.size()),
                         (static_cast<std::uint64_t>(blocks_.size() - 1) << 32) | block.size(), line});
  block.insert(block.end(), v.begin(), v.end());
  counts_.add(kind, v);
  const Bbox b = primitive_bbox(kind, v);
  bbox_.add(b);
  if (kind != Kind::boundary && kind != Kind::hole) obstacle_bbox_.add(b);
  if (kind == Kind::hole) hole_bbox_.add(b);
  return {};
}

bool operator==(const Scene& a, const Scene& b) {
  if (a.primitives_.size() != b.primitives_.size()) return false;
  for (std::size_t i = 0; i < a.primitives_.size(); ++i) {
    const Primitive& p = a.primitives_[i];
    const Primitive& q = b.primitives_[i];
    if (p.kind != q.kind || p.count != q.count) return false;
    const auto u = a.values(p), w = b.values(q);
    if (!std::equal(u.begin(), u.end(), w.begin())) return false;
  }
  return true;
}

Status TransformSink::add(Kind kind, std::span<const double> v, std::uint64_t line) {
  buffer_.assign(v.begin(), v.end());
  if (kind == Kind::circle) {
    buffer_[0] = buffer_[0] * scale_ + offset_.x;
    buffer_[1] = buffer_[1] * scale_ + offset_.y;
    buffer_[2] *= scale_;
  } else {
    for (std::size_t i = 0; i + 1 < buffer_.size(); i += 2) {
      buffer_[i] = buffer_[i] * scale_ + offset_.x;
      buffer_[i + 1] = buffer_[i + 1] * scale_ + offset_.y;
    }
  }
  return next_.add(kind, buffer_, line);
}

}  // namespace tecm
