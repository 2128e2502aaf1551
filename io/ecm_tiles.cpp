#include "tiled_ecm/io/ecm_tiles.h"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "tiled_ecm/io/atomic_file.h"
#include "tiled_ecm/io/h5_common.h"
#include "tiled_ecm/src/kernel/kernel.h"
#include "tiled_ecm/src/medial_axis.h"

namespace tecm {
namespace {

using h5::Handle;
using LD = long double;

// The compound row types, native layout in memory (stored packed).
Handle node_row_type() {
  Handle t(H5Tcreate(H5T_COMPOUND, sizeof(TileNodeRow)), H5Tclose);
  H5Tinsert(t.get(), "x", HOFFSET(TileNodeRow, x), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "y", HOFFSET(TileNodeRow, y), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "clearance", HOFFSET(TileNodeRow, clearance), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "qx", HOFFSET(TileNodeRow, qx), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "qx_lo", HOFFSET(TileNodeRow, qx_lo), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "qy", HOFFSET(TileNodeRow, qy), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "qy_lo", HOFFSET(TileNodeRow, qy_lo), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "degree", HOFFSET(TileNodeRow, degree), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "site_offset", HOFFSET(TileNodeRow, site_offset), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "site_count", HOFFSET(TileNodeRow, site_count), H5T_NATIVE_UINT32);
  return t;
}

Handle node_site_row_type() {
  Handle t(H5Tcreate(H5T_COMPOUND, sizeof(TileNodeSiteRow)), H5Tclose);
  H5Tinsert(t.get(), "site", HOFFSET(TileNodeSiteRow, site), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "x", HOFFSET(TileNodeSiteRow, x), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "y", HOFFSET(TileNodeSiteRow, y), H5T_NATIVE_DOUBLE);
  return t;
}

Handle fragment_row_type() {
  Handle t(H5Tcreate(H5T_COMPOUND, sizeof(TileFragmentRow)), H5Tclose);
  H5Tinsert(t.get(), "a", HOFFSET(TileFragmentRow, a), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "b", HOFFSET(TileFragmentRow, b), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "end0", HOFFSET(TileFragmentRow, end0), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "end1", HOFFSET(TileFragmentRow, end1), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "kind0", HOFFSET(TileFragmentRow, kind0), H5T_NATIVE_UINT8);
  H5Tinsert(t.get(), "kind1", HOFFSET(TileFragmentRow, kind1), H5T_NATIVE_UINT8);
  return t;
}

Handle portal_row_type() {
  Handle t(H5Tcreate(H5T_COMPOUND, sizeof(TilePortalRow)), H5Tclose);
  H5Tinsert(t.get(), "x", HOFFSET(TilePortalRow, x), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "y", HOFFSET(TilePortalRow, y), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "qx", HOFFSET(TilePortalRow, qx), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "qx_lo", HOFFSET(TilePortalRow, qx_lo), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "qy", HOFFSET(TilePortalRow, qy), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "qy_lo", HOFFSET(TilePortalRow, qy_lo), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "fragment", HOFFSET(TilePortalRow, fragment), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "side", HOFFSET(TilePortalRow, side), H5T_NATIVE_UINT8);
  H5Tinsert(t.get(), "kind", HOFFSET(TilePortalRow, kind), H5T_NATIVE_UINT8);
  H5Tinsert(t.get(), "link_tile", HOFFSET(TilePortalRow, link_tile), H5T_NATIVE_UINT32);
  H5Tinsert(t.get(), "link_index", HOFFSET(TilePortalRow, link_index), H5T_NATIVE_UINT32);
  return t;
}

Handle index_row_type() {
  Handle t(H5Tcreate(H5T_COMPOUND, sizeof(TileIndexRow)), H5Tclose);
  const hsize_t four[1] = {4};
  Handle box(H5Tarray_create2(H5T_NATIVE_DOUBLE, 1, four), H5Tclose);
  H5Tinsert(t.get(), "core", HOFFSET(TileIndexRow, core), box.get());
  H5Tinsert(t.get(), "node_first", HOFFSET(TileIndexRow, node_first), H5T_NATIVE_UINT64);
  H5Tinsert(t.get(), "node_count", HOFFSET(TileIndexRow, node_count), H5T_NATIVE_UINT64);
  H5Tinsert(t.get(), "site_first", HOFFSET(TileIndexRow, site_first), H5T_NATIVE_UINT64);
  H5Tinsert(t.get(), "site_count", HOFFSET(TileIndexRow, site_count), H5T_NATIVE_UINT64);
  H5Tinsert(t.get(), "fragment_first", HOFFSET(TileIndexRow, fragment_first), H5T_NATIVE_UINT64);
  H5Tinsert(t.get(), "fragment_count", HOFFSET(TileIndexRow, fragment_count), H5T_NATIVE_UINT64);
  H5Tinsert(t.get(), "portal_first", HOFFSET(TileIndexRow, portal_first), H5T_NATIVE_UINT64);
  H5Tinsert(t.get(), "portal_count", HOFFSET(TileIndexRow, portal_count), H5T_NATIVE_UINT64);
  H5Tinsert(t.get(), "vertices", HOFFSET(TileIndexRow, vertices), H5T_NATIVE_UINT64);
  H5Tinsert(t.get(), "skipped", HOFFSET(TileIndexRow, skipped), H5T_NATIVE_UINT8);
  return t;
}

/// A long double as two doubles whose sum is exactly it.
void split(LD v, double& hi, double& lo) {
  hi = static_cast<double>(v);
  lo = static_cast<double>(v - static_cast<LD>(hi));
}
LD join(double hi, double lo) { return static_cast<LD>(hi) + static_cast<LD>(lo); }

/// A dataset of rows of one type that grows by whole chunks: rows are kept
/// until a chunk is full, so every chunk is written (and deflated) once.
template <typename Row>
class Appender {
 public:
  Status create(hid_t file, const char* name, Handle type, int deflate, const std::string& path) {
    name_ = name;
    path_ = &path;
    type_ = std::move(type);
    const hsize_t dims[1] = {0}, maxdims[1] = {H5S_UNLIMITED}, chunk[1] = {h5::kChunkRows};
    Handle space(H5Screate_simple(1, dims, maxdims), H5Sclose);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_chunk(dcpl.get(), 1, chunk);
    H5Pset_obj_track_times(dcpl.get(), 0);
    if (deflate > 0) H5Pset_deflate(dcpl.get(), static_cast<unsigned>(deflate));
    Handle file_type(H5Tcopy(type_.get()), H5Tclose);
    H5Tpack(file_type.get());
    set_ = Handle(H5Dcreate2(file, name, file_type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
    if (!set_.ok()) return h5::failed(std::string("create ") + name, path);
    return {};
  }
  void add(const Row& r) { pending_.push_back(r); }
  /// Writes the full chunks (all rows with `all`).
  Status flush(bool all) {
    std::size_t n = pending_.size();
    if (!all) n -= n % h5::kChunkRows;
    if (n == 0) return {};
    const hsize_t start[1] = {written_}, count[1] = {n}, extent[1] = {written_ + n};
    if (H5Dset_extent(set_.get(), extent) < 0) return h5::failed(std::string("extend ") + name_, *path_);
    Handle file_space(H5Dget_space(set_.get()), H5Sclose);
    Handle memory_space(H5Screate_simple(1, count, nullptr), H5Sclose);
    if (H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0 ||
        H5Dwrite(set_.get(), type_.get(), memory_space.get(), file_space.get(), H5P_DEFAULT, pending_.data()) < 0)
      return h5::failed(std::string("write ") + name_, *path_);
    written_ += n;
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
    return {};
  }
  std::uint64_t rows() const { return written_ + pending_.size(); }

 private:
  const char* name_ = "";
  const std::string* path_ = nullptr;
  Handle type_{-1, H5Tclose};
  Handle set_{-1, H5Dclose};
  std::vector<Row> pending_;
  hsize_t written_ = 0;
};

}  // namespace

struct TileMajorWriter::Impl {
  std::string path;
  H5WriteOptions options;
  AtomicFile own;
  AtomicFile* out;  ///< own, or the caller's (who then commits it)
  Handle file{-1, H5Fclose};
  const Sites* sites = nullptr;  ///< the caller's (open), for positions and closest points
  TileMajorLayout layout;
  Appender<TileNodeRow> nodes;
  Appender<TileNodeSiteRow> node_sites;
  Appender<TileFragmentRow> fragments;
  std::vector<TileIndexRow> index;
  std::uint64_t vertices = 0, portals = 0;
  std::uint32_t next = 0;
  bool open = false, failed = false;

