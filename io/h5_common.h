// HDF5 helpers shared by the .ecm.h5 writers and readers (io/ only): owned
// identifiers, errors as Status, and a writer of chunked datasets and
// attributes that stores no times, so the same content gives the same bytes.
#pragma once

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/status.h"

namespace tecm::h5 {

inline constexpr hsize_t kChunkRows = 65536;

/// Owns one HDF5 identifier; closes it with the right function.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      if (id_ >= 0) close_(id_);
      id_ = o.id_;
      close_ = o.close_;
      o.id_ = -1;
    }
    return *this;
  }
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  Closer close_;
};

/// HDF5 prints its error stack by default; we report errors as Status.
inline void silence_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

inline Status failed(const std::string& what, const std::string& path) {
  return Status::io_error("HDF5: cannot " + what, SourceLocation{path});
}

class Writer {
 public:
  Writer(hid_t file, const std::string& path, int deflate) : file_(file), path_(path), deflate_(deflate) {}

  /// A chunked dataset of `rows` x `cols` elements of `type`.
  Status dataset(const char* name, hid_t type, const void* data, hsize_t rows, hsize_t cols = 1) {
    Handle set = create(name, type, rows, cols);
    if (!set.ok()) return failed(std::string("create ") + name, path_);
    if (rows > 0 && H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      return failed(std::string("write ") + name, path_);
    return {};
  }

  /// The same dataset, written a block of whole chunks at a time from what
  /// fill(first_row, row_count, out) puts in `out` (row_count x cols
  /// elements of T): no copy of the whole array is made (at 100M segments
  /// the obstacles in world coordinates would be 2.5 GB).  Same bytes.
  template <class T, class Fill>
  Status dataset_in_blocks(const char* name, hid_t type, hsize_t rows, hsize_t cols, Fill&& fill) {
    Handle set = create(name, type, rows, cols);
    if (!set.ok()) return failed(std::string("create ") + name, path_);
    const hsize_t block = 16 * kChunkRows;
    std::vector<T> buffer(static_cast<std::size_t>(std::min(rows, block) * cols));
    for (hsize_t first = 0; first < rows; first += block) {
      const hsize_t count = std::min(block, rows - first);
      fill(first, count, buffer.data());
      const hsize_t start[2] = {first, 0}, size[2] = {count, cols};
      const int rank = cols > 1 ? 2 : 1;
      Handle file_space(H5Dget_space(set.get()), H5Sclose);
      Handle mem_space(H5Screate_simple(rank, size, nullptr), H5Sclose);
      if (H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, size, nullptr) < 0 ||
          H5Dwrite(set.get(), type, mem_space.get(), file_space.get(), H5P_DEFAULT, buffer.data()) < 0)
        return failed(std::string("write ") + name, path_);
    }
    return {};
  }

