// Number formatting shared by messages and writers: the shortest decimal form
// that reads back to the same double (std::to_chars), so writing then reading a
// value is exact.
#pragma once

#include <charconv>
#include <string>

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

}  // namespace tecm
