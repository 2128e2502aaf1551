// Status: a user-facing failure as a value (STYLE.md "Errors").
//
// Stages return a Status (or fill an output and return one) instead of
// throwing; only the CLI turns a Status into a message and an exit code.  A
// Status names where the problem is (file, line, column, or a tile) and says
// what was found and what was expected.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

namespace tecm {

enum class StatusCode : std::uint8_t {
  ok,
  bad_input,  ///< the input is malformed or violates the contract (exit code 2)
  usage,      ///< the command line is wrong (exit code 2)
  io_error,   ///< a file could not be read or written (exit code 1)
  internal,   ///< an invariant broke: a bug (exit code 1)
  unavailable,  ///< a resource the run needs is missing on this machine (an EGL display; exit code 1)
};

/// Where a problem is.  Empty file / zero line or column mean "not known".
struct SourceLocation {
  std::string file;
  std::uint64_t line = 0;    ///< 1-based
  std::uint32_t column = 0;  ///< 1-based, in bytes
};

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok

  static Status bad_input(std::string message, SourceLocation where = {}) {
    return Status(StatusCode::bad_input, std::move(message), std::move(where));
  }
  static Status usage(std::string message) { return Status(StatusCode::usage, std::move(message), {}); }
  static Status io_error(std::string message, SourceLocation where = {}) {
    return Status(StatusCode::io_error, std::move(message), std::move(where));
  }
  static Status internal(std::string message) {
    return Status(StatusCode::internal, std::move(message), {});
  }
  static Status unavailable(std::string message) {
    return Status(StatusCode::unavailable, std::move(message), {});
  }

  bool ok() const { return code_ == StatusCode::ok; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  const SourceLocation& where() const { return where_; }

  /// "file:line:column" with the parts that are known ("" if none).
  std::string where_string() const;
  /// "file:line:column: message" with the parts that are known.
  std::string to_string() const;

  /// The CLI's exit code: 0 ok, 2 bad input or usage, 1 anything else.
  int exit_code() const;

 private:
  Status(StatusCode code, std::string message, SourceLocation where)
      : code_(code), message_(std::move(message)), where_(std::move(where)) {}

  StatusCode code_ = StatusCode::ok;
  std::string message_;
  SourceLocation where_;
};

}  // namespace tecm

/// Return early from the enclosing function when a Status is not ok.
#define TECM_RETURN_IF_ERROR(expr)        \
  do {                                    \
    ::tecm::Status tecm_status_ = (expr); \
    if (!tecm_status_.ok()) return tecm_status_; \
  } while (false)
