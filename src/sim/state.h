#pragma once
// Per-agent arrays, stored as structure of arrays so the force loops vectorise.

#include <cmath>
#include <cstddef>
#include <new>
#include <utility>
#include <vector>

#include "sim/lanes.h"

namespace floc {

/// Allocates on 64-byte boundaries, so that vector loops over the arrays never load across
/// two cache lines (malloc aligns to 16 bytes: every other 32-byte record, and most 64-byte
/// vectors, would straddle two).
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{64}));
  }
  void deallocate(T* p, std::size_t) { ::operator delete (p, std::align_val_t{64}); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const {
    return true;
  }
};

/// An array of doubles on cache-line boundaries.
using AlignedDoubles = std::vector<double, CacheLineAllocator<double>>;

/// N three-vectors as three arrays (x, y, z each of length N).
struct Vec3Array {
  AlignedDoubles x, y, z;

  void resize(int n) {
    x.assign(static_cast<std::size_t>(n), 0.0);
    y.assign(static_cast<std::size_t>(n), 0.0);
    z.assign(static_cast<std::size_t>(n), 0.0);
  }
  int size() const { return static_cast<int>(x.size()); }
  /// Resizes keeping the values (new entries are 0).
  void resize_keep(int n) {
    x.resize(static_cast<std::size_t>(n));
    y.resize(static_cast<std::size_t>(n));
    z.resize(static_cast<std::size_t>(n));
  }
  /// Reorders: entry s becomes the old entry order[s] (`order` a permutation of size()).
  /// `scratch` is swapped in as the new storage.
  void gather(const int* order, Vec3Array& scratch) {
    scratch.resize_keep(size());
    for (std::size_t s = 0; s < x.size(); ++s) {
      const auto o = static_cast<std::size_t>(order[s]);
      scratch.x[s] = x[o];
      scratch.y[s] = y[o];
      scratch.z[s] = z[o];
    }
    std::swap(x, scratch.x);
    std::swap(y, scratch.y);
    std::swap(z, scratch.z);
  }
};

/// `v` as N interleaved (x, y, z) floats (FrameData's layout), into `out` (resized).
inline void interleave(const Vec3Array& v, std::vector<float>& out) {
  out.resize(3 * v.x.size());
  for (std::size_t i = 0; i < v.x.size(); ++i) {
    out[3 * i] = static_cast<float>(v.x[i]);
    out[3 * i + 1] = static_cast<float>(v.y[i]);
    out[3 * i + 2] = static_cast<float>(v.z[i]);
  }
}

/// The mutable state of the agents (like mjData): positions wrapped into [0, L)^3,
/// velocities, and the last well-defined heading of each agent (used when |v| = 0).
struct AgentState {
  Vec3Array position;  ///< m (N x 3)
  Vec3Array velocity;  ///< m/s (N x 3)
  Vec3Array heading;   ///< unit vectors (N x 3)
};

/// The minimum-image difference of two coordinates already wrapped into [0, L).
inline double minimum_image(double d, double box, double half_box) {
  return minimum_image<ScalarLanes>(d, box, half_box);
}

/// Wraps a coordinate that moved by less than L since it was last wrapped into [0, L),
/// without branches (so loops over agents vectorise). Returns a value outside [0, L) (or
/// NaN) only if the move was L or more; callers check with in_box().
inline double wrap_step(double x, double box) {
  return wrap_step<ScalarLanes>(x, box);
}

inline bool in_box(double x, double box) {
  return in_box<ScalarLanes>(x, box);
}

/// Wraps any finite coordinate into [0, L).
inline double wrap(double x, double box) {
  if (x >= 0 && x < box) return x;
  if (x < 0 && x >= -box) {
    x += box;
    return x < box ? x : 0.0;  // -tiny + L rounds to L
  }
  if (x >= box && x < 2 * box) return x - box;
  x -= box * std::floor(x / box);
  return x < box && x >= 0 ? x : 0.0;
}

}  // namespace floc
