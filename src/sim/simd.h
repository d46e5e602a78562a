#pragma once
// Which SIMD target the hot loops run on (kernels.h). floc is built for a plain x86-64-v2
// baseline; the pair loop and the neighbour list also exist for AVX2 and AVX-512, and the
// best one this CPU runs is picked at the first step. FLOC_SIMD=scalar|avx2|avx512 forces
// one. Every target gives the same bits (lanes.h), so the choice changes only the speed.

#include <string>
#include <vector>

namespace floc {

struct SimdKernels;

enum class SimdTarget { kScalar, kAvx2, kAvx512 };

/// "scalar", "avx2", "avx512".
const char* simd_target_name(SimdTarget target);

/// The targets this build has and this CPU runs, from scalar up.
std::vector<SimdTarget> runnable_simd_targets();

/// The target in use: the one set_simd_target() or FLOC_SIMD named, else the best runnable.
/// Throws std::invalid_argument, with a one-line reason, when FLOC_SIMD names no target or
/// one this CPU cannot run.
SimdTarget simd_target();

/// Uses `target` from now on (between steps, not while one runs). Throws
/// std::invalid_argument if this CPU or build cannot run it.
void set_simd_target(SimdTarget target);

/// The kernel table of simd_target().
const SimdKernels& simd_kernels();

}  // namespace floc
