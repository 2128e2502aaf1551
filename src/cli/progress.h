// One progress line on stderr for long work (the tiles of a build, the
// levels of a batch): redrawn in place on a terminal at most ten times a
// second, else a plain line every 10% of the work (or every 10 s).
#pragma once

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string_view>

namespace tecm::cli {

class ProgressLine {
 public:
  ProgressLine() : tty_(::isatty(2) != 0), start_(std::chrono::steady_clock::now()), last_(start_) {}

  /// Prints `text` (no newline) for `done` of `total` when a line is due,
  /// with the rate and ETA of `unit`s; the last one (done == total) always.
  void update(std::uint64_t done, std::uint64_t total, std::string_view text, std::string_view unit) {
    const auto now = std::chrono::steady_clock::now();
    const double since_last = std::chrono::duration<double>(now - last_).count();
    const bool end = done == total;
    if (tty_) {
      if (!end && since_last < 0.1) return;
    } else {
      const std::uint64_t decile = total ? done * 10 / total : 10;
      if (!end && decile == last_decile_ && since_last < 10) return;
      last_decile_ = decile;
    }
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0;
    fmt::print(stderr, "{}{}, {:.1f} {}/s, ETA {:.0f} s{}", tty_ ? "\r" : "", text, rate, unit, eta,
               tty_ ? (end ? "\n" : "\x1b[K") : "\n");
  }

 private:
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
  std::uint64_t last_decile_ = 0;
};

}  // namespace tecm::cli
