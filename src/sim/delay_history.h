#pragma once
// Exact delay t_d = k dt: a ring of the last k + 1 evaluated accelerations. At each step the
// new value is written into one slot and the value from k steps ago is read from another;
// with k = 0 they are the same slot, so "no delay" costs nothing and is bit-identical.

#include <algorithm>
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
  /// After the very first evaluation, instead of fill_from_first(): the slots before it stay
  /// zero (the authors' published program, whose fill loop never ran).
  void mark_filled() { filled_ = true; }
  int steps() const { return static_cast<int>(slots_.size()) - 1; }
  /// A ring for `steps` steps of delay that goes on from this one, the next evaluation being
  /// number `count`: the last min(steps, k) + 1 values keep their counts; a longer delay
  /// reaches back before the oldest value held, and sees that oldest value there (as the
  /// first evaluation is seen before the start).
  void resize(int steps, long count) {
    if (count == 0 || !filled_) {
      reset(steps, slots_.empty() ? 0 : slots_[0].size());
      return;
    }
    const long old_slots = static_cast<long>(slots_.size());
    std::vector<Vec3Array> next(static_cast<std::size_t>(steps) + 1);
    const long new_slots = static_cast<long>(next.size());
    for (long q = count - new_slots; q < count; ++q) {
      const long from = std::max({q, count - old_slots, 0L});
      next[static_cast<std::size_t>(((q % new_slots) + new_slots) % new_slots)] =
          slots_[index(from)];
    }
    slots_ = std::move(next);
  }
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
