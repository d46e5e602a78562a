#pragma once
// Trajectory files: one interface for the readers and one for the writers, one table of
// formats, one place that tells a file's format (by content when reading, by extension
// when writing). Formats: H5MD 1.1 (HDF5), extended XYZ, LAMMPS text dumps (read only).
// No simulation here: readers yield plain states, writers take them.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/state.h"
#include "util/one_line.h"

namespace floc {

/// A file that cannot be read as a trajectory. what() is one line: "FILE: frame K: what".
class TrajectoryError : public std::runtime_error {
 public:
  explicit TrajectoryError(const std::string& what) : std::runtime_error(one_line(what)) {}
};

/// One stored state, agents in id order.
struct TrajectoryFrame {
  std::int64_t step = 0;  ///< step number; the frame index when the file has none
  double time = 0;        ///< s
  Vec3Array position;     ///< wrapped into [0, L) (N x 3)
  Vec3Array velocity;     ///< N x 3
  /// Values of header().columns: columns.size() x N, column-major by column (column k's
  /// values for agents 0..N-1 at [k * N, (k + 1) * N)), agents in id order like the
  /// positions. Stored as the file has them: nan and inf included.
  std::vector<double> columns;
};

/// The most per-agent columns a reader keeps: the first 64 in file order, and no more than
/// keep N x columns within 2^25 values a frame (256 MiB), so none at all past 2^25 agents.
/// Columns past these are left out, without an error.
inline constexpr int kTrajectoryMaxColumns = 64;
inline constexpr std::int64_t kTrajectoryMaxColumnValues = std::int64_t{1} << 25;
/// How many columns a reader keeps for `agents` agents.
inline int trajectory_column_limit(std::int64_t agents) {
  if (agents < 1) return kTrajectoryMaxColumns;
  const std::int64_t fit = kTrajectoryMaxColumnValues / agents;
  return static_cast<int>(fit < kTrajectoryMaxColumns ? fit : kTrajectoryMaxColumns);
}

/// What a file says about itself (what a reader knows after open()).
struct TrajectoryHeader {
  std::string format;      ///< "h5md", "xyz", "lammps"
  int agents = 0;          ///< N
  double box = 0;          ///< L (cubic, periodic)
  double dt = 0;           ///< seconds per step, 0 when the file does not say
  bool has_steps = false;  ///< frames carry real step numbers
  double speed = 0;        ///< v0 of the run that wrote it, 0 when unknown
  std::string scene_toml;  ///< floc's resolved scene of that run, "" when absent
  /// The run's log-spaced efficiency series (t, E), when stored (H5MD from floc).
  std::vector<std::pair<double, double>> efficiency_log;
  /// Where the velocities come from: "stored"; "momenta / masses"; "momenta" (no masses
  /// column: masses taken as 1); "displacement" (positions only: finite differences of the
  /// stored states, minimum image, centred inside, one-sided at the ends); "none" (one
  /// state, positions only: zero).
  std::string velocities = "stored";
  /// The times are step numbers times the dt given (a LAMMPS dump without ITEM: TIME), or
  /// times 1 s when none was given.
  bool times_from_steps = false;
  /// The file's own per-agent scalar columns besides ids, positions and velocities, in file
  /// order, fixed by the first frame; every frame carries one value per agent for each
  /// (TrajectoryFrame::columns). LAMMPS: the ITEM: ATOMS columns other than id, the
  /// positions and the velocities read (`type`, `mol`, `q`, `fx`, `c_pe`, `v_q`, ...), less
  /// those whose first atom's value is text (`element`, type labels); a later frame that
  /// lacks one is refused. Extended XYZ: the Properties of type R or I with one column
  /// (`energy:R:1`, `tag:I:1`, `masses:R:1`; not `id`, not S or L ones such as species); a
  /// later frame that lacks one is refused. H5MD: the numeric elements under the particle
  /// group other than position, velocity, box, id and image whose value is [frames, N] or
  /// [frames, N, 1] with position's number of frames, or a fixed [N] or [N, 1] dataset (the
  /// same values every frame), in name order; others are left out. At most
  /// trajectory_column_limit(N) are kept.
  std::vector<std::string> columns;
};

class TrajectoryReader {
 public:
  virtual ~TrajectoryReader() = default;
  virtual const TrajectoryHeader& header() const = 0;
  /// The next frame, in file order; false at the end. Throws TrajectoryError on a broken
  /// frame (naming the file, the frame and what is wrong).
  virtual bool next(TrajectoryFrame& frame) = 0;
};

/// Opens `path`, its format told by content. `dt` (> 0) gives the seconds per step of files
/// that store steps only (LAMMPS without ITEM: TIME); otherwise 1. Throws TrajectoryError.
std::unique_ptr<TrajectoryReader> open_trajectory(const std::string& path, double dt = 0);

/// What a writer stores besides the frames.
struct TrajectoryMeta {
  int agents = 0;
  double box = 0;
  double dt = 0;
  double speed = 0;
  std::string scene_toml;  ///< the resolved scene
  std::string creator_version;
  bool compress = true;  ///< H5MD: shuffle + deflate level 1 on positions and velocities
};

class TrajectoryWriter {
 public:
  virtual ~TrajectoryWriter() = default;
  /// Appends one state (agents in id order).
  virtual void write(std::int64_t step, double time, const Vec3Array& position,
                     const Vec3Array& velocity, double efficiency) = 0;
  /// Appends one point of the log-spaced efficiency series (formats that keep it apart).
  virtual void write_efficiency(std::int64_t step, double time, double efficiency,
                                const double heading[3]) = 0;
  /// For a checkpoint: makes everything written so far durable and returns where the file
  /// stands; a writer opened with that token goes on from there (what was written after it
  /// is dropped).
  virtual std::string checkpoint() = 0;
  /// Flushes and closes; `final_path` is where the file goes (written until then as
  /// "<path>.part"). Throws std::runtime_error naming the file.
  virtual void close(const std::string& final_path) = 0;
  /// Closes an incomplete file as it is: "<path>.part" (H5MD: with the segments of earlier
  /// checkpoints, "<path>.seg<K>", each a readable H5MD file), for a later resume.
  virtual void close_incomplete() = 0;
  /// After close(): removes what was kept for a resume (H5MD segments).
  virtual void discard_segments() {}
};

/// True if `name` ends in an extension a writer exists for (.h5, .xyz).
bool trajectory_extension_known(const std::string& name);
/// A writer for `path` (written as "<path>.part"), the format by extension. `resume`: a
/// token of checkpoint() to go on from, instead of starting a new file.
std::unique_ptr<TrajectoryWriter> open_trajectory_writer(const std::string& path,
                                                         const TrajectoryMeta& meta,
                                                         const std::string* resume = nullptr);

// The formats (trajectory_*.cpp).
std::unique_ptr<TrajectoryReader> open_h5md(const std::string& path);
std::unique_ptr<TrajectoryReader> open_xyz(const std::string& path, double dt);
std::unique_ptr<TrajectoryReader> open_lammps(const std::string& path, double dt);
std::unique_ptr<TrajectoryWriter> h5md_writer(const std::string& path, const TrajectoryMeta& meta,
                                              const std::string* resume);
std::unique_ptr<TrajectoryWriter> xyz_writer(const std::string& path, const TrajectoryMeta& meta,
                                             const std::string* resume);

}  // namespace floc
