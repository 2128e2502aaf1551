#include "tiled_ecm/io/pri_reader.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>
#include <sys/stat.h>
#include <optional>
#include <vector>

#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {

constexpr std::string_view kKeywords =
    "pri, boundary, polygon, hole, polyline, segment, point, circle or rect";

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// A token as it can be shown in a message: at most 40 bytes, non-printable
/// bytes escaped.
std::string shown(std::string_view token) {
  std::string out;
  for (std::size_t i = 0; i < token.size() && i < 40; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (token.size() > 40) out += "...";
  return out;
}

/// Parses one line at a time and hands each primitive to the sink.
class LineParser {
 public:
  LineParser(const std::string& name, SceneSink& sink, const PriReadOptions& options)
      : name_(name), sink_(sink), options_(options) {}

  Status parse(const char* begin, const char* end) {
    ++line_;
    begin_ = begin;
    const char* p = skip_space(begin, end);
    if (p == end || *p == '#') return {};
    const char* word_end = token_end(p, end);
    const std::string_view word(p, static_cast<std::size_t>(word_end - p));
    const std::uint32_t word_column = column(p);

    const bool is_header = word == "pri";
    const std::optional<Kind> kind = kind_from_name(word);
    if (!kind && !is_header) {
      return error("found '" + shown(word) + "' where a keyword was expected (" + std::string(kKeywords) + ")",
                   word_column);
    }

    values_.clear();
    columns_.clear();
    for (const char* q = skip_space(word_end, end); q != end && *q != '#'; q = skip_space(q, end)) {
      const char* t = token_end(q, end);
      double v = 0;
      TECM_RETURN_IF_ERROR(number(std::string_view(q, static_cast<std::size_t>(t - q)), column(q), v));
      values_.push_back(v);
      columns_.push_back(column(q));
      q = t;
    }

    if (is_header) return header(word_column);
    seen_primitive_ = true;
    if (auto problem = check_primitive(*kind, values_)) {
      const std::uint32_t col = problem->value_index < 0 ? word_column : columns_[problem->value_index];
      return error(problem->what, col);
    }
    if (options_.grid > 0) TECM_RETURN_IF_ERROR(check_grid(*kind));
    if (auto problem = rules_.accept(*kind, line_)) return error(*problem, word_column);
    Status s = sink_.add(*kind, values_, line_);
    if (!s.ok() && s.where().file.empty()) {
      SourceLocation where{name_, line_, word_column};
      return s.code() == StatusCode::io_error ? Status::io_error(s.message(), where)
                                              : Status::bad_input(s.message(), where);
    }
    return s;
  }

 private:
  static const char* skip_space(const char* p, const char* end) {
    while (p != end && is_space(*p)) ++p;
    return p;
  }
  static const char* token_end(const char* p, const char* end) {
    while (p != end && !is_space(*p) && *p != '#') ++p;
    return p;
  }
  std::uint32_t column(const char* p) const { return static_cast<std::uint32_t>(p - begin_ + 1); }

  Status error(std::string what, std::uint32_t col) const {
    return Status::bad_input(std::move(what), SourceLocation{name_, line_, col});
  }

  Status number(std::string_view token, std::uint32_t col, double& out) const {
    std::string_view digits = token;
    if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-' && digits[1] != '+') digits.remove_prefix(1);
    const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), out);
    if (r.ec == std::errc() && r.ptr == digits.data() + digits.size()) {
      if (std::isfinite(out)) return {};
      return error("found '" + shown(token) +
                       "': NaN and infinity are not allowed; expected a finite decimal number",
                   col);
    }
    if (r.ec == std::errc::result_out_of_range && r.ptr == digits.data() + digits.size()) {
      // Too small is not an error: like every parser, the nearest double
      // (0 or a subnormal; the grid snaps it to 0 in any case).
      const double v = std::strtod(std::string(digits).c_str(), nullptr);
      if (std::isfinite(v) && std::fabs(v) < 1) {
        out = v;
        return {};
      }
      return error("found '" + shown(token) + "', a number too large for a double; expected a finite decimal number",
                   col);
    }
    return error("found '" + shown(token) + "' where a number was expected (a decimal such as 12, -3.5 or 1e6)",
                 col);
  }

  Status header(std::uint32_t col) {
    if (seen_primitive_ || seen_header_)
      return error("the 'pri' header must come before every primitive, once", col);
    seen_header_ = true;
    if (values_.size() != 1)
      return error(fmt::format("'pri' takes exactly one number, the format version (pri 1); found {}", values_.size()),
                   col);
    if (values_[0] != 1)
      return error(fmt::format("unsupported format version {}; this reader reads version 1", format_double(values_[0])),
                   columns_[0]);
    return {};
  }

  Status check_grid(Kind kind) const {
    const std::size_t n = kind == Kind::circle ? 3 : values_.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double steps = values_[i] / options_.grid;
      if (std::fabs(steps) > 2147483647.0)
        return error(
            fmt::format("value {} is beyond the representable grid: with --grid {} it is {} steps, and the int32 grid "
                        "holds at most +-2147483647; choose a coarser --grid",
                        format_double(values_[i]), format_double(options_.grid), format_double(std::round(steps))),
            columns_[i]);
    }
    return {};
  }

  const std::string& name_;
  SceneSink& sink_;
  const PriReadOptions& options_;
  SequenceRules rules_;
  std::vector<double> values_;
  std::vector<std::uint32_t> columns_;
  const char* begin_ = nullptr;
  std::uint64_t line_ = 0;
  bool seen_primitive_ = false;
  bool seen_header_ = false;
};

