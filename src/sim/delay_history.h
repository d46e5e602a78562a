#pragma once
// Exact delay t_d = k dt: a ring of the last k + 1 evaluated accelerations. At each step the
// new value is written into one slot and the value from k steps ago is read from another;
// with k = 0 they are the same slot, so "no delay" costs nothing and is bit-identical.

#include <vector>

#include "sim/state.h"

namespace floc {

class DelayHistory {
 public:
  /// A ring for `steps` steps of delay over `agents` agents.
  void reset(int steps, int agents) {
    slots_.assign(static_cast<std::size_t>(steps) + 1, Vec3Array{});
    for (auto& s : slots_) s.resize(agents);
    filled_ = false;
  }
  /// Where evaluation number `count` (0, 1, 2, ...) writes its value.
  Vec3Array& write_slot(long count) { return slots_[index(count)]; }
  /// The value evaluated k steps before evaluation `count`, after it was written. Before
  /// the first evaluation's time the history is that first evaluation (fill_from_first).
  const Vec3Array& delayed(long count) const { return slots_[index(count + 1)]; }
  /// After the very first evaluation: copies it into every slot.
  void fill_from_first() {
    if (filled_) return;
    for (auto& s : slots_) s = slots_[0];
    filled_ = true;
  }
  int steps() const { return static_cast<int>(slots_.size()) - 1; }
  /// Every slot and whether the first evaluation filled them (for checkpoints).
  const std::vector<Vec3Array>& slots() const { return slots_; }
  bool filled() const { return filled_; }
  void restore(std::vector<Vec3Array> slots, bool filled) {
    slots_ = std::move(slots);
    filled_ = filled;
  }
  /// Reorders the agents of every slot (see Vec3Array::gather).
  void gather(const int* order, Vec3Array& scratch) {
    for (auto& s : slots_) s.gather(order, scratch);
  }

 private:
  std::size_t index(long count) const {
    return static_cast<std::size_t>(count % static_cast<long>(slots_.size()));
  }
  std::vector<Vec3Array> slots_;
  bool filled_ = false;
};

}  // namespace floc
