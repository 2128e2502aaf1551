// The scene generator behind `tiled_ecm gen` (docs/FORMAT.md, "Scene families").
//
// Every family is deterministic: the scene is a function of the family, its
// size parameter and the seed, on every platform.  Coordinates are integers in
// world units (so any power-of-two grid keeps them exact).  Primitives stream
// into a SceneSink as they are made; no family holds its scene in memory, so
// `huge 10000000` writes a 10-million-segment world in constant memory.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tiled_ecm/src/scene.h"
#include "tiled_ecm/src/status.h"

namespace tecm::gen {

enum class Family { aa, degpoints, degsegments, mccmp, random, city, plaza, overlap, huge };
enum class RandomKind { star, two_opt };

struct FamilyInfo {
  Family family;
  std::string_view name;
  std::string_view parameter;  ///< what the size parameter counts ("N", "M", ...)
  std::uint64_t min;           ///< smallest allowed size
  std::uint64_t max;           ///< largest allowed size
  std::uint64_t fallback;      ///< size used when none is given
  std::string_view summary;    ///< one line for --help
};

/// All families, in the order --help lists them.
std::span<const FamilyInfo> families();
/// The family of a name, or nullptr.
const FamilyInfo* find_family(std::string_view name);
const FamilyInfo& family_info(Family family);

struct GenConfig {
  Family family = Family::aa;
  /// The family's size parameter (see FamilyInfo); 0 means the family's default.
  std::uint64_t size = 0;
  std::uint64_t seed = 1;
  /// `random` only: star-shaped or 2-opt-untangled polygon.
  RandomKind random_kind = RandomKind::star;
  /// `random` only: one corner-cutting pass over a polygon of size/2 vertices
  /// (size must then be even).
  bool smooth = false;
};

/// Streams the scene into `sink`.  Fails with bad_input (naming the option) for
/// a size outside the family's range or options it does not take.
Status generate(const GenConfig& config, SceneSink& sink);

/// The command that reproduces a config, for the file's header comment.
std::string describe(const GenConfig& config);

// The families, one per function (gen/*.cpp); `size` is already checked.
Status gen_aa(std::uint64_t n, SceneSink& sink);
Status gen_degpoints(std::uint64_t n, bool segments, SceneSink& sink);
Status gen_mccmp(std::uint64_t k, SceneSink& sink);
Status gen_random(std::uint64_t n, RandomKind kind, bool smooth, std::uint64_t seed, SceneSink& sink);
Status gen_city(std::uint64_t buildings, std::uint64_t segments, std::uint64_t seed, SceneSink& sink);
Status gen_plaza(std::uint64_t side, std::uint64_t seed, SceneSink& sink);
Status gen_overlap(std::uint64_t m, std::uint64_t seed, SceneSink& sink);

/// The radius and the lattice points (x, y integers, x^2 + y^2 = R^2 exactly)
/// that degpoints/degsegments use for n points: the n lattice points closest to
/// the angles 2*pi*k/n.  Exposed for tests.
struct LatticeCircle {
  std::int64_t radius = 0;
  std::vector<IPoint> points;
};
LatticeCircle lattice_circle(std::uint64_t n);

}  // namespace tecm::gen
