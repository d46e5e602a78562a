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
#include <map>
#include <optional>
#include <vector>

#include "pipeline/frame_builder.h"
#include "pipeline/pipeline.h"
#include "pipeline/scene_timeline.h"
#include "pipeline/step_schedule.h"
#include "render/frame_data.h"
#include "render/render_settings.h"

namespace floc {

/// Where frames go, each with the render settings in force at it (camera, overlay, size).
/// consume() may wait (backpressure).
class FrameConsumer {
 public:
  virtual ~FrameConsumer() = default;
  virtual void consume(FrameData&& frame, const RenderSettings& settings) = 0;
};

/// The steps a live FrameSink asks for (trail samples, frames, the plot's log steps) and the
/// last step: the states from which `floc render --from` makes the same frames.
std::vector<std::int64_t> render_steps(const Scene& scene, double dt);

class FrameSink : public Sink {
 public:
  /// `timeline` (the scene's events, resolved) and `out` stay owned by the caller and must
  /// outlive the sink.
  FrameSink(const Scene& scene, const SceneTimeline& timeline, FrameConsumer& out);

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
  // The steps of a trail of length `trail` ending at `frame_step`, oldest first.
  std::vector<std::int64_t> sample_steps(std::int64_t frame_step, const TrailWindow& trail) const;
  std::vector<std::int64_t> sample_steps(int frame) const;
  TrailWindow trail_of(int frame) const;  // the trail kept at frame `frame` (trail_window)
  void emit(const Snapshot& now, std::vector<const TrailSample*> trail, std::vector<float> age);
  void emit_live(const Snapshot& now);
  void emit_from_file(const Snapshot& now);

  const Scene& scene_;
  const SceneTimeline& timeline_;
  FrameConsumer& out_;
  SourceInfo info_;
  std::optional<FrameBuilder> builder_;
  double dt_ = 0;
  std::vector<double> frame_time_;
  std::vector<std::int64_t> frame_step_;  // live sources and files with exact steps
  // Live sources: the frames' steps, their trail samples' steps, the plot's log steps.
  StepSchedule frames_, samples_, logs_;
  std::size_t next_efficiency_ = 0;  // into info_.efficiency_log (file sources)
  int next_frame_ = 0;
  std::deque<TrailSample> trail_;  // recorded, oldest first
  // File sources: the latest state shown (the frame's "now").
  TrailSample latest_;
  std::vector<float> latest_velocity_;
  // The file's columns that a frame is coloured by (render.color = "column:NAME"), by name:
  // their index in SourceInfo::columns and the latest state's values.
  std::map<std::string, std::pair<std::size_t, std::vector<float>>> latest_columns_;
  Efficiency latest_efficiency_;
  bool have_latest_ = false;
  EfficiencyHistory history_;
  int coarse_frames_ = 0;
  double max_trail_ = 0;  // the longest render.trail of any frame
  bool warned_coarse_ = false;
};

}  // namespace floc
