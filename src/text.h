// Number formatting shared by messages and writers: the shortest decimal form
// that reads back to the same double (std::to_chars), so writing then reading a
// value is exact.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

namespace tecm {

inline void append_double(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

inline std::string format_double(double v) {
  std::string s;
  append_double(s, v);
  return s;
}

/// `text` broken at spaces into lines of at most `width` characters, joined
/// by newlines (a word longer than the width stands alone on its line; runs
/// of spaces count as one).
inline std::string wrap_words(std::string_view text, std::size_t width) {
  std::string out, line;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find(' ', start), text.size());
    const std::string_view word = text.substr(start, end - start);
    start = end + 1;
    if (word.empty()) continue;
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += line + "\n";
      line.clear();
    }
    if (!line.empty()) line += ' ';
    line += word;
  }
  return out + line;
}

/// "1 tile", "2 tiles": a count and its noun, plural unless the count is 1
/// (`plural` defaults to the noun with an s).
inline std::string counted(std::uint64_t n, const std::string& noun, const std::string& plural = {}) {
  return std::to_string(n) + " " + (n == 1 ? noun : (plural.empty() ? noun + "s" : plural));
}

/// A length in world units with the digits that matter on a grid of `step`
/// world units: to the step, or to a millionth of the value where that is
/// coarser, then the shortest form (a halo of 400.00000047683716 prints 400).
inline std::string format_length(double v, double step) {
  if (!(step > 0) || !std::isfinite(v)) return format_double(v);
  const double resolution = std::max(step, std::abs(v) * 1e-6);
  const int digits = std::clamp(static_cast<int>(std::ceil(-std::log10(resolution))), 0, 17);
  const double scale = std::pow(10.0, digits);
  return format_double(std::round(v * scale) / scale);
}

}  // namespace tecm