  Impl(std::string p, const H5WriteOptions& o, AtomicFile* into)
      : path(std::move(p)), options(o), own(path), out(into ? into : &own) {}
};

TileMajorWriter::TileMajorWriter(std::string path, const H5WriteOptions& options, AtomicFile* into)
    : impl_(std::make_unique<Impl>(std::move(path), options, into)) {}

TileMajorWriter::~TileMajorWriter() {
  if (impl_) impl_->file = Handle(-1, H5Fclose);  // closed before the temporary is removed
}

Status TileMajorWriter::open(const Sites& sites, const EcmFileInfo& info, const TileMajorLayout& layout) {
  Impl& m = *impl_;
  h5::silence_hdf5();
  m.out->reserve();
  errno = 0;
  m.file = h5::create_file(m.out->temp_path());
  if (!m.file.ok()) return h5::cannot_create(m.path, errno);
  EcmFile header;
  header.info = info;
  set_obstacle_info(sites, header);
  const hid_t f = m.file.get();
  TECM_RETURN_IF_ERROR(h5::write_header(f, m.path, header, kTileMajorVersion, m.options.deflate, &sites));
  h5::Writer w(f, m.path, m.options.deflate);
  const std::int64_t origin[2] = {layout.ox, layout.oy};
  const std::uint32_t tiles[2] = {layout.nx, layout.ny};
  TECM_RETURN_IF_ERROR(w.attribute(f, "tile_origin", H5T_NATIVE_INT64, origin, 2));
  TECM_RETURN_IF_ERROR(w.attribute(f, "tile_steps", H5T_NATIVE_INT64, &layout.size));
  TECM_RETURN_IF_ERROR(w.attribute(f, "tiles", H5T_NATIVE_UINT32, tiles, 2));
  TECM_RETURN_IF_ERROR(w.group("/ecm"));
  TECM_RETURN_IF_ERROR(m.nodes.create(f, "/ecm/nodes", node_row_type(), m.options.deflate, m.path));
  TECM_RETURN_IF_ERROR(m.node_sites.create(f, "/ecm/node_sites", node_site_row_type(), m.options.deflate, m.path));
  TECM_RETURN_IF_ERROR(m.fragments.create(f, "/ecm/fragments", fragment_row_type(), m.options.deflate, m.path));
  m.sites = &sites;  // not copied: at 10M segments a copy is 280 MB of a streaming build's peak
  m.layout = layout;
  m.open = true;
  return {};
}

Status TileMajorWriter::add_tile(std::uint32_t id, const IBox& core, bool skipped, const TilePart& part) {
  Impl& m = *impl_;
  if (!m.open || m.failed) return Status::internal("TileMajorWriter: add_tile before open or after a failure");
  if (id != m.next) return Status::internal(fmt::format("TileMajorWriter: tile {} added, expected {}", id, m.next));
  ++m.next;
  const GridSpec& g = m.sites->grid;
  TileIndexRow row;
  row.core[0] = to_world(static_cast<LD>(core.x0), g.origin.x, g.step);
  row.core[1] = to_world(static_cast<LD>(core.y0), g.origin.y, g.step);
  row.core[2] = to_world(static_cast<LD>(core.x1), g.origin.x, g.step);
  row.core[3] = to_world(static_cast<LD>(core.y1), g.origin.y, g.step);
  row.node_first = m.nodes.rows();
  row.site_first = m.node_sites.rows();
  row.fragment_first = m.fragments.rows();
  row.skipped = skipped;
  std::uint32_t site_offset = 0;
  for (std::size_t i = 0; i < part.owned.nodes.size(); ++i) {
    const MaNode& n = part.owned.nodes[i];
    const auto key = part.owned.key(n);
    TileNodeRow r;
    r.x = to_world(n.q.x, g.origin.x, g.step);
    r.y = to_world(n.q.y, g.origin.y, g.step);
    r.clearance = static_cast<double>(site_distance(site_shape(*m.sites, key[0]), n.q) * g.step);
    split(n.q.x, r.qx, r.qx_lo);
    split(n.q.y, r.qy, r.qy_lo);
    r.degree = part.degree[i];
    r.site_offset = site_offset;
    r.site_count = static_cast<std::uint32_t>(key.size());
    site_offset += r.site_count;
    m.vertices += r.degree != 2;
    row.vertices += r.degree != 2;
    m.nodes.add(r);
    for (SiteId s : key) {
      const LPoint c = closest_point(site_shape(*m.sites, s), n.q);
      m.node_sites.add({s, to_world(c.x, g.origin.x, g.step), to_world(c.y, g.origin.y, g.step)});
    }
  }
  std::uint32_t portal = 0;
  for (const Fragment& f : part.fragments) {
    TileFragmentRow r;
    r.a = f.a;
    r.b = f.b;
    std::uint32_t* end[2] = {&r.end0, &r.end1};
    std::uint8_t* kind[2] = {&r.kind0, &r.kind1};
    for (int s = 0; s < 2; ++s) {
      const bool node = f.end[s].kind == FragmentEnd::owned;
      *kind[s] = node ? 0 : 1;
      *end[s] = node ? f.end[s].index : portal++;  // portals in fragment order (portals_of)
    }
    m.fragments.add(r);
  }
  row.node_count = m.nodes.rows() - row.node_first;
  row.site_count = m.node_sites.rows() - row.site_first;
  row.fragment_count = m.fragments.rows() - row.fragment_first;
  row.portal_count = portal;
  m.index.push_back(row);
  Status s = m.nodes.flush(false);
  if (s.ok()) s = m.node_sites.flush(false);
  if (s.ok()) s = m.fragments.flush(false);
  if (!s.ok()) m.failed = true;
  return s;
}

Status TileMajorWriter::finish(const std::function<const std::vector<Portal>&(std::uint32_t)>& portals) {
  Impl& m = *impl_;
  if (!m.open || m.failed) return Status::internal("TileMajorWriter: finish before open or after a failure");
  if (m.next != std::uint64_t{m.layout.nx} * m.layout.ny)
    return Status::internal(
        fmt::format("TileMajorWriter: {} tiles written of {}", m.next, std::uint64_t{m.layout.nx} * m.layout.ny));
  const hid_t f = m.file.get();
  TECM_RETURN_IF_ERROR(m.nodes.flush(true));
  TECM_RETURN_IF_ERROR(m.node_sites.flush(true));
  TECM_RETURN_IF_ERROR(m.fragments.flush(true));
  Appender<TilePortalRow> rows;
  TECM_RETURN_IF_ERROR(rows.create(f, "/ecm/portals", portal_row_type(), m.options.deflate, m.path));
  const GridSpec& g = m.sites->grid;
  for (std::uint32_t id = 0; id < m.next; ++id) {
    const std::vector<Portal>& list = portals(id);
    if (list.size() != m.index[id].portal_count)
      return Status::internal(fmt::format("TileMajorWriter: tile {} has {} portals; its fragments name {}", id,
                                          list.size(), m.index[id].portal_count));
    m.index[id].portal_first = rows.rows();
    for (const Portal& p : list) {
      TilePortalRow r;
      r.x = to_world(p.q.x, g.origin.x, g.step);
      r.y = to_world(p.q.y, g.origin.y, g.step);
      split(p.q.x, r.qx, r.qx_lo);
      split(p.q.y, r.qy, r.qy_lo);
      r.fragment = p.fragment;
      r.side = p.side;
      r.kind = p.kind;
      r.link_tile = p.link_tile;
      r.link_index = p.link_index;
      rows.add(r);
    }
    m.portals += list.size();
    TECM_RETURN_IF_ERROR(rows.flush(false));
  }
  TECM_RETURN_IF_ERROR(rows.flush(true));
  h5::Writer w(f, m.path, m.options.deflate);
  TECM_RETURN_IF_ERROR(w.dataset("/tiles", index_row_type().get(), m.index.data(), m.index.size()));
  if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) return h5::failed("flush the file", m.path);
  m.file = Handle(-1, H5Fclose);
  m.open = false;
  return m.out == &m.own ? m.own.commit() : Status{};
}

std::uint64_t TileMajorWriter::nodes() const { return impl_->nodes.rows(); }
std::uint64_t TileMajorWriter::vertices() const { return impl_->vertices; }
std::uint64_t TileMajorWriter::fragments() const { return impl_->fragments.rows(); }
std::uint64_t TileMajorWriter::portals() const { return impl_->portals; }

// ---------------------------------------------------------------------------
// Reading.

namespace {

struct SetSpec {
  const char* name;
  Handle (*type)();
};
constexpr SetSpec kTileSets[] = {{"/ecm/nodes", node_row_type},
                                 {"/ecm/node_sites", node_site_row_type},
                                 {"/ecm/fragments", fragment_row_type},
                                 {"/ecm/portals", portal_row_type}};
constexpr int kNodes = 0, kNodeSites = 1, kFragments = 2, kPortals = 3;

}  // namespace

struct TileMajorReader::Impl {
  struct Set {
    Handle set{-1, H5Dclose};
    Handle type{-1, H5Tclose};
    hsize_t rows = 0;
  };
  Handle file{-1, H5Fclose};
  Set sets[4];

