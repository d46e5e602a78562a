// libFuzzer target: one trajectory reader (FLOC_FUZZ_FORMAT: h5md, xyz or lammps). The input
// is written to a file, opened with that reader and read to the end, as `floc render --from`
// checks a file before it starts. The reader must read it or refuse it with a
// TrajectoryError of one line; anything else (another exception, a crash, a leak, a hang) is
// a finding. Built by the fuzz preset (scripts/fuzz).
//
// H5MD: libhdf5 (Debian's 1.10.8) leaks internal allocations on the error paths of corrupt
// object headers (metadata-cache entries, decoded layout messages), none of them floc's, so
// scripts/fuzz runs this target without LeakSanitizer; what floc could leak, an HDF5 object
// (file, dataset, dataspace) it left open, is checked after every input instead.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "io/trajectory.h"

#if FLOC_FUZZ_H5MD
#include <hdf5.h>
#endif

namespace {

std::unique_ptr<floc::TrajectoryReader> open_reader(const std::string& path) {
  const std::string format = FLOC_FUZZ_FORMAT;
  if (format == "h5md") return floc::open_h5md(path);
  if (format == "xyz") return floc::open_xyz(path, 0);
  return floc::open_lammps(path, 0);
}

std::string scratch_path() {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir ? dir : "/tmp") + "/floc-fuzz-" + FLOC_FUZZ_FORMAT + "-" +
         std::to_string(getpid());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = scratch_path();
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    std::abort();
  }
  try {
    auto reader = open_reader(path);
    floc::TrajectoryFrame frame;
    // Reading is bounded by what the file declares, not by its size: a few kilobytes of
    // HDF5 can declare 10^7 agents or 10^5 frames of unwritten (fill-value) data, which is
    // read as it would be for a real file of that size. So frames are read up to a budget
    // of agent-frames (none for a file of more agents than that); a hang is time out of
    // proportion to the work done.
    const int agents = reader->header().agents;
    constexpr std::int64_t kBudget = 2000000;  // agent-frames per input
    std::int64_t done = 0;
    while (done + agents <= kBudget && reader->next(frame)) {
      if (frame.position.size() != agents) std::abort();
      done += agents;
    }
  } catch (const floc::TrajectoryError& e) {
    const std::string what = e.what();
    if (what.empty() || what.find('\n') != std::string::npos) std::abort();
  }
#if FLOC_FUZZ_H5MD
  if (H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) != 0) std::abort();  // a handle left open
#endif
  return 0;
}
