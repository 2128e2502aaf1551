// Writer for the .pri format, version 1.  Numbers are written in their
// shortest round-trip form (std::to_chars), so reading a written file gives
// back the same doubles: read(write(s)) == s for every scene the reader accepts.
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <string_view>

#include "tiled_ecm/src/scene.h"
#include "tiled_ecm/src/status.h"

namespace tecm {

/// A SceneSink that writes .pri text to a stream (not owned), buffered.
class PriWriter final : public SceneSink {
 public:
  /// Writes the "pri 1" header.  `name` is used in messages.
  PriWriter(std::FILE* out, std::string name);
  ~PriWriter() override;

  /// Writes `text` as comment lines ("# ...").
  void comment(std::string_view text);
  Status add(Kind kind, std::span<const double> values, std::uint64_t line = 0) override;
  /// Writes out what is buffered; call once at the end.
  Status finish();

 private:
  Status flush();

  std::FILE* out_;
  std::string name_;
  std::string buffer_;
};

/// The .pri text of a scene, header included.
std::string pri_text(const Scene& scene);

/// Writes the primitives that `produce` sends to its sink into `path`, atomically
/// (nothing appears under `path` unless everything succeeded).  "-" writes to
/// standard output.  `comment` goes at the top as comment lines.
Status write_pri_file(const std::string& path, const std::function<Status(SceneSink&)>& produce,
                      std::string_view comment = {});

}  // namespace tecm
