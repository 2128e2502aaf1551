#include "tiled_ecm/io/ecm_h5.h"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <cstddef>
#include <cstring>

#include "tiled_ecm/io/atomic_file.h"
#include "tiled_ecm/io/ecm_tiles.h"
#include "tiled_ecm/io/h5_common.h"
#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {

using h5::failed;
using h5::Handle;
using h5::read_attribute;
using h5::read_string;
using h5::silence_hdf5;
using h5::Writer;

constexpr int kFormatVersion = 1;

// The compound row types, native layout in memory.
Handle vertex_type() {
  Handle t(H5Tcreate(H5T_COMPOUND, sizeof(EcmVertex)), H5Tclose);
  H5Tinsert(t.get(), "x", HOFFSET(EcmVertex, x), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "y", HOFFSET(EcmVertex, y), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "clearance", HOFFSET(EcmVertex, clearance), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "degree", HOFFSET(EcmVertex, degree), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "component", HOFFSET(EcmVertex, component), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "site_offset", HOFFSET(EcmVertex, site_offset), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "site_count", HOFFSET(EcmVertex, site_count), H5T_NATIVE_UINT32);
  return t;
}

Handle edge_type() {
  Handle t(H5Tcreate(H5T_COMPOUND, sizeof(EcmEdge)), H5Tclose);
  H5Tinsert(t.get(), "v0", HOFFSET(EcmEdge, v0), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "v1", HOFFSET(EcmEdge, v1), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "node_offset", HOFFSET(EcmEdge, node_offset), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "node_count", HOFFSET(EcmEdge, node_count), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "length", HOFFSET(EcmEdge, length), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "min_clearance", HOFFSET(EcmEdge, min_clearance), H5T_NATIVE_DOUBLE);
  return t;
}

Handle node_type() {
  Handle t(H5Tcreate(H5T_COMPOUND, sizeof(EcmNode)), H5Tclose);
  H5Tinsert(t.get(), "x", HOFFSET(EcmNode, x), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "y", HOFFSET(EcmNode, y), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "clearance", HOFFSET(EcmNode, clearance), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "left_x", HOFFSET(EcmNode, left_x), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "left_y", HOFFSET(EcmNode, left_y), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "right_x", HOFFSET(EcmNode, right_x), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "right_y", HOFFSET(EcmNode, right_y), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "left_site", HOFFSET(EcmNode, left_site), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "right_site", HOFFSET(EcmNode, right_site), H5T_NATIVE_UINT32);
  return t;
}

Handle component_type() {
  Handle t(H5Tcreate(H5T_COMPOUND, sizeof(EcmComponent)), H5Tclose);
  H5Tinsert(t.get(), "vertices", HOFFSET(EcmComponent, vertices), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "edges", HOFFSET(EcmComponent, edges), H5T_NATIVE_UINT32);
  return t;
}

Handle tile_type() {
  Handle t(H5Tcreate(H5T_COMPOUND, sizeof(TileStats)), H5Tclose);
  const hsize_t four[1] = {4};
  Handle box(H5Tarray_create2(H5T_NATIVE_DOUBLE, 1, four), H5Tclose);
  H5Tinsert(t.get(), "core", HOFFSET(TileStats, core), box.get());
  H5Tinsert(t.get(), "window", HOFFSET(TileStats, window), box.get());
  H5Tinsert(t.get(), "sites", HOFFSET(TileStats, sites), H5T_NATIVE_UINT64);
  H5Tinsert(t.get(), "nodes", HOFFSET(TileStats, nodes), H5T_NATIVE_UINT64);
  H5Tinsert(t.get(), "iterations", HOFFSET(TileStats, iterations), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "fallback", HOFFSET(TileStats, fallback), H5T_NATIVE_UINT8);
  H5Tinsert(t.get(), "seconds", HOFFSET(TileStats, seconds), H5T_NATIVE_DOUBLE);
  return t;
}

}  // namespace