Status check_options(const PriReadOptions& o) {
  if (!(o.grid >= 0) || !std::isfinite(o.grid))
    return Status::usage(
        fmt::format("the grid step must be a positive number of world units; found {}", format_double(o.grid)));
  if (o.chunk_bytes < 16) return Status::usage("the read chunk must be at least 16 bytes");
  return {};
}

}  // namespace

Status read_pri_text(std::string_view text, const std::string& name, SceneSink& sink,
                     const PriReadOptions& options) {
  TECM_RETURN_IF_ERROR(check_options(options));
  sink.size_hint(text.size());
  LineParser parser(name, sink, options);
  const char* p = text.data();
  const char* end = p + text.size();
  while (p != end) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    const char* line_end = nl ? nl : end;
    TECM_RETURN_IF_ERROR(parser.parse(p, line_end));
    p = nl ? nl + 1 : end;
  }
  return {};
}

Status read_pri_stream(std::FILE* in, const std::string& name, SceneSink& sink, const PriReadOptions& options) {
  TECM_RETURN_IF_ERROR(check_options(options));
  LineParser parser(name, sink, options);
  std::vector<char> buffer(options.chunk_bytes);
  std::size_t carried = 0;  // bytes of an unfinished line at the front of buffer
  for (;;) {
    if (carried == buffer.size()) buffer.resize(buffer.size() * 2);
    const std::size_t got = std::fread(buffer.data() + carried, 1, buffer.size() - carried, in);
    if (got == 0) {
      if (std::ferror(in))
        return Status::io_error("cannot read: " + std::string(std::strerror(errno)), SourceLocation{name});
      if (carried > 0) TECM_RETURN_IF_ERROR(parser.parse(buffer.data(), buffer.data() + carried));
      return {};
    }
    const char* p = buffer.data();
    const char* end = p + carried + got;
    while (const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)))) {
      TECM_RETURN_IF_ERROR(parser.parse(p, nl));
      p = nl + 1;
    }
    carried = static_cast<std::size_t>(end - p);
    std::memmove(buffer.data(), p, carried);
  }
}

Status read_pri_file(const std::string& path, SceneSink& sink, const PriReadOptions& options) {
  if (path == "-") return read_pri_stream(stdin, "<stdin>", sink, options);
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode))
    return Status::bad_input("is a directory; expected a .pri scene file", SourceLocation{path});
  std::FILE* in = std::fopen(path.c_str(), "rb");
  if (!in)
    return Status::bad_input("cannot open the scene: " + std::string(std::strerror(errno)), SourceLocation{path});
  if (S_ISREG(info.st_mode)) sink.size_hint(static_cast<std::uint64_t>(info.st_size));
  Status s = read_pri_stream(in, path, sink, options);
  std::fclose(in);
  return s;
}

}  // namespace tecm
