#pragma once
// When a sink needs a state: a sorted list of steps and a cursor through it, apart from what
// the sink does with the state. Every sink of a live source keeps its steps in one (or more)
// of these; the job asks each for its next step and advances the simulation straight there.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace floc {

/// Steps are int64; "never" is this.
inline constexpr std::int64_t kNoStep = std::numeric_limits<std::int64_t>::max();

class StepSchedule {
 public:
  StepSchedule() = default;
  /// Any order, repeats allowed: kept sorted and unique.
  explicit StepSchedule(std::vector<std::int64_t> steps) : steps_(std::move(steps)) {
    std::sort(steps_.begin(), steps_.end());
    steps_.erase(std::unique(steps_.begin(), steps_.end()), steps_.end());
  }

  /// The first scheduled step >= `step` not yet passed; kNoStep when none is left.
  std::int64_t next(std::int64_t step) const {
    const auto it =
        std::lower_bound(steps_.begin() + static_cast<std::ptrdiff_t>(cursor_), steps_.end(), step);
    return it == steps_.end() ? kNoStep : *it;
  }
  /// A state at `step` is shown: steps before it are passed; returns true (and passes it) when
  /// `step` itself is scheduled.
  bool take(std::int64_t step) {
    while (cursor_ < steps_.size() && steps_[cursor_] < step) ++cursor_;
    if (cursor_ < steps_.size() && steps_[cursor_] == step) {
      ++cursor_;
      return true;
    }
    return false;
  }

  const std::vector<std::int64_t>& steps() const { return steps_; }
  std::size_t size() const { return steps_.size(); }
  bool empty() const { return steps_.empty(); }
  /// How many steps are passed (for checkpoints); set_cursor() goes back to a saved one.
  std::size_t cursor() const { return cursor_; }
  bool set_cursor(std::size_t cursor) {
    if (cursor > steps_.size()) return false;
    cursor_ = cursor;
    return true;
  }

 private:
  std::vector<std::int64_t> steps_;
  std::size_t cursor_ = 0;
};

}  // namespace floc
