// The kernels four lanes at a time. Compiled with -mavx2 (CMakeLists.txt), run only where
// the CPU has AVX2 (simd.cpp).
#include "sim/kernels_impl.h"
#include "sim/lanes_x86.h"

namespace floc {

struct Avx2KernelTag;

const SimdKernels& avx2_kernels() {
  static constexpr SimdKernels kKernels =
      make_kernels<BasicAvx2Lanes<Avx2KernelTag>, ScalarKernelLanes<Avx2KernelTag>>();
  return kKernels;
}

}  // namespace floc
