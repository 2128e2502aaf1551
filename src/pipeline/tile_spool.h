// Where a rank of a distributed build keeps its finished tiles until rank 0
// writes the file (src/pipeline/distributed.h): each tile's part, in
// canonical order, as one record appended to a temporary file beside the
// output, which the rank removes at the end, when the build fails, or on
// SIGINT, SIGTERM and SIGHUP (io/atomic_file.h).  Rank 0 reads the records
// back by offset, in tile-id order; a record is checked as it is read (its
// size, its counts, every index into its arrays), so a damaged spool is an
// error naming the file, never a crash.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "tiled_ecm/io/atomic_file.h"
#include "tiled_ecm/src/geometry.h"
#include "tiled_ecm/src/tile_part.h"

namespace tecm {

struct SpooledTile {
  std::uint32_t id = 0;
  IBox core;
  bool skipped = false;
  TilePart part;
};

class TileSpool {
 public:
  /// The spool of the output `output` for rank `rank`.
  TileSpool(const std::string& output, int rank);
  Status open();
  /// Appends tile `id`'s part; where its record is.
  Status append(std::uint32_t id, const IBox& core, bool skipped, const TilePart& part, std::uint64_t& offset,
                std::uint64_t& size);
  /// Flushes what was appended, for another reader of the file.
  Status flush();
  /// Flushes and closes; the file stays until the spool is destroyed.
  Status close();
  /// The file the records are in (a temporary name).
  const std::string& path() const { return file_.temp_path(); }
  std::uint64_t bytes() const { return end_; }

 private:
  AtomicFile file_;
  std::uint64_t end_ = 0;
};

/// Reads records of a spool that another rank (or this one) wrote.
class SpoolReader {
 public:
  SpoolReader() = default;
  ~SpoolReader();
  SpoolReader(const SpoolReader&) = delete;
  SpoolReader& operator=(const SpoolReader&) = delete;
  Status open(const std::string& path);
  /// The record at `offset` of `size` bytes, which must be tile `id`'s.
  Status read(std::uint64_t offset, std::uint64_t size, std::uint32_t id, SpooledTile& out);

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
};

}  // namespace tecm