namespace {

/// /obstacles as set_obstacles would fill them, written from the sites a
/// block at a time.
Status write_obstacles(h5::Writer& w, const Sites& sites) {
  TECM_RETURN_IF_ERROR(w.dataset_in_blocks<double>("/obstacles/vertices", H5T_NATIVE_DOUBLE, sites.points.size(), 2,
                                                   [&](hsize_t first, hsize_t n, double* out) {
                                                     for (hsize_t i = 0; i < n; ++i) {
                                                       const Vec2 p = sites.world(sites.points[first + i]);
                                                       out[2 * i] = p.x;
                                                       out[2 * i + 1] = p.y;
                                                     }
                                                   }));
  TECM_RETURN_IF_ERROR(w.dataset_in_blocks<std::uint32_t>("/obstacles/segments", H5T_NATIVE_UINT32,
                                                          sites.segments.size(), 2,
                                                          [&](hsize_t first, hsize_t n, std::uint32_t* out) {
                                                            for (hsize_t i = 0; i < n; ++i) {
                                                              out[2 * i] = sites.segments[first + i].a;
                                                              out[2 * i + 1] = sites.segments[first + i].b;
                                                            }
                                                          }));
  TECM_RETURN_IF_ERROR(
      w.dataset_in_blocks<std::uint8_t>("/obstacles/segment_sides", H5T_NATIVE_UINT8, sites.segments.size(), 1,
                                        [&](hsize_t first, hsize_t n, std::uint8_t* out) {
                                          for (hsize_t i = 0; i < n; ++i)
                                            out[i] = static_cast<std::uint8_t>(sites.segments[first + i].side);
                                        }));
  return w.dataset("/obstacles/points", H5T_NATIVE_UINT32, sites.isolated.data(), sites.isolated.size());
}

}  // namespace

Status h5::write_header(hid_t f, const std::string& path, const EcmFile& file, int version, int deflate,
                        const Sites* sites) {
  Writer w(f, path, deflate);
  const EcmFileInfo& info = file.info;
  TECM_RETURN_IF_ERROR(w.attribute(f, "format", "tiled_ecm"));
  TECM_RETURN_IF_ERROR(w.attribute(f, "format_version", H5T_NATIVE_INT, &version));
  TECM_RETURN_IF_ERROR(w.attribute(f, "generator", "tiled_ecm 0.1.0"));
  TECM_RETURN_IF_ERROR(w.attribute(f, "source", info.source));
  TECM_RETURN_IF_ERROR(w.attribute(f, "backend", info.backend));
  TECM_RETURN_IF_ERROR(w.attribute(f, "grid", H5T_NATIVE_DOUBLE, &info.grid));
  TECM_RETURN_IF_ERROR(w.attribute(f, "grid_origin", H5T_NATIVE_DOUBLE, info.origin, 2));
  TECM_RETURN_IF_ERROR(w.attribute(f, "bbox", H5T_NATIVE_DOUBLE, info.bbox, 4));
  TECM_RETURN_IF_ERROR(w.attribute(f, "tile", H5T_NATIVE_DOUBLE, &info.tile));
  TECM_RETURN_IF_ERROR(w.attribute(f, "overlap", H5T_NATIVE_DOUBLE, &info.overlap));
  if (!info.scene_hash.empty()) TECM_RETURN_IF_ERROR(w.attribute(f, "scene_hash", info.scene_hash));
  if (!info.build_options.empty()) TECM_RETURN_IF_ERROR(w.attribute(f, "build_options", info.build_options));

  TECM_RETURN_IF_ERROR(w.group("/obstacles"));
  if (sites) return write_obstacles(w, *sites);
  TECM_RETURN_IF_ERROR(
      w.dataset("/obstacles/vertices", H5T_NATIVE_DOUBLE, file.site_points.data(), file.site_points.size(), 2));
  TECM_RETURN_IF_ERROR(
      w.dataset("/obstacles/segments", H5T_NATIVE_UINT32, file.segment_ends.data(), file.segment_ends.size() / 2, 2));
  TECM_RETURN_IF_ERROR(
      w.dataset("/obstacles/segment_sides", H5T_NATIVE_UINT8, file.segment_sides.data(), file.segment_sides.size()));
  TECM_RETURN_IF_ERROR(w.dataset("/obstacles/points", H5T_NATIVE_UINT32, file.isolated.data(), file.isolated.size()));
  return {};
}

