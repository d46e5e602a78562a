#pragma once
// The Python module's simulation: a Simulation of a scene as `floc run` starts it, stepped
// by hand from Python, with the scene's [[events]] taking effect at their steps and the
// frames a render of the same steps would draw (LiveFrames). Knows nothing of Python but
// the stop check it is handed.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/live_frames.h"
#include "scene/scene.h"
#include "sim/simulation.h"

namespace floc::python {

/// A state that became non-finite (NaN or infinite), as `floc run` stops with exit 3.
class NonFiniteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The start was stopped (keep_going said false during the equilibration).
class Stopped : public std::runtime_error {
 public:
  Stopped() : std::runtime_error("interrupted") {}
};

/// Asked now and then while stepping (about every 50 ms): false stops the stepping between two
/// steps (a pending KeyboardInterrupt), the simulation left usable at the step it reached.
using KeepGoing = std::function<bool()>;
/// Runs `work` without the interpreter's lock (the stepping itself).
using Unlocked = std::function<void(const std::function<void()>& work)>;

class LiveSimulation {
 public:
  /// The start `floc run` makes of `scene`: placed or read from start.from, an ordered
  /// start equilibrated (false from keep_going stops it: Stopped).
  LiveSimulation(const Scene& scene, const KeepGoing& keep_going, const Unlocked& unlocked);
  /// The state of a checkpoint `floc run` (or save_checkpoint) wrote.
  static std::unique_ptr<LiveSimulation> from_checkpoint(const std::string& path);

  /// Advances to step `target` (>= step()); false if keep_going stopped it first.
  bool advance_to(std::int64_t target, const KeepGoing& keep_going, const Unlocked& unlocked);
  /// The step nearest a time, as a frame at that time is placed (`floc snapshot --at`).
  std::int64_t step_of(double time) const;

  /// A live key (as an [[event]] would change it): validated as --set, one-line SceneError.
  void set(const std::string& key, const std::string& toml_value);
  /// Replaces positions or velocities (N x 3, agent order; checked finite by the caller).
  void set_positions(const Vec3Array& position);
  void set_velocities(const Vec3Array& velocity);

  /// Writes a checkpoint that from_checkpoint() and start.from read: the scene in force now
  /// (with live changes) and the events still to come.
  void save_checkpoint(const std::string& path) const;

  const Simulation& sim() const { return *sim_; }
  /// The scene in force at the current step (events and set() applied).
  const Scene& scene() const { return now_; }
  /// The scene as given, with its events.
  const Scene& given() const { return scene_; }
  const LiveFrames& frames() const { return *frames_; }
  LiveFrames& frames() { return *frames_; }
  /// The render settings a frame of the current state is drawn with (the scene in force;
  /// the plot's time axis as in the scene's movie).
  RenderSettings render_settings() const;

 private:
  LiveSimulation() = default;
  void apply_due_events();

  Scene scene_, now_;
  std::vector<std::int64_t> event_steps_;
  std::size_t applied_ = 0;
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<LiveFrames> frames_;
  std::int64_t chunk_ = 1;  // steps per unlocked stretch, grown to about 20 ms
};

}  // namespace floc::python
