// The kernels eight lanes at a time. Compiled with -mavx512f -mavx512vl (CMakeLists.txt),
// run only where the CPU has both (simd.cpp).
#if !defined(__clang__)
// GCC 12 warns that the undefined upper lanes its own intrinsics start from
// (_mm512_undefined_pd) may be used uninitialised; they never are.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "sim/kernels_impl.h"
#include "sim/lanes_x86.h"

namespace floc {

struct Avx512KernelTag;

const SimdKernels& avx512_kernels() {
  static constexpr SimdKernels kKernels =
      make_kernels<BasicAvx512Lanes<Avx512KernelTag>, ScalarKernelLanes<Avx512KernelTag>>();
  return kKernels;
}

}  // namespace floc