namespace {

Status write_all(hid_t f, const std::string& path, const EcmFile& file, int deflate) {
  TECM_RETURN_IF_ERROR(h5::write_header(f, path, file, kFormatVersion, deflate));
  Writer w(f, path, deflate);
  const Ecm& e = file.ecm;
  TECM_RETURN_IF_ERROR(w.group("/ecm"));
  TECM_RETURN_IF_ERROR(w.dataset("/ecm/vertices", vertex_type().get(), e.vertices.data(), e.vertices.size()));
  TECM_RETURN_IF_ERROR(w.dataset("/ecm/vertex_sites", H5T_NATIVE_UINT32, e.vertex_sites.data(), e.vertex_sites.size()));
  TECM_RETURN_IF_ERROR(w.dataset("/ecm/edges", edge_type().get(), e.edges.data(), e.edges.size()));
  TECM_RETURN_IF_ERROR(w.dataset("/ecm/edge_nodes", node_type().get(), e.nodes.data(), e.nodes.size()));
  TECM_RETURN_IF_ERROR(w.dataset("/ecm/components", component_type().get(), e.components.data(), e.components.size()));
  Handle ecm_group(H5Gopen2(f, "/ecm", H5P_DEFAULT), H5Gclose);
  TECM_RETURN_IF_ERROR(w.attribute(ecm_group.get(), "event_points", H5T_NATIVE_UINT64, &e.event_points));
  return w.dataset("/tiles", tile_type().get(), file.tiles.data(), file.tiles.size());
}

}  // namespace

void set_obstacle_info(const Sites& sites, EcmFile& file) {
  // The world box of the points is the world of their integer box: world()
  // is monotone in each coordinate, rounding included.
  Bbox box;
  if (const std::optional<IBox> b = integer_bounds(sites.points)) {
    const Vec2 lo = sites.world({b->x0, b->y0}), hi = sites.world({b->x1, b->y1});
    box.add(lo.x, lo.y);
    box.add(hi.x, hi.y);
  }
  file.info.bbox[0] = box.xmin;
  file.info.bbox[1] = box.ymin;
  file.info.bbox[2] = box.xmax;
  file.info.bbox[3] = box.ymax;
  file.info.grid = sites.grid.step;
  file.info.origin[0] = sites.grid.origin.x;
  file.info.origin[1] = sites.grid.origin.y;
}

void set_obstacles(const Sites& sites, EcmFile& file) {
  file.site_points.clear();
  file.site_points.reserve(sites.points.size());
  for (const IPoint& p : sites.points) file.site_points.push_back(sites.world(p));
  file.segment_ends.clear();
  file.segment_sides.clear();
  file.segment_ends.reserve(2 * sites.segments.size());
  file.segment_sides.reserve(sites.segments.size());
  for (const SiteSegment& s : sites.segments) {
    file.segment_ends.push_back(s.a);
    file.segment_ends.push_back(s.b);
    file.segment_sides.push_back(static_cast<std::uint8_t>(s.side));
  }
  file.isolated = sites.isolated;
  set_obstacle_info(sites, file);
}

Status write_ecm_h5(AtomicFile& out, const EcmFile& file, const H5WriteOptions& options) {
  silence_hdf5();
  const std::string& path = out.path();
  out.reserve();
  errno = 0;
  Handle f = h5::create_file(out.temp_path());
  if (!f.ok()) return h5::cannot_create(path, errno);
  TECM_RETURN_IF_ERROR(write_all(f.get(), path, file, options.deflate));
  if (H5Fflush(f.get(), H5F_SCOPE_GLOBAL) < 0) return failed("flush the file", path);
  return {};
}

Status write_ecm_h5(const std::string& path, const EcmFile& file, const H5WriteOptions& options) {
  AtomicFile out(path);
  TECM_RETURN_IF_ERROR(write_ecm_h5(out, file, options));
  return out.commit();
}

