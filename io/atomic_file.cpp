#include "io/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fmt/format.h>
#include <unistd.h>

namespace tecm {
namespace {
std::atomic<unsigned> g_counter{0};

std::string why() { return std::strerror(errno); }
}  // namespace

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  if (!temp_.empty()) std::remove(temp_.c_str());
  temp_.clear();
}

Status AtomicFile::open() {
  discard();
  temp_ = fmt::format("{}.tmp.{}.{}", path_, ::getpid(), g_counter++);
  file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_) {
    const std::string reason = why();
    temp_.clear();
    return Status::io_error("cannot create the output file: " + reason, SourceLocation{path_});
  }
  return {};
}

void AtomicFile::reserve() {
  discard();
  temp_ = fmt::format("{}.tmp.{}.{}", path_, ::getpid(), g_counter++);
}

Status AtomicFile::commit() {
  if (temp_.empty()) return Status::internal("AtomicFile::commit without open: " + path_);
  if (file_) TECM_RETURN_IF_ERROR(close_file());
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const std::string r = why();
    discard();
    return Status::io_error("cannot rename the finished output into place: " + r, SourceLocation{path_});
  }
  committed_ = true;
  return {};
}

Status AtomicFile::close_file() {
  const bool write_failed = std::fflush(file_) != 0 || std::ferror(file_) != 0;
  const std::string reason = why();
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (write_failed || close_failed) {
    discard();
    return Status::io_error("cannot write the output file: " + reason, SourceLocation{path_});
  }
  return {};
}

}  // namespace tecm
