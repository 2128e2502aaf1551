#include "tiled_ecm/src/status.h"

#include <fmt/format.h>

namespace tecm {

std::string Status::where_string() const {
  std::string out = where_.file;
  if (!out.empty() && where_.line > 0) {
    out += fmt::format(":{}", where_.line);
    if (where_.column > 0) out += fmt::format(":{}", where_.column);
  }
  return out;
}

std::string Status::to_string() const {
  if (ok()) return "ok";
  const std::string where = where_string();
  return where.empty() ? message_ : where + ": " + message_;
}

int Status::exit_code() const {
  switch (code_) {
    case StatusCode::ok: return 0;
    case StatusCode::bad_input:
    case StatusCode::usage: return 2;
    case StatusCode::io_error:
    case StatusCode::internal:
    case StatusCode::unavailable: return 1;
  }
  return 1;
}

}  // namespace tecm