namespace {

// The datasets EcmReader opens, in this order, with their row width.
struct DatasetSpec {
  const char* name;
  hsize_t cols;
};
constexpr DatasetSpec kDatasets[] = {
    {"/obstacles/vertices", 2}, {"/obstacles/segments", 2}, {"/obstacles/segment_sides", 1},
    {"/obstacles/points", 1},   {"/ecm/vertices", 1},       {"/ecm/vertex_sites", 1},
    {"/ecm/edges", 1},          {"/ecm/edge_nodes", 1},     {"/ecm/components", 1},
    {"/tiles", 1}};
constexpr int kSides = 2;  // segment_sides, read with segments
constexpr std::size_t kDatasetCount = sizeof kDatasets / sizeof kDatasets[0];

int dataset_index(EcmReader::Dataset d) {
  switch (d) {
    case EcmReader::Dataset::vertices: return 0;
    case EcmReader::Dataset::segments: return 1;
    case EcmReader::Dataset::points: return 3;
    case EcmReader::Dataset::ecm_vertices: return 4;
    case EcmReader::Dataset::vertex_sites: return 5;
    case EcmReader::Dataset::edges: return 6;
    case EcmReader::Dataset::nodes: return 7;
    case EcmReader::Dataset::components: return 8;
    case EcmReader::Dataset::tiles: return 9;
  }
  return 0;
}

Handle memory_type(int index) {
  switch (index) {
    case 0: return Handle(H5Tcopy(H5T_NATIVE_DOUBLE), H5Tclose);
    case 1: case 3: case 5: return Handle(H5Tcopy(H5T_NATIVE_UINT32), H5Tclose);
    case 2: return Handle(H5Tcopy(H5T_NATIVE_UINT8), H5Tclose);
    case 4: return vertex_type();
    case 6: return edge_type();
    case 7: return node_type();
    case 8: return component_type();
    default: return tile_type();
  }
}

}  // namespace

struct EcmReader::Impl {
  struct Set {
    Handle set{-1, H5Dclose};
    Handle type{-1, H5Tclose};
    hsize_t rows = 0;
  };
  Handle file{-1, H5Fclose};
  Set sets[kDatasetCount];
  /// A tile-major file's ECM, joined and in canonical order (io/ecm_tiles.h):
  /// the rows of every dataset after /obstacles come from here.
  std::unique_ptr<EcmFile> assembled;

  /// The assembled rows of dataset `index` (>= 4): where, and the row size.
  std::pair<const void*, std::size_t> assembled_rows(int index) const {
    const EcmFile& a = *assembled;
    switch (index) {
      case 4:
        return {a.ecm.vertices.data(), sizeof(EcmVertex)};
      case 5:
        return {a.ecm.vertex_sites.data(), sizeof(SiteId)};
      case 6:
        return {a.ecm.edges.data(), sizeof(EcmEdge)};
      case 7:
        return {a.ecm.nodes.data(), sizeof(EcmNode)};
      case 8:
        return {a.ecm.components.data(), sizeof(EcmComponent)};
      default:
        return {a.tiles.data(), sizeof(TileStats)};
    }
  }
  std::uint64_t assembled_count(int index) const {
    const EcmFile& a = *assembled;
    switch (index) {
      case 4:
        return a.ecm.vertices.size();
      case 5:
        return a.ecm.vertex_sites.size();
      case 6:
        return a.ecm.edges.size();
      case 7:
        return a.ecm.nodes.size();
      case 8:
        return a.ecm.components.size();
      default:
        return a.tiles.size();
    }
  }
};

EcmReader::EcmReader() = default;
EcmReader::~EcmReader() = default;

