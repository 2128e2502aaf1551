// libFuzzer target: the .pri reader and normalization on arbitrary bytes.
//
// Whatever the input, reading either fails with a status or gives a scene;
// normalizing a scene either fails with a status or gives sites that keep
// their contract: sorted and unique, segments meeting only at shared
// endpoints (checked exactly), no isolated point on a segment, every
// coordinate within int32.  A broken contract aborts, which libFuzzer
// reports with the input.  Scenes with many vertices are skipped to keep each
// input fast (the contract check is quadratic past the grid).
//
// Built two ways: with clang's -fsanitize=fuzzer (CMake preset `fuzz`,
// benchmarks/fuzz_reader.sh), and in the ordinary build with a driver that
// runs files and folders through it (the CTest smoke run on the seed corpus).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "tiled_ecm/io/pri_reader.h"
#include "tiled_ecm/src/normalize.h"
#include "tiled_ecm/src/snap_round.h"

namespace {

[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "pri_normalize_fuzz: contract broken: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tecm;
  Scene scene;
  const Status read = read_pri_text(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.pri", scene);
  if (!read.ok()) {
    if (read.message().empty()) broken("a failed read without a message");
    return 0;
  }
  std::size_t values = 0;
  for (const Primitive& p : scene.primitives()) {
    const auto v = scene.values(p);
    values += p.kind == Kind::circle ? (v.size() > 3 ? static_cast<std::size_t>(v[3]) * 2 : 64) : v.size();
  }
  if (values > 4000) return 0;
  Sites sites;
  NormalizeReport report;
  const Status s = normalize(scene, {}, sites, report);
  if (!s.ok()) {
    if (s.code() == StatusCode::internal) broken(s.message().c_str());
    return 0;
  }
  if (const std::string why = sites.validate(); !why.empty()) broken(why.c_str());
  std::vector<SnapSegment> segs;
  for (const SiteSegment& g : sites.segments) segs.push_back({sites.points[g.a], sites.points[g.b], 0});
  if (find_improper_pair(segs)) broken("two segments meet other than at a shared endpoint");
  for (std::uint32_t i : sites.isolated)
    for (const SnapSegment& g : segs)
      if (segments_intersect(g.a, g.b, sites.points[i], sites.points[i])) broken("an isolated point lies on a segment");
  for (const IPoint& p : sites.points)
    if (std::llabs(p.x) > 2147483647LL || std::llabs(p.y) > 2147483647LL) broken("a coordinate outside int32");
  return 0;
}