  Status read(int k, std::uint64_t first, std::uint64_t count, void* out, const std::string& path) const {
    if (count == 0) return {};
    Handle file_space(H5Dget_space(sets[k].set.get()), H5Sclose);
    const hsize_t start[1] = {first}, extent[1] = {count};
    Handle memory_space(H5Screate_simple(1, extent, nullptr), H5Sclose);
    if (H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, extent, nullptr) < 0 ||
        H5Dread(sets[k].set.get(), sets[k].type.get(), memory_space.get(), file_space.get(), H5P_DEFAULT, out) < 0)
      return h5::failed(std::string("read ") + kTileSets[k].name, path);
    return {};
  }
};

TileMajorReader::TileMajorReader() = default;
TileMajorReader::~TileMajorReader() = default;

std::int64_t TileMajorReader::file_id() const { return impl_ ? impl_->file.get() : -1; }

Status TileMajorReader::open(const std::string& path) {
  h5::silence_hdf5();
  path_ = path;
  impl_.reset();
  index_.clear();
  auto bad = [&](const std::string& what) { return Status::bad_input(what, SourceLocation{path}); };
  if (H5Fis_hdf5(path.c_str()) <= 0) return bad("not an HDF5 file (expected a .ecm.h5 written by tiled_ecm)");
  auto impl = std::make_unique<Impl>();
  impl->file = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!impl->file.ok()) return bad("cannot open the HDF5 file");
  const hid_t f = impl->file.get();
  std::string format;
  int version = 0;
  TECM_RETURN_IF_ERROR(h5::read_string(f, "format", format, path));
  TECM_RETURN_IF_ERROR(h5::read_attribute(f, "format_version", H5T_NATIVE_INT, &version, path));
  if (format != "tiled_ecm" || version != kTileMajorVersion)
    return bad(fmt::format("format '{}' version {}; expected tiled_ecm version 2 (tile-major)", format, version));
  EcmFileInfo info;
  TECM_RETURN_IF_ERROR(h5::read_string(f, "source", info.source, path));
  TECM_RETURN_IF_ERROR(h5::read_string(f, "backend", info.backend, path));
  TECM_RETURN_IF_ERROR(h5::read_attribute(f, "grid", H5T_NATIVE_DOUBLE, &info.grid, path));
  TECM_RETURN_IF_ERROR(h5::read_attribute(f, "grid_origin", H5T_NATIVE_DOUBLE, info.origin, path));
  TECM_RETURN_IF_ERROR(h5::read_attribute(f, "bbox", H5T_NATIVE_DOUBLE, info.bbox, path));
  TECM_RETURN_IF_ERROR(h5::read_attribute(f, "tile", H5T_NATIVE_DOUBLE, &info.tile, path));
  TECM_RETURN_IF_ERROR(h5::read_attribute(f, "overlap", H5T_NATIVE_DOUBLE, &info.overlap, path));
  TECM_RETURN_IF_ERROR(h5::read_optional_string(f, "scene_hash", info.scene_hash, path));
  TECM_RETURN_IF_ERROR(h5::read_optional_string(f, "build_options", info.build_options, path));
  TileMajorLayout layout;
  std::int64_t origin[2] = {0, 0};
  std::uint32_t tiles[2] = {0, 0};
  TECM_RETURN_IF_ERROR(h5::read_attribute(f, "tile_origin", H5T_NATIVE_INT64, origin, path));
  TECM_RETURN_IF_ERROR(h5::read_attribute(f, "tile_steps", H5T_NATIVE_INT64, &layout.size, path));
  TECM_RETURN_IF_ERROR(h5::read_attribute(f, "tiles", H5T_NATIVE_UINT32, tiles, path));
  layout.ox = origin[0];
  layout.oy = origin[1];
  layout.nx = tiles[0];
  layout.ny = tiles[1];
  if (layout.size < 1 || layout.nx < 1 || layout.ny < 1 || std::uint64_t{layout.nx} * layout.ny > (1u << 24))
    return bad(
        fmt::format("tile grid {} x {} of {} steps; expected at least one tile of at least one step and at "
                    "most 2^24 tiles",
                    layout.nx, layout.ny, layout.size));
  for (int k = 0; k < 4; ++k) {
    Impl::Set& s = impl->sets[k];
    s.set = Handle(H5Dopen2(f, kTileSets[k].name, H5P_DEFAULT), H5Dclose);
    if (!s.set.ok()) return bad(std::string("missing dataset ") + kTileSets[k].name);
    Handle space(H5Dget_space(s.set.get()), H5Sclose);
    hsize_t dims[1] = {0};
    if (H5Sget_simple_extent_ndims(space.get()) != 1 || H5Sget_simple_extent_dims(space.get(), dims, nullptr) != 1)
      return bad(std::string("dataset ") + kTileSets[k].name + " has an unexpected shape (expected N)");
    s.rows = dims[0];
    s.type = kTileSets[k].type();
  }
  Handle tiles_set(H5Dopen2(f, "/tiles", H5P_DEFAULT), H5Dclose);
  if (!tiles_set.ok()) return bad("missing dataset /tiles");
  {
    Handle space(H5Dget_space(tiles_set.get()), H5Sclose);
    hsize_t dims[1] = {0};
    if (H5Sget_simple_extent_ndims(space.get()) != 1 || H5Sget_simple_extent_dims(space.get(), dims, nullptr) != 1 ||
        dims[0] != std::uint64_t{layout.nx} * layout.ny)
      return bad(fmt::format("/tiles has an unexpected shape; expected {} rows (tiles {} x {})",
                             std::uint64_t{layout.nx} * layout.ny, layout.nx, layout.ny));
    std::vector<TileIndexRow> index(dims[0]);
    Handle type = index_row_type();
    if (H5Dread(tiles_set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, index.data()) < 0)
      return h5::failed("read /tiles", path);
    // Every dataset's rows are the tiles' ranges one after another.
    std::uint64_t next[4] = {0, 0, 0, 0};
    for (std::size_t t = 0; t < index.size(); ++t) {
      const TileIndexRow& r = index[t];
      const std::uint64_t first[4] = {r.node_first, r.site_first, r.fragment_first, r.portal_first};
      const std::uint64_t count[4] = {r.node_count, r.site_count, r.fragment_count, r.portal_count};
      for (int k = 0; k < 4; ++k) {
        if (first[k] != next[k] ||
            count[k] > impl->sets[k].rows - std::min<std::uint64_t>(impl->sets[k].rows, first[k]))
          return bad(fmt::format("/tiles row {}: rows {}..{} of {}; expected to start at {} and end by {}", t, first[k],
                                 first[k] + count[k], kTileSets[k].name, next[k], impl->sets[k].rows));
        next[k] += count[k];
      }
      if (r.node_count > 0xffffffffu || r.fragment_count > 0xffffffffu || r.portal_count > 0xffffffffu ||
          r.site_count > 0xffffffffu)
        return bad(fmt::format("/tiles row {}: more than 2^32 rows in one tile", t));
    }
    for (int k = 0; k < 4; ++k)
      if (next[k] != impl->sets[k].rows)
        return bad(fmt::format("{} has {} rows; the tiles name {}", kTileSets[k].name, impl->sets[k].rows, next[k]));
    index_ = std::move(index);
  }
  info_ = std::move(info);
  layout_ = layout;
  impl_ = std::move(impl);
  return {};
}

