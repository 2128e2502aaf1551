#include "io/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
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

namespace {

/// Whether two paths name one file: the same inode where both exist, else
/// the same absolute path with "." and ".." resolved.
bool same_file(const std::string& a, const std::string& b) {
  std::error_code ea, eb, eq;
  if (std::filesystem::exists(a, ea) && std::filesystem::exists(b, eb)) return std::filesystem::equivalent(a, b, eq);
  return std::filesystem::weakly_canonical(a, ea) == std::filesystem::weakly_canonical(b, eb) && !ea && !eb;
}

}  // namespace

Status check_outputs(std::span<const std::string> inputs, std::span<const std::string> outputs) {
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const std::string& out = outputs[k];
    if (out == "-") continue;  // standard output
    std::error_code is_dir;
    if (std::filesystem::is_directory(out, is_dir) || (!out.empty() && out.back() == '/'))
      return Status::usage(fmt::format("the output {} is a directory: expected a file name (such as {}{}out.ecm.h5)",
                                       out, out, out.back() == '/' ? "" : "/"));
    for (const std::string& in : inputs)
      if (same_file(out, in))
        return Status::usage(fmt::format("the output {} is the input {}: refusing to overwrite an input", out, in));
    for (std::size_t j = 0; j < k; ++j)
      if (same_file(out, outputs[j]))
        return Status::usage(fmt::format("two outputs are one file: {} and {}", outputs[j], out));
    std::filesystem::path dir = std::filesystem::path(out).parent_path();
    if (dir.empty()) dir = ".";
    std::error_code e;
    if (!std::filesystem::is_directory(dir, e))
      return Status::io_error(fmt::format("cannot write {}: its directory {} does not exist", out, dir.string()));
    if (::access(dir.c_str(), W_OK) != 0)
      return Status::io_error(fmt::format("cannot write {}: its directory {} is not writable ({})", out, dir.string(),
                                          std::strerror(errno)));
  }
  return {};
}

}  // namespace tecm
