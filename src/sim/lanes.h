#pragma once
// The pair law, written once for every lane type: one double at a time (BasicScalarLanes) or
// a vector of them (lanes_x86.h). A lane type L provides
//   V, M            a value and a mask of L::kWidth lanes
//   set(x)          every lane x
//   add sub mul div sqrt, lt gt (masks), select(m, a, b) (a where m, else b)
//   (and ge, which only the scalar lanes need)
// Every operation is the IEEE operation on each lane, so a result has the same bits at any
// width: the scalar loops, the AVX2 and the AVX-512 kernels all call these two functions.
//
// Each SIMD target's code is compiled in its own translation unit with its own flags
// (kernels_*.cpp); the lane types, and so every template instantiated on them, are distinct
// types per target (the Tag), so that the linker never merges a wide function into the
// baseline code.

#include <cmath>

namespace floc {

template <class Tag>
struct BasicScalarLanes {
  using V = double;
  using M = bool;
  static constexpr int kWidth = 1;
  static V set(double x) { return x; }
  static V add(V a, V b) { return a + b; }
  static V sub(V a, V b) { return a - b; }
  static V mul(V a, V b) { return a * b; }
  static V div(V a, V b) { return a / b; }
  static V sqrt(V a) { return std::sqrt(a); }
  static M lt(V a, V b) { return a < b; }
  static M gt(V a, V b) { return a > b; }
  static M ge(V a, V b) { return a >= b; }
  static V select(M m, V a, V b) { return m ? a : b; }
};

/// The lane type of the baseline code (outside the per-target kernels).
using ScalarLanes = BasicScalarLanes<void>;

/// The minimum-image difference of two coordinates already wrapped into [0, L): d - L above
/// L/2, d + L below -L/2, else d (each exact).
template <class L>
typename L::V minimum_image(typename L::V d, typename L::V box, typename L::V half_box) {
  const typename L::V neg_half = L::sub(L::set(0.0), half_box);
  return L::select(L::gt(d, half_box), L::sub(d, box),
                   L::select(L::lt(d, neg_half), L::add(d, box), d));
}

/// The repulsion c/m |r|^-3 (times r: the force per unit mass) where `inside`, exactly 0
/// elsewhere; r2 -> 1 outside, so that 0/0 (a pair with itself, or beyond R) never occurs.
template <class L>
typename L::V repulsion_over_r3(typename L::V r2, typename L::M inside, typename L::V strength) {
  const typename L::V safe = L::select(inside, r2, L::set(1.0));
  return L::select(inside, L::div(strength, L::mul(safe, L::sqrt(safe))), L::set(0.0));
}

/// Wraps a coordinate that moved by less than L since it was last wrapped into [0, L),
/// without branches. Outside [0, L) (or NaN) only if the move was L or more (see in_box).
template <class L>
typename L::V wrap_step(typename L::V x, typename L::V box) {
  const typename L::V up = L::select(L::lt(x, L::set(0.0)), L::add(x, box), x);
  return L::select(L::ge(up, box), L::sub(up, box), up);  // -tiny + L rounding to L too
}

/// 0 <= x < L, for one lane. (Written with && rather than through L: GCC 12 vectorises the
/// loops around it only so.)
template <class L>
bool in_box(double x, double box) {
  return x >= 0 && x < box;
}

/// |r|^2 of a difference.
template <class L>
typename L::V norm2(typename L::V dx, typename L::V dy, typename L::V dz) {
  return L::add(L::add(L::mul(dx, dx), L::mul(dy, dy)), L::mul(dz, dz));
}

}  // namespace floc