std::vector<std::uint32_t> TileMajorReader::tiles_in(double xmin, double ymin, double xmax, double ymax) const {
  std::vector<std::uint32_t> out;
  for (std::uint32_t t = 0; t < index_.size(); ++t) {
    const double* c = index_[t].core;
    // The outer tiles own everything beyond their outer sides.
    const std::uint32_t ix = t % layout_.nx, iy = t / layout_.nx;
    const bool left = ix == 0, right = ix + 1 == layout_.nx, bottom = iy == 0, top = iy + 1 == layout_.ny;
    if ((left || xmax >= c[0]) && (right || xmin <= c[2]) && (bottom || ymax >= c[1]) && (top || ymin <= c[3]))
      out.push_back(t);
  }
  return out;
}

Status TileMajorReader::read_tile(std::uint32_t id, Tile& out) const {
  if (!impl_) return Status::internal("TileMajorReader: read before a successful open");
  if (id >= index_.size())
    return Status::bad_input(fmt::format("tile {} requested; the file has {}", id, index_.size()),
                             SourceLocation{path_});
  const TileIndexRow& r = index_[id];
  Tile t;
  t.index = r;
  t.nodes.resize(r.node_count);
  t.node_sites.resize(r.site_count);
  t.fragments.resize(r.fragment_count);
  t.portals.resize(r.portal_count);
  TECM_RETURN_IF_ERROR(impl_->read(kNodes, r.node_first, r.node_count, t.nodes.data(), path_));
  TECM_RETURN_IF_ERROR(impl_->read(kNodeSites, r.site_first, r.site_count, t.node_sites.data(), path_));
  TECM_RETURN_IF_ERROR(impl_->read(kFragments, r.fragment_first, r.fragment_count, t.fragments.data(), path_));
  TECM_RETURN_IF_ERROR(impl_->read(kPortals, r.portal_first, r.portal_count, t.portals.data(), path_));
  rows_read_ += r.node_count + r.site_count + r.fragment_count + r.portal_count;
  auto bad = [&](const std::string& what) {
    return Status::bad_input(fmt::format("tile {} ({}, {}): {}", id, id % layout_.nx, id / layout_.nx, what),
                             SourceLocation{path_});
  };
  for (std::size_t i = 0; i < t.nodes.size(); ++i) {
    const TileNodeRow& n = t.nodes[i];
    if (n.site_count == 0 || n.site_offset > r.site_count || n.site_count > r.site_count - n.site_offset)
      return bad(fmt::format("/ecm/nodes row {}: sites {}..{}; the tile has {} node_sites rows", r.node_first + i,
                             n.site_offset, std::uint64_t{n.site_offset} + n.site_count, r.site_count));
    for (double v : {n.x, n.y, n.clearance, n.qx, n.qx_lo, n.qy, n.qy_lo})
      if (!std::isfinite(v)) return bad(fmt::format("/ecm/nodes row {}: a value that is not finite", r.node_first + i));
  }
  for (std::size_t i = 0; i < t.fragments.size(); ++i) {
    const TileFragmentRow& fr = t.fragments[i];
    const std::uint32_t ends[2] = {fr.end0, fr.end1};
    const std::uint8_t kinds[2] = {fr.kind0, fr.kind1};
    for (int s = 0; s < 2; ++s) {
      const std::uint64_t limit = kinds[s] == 0 ? r.node_count : r.portal_count;
      if (kinds[s] > 1 || ends[s] >= limit)
        return bad(
            fmt::format("/ecm/fragments row {}: end {} is {} of kind {}; expected kind 0 (a node, below {}) "
                        "or 1 (a portal, below {})",
                        r.fragment_first + i, s, ends[s], static_cast<int>(kinds[s]), r.node_count, r.portal_count));
    }
  }
  for (std::size_t i = 0; i < t.portals.size(); ++i) {
    const TilePortalRow& p = t.portals[i];
    if (p.fragment >= r.fragment_count || p.side > 1 || (p.kind != Portal::seam && p.kind != Portal::node))
      return bad(fmt::format(
          "/ecm/portals row {}: fragment {}, side {}, kind {}; expected a fragment below {}, side "
          "0 or 1, kind 1 or 2",
          r.portal_first + i, p.fragment, static_cast<int>(p.side), static_cast<int>(p.kind), r.fragment_count));
    const TileFragmentRow& fr = t.fragments[p.fragment];
    if ((p.side == 0 ? fr.kind0 : fr.kind1) != 1 || (p.side == 0 ? fr.end0 : fr.end1) != i)
      return bad(fmt::format("/ecm/portals row {}: its fragment's end {} is not this portal", r.portal_first + i,
                             static_cast<int>(p.side)));
    if (p.link_tile >= index_.size())
      return bad(fmt::format("/ecm/portals row {}: linked to tile {}; the file has {}", r.portal_first + i, p.link_tile,
                             index_.size()));
    const TileIndexRow& other = index_[p.link_tile];
    if (p.link_index >= (p.kind == Portal::seam ? other.portal_count : other.node_count))
      return bad(fmt::format("/ecm/portals row {}: linked to {} {} of tile {}, which has {}", r.portal_first + i,
                             p.kind == Portal::seam ? "portal" : "node", p.link_index, p.link_tile,
                             p.kind == Portal::seam ? other.portal_count : other.node_count));
  }
  out = std::move(t);
  return {};
}

