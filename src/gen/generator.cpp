#include "tiled_ecm/src/gen/generator.h"

#include <array>
#include <fmt/format.h>

namespace tecm::gen {
namespace {

constexpr std::array<FamilyInfo, 9> kFamilies = {{
    {Family::aa, "aa", "N", 1, 4096, 16,
     "N x N axis-aligned squares (side 8, pitch 16) in a square room; street junctions are co-circular"},
    {Family::degpoints, "degpoints", "N", 3, 729, 16,
     "N points exactly co-circular (integer lattice points of one circle), at nearly equal angles"},
    {Family::degsegments, "degsegments", "N", 3, 729, 16,
     "N segments from the centre to N exactly co-circular lattice points: all meet at one point"},
    {Family::mccmp, "mccmp", "K", 1, 256, 2,
     "K x K square frames each enclosing its own room, plus two triangular rooms touching at one "
     "vertex: K*K + 3 free-space components"},
    {Family::random, "random", "N", 3, 100000, 64,
     "a random simple polygon with N vertices (--kind star|2opt, --smooth; 2opt up to N = 5000)"},
    {Family::city, "city", "M", 1, 20000000, 1000,
     "M buildings (rotated rectangles, convex and L/U-shaped footprints) on lots along a street grid"},
    {Family::plaza, "plaza", "SIDE", 1536, 67108864, 8192,
     "an open square plaza SIDE world units wide (multiple of 64), ringed by 2304 small buildings"},
    {Family::overlap, "overlap", "M", 2, 10000000, 64,
     "M obstacles in clusters that overlap or touch (crossing walls, shared edges, duplicates, "
     "points on walls, T-junctions, a rect across a hole's edge)"},
    {Family::huge, "huge", "S", 1000, 1000000000, 10000000,
     "a city of about S segments, streamed to the file in constant memory"},
}};

}  // namespace

std::span<const FamilyInfo> families() { return kFamilies; }

const FamilyInfo* find_family(std::string_view name) {
  for (const FamilyInfo& f : kFamilies)
    if (f.name == name) return &f;
  return nullptr;
}

const FamilyInfo& family_info(Family family) { return kFamilies[static_cast<std::size_t>(family)]; }

Status generate(const GenConfig& config, SceneSink& sink) {
  const FamilyInfo& info = family_info(config.family);
  const std::uint64_t size = config.size == 0 ? info.fallback : config.size;
  if (size < info.min || size > info.max)
    return Status::bad_input(
        fmt::format("{} {} must be from {} to {}; found {}", info.name, info.parameter, info.min, info.max, size));
  if (config.family != Family::random && (config.smooth || config.random_kind != RandomKind::star))
    return Status::bad_input("--kind and --smooth apply to the random family only, not to " +
                             std::string(info.name));
  switch (config.family) {
    case Family::aa: return gen_aa(size, sink);
    case Family::degpoints: return gen_degpoints(size, false, sink);
    case Family::degsegments: return gen_degpoints(size, true, sink);
    case Family::mccmp: return gen_mccmp(size, sink);
    case Family::random: return gen_random(size, config.random_kind, config.smooth, config.seed, sink);
    case Family::city: return gen_city(size, 0, config.seed, sink);
    case Family::plaza: return gen_plaza(size, config.seed, sink);
    case Family::overlap: return gen_overlap(size, config.seed, sink);
    case Family::huge: return gen_city(0, size, config.seed, sink);
  }
  return Status::internal("unknown family");
}

std::string describe(const GenConfig& config) {
  const FamilyInfo& info = family_info(config.family);
  std::string s = fmt::format("tiled_ecm gen {} {} --seed {}", info.name,
                              config.size == 0 ? info.fallback : config.size, config.seed);
  if (config.family == Family::random)
    s += std::string(" --kind ") + (config.random_kind == RandomKind::star ? "star" : "2opt");
  if (config.smooth) s += " --smooth";
  return s;
}

}  // namespace tecm::gen
