#include "io/trajectory.h"

#include <cmath>

#include <cstring>
#include <filesystem>
#include <fstream>

namespace floc {

namespace {

bool ends_with(const std::string& s, const char* tail) {
  const std::size_t n = std::strlen(tail);
  return s.size() >= n && s.compare(s.size() - n, n, tail) == 0;
}

}  // namespace

namespace {

// A reader of positions only, given velocities: finite differences of the stored states
// (minimum image), centred between the states before and after, one-sided at the first and
// the last; zero for a file of one state. One state is read ahead. Each frame's per-agent
// columns go out with it as read.
class DisplacementVelocities : public TrajectoryReader {
 public:
  explicit DisplacementVelocities(std::unique_ptr<TrajectoryReader> in) : in_(std::move(in)) {
    header_ = in_->header();
    have_next_ = in_->next(next_);
    if (have_next_ && !in_->next(after_))
      header_.velocities = "none";  // one state
    else
      have_after_ = have_next_;
  }
  const TrajectoryHeader& header() const override { return header_; }
  bool next(TrajectoryFrame& f) override {
    if (!have_next_) return false;
    f = std::move(next_);
    const TrajectoryFrame* before = have_before_ ? &before_ : nullptr;
    const TrajectoryFrame* after = have_after_ ? &after_ : nullptr;
    estimate(before ? *before : f, after ? *after : f, f);
    // Shift: the frame handed out is the next one's "before" (its time and positions are
    // all the estimate needs of it).
    before_.time = f.time;
    before_.position = f.position;
    have_before_ = true;
    have_next_ = have_after_;
    if (have_after_) {
      next_ = std::move(after_);
      have_after_ = in_->next(after_);
    }
    return true;
  }

 private:
  void estimate(const TrajectoryFrame& a, const TrajectoryFrame& b, TrajectoryFrame& f) const {
    const int n = f.position.size();
    f.velocity.resize(n);
    const double span = b.time - a.time;
    if (!(span > 0)) return;  // one state: no motion to see
    const double box = header_.box;
    auto rate = [&](double from, double to) {
      const double d = to - from;
      return (d - box * std::round(d / box)) / span;
    };
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      f.velocity.x[i] = rate(a.position.x[i], b.position.x[i]);
      f.velocity.y[i] = rate(a.position.y[i], b.position.y[i]);
      f.velocity.z[i] = rate(a.position.z[i], b.position.z[i]);
    }
  }

  std::unique_ptr<TrajectoryReader> in_;
  TrajectoryHeader header_;
  TrajectoryFrame before_, next_, after_;
  bool have_before_ = false, have_next_ = false, have_after_ = false;
};

std::unique_ptr<TrajectoryReader> with_velocities(std::unique_ptr<TrajectoryReader> r) {
  if (r->header().velocities != "displacement") return r;
  return std::make_unique<DisplacementVelocities>(std::move(r));
}

}  // namespace

std::unique_ptr<TrajectoryReader> open_trajectory(const std::string& path, double dt) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw TrajectoryError(path +
                          ": is a directory, not a trajectory (allowed: an H5MD, extended XYZ or "
                          "LAMMPS text dump file)");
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
  if (first.rfind("ITEM:", 0) == 0) return with_velocities(open_lammps(path, dt));
  if (!first.empty() && first.find_first_not_of("0123456789 \t\r") == std::string::npos)
    return with_velocities(open_xyz(path, dt));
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
