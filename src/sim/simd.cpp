#include "sim/simd.h"

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "sim/kernels.h"

namespace floc {

// One per kernels_*.cpp.
const SimdKernels& scalar_kernels();
#if defined(FLOC_HAVE_X86_KERNELS)
const SimdKernels& avx2_kernels();
const SimdKernels& avx512_kernels();
#endif

namespace {

bool cpu_runs(SimdTarget target) {
  switch (target) {
    case SimdTarget::kScalar:
      return true;
#if defined(FLOC_HAVE_X86_KERNELS)
    // The compiler's checks include the operating system's support for the wide registers.
    case SimdTarget::kAvx2:
      return __builtin_cpu_supports("avx2");
    case SimdTarget::kAvx512:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx512f") &&
             __builtin_cpu_supports("avx512vl");
#else
    default:
      return false;
#endif
  }
  return false;
}

const SimdKernels& table(SimdTarget target) {
  switch (target) {
#if defined(FLOC_HAVE_X86_KERNELS)
    case SimdTarget::kAvx2:
      return avx2_kernels();
    case SimdTarget::kAvx512:
      return avx512_kernels();
#endif
    default:
      return scalar_kernels();
  }
}

std::string runnable_list() {
  std::string out;
  for (SimdTarget t : runnable_simd_targets())
    out += (out.empty() ? "" : ", ") + std::string(simd_target_name(t));
  return out;
}

SimdTarget chosen_at_start() {
  const char* env = std::getenv("FLOC_SIMD");
  if (env == nullptr || *env == 0) return runnable_simd_targets().back();
  for (SimdTarget t : {SimdTarget::kScalar, SimdTarget::kAvx2, SimdTarget::kAvx512})
    if (std::string(env) == simd_target_name(t)) {
      if (!cpu_runs(t))
        throw std::invalid_argument(std::string("FLOC_SIMD=") + env +
                                    ": this CPU or build cannot run it (it runs " +
                                    runnable_list() + ")");
      return t;
    }
  throw std::invalid_argument(std::string("FLOC_SIMD=") + env +
                              ": allowed scalar, avx2, avx512 (this CPU runs " + runnable_list() +
                              ")");
}

struct Choice {
  std::atomic<const SimdKernels*> kernels{nullptr};
  std::atomic<int> target{-1};
};
Choice& choice() {
  static Choice c;
  return c;
}

void use(SimdTarget target) {
  choice().target.store(static_cast<int>(target), std::memory_order_relaxed);
  choice().kernels.store(&table(target), std::memory_order_release);
}

}  // namespace

const char* simd_target_name(SimdTarget target) {
  switch (target) {
    case SimdTarget::kScalar:
      return "scalar";
    case SimdTarget::kAvx2:
      return "avx2";
    case SimdTarget::kAvx512:
      return "avx512";
  }
  return "?";
}

std::vector<SimdTarget> runnable_simd_targets() {
  std::vector<SimdTarget> out;
  for (SimdTarget t : {SimdTarget::kScalar, SimdTarget::kAvx2, SimdTarget::kAvx512})
    if (cpu_runs(t)) out.push_back(t);
  return out;
}

SimdTarget simd_target() {
  if (choice().kernels.load(std::memory_order_acquire) == nullptr) use(chosen_at_start());
  return static_cast<SimdTarget>(choice().target.load(std::memory_order_relaxed));
}

void set_simd_target(SimdTarget target) {
  if (!cpu_runs(target))
    throw std::invalid_argument(std::string("SIMD target ") + simd_target_name(target) +
                                ": this CPU or build cannot run it (it runs " + runnable_list() +
                                ")");
  use(target);
}

const SimdKernels& simd_kernels() {
  const SimdKernels* k = choice().kernels.load(std::memory_order_acquire);
  if (k == nullptr) {
    simd_target();
    k = choice().kernels.load(std::memory_order_acquire);
  }
  return *k;
}

}  // namespace floc
