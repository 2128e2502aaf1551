// Streaming reader for the .pri scene format, version 1 (DESIGN.md §8,
// docs/FORMAT.md).
//
// The file is read in chunks and parsed line by line with std::from_chars;
// each primitive goes to a SceneSink as soon as its line is read, so memory is
// bounded by the longest line, not the file.  The first error stops the read
// and names file:line:column, what was found and what was expected.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

#include "tiled_ecm/src/scene.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

struct PriReadOptions {
  /// World units per grid step that the scene will be snapped to.  0 (the
  /// default) means the automatic grid, chosen later from the extent, which
  /// every accepted scene fits.  With a step, each coordinate x must satisfy
  /// |x / grid| <= 2^31 - 1 (int32), else the read fails at that number.
  double grid = 0;
  /// Bytes read per chunk (>= 16).  A longer line grows the buffer; tests set
  /// this small to make lines straddle chunks.
  std::size_t chunk_bytes = std::size_t{1} << 22;
};

/// Reads `path` ("-" reads standard input) into `sink`.
Status read_pri_file(const std::string& path, SceneSink& sink, const PriReadOptions& options = {});

/// Reads an open stream; `name` is used in messages.
Status read_pri_stream(std::FILE* in, const std::string& name, SceneSink& sink,
                       const PriReadOptions& options = {});

/// Reads text held in memory; `name` is used in messages.
Status read_pri_text(std::string_view text, const std::string& name, SceneSink& sink,
                     const PriReadOptions& options = {});

}  // namespace tecm