Status TileMajorReader::read_portals(std::uint32_t id, std::vector<TilePortalRow>& out) const {
  if (!impl_) return Status::internal("TileMajorReader: read before a successful open");
  if (id >= index_.size())
    return Status::bad_input(fmt::format("tile {} requested; the file has {}", id, index_.size()),
                             SourceLocation{path_});
  const TileIndexRow& r = index_[id];
  std::vector<TilePortalRow> portals(r.portal_count);
  TECM_RETURN_IF_ERROR(impl_->read(kPortals, r.portal_first, r.portal_count, portals.data(), path_));
  rows_read_ += r.portal_count;
  for (std::size_t i = 0; i < portals.size(); ++i) {
    const TilePortalRow& p = portals[i];
    const bool linked =
        p.link_tile < index_.size() &&
        p.link_index < (p.kind == Portal::seam ? index_[p.link_tile].portal_count : index_[p.link_tile].node_count);
    if (p.fragment >= r.fragment_count || p.side > 1 || (p.kind != Portal::seam && p.kind != Portal::node) || !linked)
      return Status::bad_input(
          fmt::format("tile {}: /ecm/portals row {}: fragment {}, side {}, kind {}, linked to {} of tile {}; "
                      "expected a fragment below {}, side 0 or 1, kind 1 or 2, and a link within the file",
                      id, r.portal_first + i, p.fragment, static_cast<int>(p.side), static_cast<int>(p.kind),
                      p.link_index, p.link_tile, r.fragment_count),
          SourceLocation{path_});
  }
  out = std::move(portals);
  return {};
}

