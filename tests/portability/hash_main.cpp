// The determinism hash (tests/sim/state_hash.h) on 1 and 2 threads, for machines the test
// suite is not built for (tests/portability/aarch64_test.sh runs it under qemu-aarch64).
// Exit 0 when both equal the recorded constant.

#include <cinttypes>
#include <cstdio>

#include "sim/simd.h"
#include "sim/state_hash.h"

int main() {
  int bad = 0;
  for (int threads : {1, 2}) {
    const std::uint64_t h = floc::test::state_hash(threads);
    const bool same = h == floc::test::kExpectedHash;
    std::printf("%d thread(s), %s kernels: 0x%016" PRIx64 " %s\n", threads,
                floc::simd_target_name(floc::simd_target()), h,
                same ? "(the recorded hash)" : "DIFFERS from the recorded hash");
    bad += same ? 0 : 1;
  }
  return bad == 0 ? 0 : 1;
}
