// libFuzzer target: the OBJ importer (import/obj_reader.cpp) and the
// normalization of the scene it makes, on arbitrary bytes.
//
// The first byte picks the options (up axis, slope, band, two-sided); the
// rest is the mesh.  Whatever it is, the import either fails with a status
// that has a message (never an internal one) or gives a scene that the
// .pri rules accept (ValidatingSink) and that normalizes without an
// internal error into sites that keep their contract.  A broken promise
// aborts, which libFuzzer reports with the input.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "tiled_ecm/import/importers.h"
#include "tiled_ecm/src/normalize.h"

namespace {

[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "obj_import_fuzz: promise broken: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tecm;
  if (size == 0 || size > 1 << 16) return 0;
  ImportOptions o;
  const std::uint8_t pick = data[0];
  o.up = "xyz"[pick % 3];
  o.max_slope = (pick >> 2) % 2 ? 80 : 45;
  o.two_sided = (pick >> 3) % 2;
  o.band = (pick >> 4) % 2;
  o.floor0 = -1;
  o.floor1 = 1;
  Scene scene;
  ValidatingSink checked(scene);
  ImportReport report;
  const Status s = read_obj_text(std::string_view(reinterpret_cast<const char*>(data + 1), size - 1), "fuzz.obj",
                                 checked, o, report);
  if (!s.ok()) {
    if (s.message().empty()) broken("a failed import without a message");
    if (s.code() == StatusCode::internal) broken(s.message().c_str());
    return 0;
  }
  if (report.walkable == 0) broken("a scene without a walkable face");
  if (scene.counts().vertices > 4000) return 0;
  Sites sites;
  NormalizeReport normalized;
  const Status n = normalize(scene, {}, sites, normalized);
  if (!n.ok()) {
    if (n.code() == StatusCode::internal) broken(n.message().c_str());
    return 0;
  }
  if (const std::string why = sites.validate(); !why.empty()) broken(why.c_str());
  return 0;
}