Status EcmReader::open(const std::string& path, bool join_tiles) {
  silence_hdf5();
  path_ = path;
  impl_.reset();
  tile_major_ = false;
  if (path == "-")
    return Status::usage("-: a .ecm.h5 file cannot be read from standard input (HDF5 needs a file); name the file");
  std::error_code e;
  if (!std::filesystem::exists(path, e))
    return Status::bad_input("cannot open: no such file (expected a .ecm.h5 written by tiled_ecm)",
                             SourceLocation{path});
  if (std::filesystem::is_directory(path, e))
    return Status::bad_input("is a directory (expected a .ecm.h5 written by tiled_ecm)", SourceLocation{path});
  if (H5Fis_hdf5(path.c_str()) <= 0)
    return Status::bad_input("not an HDF5 file (expected a .ecm.h5 written by tiled_ecm)", SourceLocation{path});
  auto impl = std::make_unique<Impl>();
  impl->file = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  const hid_t f = impl->file.get();
  if (!impl->file.ok()) return Status::bad_input("cannot open the HDF5 file", SourceLocation{path});
  EcmFileInfo info;
  std::string format;
  // Another program's HDF5 file: one message, whatever its attributes are.
  if (Status s = read_string(f, "format", format, path); !s.ok() || format != "tiled_ecm")
    return Status::bad_input(
        fmt::format("not a tiled_ecm file: {} (expected a .ecm.h5 written by tiled_ecm)",
                    s.ok() ? fmt::format("its format attribute is '{}'", format) : std::string(s.message())),
        SourceLocation{path});
  int version = 0;
  TECM_RETURN_IF_ERROR(read_attribute(f, "format_version", H5T_NATIVE_INT, &version, path));
  if (version != kFormatVersion && version != kTileMajorVersion)
    return Status::bad_input(fmt::format("tiled_ecm format_version {}; this build reads versions 1 and 2", version),
                             SourceLocation{path});
  const bool tile_major = version == kTileMajorVersion;
  TECM_RETURN_IF_ERROR(read_string(f, "source", info.source, path));
  TECM_RETURN_IF_ERROR(read_string(f, "backend", info.backend, path));
  TECM_RETURN_IF_ERROR(read_attribute(f, "grid", H5T_NATIVE_DOUBLE, &info.grid, path));
  TECM_RETURN_IF_ERROR(read_attribute(f, "grid_origin", H5T_NATIVE_DOUBLE, info.origin, path));
  TECM_RETURN_IF_ERROR(read_attribute(f, "bbox", H5T_NATIVE_DOUBLE, info.bbox, path));
  TECM_RETURN_IF_ERROR(read_attribute(f, "tile", H5T_NATIVE_DOUBLE, &info.tile, path));
  TECM_RETURN_IF_ERROR(read_attribute(f, "overlap", H5T_NATIVE_DOUBLE, &info.overlap, path));
  TECM_RETURN_IF_ERROR(h5::read_optional_string(f, "scene_hash", info.scene_hash, path));
  TECM_RETURN_IF_ERROR(h5::read_optional_string(f, "build_options", info.build_options, path));
  for (std::size_t i = 0; i < (tile_major ? 4 : kDatasetCount); ++i) {
    const DatasetSpec& spec = kDatasets[i];
    Impl::Set& s = impl->sets[i];
    s.set = Handle(H5Dopen2(f, spec.name, H5P_DEFAULT), H5Dclose);
    if (!s.set.ok()) return Status::bad_input(std::string("missing dataset ") + spec.name, SourceLocation{path});
    Handle space(H5Dget_space(s.set.get()), H5Sclose);
    hsize_t dims[2] = {0, 1};
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 1 || rank > 2 || H5Sget_simple_extent_dims(space.get(), dims, nullptr) != rank ||
        (rank == 2 && dims[1] != spec.cols) || (rank == 1 && spec.cols != 1))
      return Status::bad_input(std::string("dataset ") + spec.name + " has an unexpected shape (expected " +
                                   (spec.cols == 1 ? std::string("N") : fmt::format("N x {}", spec.cols)) + ")",
                               SourceLocation{path});
    s.rows = dims[0];
    s.type = memory_type(static_cast<int>(i));
  }
  if (impl->sets[kSides].rows != impl->sets[1].rows)
    return Status::bad_input(fmt::format("/obstacles/segment_sides has {} rows; expected one per segment ({})",
                                         impl->sets[kSides].rows, impl->sets[1].rows),
                             SourceLocation{path});
  if (tile_major) {
    info_ = std::move(info);
    impl_ = std::move(impl);
    tile_major_ = true;
    return join_tiles ? assemble(path) : Status{};
  }
  Handle ecm_group(H5Gopen2(f, "/ecm", H5P_DEFAULT), H5Gclose);
  TECM_RETURN_IF_ERROR(read_attribute(ecm_group.get(), "event_points", H5T_NATIVE_UINT64, &event_points_, path));
  info_ = std::move(info);
  impl_ = std::move(impl);
  return {};
}

