#pragma once
// The frame maker: keeps the trail samples and the E(t) history that the scene's frames
// need and hands one FrameData per frame to a FrameConsumer (the recorder, later a live
// view). Only observes states.
//
// Live sources: it asks for exactly the steps of each frame's trail samples, the frame
// itself and (for the plot) the log-spaced steps. File sources: each frame is the last
// stored state at or before the frame time; its trail is made of the stored states inside
// the trail window nearest to the wanted sample times, so a file written with
// output.trajectory_every = "render" gives the very FrameData of the live run.

#include <deque>
#include <set>
#include <vector>

#include "app/pipeline.h"
#include "render/frame_data.h"

namespace floc {

/// Where frames go. consume() may wait (backpressure).
class FrameConsumer {
 public:
  virtual ~FrameConsumer() = default;
  virtual void consume(FrameData&& frame) = 0;
};

/// The steps a live FrameSink asks for (trail samples, frames, the plot's log steps) and the
/// last step: the states from which `floc render --from` makes the same frames.
std::vector<std::int64_t> render_steps(const Scene& scene, double dt);

class FrameSink : public Sink {
 public:
  /// `out` stays owned by the caller and must outlive the sink.
  FrameSink(const Scene& scene, FrameConsumer& out);

  void start(const SourceInfo& info) override;
  std::int64_t next_step(std::int64_t step) const override;
  void observe(const Snapshot& state) override;
  void finish(JobEnd end) override;
  SinkReport report() const override;
  std::string progress_detail() const override;
  std::string name() const override { return "frames"; }
  std::string save() override;
  void restore(const std::string& saved) override;

  int frame_count() const { return static_cast<int>(frame_time_.size()); }
  int frames_done() const { return next_frame_; }
  /// Frames whose trail had fewer than half of render.trail_samples samples in the file.
  int coarse_frames() const { return coarse_frames_; }

 private:
  friend std::vector<std::int64_t> render_steps(const Scene& scene, double dt);
  struct Sample {
    std::int64_t step;
    double time;
    std::vector<float> position;  // N x 3
  };
  // The steps of frame `frame`'s trail samples, oldest first (live sources and exact files).
  std::vector<std::int64_t> sample_steps(int frame) const;
  std::vector<std::int64_t> sample_steps(std::int64_t frame_step, double trail) const;
  double trail_of(int frame) const;  // render.trail at frame `frame` (events may change it)
  void queue_samples_up_to(std::int64_t step) const;
  void emit(const Snapshot& now, const std::vector<const Sample*>& trail,
            const std::vector<float>& age);
  void emit_live(const Snapshot& now);
  void emit_from_file(const Snapshot& now);
  void add_history(double t, double e);
  static Sample sample_of(const Snapshot& s);

  const Scene& scene_;
  FrameConsumer& out_;
  SourceInfo info_;
  double dt_ = 0;
  std::vector<double> frame_time_;
  std::vector<std::int64_t> frame_step_;  // live and exact files
  std::vector<std::int64_t> log_step_;    // live sources with the plot on
  std::size_t next_log_ = 0;
  std::size_t next_efficiency_ = 0;  // into info_.efficiency_log (file sources)
  int next_frame_ = 0;
  mutable int frames_queued_ = 0;           // frames whose sample steps are in pending_
  mutable std::set<std::int64_t> pending_;  // sample steps still to record
  std::deque<Sample> samples_;              // recorded, oldest first
  // File sources: the latest state shown (the frame's "now").
  Sample latest_;
  std::vector<float> latest_velocity_;
  Efficiency latest_efficiency_;
  bool have_latest_ = false;
  std::vector<double> history_t_, history_e_;
  int coarse_frames_ = 0;
  // With events: each frame's render.trail and (live sources) text-block parameters.
  std::vector<double> frame_trail_;
  double max_trail_ = 0;
  std::vector<std::vector<std::pair<std::string, std::string>>> frame_parameters_;
  bool warned_coarse_ = false;
};

}  // namespace floc
