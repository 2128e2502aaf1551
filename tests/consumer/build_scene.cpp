// The build as a library (tiled_ecm::core): reads a .pri scene, builds its ECM
// in tiles and writes the .ecm.h5 file, as `tiled_ecm SCENE -o OUT --tile T`.
//
//   build_scene SCENE.pri OUT.ecm.h5 TILE
#include <cstdio>
#include <cstdlib>
#include <utility>

#include <tiled_ecm/io/pri_reader.h>
#include <tiled_ecm/src/pipeline/ecm_file.h>
#include <tiled_ecm/src/pipeline/pipeline.h>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s SCENE.pri OUT.ecm.h5 TILE\n", argv[0]);
    return 2;
  }
  tecm::Scene scene;
  if (const tecm::Status s = tecm::read_pri_file(argv[1], scene); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.to_string().c_str());
    return s.exit_code();
  }
  tecm::BuildOptions options;
  options.source = argv[1];
  options.tile = std::strtod(argv[3], nullptr);
  tecm::BuildResult result;
  if (const tecm::Status s = tecm::build(std::move(scene), options, result); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.to_string().c_str());
    return s.exit_code();
  }
  const tecm::EcmFile file = tecm::ecm_file(std::move(result), {argv[1], "boost", options.tile});
  if (const tecm::Status s = tecm::write_ecm_h5(argv[2], file); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.to_string().c_str());
    return s.exit_code();
  }
  return 0;
}