Status EcmReader::assemble(const std::string& path) {
  auto file = std::make_unique<EcmFile>();
  file->info = info_;
  Status s = read_site_points(0, rows(Dataset::vertices), file->site_points);
  if (s.ok()) s = read_segments(0, rows(Dataset::segments), file->segment_ends, file->segment_sides);
  if (s.ok()) s = read_isolated(0, rows(Dataset::points), file->isolated);
  Sites sites;
  if (s.ok()) s = sites_from_file(*file, sites);
  TileMajorReader tiles;
  if (s.ok()) s = tiles.open(path);
  if (s.ok()) s = assemble_ecm(tiles, sites, file->ecm, file->tiles);
  if (!s.ok()) {
    impl_.reset();
    return s;
  }
  file->ecm.event_points = file->ecm.nodes.size() - 2 * file->ecm.edges.size();
  event_points_ = file->ecm.event_points;
  impl_->assembled = std::move(file);
  return {};
}

bool EcmReader::joined() const { return impl_ && (!tile_major_ || impl_->assembled); }

std::uint64_t EcmReader::rows(Dataset d) const {
  if (!impl_) return 0;
  const int index = dataset_index(d);
  return impl_->assembled && index >= 4 ? impl_->assembled_count(index) : impl_->sets[index].rows;
}

Status EcmReader::read(Dataset d, std::uint64_t first, std::uint64_t count, void* out) const {
  return read_index(dataset_index(d), first, count, out);
}

Status EcmReader::read_index(int index, std::uint64_t first, std::uint64_t count, void* out) const {
  TECM_RETURN_IF_ERROR(check_range(index, first, count));
  if (impl_->assembled && index >= 4) {
    const auto [rows, size] = impl_->assembled_rows(index);
    if (count > 0) std::memcpy(out, static_cast<const char*>(rows) + first * size, count * size);
    return {};
  }
  const Impl::Set& s = impl_->sets[index];
  const DatasetSpec& spec = kDatasets[index];
  if (count == 0) return {};
  Handle file_space(H5Dget_space(s.set.get()), H5Sclose);
  const hsize_t start[2] = {first, 0}, extent[2] = {count, spec.cols};
  const int rank = spec.cols > 1 ? 2 : 1;
  if (H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, extent, nullptr) < 0)
    return failed(std::string("select rows of ") + spec.name, path_);
  Handle memory_space(H5Screate_simple(rank, extent, nullptr), H5Sclose);
  if (H5Dread(s.set.get(), s.type.get(), memory_space.get(), file_space.get(), H5P_DEFAULT, out) < 0)
    return failed(std::string("read ") + spec.name, path_);
  return {};
}

Status EcmReader::check_range(int index, std::uint64_t first, std::uint64_t count) const {
  if (!impl_) return Status::internal("EcmReader: read before a successful open");
  const std::uint64_t rows = impl_->assembled && index >= 4 ? impl_->assembled_count(index) : impl_->sets[index].rows;
  if (first > rows || count > rows - first)
    return Status::bad_input(
        fmt::format("rows {}..{} of {} requested; it has {}", first, first + count, kDatasets[index].name, rows),
        SourceLocation{path_});
  return {};
}

int EcmReader::index_of(Dataset d) { return dataset_index(d); }

Status EcmReader::read_segments(std::uint64_t first, std::uint64_t count, std::vector<std::uint32_t>& ends,
                                std::vector<std::uint8_t>& sides) const {
  TECM_RETURN_IF_ERROR(check_range(kSides, first, count));
  ends.resize(2 * count);
  sides.resize(count);
  TECM_RETURN_IF_ERROR(read(Dataset::segments, first, count, ends.data()));
  return read_index(kSides, first, count, sides.data());
}