Status TileMajorReader::read_node_links(std::uint32_t id, std::vector<NodeLink>& out) const {
  out.clear();
  if (id >= index_.size())
    return Status::bad_input(fmt::format("tile {} requested; the file has {}", id, index_.size()),
                             SourceLocation{path_});
  const std::int64_t ix = id % layout_.nx, iy = id / layout_.nx;
  std::vector<TilePortalRow> portals;
  for (std::int64_t y = std::max<std::int64_t>(0, iy - 1); y <= std::min<std::int64_t>(layout_.ny - 1, iy + 1); ++y)
    for (std::int64_t x = std::max<std::int64_t>(0, ix - 1); x <= std::min<std::int64_t>(layout_.nx - 1, ix + 1); ++x) {
      const auto n = static_cast<std::uint32_t>(y * layout_.nx + x);
      if (n == id || index_[n].portal_count == 0) continue;
      TECM_RETURN_IF_ERROR(read_portals(n, portals));
      for (std::size_t k = 0; k < portals.size(); ++k) {
        const TilePortalRow& p = portals[k];
        if (p.kind != Portal::node || p.link_tile != id) continue;
        if (p.link_index >= index_[id].node_count)
          return Status::bad_input(fmt::format("tile {}: /ecm/portals row {} is linked to node {} of tile {}, which "
                                               "has {}",
                                               n, index_[n].portal_first + k, p.link_index, id, index_[id].node_count),
                                   SourceLocation{path_});
        out.push_back({n, static_cast<std::uint32_t>(k), p});
      }
    }
  return {};
}

