// The kernels one lane at a time: the reference every vector target matches bit for bit,
// and the target of CPUs without AVX2 (and of every non-x86 build).
#include "sim/kernels_impl.h"

namespace floc {

struct ScalarKernelTag;

const SimdKernels& scalar_kernels() {
  using S = ScalarKernelLanes<ScalarKernelTag>;
  static constexpr SimdKernels kKernels = make_kernels<S, S>();
  return kKernels;
}

}  // namespace floc