Status read_ecm_stamp(const std::string& path, EcmStamp& out) {
  silence_hdf5();
  out = {};
  if (H5Fis_hdf5(path.c_str()) <= 0)
    return Status::bad_input("not an HDF5 file (expected a .ecm.h5 written by tiled_ecm)", SourceLocation{path});
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) return Status::bad_input("cannot open the HDF5 file", SourceLocation{path});
  std::string format;
  if (Status s = read_string(file.get(), "format", format, path); !s.ok() || format != "tiled_ecm")
    return Status::bad_input("not a tiled_ecm file", SourceLocation{path});
  TECM_RETURN_IF_ERROR(read_attribute(file.get(), "format_version", H5T_NATIVE_INT, &out.format_version, path));
  TECM_RETURN_IF_ERROR(h5::read_optional_string(file.get(), "scene_hash", out.scene_hash, path));
  return h5::read_optional_string(file.get(), "build_options", out.build_options, path);
}

Status read_ecm_h5(const std::string& path, EcmFile& out, bool validate) {
  EcmReader reader;
  TECM_RETURN_IF_ERROR(reader.open(path));
  using D = EcmReader::Dataset;
  EcmFile r;
  r.info = reader.info();
  TECM_RETURN_IF_ERROR(reader.read_site_points(0, reader.rows(D::vertices), r.site_points));
  TECM_RETURN_IF_ERROR(reader.read_segments(0, reader.rows(D::segments), r.segment_ends, r.segment_sides));
  TECM_RETURN_IF_ERROR(reader.read_isolated(0, reader.rows(D::points), r.isolated));
  TECM_RETURN_IF_ERROR(reader.read_vertices(0, reader.rows(D::ecm_vertices), r.ecm.vertices));
  TECM_RETURN_IF_ERROR(reader.read_vertex_sites(0, reader.rows(D::vertex_sites), r.ecm.vertex_sites));
  TECM_RETURN_IF_ERROR(reader.read_edges(0, reader.rows(D::edges), r.ecm.edges));
  TECM_RETURN_IF_ERROR(reader.read_nodes(0, reader.rows(D::nodes), r.ecm.nodes));
  TECM_RETURN_IF_ERROR(reader.read_components(0, reader.rows(D::components), r.ecm.components));
  TECM_RETURN_IF_ERROR(reader.read_tiles(0, reader.rows(D::tiles), r.tiles));
  r.ecm.event_points = reader.event_points();
  const std::string problem = validate ? file_problem(r) : std::string();
  if (!problem.empty()) return Status::bad_input("the file is inconsistent: " + problem, SourceLocation{path});
  out = std::move(r);
  return {};
}