Status sites_from_file(const EcmFile& file, Sites& out) {
  Sites s;
  s.grid.step = file.info.grid;
  s.grid.origin = {file.info.origin[0], file.info.origin[1]};
  s.grid.automatic = false;
  auto bad = [&](const std::string& what) { return Status::bad_input(what, SourceLocation{file.info.source}); };
  if (!(s.grid.step > 0) || !std::isfinite(s.grid.step)) return bad("the grid step is not a positive number");
  s.points.reserve(file.site_points.size());
  for (std::size_t i = 0; i < file.site_points.size(); ++i) {
    const Vec2 w = file.site_points[i];
    const double gx = (w.x - s.grid.origin.x) / s.grid.step, gy = (w.y - s.grid.origin.y) / s.grid.step;
    // Sites are kept in int32 (SitePoints), as normalization makes them.
    constexpr double lo = -2147483648.0, hi = 2147483647.0;
    if (!(gx >= lo && gx <= hi && gy >= lo && gy <= hi) || gx != std::round(gx) || gy != std::round(gy))
      return bad(
          fmt::format("/obstacles/vertices row {} ({}, {}) is not a point of the grid within 2^31 steps of "
                      "its origin",
                      i, w.x, w.y));
    const IPoint p{static_cast<std::int64_t>(gx), static_cast<std::int64_t>(gy)};
    if (s.world(p).x != w.x || s.world(p).y != w.y)
      return bad(fmt::format("/obstacles/vertices row {} ({}, {}) is not a point of the grid", i, w.x, w.y));
    s.points.push_back(p);
  }
  for (std::size_t j = 0; j < file.segment_sides.size(); ++j) {
    for (int e = 0; e < 2; ++e)
      if (file.segment_ends[2 * j + e] >= file.site_points.size())
        return bad(fmt::format("/obstacles/segments row {} names vertex {}, but there are {} vertices", j,
                               file.segment_ends[2 * j + e], file.site_points.size()));
    s.segments.push_back({file.segment_ends[2 * j], file.segment_ends[2 * j + 1],
                          file.segment_sides[j] == 2 ? SegmentSide::both : SegmentSide::left});
  }
  s.isolated = file.isolated;
  if (std::string problem = s.validate(); !problem.empty()) return bad("the obstacles are not normalized: " + problem);
  out = std::move(s);
  return {};
}

