// Reads each .ecm.h5 file named (either format) and prints its counts; with
// `--copy OUT` writes the first file's content again to OUT (read_ecm_h5,
// write_ecm_h5).  The test compares the counts with h5py's and the copy with
// the original (tiled_ecm diff).
#include <cstdio>
#include <string>

#include <tiled_ecm/io/ecm_h5.h>
#include <tiled_ecm/io/ecm_tiles.h>

#include "src/status.h"  // the consumer's own

int consumer_truncate(double d);

int main(int argc, char** argv) {
  std::string copy;
  int first = 1;
  if (argc > 2 && std::string(argv[1]) == "--copy") {
    copy = argv[2];
    first = 3;
  }
  for (int i = first; i < argc; ++i) {
    tecm::EcmReader reader;
    if (const tecm::Status s = reader.open(argv[i]); !s.ok()) {
      std::fprintf(stderr, "%s\n", s.to_string().c_str());
      return s.exit_code();
    }
    std::printf("%s: format %d vertices %llu edges %llu segments %llu\n", argv[i], reader.tile_major() ? 2 : 1,
                static_cast<unsigned long long>(reader.rows(tecm::EcmReader::Dataset::ecm_vertices)),
                static_cast<unsigned long long>(reader.rows(tecm::EcmReader::Dataset::edges)),
                static_cast<unsigned long long>(reader.rows(tecm::EcmReader::Dataset::segments)));
  }
  if (!copy.empty()) {
    tecm::EcmFile file;
    if (const tecm::Status s = tecm::read_ecm_h5(argv[first], file); !s.ok()) {
      std::fprintf(stderr, "%s\n", s.to_string().c_str());
      return s.exit_code();
    }
    if (const tecm::Status s = tecm::write_ecm_h5(copy, file); !s.ok()) {
      std::fprintf(stderr, "%s\n", s.to_string().c_str());
      return s.exit_code();
    }
  }
  return consumer_status() + consumer_truncate(0.5);
}
