#include <cstdlib>  // first: it says whether this is glibc (__GLIBC__)

#include "app/cli.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

int main(int argc, char** argv) {
#if defined(__GLIBC__)
  // Frames are megabytes each (10^5 agents: 1.2 MB of positions, 8 MB of 1080p pixels),
  // allocated on one thread and freed on another, several times a frame. glibc would map and
  // unmap each (or trim the heap after it), and every frame would fault the fresh pages in
  // again. Kept mapped, they are reused.
  // Peak memory is unchanged: what is kept is what a frame needs again. (<cstdlib> comes
  // first so that __GLIBC__ is defined here: without it this block was compiled out.)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
  return floc::floc_main(argc, argv);
}
