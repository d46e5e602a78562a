#pragma once
// The live session of `floc serve`: a Simulation stepped at a chosen rate of simulated
// seconds per wall second, drawn by the same Renderer that `floc render` uses, on a thread of
// its own (which owns the EGL context). Each frame is published as a JPEG for the viewers
// (who take the newest and skip the rest) and, while recording, added to an MP4.
//
// Controls (any thread) are validated at once, exactly as scene keys are, and applied by the
// session thread between steps. Each applied change is recorded as a scene event at the step
// it took effect, so scene_toml() is the session as a scene that `floc run` / `floc render`
// turn into the same trajectory, bit for bit.
//
// A change that makes the state non-finite (or any other error of the session thread) does
// not end the thread: the session is "failed", says why in state_json(), refuses changes
// (UnavailableError) and takes only restart(). Recordings are named live-N.mp4 with the
// next N not in the directory (created at once, never an existing file) and end on their
// own at LiveLimits' caps.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "scene/scene.h"
#include "serve/live_control.h"

namespace floc {

/// The bounds of a live session: floc serve's --max-recording-minutes / --max-recording-mb.
struct LiveLimits {
  /// A recording ends once its movie is this long (frames at 30 frames/s).
  double max_recording_minutes = 60;
  /// A recording ends once its file holds this many MiB (2^20 bytes).
  double max_recording_mb = 2048;
  /// Changes waiting for the session thread at most; beyond, UnavailableError (503).
  std::size_t max_queued_commands = 256;
};

class LiveSession : public LiveControl {
 public:
  /// `record_dir`: where recordings go (created at the first one). Nothing starts yet.
  LiveSession(const Scene& scene, std::string egl_device, std::string record_dir,
              const LiveLimits& limits = {});
  ~LiveSession() override;
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  /// Starts the session thread and waits for its EGL context and renderer (and an ordered
  /// start's equilibration); throws their error.
  void start();
  /// Stops the thread; a recording in progress is finished.
  void stop();
  /// GL vendor / renderer / EGL platform, for the first line.
  std::string gl_description() const;

  // LiveControl
  std::uint64_t set(const std::vector<std::pair<std::string, std::string>>& changes) override;
  void pause() override;
  void resume() override;
  std::uint64_t step(std::int64_t steps) override;
  std::uint64_t restart() override;
  std::string state_json() const override;
  std::string scene_toml() const override;
  std::string frame_png() const override;
  std::string record_start() override;
  std::string record_stop() override;
  std::vector<std::string> recordings() const override;
  std::string recording_path(const std::string& name) const override;
  LiveFrame wait_frame(std::uint64_t after, int timeout_ms) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace floc
