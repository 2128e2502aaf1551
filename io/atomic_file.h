// A file that appears under its name only when complete (DESIGN.md §9: "a
// crash never leaves half a file").  Output goes to a temporary file beside
// the target, which commit() renames over it; without commit() (an error, an
// exception) the temporary file is removed, and so it is when the process
// is ended by SIGINT, SIGTERM or SIGHUP (a handler removes every temporary
// in progress, then ends the process as the signal would have).  A
// temporary of the same target that a process no longer running left (one
// killed by SIGKILL) is removed when the next one is made.
#pragma once

#include <cstdio>
#include <span>
#include <string>

#include "tiled_ecm/src/status.h"

namespace tecm {

/// Where writing `path` lands: a symlink (and a chain of them) is followed
/// to its target, which need not exist yet; any other path is itself.
std::string resolve_symlinks(const std::string& path);

class AtomicFile {
 public:
  /// A symlink at `path` is followed: its target is written (and replaced by
  /// the rename), the link stays.
  explicit AtomicFile(std::string path) : path_(std::move(path)), target_(resolve_symlinks(path_)) {}
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  /// Creates the temporary file ("<path>.tmp.<pid>.<n>") for writing.
  Status open();
  /// Only chooses the temporary name, for libraries that create the file
  /// themselves (HDF5); commit() then renames whatever is there.
  void reserve();
  std::FILE* file() const { return file_; }
  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_; }

  /// Flushes and closes the temporary file: its write errors surface here,
  /// and commit() then only renames.  A run with several outputs closes them
  /// all before it commits any.
  Status close();
  /// Flushes, closes and renames the temporary file to the target path.
  Status commit();

 private:
  void discard();
  Status close_file();

  std::string path_;
  std::string target_;  ///< path_ with symlinks followed: the temporary goes beside it, the rename onto it
  std::string temp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
  int slot_ = -1;  ///< the temporary's slot for the signal handler (SIGINT, SIGTERM, SIGHUP remove it)
};

/// A run's outputs, checked before any work: none is one of its inputs or
/// another output (the same file, by path or by inode), and each one's
/// directory exists and is writable.  A usage error naming both paths, or
/// an I/O error naming the directory; nothing is created.
Status check_outputs(std::span<const std::string> inputs, std::span<const std::string> outputs);

}  // namespace tecm
