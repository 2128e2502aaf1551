// The scene as read from a .pri file (DESIGN.md §1, §8): a list of primitives
// in their declared form (a circle stays a circle), before normalization.
//
// Producers (the .pri reader, the scene generator) push primitives into a
// SceneSink, so that a huge world can stream from a generator straight into a
// file, or from a file into a later stage, without a whole copy in memory.
// Scene is the sink that keeps everything.
//
// The rules for a single primitive (counts, finiteness, ranges) and for their
// order (one boundary; a hole follows its polygon) live here, once, and both
// the reader and Scene::add enforce them.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

enum class Kind : std::uint8_t { boundary, polygon, hole, polyline, segment, point, circle, rect };
inline constexpr int kKindCount = 8;

/// The .pri keyword of a kind ("polygon", ...).
std::string_view kind_name(Kind kind);
/// The kind of a .pri keyword, or nothing for an unknown word.
std::optional<Kind> kind_from_name(std::string_view word);

/// Coordinates beyond this magnitude (2^52, world units) are refused: the
/// extent of the scene must stay finite and a double must still resolve one
/// world unit there.
inline constexpr double kMaxWorldCoordinate = 4503599627370496.0;
/// The most vertices a `circle` may ask for.
inline constexpr int kMaxCircleVertices = 1 << 20;
/// The vertex count of a `circle` without an explicit n.
inline constexpr int kDefaultCircleVertices = 32;

/// What is wrong with one primitive's values, if anything.  value_index is the
/// offending value (0-based), or -1 when the primitive as a whole is wrong.
struct PrimitiveProblem {
  std::string what;
  int value_index = -1;
};

/// Checks one primitive's values against DESIGN.md §8.  A `circle` may have 3
/// or 4 values here; everywhere after the reader it has 4 (see normalized_circle).
std::optional<PrimitiveProblem> check_primitive(Kind kind, std::span<const double> values);

/// Enforces the order rules: at most one boundary, and a hole right after its
/// polygon or after another hole of the same polygon.  Give it every primitive in
/// order with its source line (or any increasing number).
class SequenceRules {
 public:
  std::optional<std::string> accept(Kind kind, std::uint64_t line);

 private:
  std::uint64_t boundary_line_ = 0;
  std::uint64_t previous_line_ = 0;
  std::optional<Kind> previous_;
};

/// Receives primitives in file order.  `line` is the source line (0 when the
/// primitive was generated).  An error stops the producer.
class SceneSink {
 public:
  virtual ~SceneSink() = default;
  virtual Status add(Kind kind, std::span<const double> values, std::uint64_t line) = 0;
  /// Told once, before the first add, how many bytes of .pri text will follow
  /// (when known), so that storage can be sized once instead of regrown.
  virtual void size_hint(std::uint64_t /*input_bytes*/) {}
};

/// One stored primitive: `count` values at `offset` in Scene's storage (its
/// block in the high 32 bits, the place in the block in the low 32).
struct Primitive {
  Kind kind;
  std::uint32_t count;
  std::uint64_t offset;
  std::uint64_t line;  ///< source line, 0 if generated
};

/// Counts of what a scene holds.
struct SceneCounts {
  std::uint64_t by_kind[kKindCount] = {};
  std::uint64_t vertices = 0;  ///< polygon corners and polyline/segment ends (circles: n each)
  std::uint64_t segments = 0;  ///< boundary pieces: n per ring, n-1 per polyline, 4 per rect
  std::uint64_t points = 0;    ///< isolated point obstacles
  std::uint64_t of(Kind k) const { return by_kind[static_cast<int>(k)]; }
  /// Adds one primitive's share.
  void add(Kind kind, std::span<const double> values);
};

/// A whole scene in memory.  Circles are stored with 4 values (cx cy r n).
class Scene final : public SceneSink {
 public:
  Status add(Kind kind, std::span<const double> values, std::uint64_t line = 0) override;
  void size_hint(std::uint64_t input_bytes) override;

