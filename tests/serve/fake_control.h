#pragma once
// A LiveControl without simulation or GL: changes are validated on a real scene exactly as
// the live session does (apply_changes), the rest is recorded. For the API tests and the
// HTTP fuzz target.

#include <string>
#include <utility>
#include <vector>

#include "scene/scene.h"
#include "serve/live_control.h"

namespace floc::test {

class FakeControl : public LiveControl {
 public:
  explicit FakeControl(Scene scene = parse_scene("", "live.toml")) : scene_(std::move(scene)) {}
  std::uint64_t set(const std::vector<std::pair<std::string, std::string>>& changes) override {
    std::vector<std::pair<std::string, std::string>> scene_changes;
    for (const auto& c : changes)
      if (c.first != "run.speed") scene_changes.push_back(c);
    if (!scene_changes.empty())
      scene_ = apply_changes(scene_, scene_changes, "POST /api/set", false);
    return ++seq_;
  }
  void pause() override { paused_ = true; }
  void resume() override { paused_ = false; }
  std::uint64_t step(std::int64_t steps) override {
    stepped_ += steps;
    return ++seq_;
  }
  std::string state_json() const override {
    return "{\"paused\": " + std::string(paused_ ? "true" : "false") +
           ", \"noise\": " + shortest_float_text(scene_.sim.model.noise) + "}";
  }
  std::string scene_toml() const override { return resolved_toml(scene_); }
  std::string frame_png() const override { return "\x89PNG"; }
  std::string record_start() override {
    if (recording_) throw ConflictError("a recording is running already");
    recording_ = true;
    return "live-1.mp4";
  }
  std::string record_stop() override {
    if (!recording_) throw ConflictError("no recording is running");
    recording_ = false;
    return "live-1.mp4";
  }
  std::vector<std::string> recordings() const override { return {}; }
  std::string recording_path(const std::string&) const override { return {}; }
  LiveFrame wait_frame(std::uint64_t, int) const override { return {}; }

  const Scene& scene() const { return scene_; }
  bool paused() const { return paused_; }
  std::int64_t stepped() const { return stepped_; }

 private:
  Scene scene_;
  std::uint64_t seq_ = 0;
  bool paused_ = false, recording_ = false;
  std::int64_t stepped_ = 0;
};

}  // namespace floc::test
