#pragma once
// A LiveControl without simulation or GL: changes are validated on a real scene exactly as
// the live session does (apply_changes), the rest is recorded. For the API tests, the
// socket tests (which may call it from several threads: every call takes the mutex) and the
// HTTP fuzz target.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "scene/scene.h"
#include "serve/live_control.h"

namespace floc::test {

class FakeControl : public LiveControl {
 public:
  explicit FakeControl(Scene scene = parse_scene("", "live.toml"))
      : start_(scene), scene_(std::move(scene)) {}
  std::uint64_t set(const std::vector<std::pair<std::string, std::string>>& changes) override {
    std::lock_guard lock(m_);
    refuse_if_unavailable();
    std::vector<std::pair<std::string, std::string>> scene_changes;
    for (const auto& c : changes)
      if (c.first != "run.speed") scene_changes.push_back(c);
    if (!scene_changes.empty())
      scene_ = apply_changes(scene_, scene_changes, "POST /api/set", false);
    return ++seq_;
  }
  void pause() override {
    std::lock_guard lock(m_);
    refuse_if_unavailable();
    paused_ = true;
  }
  void resume() override {
    std::lock_guard lock(m_);
    refuse_if_unavailable();
    paused_ = false;
  }
  std::uint64_t step(std::int64_t steps) override {
    std::lock_guard lock(m_);
    refuse_if_unavailable();
    stepped_ += steps;
    return ++seq_;
  }
  std::uint64_t restart() override {
    std::lock_guard lock(m_);
    scene_ = start_;
    unavailable_.clear();
    ++restarts_;
    return ++seq_;
  }
  std::string state_json() const override {
    std::lock_guard lock(m_);
    return "{\"paused\": " + std::string(paused_ ? "true" : "false") +
           ", \"noise\": " + shortest_float_text(scene_.sim.model.noise) + "}";
  }
  std::string scene_toml() const override {
    std::lock_guard lock(m_);
    return resolved_toml(scene_);
  }
  std::string frame_png() const override { return "\x89PNG"; }
  std::string record_start() override {
    std::lock_guard lock(m_);
    refuse_if_unavailable();
    if (recording_) throw ConflictError("a recording is running already");
    recording_ = true;
    return "live-1.mp4";
  }
  std::string record_stop() override {
    std::lock_guard lock(m_);
    if (!recording_) throw ConflictError("no recording is running");
    recording_ = false;
    return "live-1.mp4";
  }
  std::vector<std::string> recordings() const override {
    std::lock_guard lock(m_);
    std::vector<std::string> names;
    for (const auto& [name, path] : recordings_) names.push_back(name);
    return names;
  }
  std::string recording_path(const std::string& name) const override {
    std::lock_guard lock(m_);
    const auto it = recordings_.find(name);
    return it == recordings_.end() ? std::string() : it->second;
  }
  /// With stream_frames(): a new frame every few milliseconds; else none.
  LiveFrame wait_frame(std::uint64_t after, int timeout_ms) const override {
    std::shared_ptr<const std::string> jpeg;
    {
      std::lock_guard lock(m_);
      jpeg = frame_;
    }
    if (!jpeg) return {};
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeout_ms, 5)));
    return {after + 1, jpeg, "{\"frame\": " + std::to_string(after + 1) + "}"};
  }

  /// From now on set, pause, resume, step and record_start throw UnavailableError(why), as a
  /// failed session does, until restart().
  void make_unavailable(const std::string& why) {
    std::lock_guard lock(m_);
    unavailable_ = why;
  }
  /// wait_frame() returns a new frame of `jpeg_bytes` bytes every few milliseconds.
  void stream_frames(std::size_t jpeg_bytes) {
    std::lock_guard lock(m_);
    frame_ = std::make_shared<const std::string>(jpeg_bytes, '\xff');
  }
  /// A finished recording `name` whose file is `path`.
  void add_recording(const std::string& name, const std::string& path) {
    std::lock_guard lock(m_);
    recordings_[name] = path;
  }

  const Scene& scene() const { return scene_; }
  bool paused() const { return paused_; }
  std::int64_t stepped() const { return stepped_; }
  int restarts() const { return restarts_; }

 private:
  void refuse_if_unavailable() const {
    if (!unavailable_.empty()) throw UnavailableError(unavailable_);
  }

  mutable std::mutex m_;
  const Scene start_;
  Scene scene_;
  std::uint64_t seq_ = 0;
  bool paused_ = false, recording_ = false;
  std::int64_t stepped_ = 0;
  int restarts_ = 0;
  std::string unavailable_;
  std::shared_ptr<const std::string> frame_;
  std::map<std::string, std::string> recordings_;
};

}  // namespace floc::test