Status assemble_ecm(const TileMajorReader& reader, const Sites& sites, Ecm& out, std::vector<TileStats>& tiles) {
  const std::uint32_t count = reader.tile_count();
  auto site_ok = [&](SiteId s) {
    return is_segment_site(s) ? site_index(s) < sites.segments.size() : site_index(s) < sites.points.size();
  };
  const std::string& path = reader.info().source;
  auto bad = [&](const std::string& what) { return Status::bad_input(what, SourceLocation{path}); };
  // 1. Nodes, tile after tile; fragments and portals kept flat with their tile's base.
  MaGraph g;
  struct Frag {
    std::uint32_t a, b;
    std::uint64_t end[2];  ///< a global node, or kPortal | global portal
  };
  constexpr std::uint64_t kPortal = std::uint64_t{1} << 63;
  std::vector<Frag> frags;
  std::vector<TilePortalRow> portals;
  std::vector<std::uint64_t> node_base(count + 1, 0), frag_base(count + 1, 0), portal_base(count + 1, 0);
  tiles.assign(count, TileStats{});
  for (std::uint32_t t = 0; t < count; ++t) {
    TileMajorReader::Tile tile;
    TECM_RETURN_IF_ERROR(reader.read_tile(t, tile));
    node_base[t + 1] = node_base[t] + tile.nodes.size();
    frag_base[t + 1] = frag_base[t] + tile.fragments.size();
    portal_base[t + 1] = portal_base[t] + tile.portals.size();
    TileStats& ts = tiles[t];
    std::copy(tile.index.core, tile.index.core + 4, ts.core);
    std::copy(tile.index.core, tile.index.core + 4, ts.window);
    ts.nodes = tile.nodes.size();
    ts.iterations = tile.index.skipped ? 0 : 1;
    std::vector<SiteId> key;
    for (const TileNodeRow& n : tile.nodes) {
      key.clear();
      for (std::uint32_t k = 0; k < n.site_count; ++k) {
        const SiteId s = tile.node_sites[n.site_offset + k].site;
        if (!site_ok(s) || (!key.empty() && s <= key.back()))
          return bad(fmt::format("tile {}: a node's sites are not sorted sites of /obstacles (site {})", t, s));
        key.push_back(s);
      }
      g.add_node(key, {join(n.qx, n.qx_lo), join(n.qy, n.qy_lo)});
    }
    for (const TileFragmentRow& fr : tile.fragments) {
      if (!site_ok(fr.a) || !site_ok(fr.b) || fr.a >= fr.b)
        return bad(
            fmt::format("tile {}: a fragment of sites {} and {}; expected two sites of /obstacles, the smaller "
                        "first",
                        t, fr.a, fr.b));
      Frag f{fr.a, fr.b, {}};
      f.end[0] = fr.kind0 == 0 ? node_base[t] + fr.end0 : kPortal | (portal_base[t] + fr.end0);
      f.end[1] = fr.kind1 == 0 ? node_base[t] + fr.end1 : kPortal | (portal_base[t] + fr.end1);
      frags.push_back(f);
    }
    portals.insert(portals.end(), tile.portals.begin(), tile.portals.end());
  }
  if (g.nodes.size() > 0xffffffffu) return bad("more than 2^32 nodes");
  // 2. Every portal's far side: a node, or the partner portal's fragment end.
  auto portal_q = [&](const TilePortalRow& p) { return LPoint{join(p.qx, p.qx_lo), join(p.qy, p.qy_lo)}; };
  const std::uint64_t nportals = portals.size();
  std::vector<std::uint32_t> tile_of(nportals);
  for (std::uint32_t t = 0; t < count; ++t)
    for (std::uint64_t k = portal_base[t]; k < portal_base[t + 1]; ++k) tile_of[k] = t;
  auto describe = [&](std::uint64_t k) {
    return fmt::format("tile {}: /ecm/portals row {} at ({}, {})", tile_of[k], k, portals[k].x, portals[k].y);
  };
  std::vector<std::uint64_t> far(nportals);  // a node, or kPortal | partner portal
  for (std::uint64_t k = 0; k < nportals; ++k) {
    const TilePortalRow& p = portals[k];
    const LPoint q = portal_q(p);
    if (p.kind == Portal::node) {
      const std::uint64_t n = node_base[p.link_tile] + p.link_index;
      if (g.nodes[n].q.x != q.x || g.nodes[n].q.y != q.y)
        return bad(describe(k) + ": linked to a node at another position");
      far[k] = n;
    } else {
      const std::uint64_t partner = portal_base[p.link_tile] + p.link_index;
      const TilePortalRow& o = portals[partner];
      if (o.kind != Portal::seam || o.link_tile != tile_of[k] || portal_base[o.link_tile] + o.link_index != k ||
          partner == k)
        return bad(describe(k) + ": its partner portal is not linked back to it");
      const LPoint oq = portal_q(o);
      if (oq.x != q.x || oq.y != q.y) return bad(describe(k) + ": its partner portal is at another position");
      far[k] = kPortal | partner;
    }
  }
  // 3. Pieces: a fragment between two nodes, or a chain through seam points.
  auto node_of = [&](std::uint64_t end) -> std::uint64_t {
    const std::uint64_t e = frags[end / 2].end[end % 2];
    if (!(e & kPortal)) return e;
    const std::uint64_t k = e & ~kPortal;
    return portals[k].kind == Portal::node ? far[k] : kNoEnd;
  };
  auto partner = [&](std::uint64_t end) -> std::uint64_t {
    const std::uint64_t p = far[frags[end / 2].end[end % 2] & ~kPortal] & ~kPortal;
    return 2 * (frag_base[tile_of[p]] + portals[p].fragment) + portals[p].side;
  };
  auto sites_of = [&](std::uint64_t f) { return std::pair<SiteId, SiteId>{frags[f].a, frags[f].b}; };
  if (Status s = join_fragments(frags.size(), node_of, partner, sites_of, /*direct=*/true, g.pieces); !s.ok())
    return bad("the tiles' fragments do not join: " + s.message());
  frags = {};
  portals = {};
  Ecm ecm;
  if (Status s = form_ecm(sites, std::move(g), ecm); !s.ok())
    return bad("the tiles do not form an ECM: " + s.message());
  out = std::move(ecm);
  return {};
}

}  // namespace tecm
