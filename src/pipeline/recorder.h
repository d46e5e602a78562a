#pragma once
// The recorder: FrameData -> the GL renderer (on a thread of its own, which owns the EGL
// context) -> RGBA frames -> the image outputs: the MP4 movie, numbered PNG frames (encoded
// by a small pool of threads) and the two-panel still. Bounded queues between the stages
// keep memory flat; a slow stage makes the ones before it wait.
//
// An interrupted or failed job keeps what was recorded: the movie's frames so far are
// finished as <movie>.partial.mp4 (playable), PNG frames already written stay. With
// checkpoints the movie is written in segments (<movie>.seg<K>, one per checkpoint
// interval), joined without re-encoding at the end; a resumed render keeps the segments of
// its checkpoint and goes on with the next frame.

#include <atomic>
#include <memory>
#include <string>

#include "pipeline/frame_sink.h"
#include "pipeline/pipeline.h"

namespace floc {

class Recorder : public JobPart, public FrameConsumer {
 public:
  /// Starts the render thread and waits until its EGL context and renderer exist; throws
  /// (the EGL or GL error) if they cannot be made. Nothing is written yet. `scene` (its
  /// output, frames and render size) must outlive the recorder; each frame is drawn with the
  /// settings handed in with it (the camera and overlay in force at that frame).
  Recorder(const Scene& scene, const std::string& egl_device, bool quiet);
  ~Recorder() override;

  /// Opens the outputs in `dir` (the movie, frames/) and starts the encode stage. `resume`:
  /// the position a checkpoint saved (frames so far, movie segments), to go on from it.
  void open(const std::string& dir, const std::string* resume = nullptr);
  /// Instead of open(): every frame goes to the PNG file `path` (`floc snapshot`: one frame).
  void open_snapshot(const std::string& path);

  void consume(FrameData&& frame, const RenderSettings& settings) override;
  /// Frames handed in so far (those a failed stage dropped included).
  int frames_in() const;

  void finish(JobEnd end) override;
  SinkReport report() const override;
  bool failed() const override;
  std::string name() const override { return "recorder"; }
  /// Waits until every frame handed in so far is in the movie and the PNG files, closes the
  /// movie segment and starts the next; returns the frame count and segments.
  std::string save() override;
  void commit() override;

  /// GL vendor/renderer/EGL platform, for the first progress line.
  std::string gl_description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace floc