namespace {

bool finite(double v) { return std::isfinite(v); }
bool finite_box(const double b[4]) {
  return finite(b[0]) && finite(b[1]) && finite(b[2]) && finite(b[3]) && b[0] <= b[2] && b[1] <= b[3];
}
bool clearance_ok(double c) { return finite(c) && c >= 0; }

std::string obstacles_problem(const EcmFile& f) {
  const std::size_t np = f.site_points.size();
  for (std::size_t i = 0; i < np; ++i)
    if (!finite(f.site_points[i].x) || !finite(f.site_points[i].y))
      return fmt::format("/obstacles/vertices row {} is not finite", i);
  if (f.segment_ends.size() != 2 * f.segment_sides.size())
    return fmt::format("/obstacles/segments has {} rows, /obstacles/segment_sides {}", f.segment_ends.size() / 2,
                       f.segment_sides.size());
  for (std::size_t j = 0; j < f.segment_sides.size(); ++j) {
    if (f.segment_ends[2 * j] >= np || f.segment_ends[2 * j + 1] >= np)
      return fmt::format("/obstacles/segments row {} names vertex {}; there are {}", j,
                         std::max(f.segment_ends[2 * j], f.segment_ends[2 * j + 1]), np);
    if (f.segment_sides[j] != 1 && f.segment_sides[j] != 2)
      return fmt::format("/obstacles/segment_sides row {} is {}; expected 1 (left) or 2 (both)", j,
                         static_cast<int>(f.segment_sides[j]));
  }
  for (std::size_t k = 0; k < f.isolated.size(); ++k)
    if (f.isolated[k] >= np)
      return fmt::format("/obstacles/points row {} names vertex {}; there are {}", k, f.isolated[k], np);
  return {};
}

std::string ecm_values_problem(const EcmFile& f) {
  const Ecm& e = f.ecm;
  const std::size_t np = f.site_points.size(), ns = f.segment_sides.size();
  const auto bad_site = [&](SiteId id) { return is_segment_site(id) ? site_index(id) >= ns : site_index(id) >= np; };
  for (std::size_t v = 0; v < e.vertices.size(); ++v)
    if (!finite(e.vertices[v].x) || !finite(e.vertices[v].y) || !clearance_ok(e.vertices[v].clearance))
      return fmt::format("/ecm/vertices row {}: a position or clearance that is not finite, or a negative clearance",
                         v);
  for (std::size_t k = 0; k < e.vertex_sites.size(); ++k)
    if (bad_site(e.vertex_sites[k]))
      return fmt::format("/ecm/vertex_sites row {} names site {}, which /obstacles does not have", k,
                         e.vertex_sites[k]);
  for (std::size_t i = 0; i < e.edges.size(); ++i)
    if (!clearance_ok(e.edges[i].length) || !clearance_ok(e.edges[i].min_clearance))
      return fmt::format("/ecm/edges row {}: a length or least clearance that is not finite or is negative", i);
  for (std::size_t k = 0; k < e.nodes.size(); ++k) {
    const EcmNode& n = e.nodes[k];
    if (!finite(n.x) || !finite(n.y) || !clearance_ok(n.clearance) || !finite(n.left_x) || !finite(n.left_y) ||
        !finite(n.right_x) || !finite(n.right_y))
      return fmt::format("/ecm/edge_nodes row {}: a position or clearance that is not finite, or a negative clearance",
                         k);
    if (bad_site(n.left_site) || bad_site(n.right_site))
      return fmt::format("/ecm/edge_nodes row {} names site {}, which /obstacles does not have", k,
                         bad_site(n.left_site) ? n.left_site : n.right_site);
  }
  std::uint64_t vertices = 0, edges = 0;
  for (const EcmComponent& c : e.components) {
    vertices += c.vertices;
    edges += c.edges;
  }
  if (vertices != e.vertices.size() || edges != e.edges.size())
    return fmt::format("/ecm/components counts {} vertices and {} edges; the file has {} and {}", vertices, edges,
                       e.vertices.size(), e.edges.size());
  for (std::size_t t = 0; t < f.tiles.size(); ++t)
    if (!finite_box(f.tiles[t].core) || !finite_box(f.tiles[t].window) || !finite(f.tiles[t].seconds))
      return fmt::format("/tiles row {}: a box that is not finite or not ordered", t);
  return {};
}

}  // namespace

std::string file_problem(const EcmFile& f) {
  const EcmFileInfo& i = f.info;
  if (!(finite(i.grid) && i.grid > 0))
    return fmt::format("the grid step {} is not a positive number", format_double(i.grid));
  if (!finite(i.origin[0]) || !finite(i.origin[1])) return "the grid origin is not finite";
  if (!finite_box(i.bbox)) return "the bbox attribute is not finite or not ordered (xmin ymin xmax ymax)";
  if (!(finite(i.tile) && i.tile >= 0) || !(finite(i.overlap) && i.overlap >= 0))
    return "the tile or overlap attribute is not a number >= 0";
  if (std::string p = obstacles_problem(f); !p.empty()) return p;
  if (std::string p = ecm_values_problem(f); !p.empty()) return p;
  if (std::string p = f.ecm.validate(); !p.empty()) return "the ECM: " + p;
  return {};
}

}  // namespace tecm
