#pragma once
// The file source: a trajectory (H5MD, extended XYZ, LAMMPS dump) in place of a
// simulation. The whole file is read once when it is opened, to check every frame (a broken
// file is refused before anything is written) and to learn its end; the job then reads it
// again, one frame at a time (memory stays flat however long the file).

#include <memory>

#include "io/trajectory.h"
#include "pipeline/pipeline.h"
#include "scene/scene.h"

namespace floc {

class FileSource : public Source {
 public:
  /// Opens and checks `path`. `dt`: seconds per step for files that store steps only.
  /// Throws TrajectoryError.
  FileSource(const std::string& path, double dt);

  const SourceInfo& info() const override { return info_; }
  JobEnd run(std::vector<Sink*>& sinks, const std::function<bool()>& keep_going,
             const std::function<void(double, double)>& on_progress,
             const std::function<void()>& safe_point) override;
  std::string end_message() const override { return message_; }
  RunFields report() const override;
  std::string summary() const override;
  /// The resolved scene of the floc run that wrote the file, "" if it has none.
  const std::string& scene_toml() const { return scene_toml_; }
  /// Fits `scene` (the one the file is rendered with) to what the file holds: no E(t) plot
  /// for a single state without velocities; for files floc did not write, the plot's time
  /// axis linear or log as the states are spaced and over their times (keys the scene gives
  /// stay as given).
  void fit_scene(Scene& scene) const;

 private:
  enum class Spacing { kLinear, kLog, kOther };
  static Spacing spacing_of(const std::vector<double>& times);
  Efficiency efficiency_of(const Vec3Array& velocity) const;

  std::string path_;
  double dt_;
  SourceInfo info_;
  std::string format_;
  std::int64_t frames_ = 0, shown_ = 0;
  double last_time_ = 0, last_e_ = 0;
  std::string message_;
  std::string scene_toml_;
  std::string velocities_;  ///< TrajectoryHeader::velocities
  Spacing spacing_ = Spacing::kOther;
  double first_time_ = 0;
};

}  // namespace floc
