#pragma once
// What the HTTP API may ask of a live session: the seam between the request handling
// (api.h, which knows no simulation or GL) and the session (live_session.h).

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace floc {

/// A published frame: its number, the JPEG and a JSON line about it
/// ({"frame": 12, "t": 3.5, "E": 0.41, "seq": 3}: seq is the last control change it shows).
struct LiveFrame {
  std::uint64_t id = 0;  ///< 0: none yet
  std::shared_ptr<const std::string> jpeg;
  std::string meta;
};

/// A request the session refuses as it stands (409: e.g. a recording already running).
class ConflictError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A request the session cannot take now (503): it failed (only a restart is taken), or too
/// many changes wait to be applied. The message says which and what is allowed.
class UnavailableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class LiveControl {
 public:
  virtual ~LiveControl() = default;
  /// Validates (key, TOML value text) changes exactly as scene keys (SceneError, one line,
  /// nothing changed) and queues them; returns their sequence number. Live keys, plus
  /// model.agents / model.box (a new start) and run.speed (simulated s per wall s).
  /// Every call that queues something (set, pause, resume, step, record_start, restart)
  /// throws UnavailableError instead when the session has failed (restart excepted) or its
  /// queue is full.
  virtual std::uint64_t set(const std::vector<std::pair<std::string, std::string>>& changes) = 0;
  virtual void pause() = 0;
  virtual void resume() = 0;
  /// While paused: advances `steps` steps (0: one frame's worth); returns a sequence number
  /// that the first frame showing all of them carries (many steps take several frames).
  virtual std::uint64_t step(std::int64_t steps) = 0;
  /// Starts again from the scene the session began with (its events, speed and pause
  /// undone); the way out of a failed session. Returns a sequence number.
  virtual std::uint64_t restart() = 0;
  /// t, E, N, paused, frames/s, speed and every live key's value, as a JSON object; with
  /// "failed": true and "failure": why, once a change made the state non-finite.
  virtual std::string state_json() const = 0;
  /// The session so far as a scene (base scene, events, run.duration = now).
  virtual std::string scene_toml() const = 0;
  /// The current frame at full resolution as PNG bytes ("" before the first frame).
  virtual std::string frame_png() const = 0;
  /// Starts an MP4 of what is shown; returns its file name. ConflictError if one runs.
  virtual std::string record_start() = 0;
  /// Finishes it; returns its file name. ConflictError if none runs, UnavailableError at once
  /// if the session has failed (which finished the recording).
  virtual std::string record_stop() = 0;
  /// The finished recordings' file names.
  virtual std::vector<std::string> recordings() const = 0;
  /// The path of a finished recording, "" if `name` is not one.
  virtual std::string recording_path(const std::string& name) const = 0;
  /// The newest frame once its id is above `after`, or the newest after `timeout_ms`.
  virtual LiveFrame wait_frame(std::uint64_t after, int timeout_ms) const = 0;
};

}  // namespace floc
