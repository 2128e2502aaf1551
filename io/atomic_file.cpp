#include "tiled_ecm/io/atomic_file.h"

#include <atomic>
#include <csignal>
#include <mutex>
#include <signal.h>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <unistd.h>

namespace tecm {
namespace {
std::atomic<unsigned> g_counter{0};

std::string why() { return std::strerror(errno); }

// Temporary files in progress, for the signal handler: SIGINT, SIGTERM and
// SIGHUP remove them before the process ends.  SIGKILL cannot be caught: the
// temporary then stays under its .tmp name, and the target is untouched.
constexpr int kSlots = 32;
constexpr std::size_t kPathBytes = 4096;
enum : int { kFree = 0, kWriting = 1, kPublished = 2 };
struct Slot {
  std::atomic<int> state{kFree};
  char path[kPathBytes];
};
Slot g_slots[kSlots];

extern "C" void remove_temporaries(int sig) {
  for (Slot& s : g_slots)
    if (s.state.load(std::memory_order_acquire) == kPublished) ::unlink(s.path);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction before {};
      if (::sigaction(sig, nullptr, &before) != 0 || before.sa_handler == SIG_IGN) continue;  // nohup: stays ignored
      struct sigaction now {};
      now.sa_handler = remove_temporaries;
      sigemptyset(&now.sa_mask);
      ::sigaction(sig, &now, nullptr);
    }
  });
}

/// A slot holding `path` for the handler, or -1 (all in use, or too long).
int register_temporary(const std::string& path) {
  if (path.size() + 1 > kPathBytes) return -1;
  install_handlers();
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (!g_slots[i].state.compare_exchange_strong(expected, kWriting)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(kPublished, std::memory_order_release);
    return i;
  }
  return -1;
}

void unregister_temporary(int& slot) {
  if (slot >= 0) g_slots[slot].state.store(kFree, std::memory_order_release);
  slot = -1;
}

/// Removes "<path>.tmp.PID.N" files that a process no longer running left
/// (a build killed by SIGKILL, or a crash): only this target's, only when
/// PID is certainly gone.
void remove_stale_temporaries(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = target.filename().string() + ".tmp.";
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = name.substr(prefix.size());  // PID.N
    const std::size_t dot = rest.find('.');
    if (dot == 0 || dot == std::string::npos || dot + 1 == rest.size() ||
        rest.find_first_not_of("0123456789.") != std::string::npos || rest.find('.', dot + 1) != std::string::npos)
      continue;
    const long pid = std::strtol(rest.substr(0, dot).c_str(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code ignored;
    fs::remove(it->path(), ignored);
  }
}

}  // namespace

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  if (!temp_.empty()) std::remove(temp_.c_str());
  unregister_temporary(slot_);
  temp_.clear();
}

Status AtomicFile::open() {
  discard();
  remove_stale_temporaries(target_);
  temp_ = fmt::format("{}.tmp.{}.{}", target_, ::getpid(), g_counter++);
  slot_ = register_temporary(temp_);
  file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_) {
    const std::string reason = why();
    temp_.clear();
    unregister_temporary(slot_);
    return Status::io_error("cannot create the output file: " + reason, SourceLocation{path_});
  }
  return {};
}

void AtomicFile::reserve() {
  discard();
  remove_stale_temporaries(target_);
  temp_ = fmt::format("{}.tmp.{}.{}", target_, ::getpid(), g_counter++);
  slot_ = register_temporary(temp_);
}

Status AtomicFile::close() {
  if (temp_.empty()) return Status::internal("AtomicFile::close without open: " + path_);
  return file_ ? close_file() : Status{};
}

Status AtomicFile::commit() {
  if (temp_.empty()) return Status::internal("AtomicFile::commit without open: " + path_);
  if (file_) TECM_RETURN_IF_ERROR(close_file());
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    const std::string r = why();
    discard();
    return Status::io_error("cannot rename the finished output into place: " + r, SourceLocation{path_});
  }
  committed_ = true;
  unregister_temporary(slot_);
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

namespace {

std::string special_kind(const std::filesystem::file_status& s) {
  switch (s.type()) {
    case std::filesystem::file_type::fifo:
      return "a FIFO";
    case std::filesystem::file_type::character:
      return "a character device";
    case std::filesystem::file_type::block:
      return "a block device";
    case std::filesystem::file_type::socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

}  // namespace

std::string resolve_symlinks(const std::string& path) {
  namespace fs = std::filesystem;
  fs::path cur = path;
  for (int hops = 0; hops < 40; ++hops) {  // as the kernel's limit on nested links
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(cur, ec)) || ec) return cur.string();
    const fs::path target = fs::read_symlink(cur, ec);
    if (ec) return cur.string();
    cur = target.is_absolute() ? target : cur.parent_path() / target;
  }
  return cur.string();
}

Status check_outputs(std::span<const std::string> inputs, std::span<const std::string> outputs) {
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const std::string& out = outputs[k];
    if (out == "-") continue;  // standard output
    std::error_code is_dir;
    if (std::filesystem::is_directory(out, is_dir) || (!out.empty() && out.back() == '/'))
      return Status::usage(fmt::format("the output {} is a directory: expected a file name (such as {}{}out.ecm.h5)",
                                       out, out, out.back() == '/' ? "" : "/"));
    // Only regular files are written: a FIFO, a device or a socket at the
    // path would be replaced by the final rename (as root, -o /dev/null would
    // replace the system's /dev/null).  A symlink is followed (to its target).
    std::error_code st;
    const std::filesystem::file_status status = std::filesystem::status(out, st);
    if (!st && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
      return Status::usage(
          fmt::format("the output {} is {}: expected a regular file or a new name (tiled_ecm never "
                      "replaces a special file)",
                      out, special_kind(status)));
    for (const std::string& in : inputs)
      if (same_file(out, in))
        return Status::usage(fmt::format("the output {} is the input {}: refusing to overwrite an input", out, in));
    for (std::size_t j = 0; j < k; ++j)
      if (same_file(out, outputs[j]))
        return Status::usage(fmt::format("two outputs are one file: {} and {}", outputs[j], out));
    std::filesystem::path dir = std::filesystem::path(resolve_symlinks(out)).parent_path();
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
