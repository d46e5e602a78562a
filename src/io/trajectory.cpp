#include "io/trajectory.h"

#include <cstring>
#include <fstream>

namespace floc {

namespace {

bool ends_with(const std::string& s, const char* tail) {
  const std::size_t n = std::strlen(tail);
  return s.size() >= n && s.compare(s.size() - n, n, tail) == 0;
}

}  // namespace

std::unique_ptr<TrajectoryReader> open_trajectory(const std::string& path, double dt) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TrajectoryError(path + ": cannot open trajectory: " + std::strerror(errno));
  char head[512] = {};
  in.read(head, sizeof head - 1);
  const std::string start(head, static_cast<std::size_t>(in.gcount()));
  if (start.empty()) throw TrajectoryError(path + ": empty file, not a trajectory");
  static const char kHdf5[] = "\x89HDF\r\n\x1a\n";
  if (start.compare(0, 8, kHdf5, 8) == 0) return open_h5md(path);
  // Text formats: the first line that is not blank.
  std::size_t b = start.find_first_not_of(" \t\r\n");
  const std::string first = b == std::string::npos ? "" : start.substr(b, start.find('\n', b) - b);
  if (first.rfind("ITEM:", 0) == 0) return open_lammps(path, dt);
  if (!first.empty() && first.find_first_not_of("0123456789 \t\r") == std::string::npos)
    return open_xyz(path, dt);
  throw TrajectoryError(path +
                        ": not a trajectory floc reads (allowed: H5MD, extended XYZ, LAMMPS "
                        "text dump with ITEM: lines)");
}

bool trajectory_extension_known(const std::string& name) {
  return ends_with(name, ".h5") || ends_with(name, ".xyz");
}

std::unique_ptr<TrajectoryWriter> open_trajectory_writer(const std::string& path,
                                                         const TrajectoryMeta& meta,
                                                         const std::string* resume) {
  if (ends_with(path, ".h5")) return h5md_writer(path, meta, resume);
  if (ends_with(path, ".xyz")) return xyz_writer(path, meta, resume);
  throw std::runtime_error(path + ": unknown trajectory extension (allowed: .h5, .xyz)");
}

}  // namespace floc
