// What a build measures as it goes and whom it tells (Recast's rcContext is
// the model): named timers and counters, summed over threads, and the
// callbacks a caller listens with.  The pipeline times its stages with
// BuildContext::Stage; the summary, --stats and the file's rows read the
// totals by name (Measures), never by position.
//
// Names: the stages "normalize", "voronoi" and "medial axis" (one tile) or
// "tiles", "merge" and "ECM" (tiled); per-tile phases summed over tiles,
// "tile/<phase>" (TileOutput::kPhaseNames); the medial axis's phases,
// "ecm/<phase>" (MedialAxisStats::kPhaseNames).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tecm {

/// The phases of one tile's build (TileOutput::phase_seconds, in this order),
/// summed over tiles as "tile/<name>".
inline constexpr const char* kTilePhaseNames[5] = {"sites", "voronoi", "medial_axis", "finality", "clip"};

/// Named seconds and counts, in the order first added.
struct Measures {
  std::vector<std::pair<std::string, double>> seconds;
  std::vector<std::pair<std::string, std::uint64_t>> counts;

  /// The seconds under `name`, 0 where there are none.
  double time(std::string_view name) const {
    for (const auto& [k, v] : seconds)
      if (k == name) return v;
    return 0;
  }
  std::uint64_t count(std::string_view name) const {
    for (const auto& [k, v] : counts)
      if (k == name) return v;
    return 0;
  }
  void add_time(std::string_view name, double s) {
    for (auto& [k, v] : seconds)
      if (k == name) {
        v += s;
        return;
      }
    seconds.emplace_back(std::string(name), s);
  }
  void add_count(std::string_view name, std::uint64_t n) {
    for (auto& [k, v] : counts)
      if (k == name) {
        v += n;
        return;
      }
    counts.emplace_back(std::string(name), n);
  }
};

class BuildContext {
 public:
  /// A stage finished (name, seconds); tiles done of total.  Either may be
  /// empty.  Progress is called under the context's lock, one call at a time,
  /// with `done` counting up.
  std::function<void(std::string_view stage, double seconds)> on_stage;
  std::function<void(std::uint64_t done, std::uint64_t total)> on_progress;
  /// A warning about the build's settings, told before the work it is about
  /// (also kept in BuildResult::warnings).  May be empty.
  std::function<void(std::string_view warning)> on_warning;

  /// Times a stage from construction to destruction: adds its seconds under
  /// its name and tells on_stage.
  class Stage {
   public:
    Stage(BuildContext& ctx, std::string name)
        : ctx_(ctx), name_(std::move(name)), start_(std::chrono::steady_clock::now()) {}
    Stage(const Stage&) = delete;
    Stage& operator=(const Stage&) = delete;
    ~Stage() {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      ctx_.add_time(name_, s);
      if (ctx_.on_stage) ctx_.on_stage(name_, s);
    }

   private:
    BuildContext& ctx_;
    std::string name_;
    std::chrono::steady_clock::time_point start_;
  };

  void add_time(std::string_view name, double seconds) {
    std::lock_guard lock(m_);
    measures_.add_time(name, seconds);
  }
  void add_count(std::string_view name, std::uint64_t n) {
    std::lock_guard lock(m_);
    measures_.add_count(name, n);
  }
  /// One more of `total` done (tiles): on_progress hears the counts in order.
  /// `n` more (tiles another process of a distributed build finished).
  void advance(std::uint64_t total, std::uint64_t n = 1) {
    if (n == 0) return;
    std::lock_guard lock(m_);
    done_ += n;
    if (on_progress) on_progress(done_, total);
  }
  Measures measures() const {
    std::lock_guard lock(m_);
    return measures_;
  }

 private:
  mutable std::mutex m_;
  Measures measures_;
  std::uint64_t done_ = 0;
};

}  // namespace tecm
