#pragma once
// Drives the simulation for a movie: steps it, logs efficiency.tsv on the way, samples each
// agent's trail before every frame time, and hands out one FrameData per frame. Only reads
// the simulation's state (it never changes the physics: the same steps are taken as by
// `floc run`, so the numbers in efficiency.tsv are the same).

#include <cstdio>
#include <deque>
#include <set>
#include <vector>

#include "app/job.h"
#include "render/frame_data.h"
#include "scene/scene.h"
#include "sim/simulation.h"

namespace floc {

class FrameSource {
 public:
  /// `log` receives the efficiency lines; it stays owned by the caller.
  FrameSource(Simulation& sim, const Scene& scene, EfficiencyLog& log);

  /// Advances to the next frame time and fills `frame`. False when every frame is out, or
  /// when the simulation failed (see status()).
  bool next(FrameData& frame);
  /// After the last frame: runs on to run.duration, logging. `keep_going()` is polled.
  template <class KeepGoing>
  StepStatus finish(KeepGoing&& keep_going);

  const StepStatus& status() const { return status_; }
  int frame_count() const { return static_cast<int>(frame_steps_.size()); }
  int frames_done() const { return next_frame_; }
  /// Simulated time of frame k.
  double frame_time(int k) const;

 private:
  void queue_samples_up_to(std::int64_t step);
  bool advance_to(std::int64_t step);  // handles sample and log events on the way
  void record_sample();
  void log_efficiency();

  Simulation& sim_;
  const Scene& scene_;
  EfficiencyLog& log_;
  double dt_;
  std::vector<std::int64_t> frame_steps_;
  std::vector<std::int64_t> log_steps_;
  std::size_t next_log_ = 0;
  int next_frame_ = 0;
  int frames_queued_ = 0;           // frames whose sample steps are in pending_
  std::set<std::int64_t> pending_;  // sample steps still to record
  struct Sample {
    std::int64_t step;
    std::vector<float> position;  // N x 3
  };
  std::deque<Sample> samples_;  // recorded, oldest first
  std::vector<double> history_t_, history_e_;
  StepStatus status_;
};

template <class KeepGoing>
StepStatus FrameSource::finish(KeepGoing&& keep_going) {
  while (status_.ok && next_log_ < log_steps_.size()) {
    const std::int64_t target = std::min(log_steps_[next_log_], sim_.step() + 20000);
    if (!advance_to(target)) break;
    if (!keep_going()) {
      status_.ok = false;
      status_.stopped = true;
      status_.time = sim_.time();
      status_.step = sim_.step();
    }
  }
  return status_;
}

}  // namespace floc