  const std::vector<Primitive>& primitives() const { return primitives_; }
  std::span<const double> values(const Primitive& p) const {
    return {blocks_[p.offset >> 32].data() + (p.offset & 0xffffffffu), p.count};
  }
  /// Frees the values of the primitives before primitives()[first] (whole
  /// blocks of 16 MiB): for a reader that is done with them, such as
  /// normalization snapping a scene it owns, so that the scene and what it
  /// becomes are not resident at once.  Reading those values afterwards is
  /// undefined.  Returns the bytes freed.
  std::size_t release_before(std::size_t first);
  SceneCounts counts() const { return counts_; }
  /// The bounding box of everything, circles by their polygon's corners.
  Bbox bbox() const { return bbox_; }
  /// The box of the obstacles alone (what the default boundary grows from).
  Bbox obstacle_bbox() const { return obstacle_bbox_; }
  /// The box of every hole (a hole may reach outside its polygon; the grid must hold it).
  Bbox hole_bbox() const { return hole_bbox_; }
  bool has_boundary() const { return counts_.of(Kind::boundary) > 0; }

  /// Same primitives with the same values (source lines are not compared).
  friend bool operator==(const Scene& a, const Scene& b);

 private:
  static constexpr std::size_t kBlockValues = std::size_t{1} << 21;
  std::vector<Primitive> primitives_;
  std::vector<std::vector<double>> blocks_;  ///< values, a primitive never split across two
  std::size_t released_ = 0;                 ///< blocks_[0, released_) are freed
  SceneCounts counts_;
  SequenceRules rules_;
  Bbox bbox_;
  Bbox obstacle_bbox_;
  Bbox hole_bbox_;
};

/// Sends every primitive of `scene`, in order, to `sink`.
Status replay(const Scene& scene, SceneSink& sink);

/// The box of one primitive (a circle by its polygon, DESIGN.md §8).
Bbox primitive_bbox(Kind kind, std::span<const double> values);

/// Writes the 4-value form of a circle (adds the default n) into `out`.
void normalized_circle(std::span<const double> values, double out[4]);

/// The boundary that applies when a scene declares none: the obstacles'
/// bounding box grown by 5% on each side (DESIGN.md §1).
Bbox default_boundary(const Bbox& obstacles);

/// Forwards to another sink after mapping every coordinate x to x*scale+offset
/// (radii by scale).  scale must be > 0.
class TransformSink final : public SceneSink {
 public:
  TransformSink(SceneSink& next, double scale, Vec2 offset) : next_(next), scale_(scale), offset_(offset) {}
  Status add(Kind kind, std::span<const double> values, std::uint64_t line) override;

 private:
  SceneSink& next_;
  double scale_;
  Vec2 offset_;
  std::vector<double> buffer_;
};

/// Checks every primitive (check_primitive, SequenceRules) before passing it
/// on: what a producer streams is then always a scene the reader accepts.
class ValidatingSink final : public SceneSink {
 public:
  explicit ValidatingSink(SceneSink& next) : next_(next) {}
  Status add(Kind kind, std::span<const double> values, std::uint64_t line) override;

 private:
  SceneSink& next_;
  SequenceRules rules_;
};

/// "1 boundary, 12 polygons, 3 holes" for the kinds present, then vertex and segment totals.
std::string describe_counts(const SceneCounts& counts);

/// The box that bounds the walkable area: the boundary's box, or the default
/// boundary (DESIGN.md §1) when the scene has none, joined with every obstacle
/// that meets it (those entirely outside the boundary's box are dropped before
/// snapping, so they neither choose the grid nor need to fit it).  Fails when
/// that box is empty or has zero width or height.
Status walkable_box(const Scene& scene, Bbox& out);

/// The boundary's box, or an empty box when the scene has no boundary.
Bbox boundary_box(const Scene& scene);

/// The scene as written, as rings in world units: the boundary (the default
/// boundary when there is none) and each areal obstacle (a polygon with its
/// holes, outer ring first; a rect; a circle's polygon).  Walls and points
/// have no area and are left out.
struct SceneRings {
  std::vector<Vec2> boundary;
  std::vector<std::vector<std::vector<Vec2>>> obstacles;
};
SceneRings scene_rings(const Scene& scene);

/// Counts what passes, keeps nothing.
class CountingSink final : public SceneSink {
 public:
  Status add(Kind kind, std::span<const double> values, std::uint64_t) override {
    counts.add(kind, values);
    return {};
  }
  SceneCounts counts;
};

}  // namespace tecm