  Status group(const char* name) {
    Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
    H5Pset_obj_track_times(gcpl.get(), 0);
    Handle g(H5Gcreate2(file_, name, H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
    return g.ok() ? Status{} : failed(std::string("create group ") + name, path_);
  }

  Status attribute(hid_t on, const char* name, const std::string& value) {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), std::max<std::size_t>(1, value.size()));
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle a(H5Acreate2(on, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!a.ok() || H5Awrite(a.get(), type.get(), value.empty() ? " " : value.c_str()) < 0)
      return failed(std::string("write attribute ") + name, path_);
    return {};
  }

  Status attribute(hid_t on, const char* name, hid_t type, const void* value, hsize_t count = 1) {
    Handle space(count == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr), H5Sclose);
    Handle a(H5Acreate2(on, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!a.ok() || H5Awrite(a.get(), type, value) < 0) return failed(std::string("write attribute ") + name, path_);
    return {};
  }

 private:
  Handle create(const char* name, hid_t type, hsize_t rows, hsize_t cols) {
    const int rank = cols > 1 ? 2 : 1;
    const hsize_t dims[2] = {rows, cols}, maxdims[2] = {H5S_UNLIMITED, cols};
    const hsize_t chunk[2] = {std::max<hsize_t>(1, std::min(rows, kChunkRows)), cols};
    Handle space(H5Screate_simple(rank, dims, maxdims), H5Sclose);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_chunk(dcpl.get(), rank, chunk);
    H5Pset_obj_track_times(dcpl.get(), 0);  // same content, same bytes
    if (deflate_ > 0) H5Pset_deflate(dcpl.get(), static_cast<unsigned>(deflate_));
    // A compound is stored packed: its padding bytes (whatever memory held)
    // would make the same content give different files.
    Handle file_type(H5Tcopy(type), H5Tclose);
    if (H5Tget_class(type) == H5T_COMPOUND) H5Tpack(file_type.get());
    return Handle(H5Dcreate2(file_, name, file_type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                  H5Dclose);
  }

  hid_t file_;
  const std::string& path_;
  int deflate_;
};

/// The error for a file HDF5 could not create, with the system's reason.
inline Status cannot_create(const std::string& path, int err) {
  return Status::io_error(err != 0 ? fmt::format("cannot create the output file: {}", std::strerror(err))
                                   : std::string("cannot create the output file"),
                          SourceLocation{path});
}

/// A file created for writing with no times in the root group's header
/// (with them, two writes of the same ECM differed whenever a second ticked
/// between them).
inline Handle create_file(const std::string& temp_path) {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST);
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  H5Pset_obj_track_times(fcpl.get(), 0);
  return Handle(H5Fcreate(temp_path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
}

inline Status read_attribute(hid_t on, const char* name, hid_t type, void* value, const std::string& path) {
  Handle a(H5Aopen(on, name, H5P_DEFAULT), H5Aclose);
  if (!a.ok() || H5Aread(a.get(), type, value) < 0)
    return Status::bad_input(std::string("missing attribute ") + name, SourceLocation{path});
  return {};
}

inline Status read_string(hid_t on, const char* name, std::string& value, const std::string& path) {
  Handle a(H5Aopen(on, name, H5P_DEFAULT), H5Aclose);
  if (!a.ok()) return Status::bad_input(std::string("missing attribute ") + name, SourceLocation{path});
  Handle type(H5Aget_type(a.get()), H5Tclose);
  auto unreadable = [&] {
    return Status::bad_input(
        fmt::format("attribute {} is not a string (expected a .ecm.h5 written by tiled_ecm)", name),
        SourceLocation{path});
  };
  if (H5Tget_class(type.get()) != H5T_STRING) return unreadable();
  Handle space(H5Aget_space(a.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return unreadable();
  if (H5Tis_variable_str(type.get()) > 0) {  // h5py's default for str attributes
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));  // UTF-8 from h5py
    char* text = nullptr;
    if (H5Aread(a.get(), mem.get(), &text) < 0 || !text) return unreadable();
    value = text;
    H5free_memory(text);
  } else {
    const std::size_t size = H5Tget_size(type.get());
    if (size == 0 || size > (1u << 20)) return unreadable();
    std::string buf(size, '\0');
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), size);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    if (H5Aread(a.get(), mem.get(), buf.data()) < 0) return unreadable();
    value = buf.substr(0, std::strlen(buf.c_str()));
  }
  if (value == " ") value.clear();
  return {};
}

/// read_string for an attribute older files lack: absent leaves `value` empty.
inline Status read_optional_string(hid_t on, const char* name, std::string& value, const std::string& path) {
  value.clear();
  const htri_t exists = H5Aexists(on, name);
  if (exists < 0) return Status::bad_input(std::string("cannot read attribute ") + name, SourceLocation{path});
  return exists > 0 ? read_string(on, name, value, path) : Status{};
}

/// The root attributes (format_version `version`) and /obstacles: from
/// `file`'s arrays, or, given `sites`, from the sites themselves a block of
/// chunks at a time (the same bytes).
Status write_header(hid_t f, const std::string& path, const EcmFile& file, int version, int deflate,
                    const Sites* sites = nullptr);

}  // namespace tecm::h5
