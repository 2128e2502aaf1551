#include "tiled_ecm/io/pri_writer.h"

#include <cerrno>
#include <cstring>

#include "tiled_ecm/io/atomic_file.h"
#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {
constexpr std::size_t kFlushBytes = std::size_t{1} << 20;

void append_primitive(std::string& out, Kind kind, std::span<const double> values) {
  out += kind_name(kind);
  for (double v : values) {
    out += ' ';
    append_double(out, v);
  }
  out += '\n';
}
}  // namespace

PriWriter::PriWriter(std::FILE* out, std::string name) : out_(out), name_(std::move(name)) {
  buffer_.reserve(kFlushBytes + 4096);
  buffer_ += "pri 1\n";
}

PriWriter::~PriWriter() = default;

void PriWriter::comment(std::string_view text) {
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    buffer_ += "# ";
    buffer_ += text.substr(0, nl);
    buffer_ += '\n';
    if (nl == std::string_view::npos) break;
    text.remove_prefix(nl + 1);
  }
}

Status PriWriter::add(Kind kind, std::span<const double> values, std::uint64_t) {
  append_primitive(buffer_, kind, values);
  if (buffer_.size() >= kFlushBytes) return flush();
  return {};
}

Status PriWriter::flush() {
  if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), out_) != buffer_.size())
    return Status::io_error("cannot write: " + std::string(std::strerror(errno)), SourceLocation{name_});
  buffer_.clear();
  return {};
}

Status PriWriter::finish() {
  TECM_RETURN_IF_ERROR(flush());
  if (std::fflush(out_) != 0)
    return Status::io_error("cannot write: " + std::string(std::strerror(errno)), SourceLocation{name_});
  return {};
}

std::string pri_text(const Scene& scene) {
  std::string out = "pri 1\n";
  for (const Primitive& p : scene.primitives()) append_primitive(out, p.kind, scene.values(p));
  return out;
}

Status write_pri_file(const std::string& path, const std::function<Status(SceneSink&)>& produce,
                      std::string_view comment) {
  if (path == "-") {
    PriWriter writer(stdout, "<stdout>");
    writer.comment(comment);
    TECM_RETURN_IF_ERROR(produce(writer));
    return writer.finish();
  }
  AtomicFile file(path);
  TECM_RETURN_IF_ERROR(file.open());
  PriWriter writer(file.file(), path);
  if (!comment.empty()) writer.comment(comment);
  TECM_RETURN_IF_ERROR(produce(writer));
  TECM_RETURN_IF_ERROR(writer.finish());
  return file.commit();
}

}  // namespace tecm
