// Normalization seconds with and without ring repair (issue 14): a scene of
// FAMILY (city: disjoint buildings, the fast path; overlap: overlapping
// obstacles, the exact union) and the same scene with 1% and 10% of its
// polygons made to cross themselves (two neighbouring vertices swapped: a
// bow tie).  Prints one row per fraction, best of 3 runs each, and the ratio
// to the clean scene from the same run.
//
//   build/benchmarks/normalize_bench [FAMILY] [SIZE]     (default: city 175000, about 1M vertices)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tiled_ecm/src/gen/generator.h"
#include "tiled_ecm/src/normalize.h"

namespace {

using namespace tecm;

/// The scene with every k-th polygon's first two vertices swapped (k = 0: none).
Scene corrupted(const Scene& clean, std::uint64_t every, std::uint64_t& made) {
  Scene out;
  made = 0;
  std::uint64_t polygon = 0;
  for (const Primitive& p : clean.primitives()) {
    const auto v = clean.values(p);
    std::vector<double> values(v.begin(), v.end());
    if (p.kind == Kind::polygon && values.size() >= 8 && every > 0 && polygon++ % every == 0) {
      std::swap(values[0], values[2]);
      std::swap(values[1], values[3]);
      ++made;
    }
    if (!out.add(p.kind, values, p.line).ok()) std::abort();
  }
  return out;
}

double best_seconds(const Scene& scene, NormalizeReport& report) {
  double best = 1e300;
  for (int run = 0; run < 3; ++run) {
    Sites sites;
    const auto t = std::chrono::steady_clock::now();
    if (!normalize(scene, {}, sites, report).ok()) std::abort();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count());
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string family = argc > 1 ? argv[1] : "city";
  const std::uint64_t size = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 175000;
  gen::GenConfig config;
  const gen::FamilyInfo* info = gen::find_family(family);
  if (!info) {
    std::fprintf(stderr, "normalize_bench: unknown family %s\n", family.c_str());
    return 2;
  }
  config.family = info->family;
  config.size = size;
  Scene clean;
  if (!gen::generate(config, clean).ok()) return 1;
  std::uint64_t vertices = 0;
  for (const Primitive& p : clean.primitives()) vertices += clean.values(p).size() / 2;
  std::printf("%s %llu: %llu primitives, %llu vertices\n", family.c_str(), static_cast<unsigned long long>(size),
              static_cast<unsigned long long>(clean.primitives().size()), static_cast<unsigned long long>(vertices));
  std::printf("%-10s %-10s %-14s %-12s %s\n", "repair", "rings", "repaired", "seconds", "vs clean");
  double clean_seconds = 0;
  for (const auto& [name, every] : std::vector<std::pair<const char*, std::uint64_t>>{{"0%", 0}, {"1%", 100}, {"10%", 10}}) {
    std::uint64_t made = 0;
    const Scene scene = corrupted(clean, every, made);
    NormalizeReport report;
    const double s = best_seconds(scene, report);
    if (every == 0) clean_seconds = s;
    std::printf("%-10s %-10llu %-14llu %-12.3f %.2fx\n", name, static_cast<unsigned long long>(made),
                static_cast<unsigned long long>(report.rings_repaired), s, s / clean_seconds);
  }
  return 0;
}
