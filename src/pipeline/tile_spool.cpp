#include "tiled_ecm/src/pipeline/tile_spool.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>

#include "tiled_ecm/src/bytes.h"

namespace tecm {
namespace {

constexpr std::uint32_t kMagic = 0x4c505354;  // "TSPL"

/// Every fragment end names an element that exists.
bool ends_in_range(const TilePart& p) {
  for (const Fragment& f : p.fragments)
    for (const FragmentEnd& e : f.end) {
      const std::size_t n = e.kind == FragmentEnd::owned  ? p.owned.nodes.size()
                            : e.kind == FragmentEnd::ref  ? p.refs.nodes.size()
                            : e.kind == FragmentEnd::seam ? p.seams.size()
                                                          : 0;
      if (e.index >= n) return false;
    }
  return p.degree.size() == p.owned.nodes.size();
}

}  // namespace

TileSpool::TileSpool(const std::string& output, int rank) : file_(fmt::format("{}.rank{}", output, rank)) {}

Status TileSpool::open() { return file_.open(); }

Status TileSpool::append(std::uint32_t id, const IBox& core, bool skipped, const TilePart& part, std::uint64_t& offset,
                         std::uint64_t& size) {
  ByteWriter w;
  w.put(kMagic);
  w.put(id);
  w.put(core);
  w.put<std::uint8_t>(skipped);
  put_nodes(w, part.owned);
  w.put_vector(part.degree);
  put_nodes(w, part.refs);
  w.put_vector(part.seams);
  w.put_vector(part.fragments);
  offset = end_;
  size = w.size();
  if (std::fwrite(w.bytes().data(), 1, size, file_.file()) != size)
    return Status::io_error(fmt::format("cannot write the tile spool: {}", std::strerror(errno)),
                            SourceLocation{file_.temp_path()});
  end_ += size;
  return {};
}

Status TileSpool::flush() {
  if (std::fflush(file_.file()) != 0)
    return Status::io_error(fmt::format("cannot write the tile spool: {}", std::strerror(errno)),
                            SourceLocation{file_.temp_path()});
  return {};
}

Status TileSpool::close() { return file_.close(); }

SpoolReader::~SpoolReader() {
  if (file_) std::fclose(file_);
}

Status SpoolReader::open(const std::string& path) {
  path_ = path;
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_)
    return Status::io_error(fmt::format("cannot open another rank's tile spool: {} (the output's directory must be "
                                        "one file system that every rank sees)",
                                        std::strerror(errno)),
                            SourceLocation{path});
  return {};
}

Status SpoolReader::read(std::uint64_t offset, std::uint64_t size, std::uint32_t id, SpooledTile& out) {
  auto damaged = [&](const char* what) {
    return Status::io_error(fmt::format("tile spool: the record of tile {} at byte {} {}", id, offset, what),
                            SourceLocation{path_});
  };
  if (size > (std::uint64_t{1} << 40)) return damaged("claims more than 1 TiB");
  buffer_.resize(size);
  if (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0 || std::fread(buffer_.data(), 1, size, file_) != size)
    return damaged("cannot be read (the file is shorter)");
  ByteReader r(buffer_);
  std::uint32_t magic = 0;
  std::uint8_t skipped = 0;
  out = SpooledTile{};
  if (!r.get(magic) || magic != kMagic || !r.get(out.id) || out.id != id) return damaged("is not that tile's");
  if (!r.get(out.core) || !r.get(skipped) || skipped > 1 || !append_nodes(r, out.part.owned) ||
      !r.get_vector(out.part.degree) || !append_nodes(r, out.part.refs) || !r.get_vector(out.part.seams) ||
      !r.get_vector(out.part.fragments) || !r.done() || !ends_in_range(out.part))
    return damaged("is damaged");
  out.skipped = skipped != 0;
  return {};
}

}  // namespace tecm
