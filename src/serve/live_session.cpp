#include "serve/live_session.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <future>
#include <regex>

#include <nlohmann/json.hpp>

#include "pipeline/live_frames.h"
#include "pipeline/output.h"
#include "pipeline/recorder.h"
#include "pipeline/step_schedule.h"
#include "record/jpeg_encoder.h"
#include "record/png_writer.h"
#include "render/egl_context.h"
#include "render/renderer.h"
#include "sim/observables.h"
#include "sim/params.h"
#include "sim/simulation.h"

namespace floc {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kMaxFps = 30;         // frames per second at most (viewers see up to this)
constexpr double kStepBudget = 0.030;  // wall seconds of stepping per frame at most
// The plot's log-spaced E(t) points are scheduled this far (simulated seconds).
constexpr double kMaxRunSpeed = 1e6;
constexpr double kDefaultRunSpeed = 10;  // simulated seconds per wall second at the start

struct Command {
  enum Kind { kSet, kPause, kResume, kStep, kRecordStart, kRecordStop, kRestart } kind;
  std::vector<std::pair<std::string, std::string>> changes;
  std::int64_t steps = 0;
  std::uint64_t seq = 0;
  std::string name;  // recordings
};

bool restarts(const std::string& key) {
  return key == "model.agents" || key == "model.box";
}

// The next recording's name in `dir`: live-N.mp4 with N above every live-N.mp4 there (so
// recordings of earlier sessions in the same directory stay), created empty at once with
// O_EXCL, so that no file is ever overwritten, not even one made a moment ago by another
// floc serve. The movie is renamed onto it when it is finished.
std::string reserve_recording(const std::string& dir) {
  std::filesystem::create_directories(dir);
  static const std::regex kName(R"(live-([0-9]{1,9})\.mp4)");
  long next = 1;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (std::regex_match(name, m, kName)) next = std::max(next, std::stol(m[1].str()) + 1);
  }
  for (;; ++next) {
    const std::string name = "live-" + std::to_string(next) + ".mp4";
    const std::string path = dir + "/" + name;
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      return name;
    }
    if (errno != EEXIST)
      throw std::runtime_error("cannot create the recording " + path + ": " + std::strerror(errno));
  }
}

// A recording: the ordinary recorder (its own render thread and EGL context, the movie
// written as `floc render` writes it), fed with frames on a fixed grid of steps from its
// start: every `every` steps, a multiple of the trail's sample spacing. Its frames are those
// `floc render` makes of the replay scene written beside the movie (live-N.toml).
struct Recording {
  std::string name;  // live-N.mp4
  Scene scene;       // the session's scene at the start, writing only the movie
  std::unique_ptr<Recorder> recorder;
  EfficiencyHistory history;           // the plot's curve as the replay's frame maker keeps it
  std::int64_t every = 1;              // steps between frames
  std::int64_t next = 0;               // the step of the next frame
  std::int64_t first = -1, last = -1;  // the steps of the first and the last frame
  bool due = false;  // a frame of the current step waits for the commands of that step
};

// The replay scene of a finished recording: the session's start and events, run to the
// last frame, with the recording's frames.
std::string replay_toml(Scene scene, const std::vector<SceneEvent>& events, const Recording& r,
                        int frames) {
  const double dt = scene.sim.integrator.dt;
  scene.events = events;
  scene.run.duration = static_cast<double>(r.last) * dt;
  scene.frames.start = static_cast<double>(r.first) * dt;
  scene.frames.end = scene.run.duration;
  scene.frames.count = frames;
  scene.frames.spacing = FrameSpacing::kLinear;
  scene.output = r.scene.output;
  return "# floc serve recording " + r.name + ": floc render this file to make the same frames\n" +
         resolved_toml(scene);
}

}  // namespace

struct LiveSession::Impl {
  std::string device, record_dir;

  // Guarded by m.
  mutable std::mutex m;
  mutable std::condition_variable frame_cv;
  Scene validated;  // the scene with every accepted change (new changes are checked on it)
  double validated_speed = kDefaultRunSpeed;
  std::deque<Command> commands;
  std::uint64_t next_seq = 1;
  Scene base;                      // the scene the session (or its last new start) began with
  std::vector<SceneEvent> events;  // applied changes, at the time they took effect
  std::int64_t step_now = 0;
  double dt = 1e-3, time_now = 0, efficiency_now = 0, fps = 0, achieved_speed = 0;
  double run_speed = kDefaultRunSpeed;
  bool paused = false;
  std::string fingerprint;
  Scene applied;  // the scene as the session thread runs it
  LiveFrame latest;
  std::vector<std::uint8_t> latest_rgba;
  int latest_w = 0, latest_h = 0;
  std::string recording;  // the file being recorded, "" for none
  std::vector<std::string> finished;
  std::string recording_note;      // why the last recording ended on its own ("" if it did not)
  std::int64_t steps_pending = 0;  // steps of /api/step not taken yet
  std::uint64_t done_seq = 0;      // the last command the session thread has applied
  bool failed = false;             // the session thread stopped stepping: only restart is taken
  std::string failure;             // why, one line
  std::string gl;
  Scene start;  // the scene as given: what restart() starts again from (set once)
  const LiveLimits limits;

  std::thread thread;
  std::atomic<bool> stop{false};
  std::promise<void> ready;

  Impl(const Scene& s, const LiveLimits& l) : validated(s), base(s), applied(s), limits(l) {
    validated.events.clear();
    base.events.clear();
    applied.events.clear();
    dt = s.sim.integrator.dt;
  }

  void run();
  // Throws UnavailableError when no change may be queued now (m held).
  void check_accepting(bool restarting) const;
};

void LiveSession::Impl::check_accepting(bool restarting) const {
  if (failed && !restarting)
    throw UnavailableError("the session failed: " + failure +
                           " (allowed now: POST /api/restart, which starts again from the scene)");
  if (commands.size() >= limits.max_queued_commands)
    throw UnavailableError("the session is busy: " + std::to_string(commands.size()) +
                           " changes wait to be applied (allowed: at most " +
                           std::to_string(limits.max_queued_commands) + " waiting; try again)");
}

LiveSession::LiveSession(const Scene& scene, std::string egl_device, std::string record_dir,
                         const LiveLimits& limits)
    : impl_(std::make_unique<Impl>(scene, limits)) {
  impl_->device = std::move(egl_device);
  impl_->record_dir = std::move(record_dir);
  if (impl_->validated.render.overlay.plot_t_max <= 0)
    impl_->validated.render.overlay.plot_t_max = scene.run.duration;
  impl_->applied = impl_->validated;
  impl_->base = impl_->validated;
  impl_->start = impl_->validated;
}

LiveSession::~LiveSession() {
  stop();
}

void LiveSession::start() {
  std::future<void> ready = impl_->ready.get_future();
  impl_->thread = std::thread([this] { impl_->run(); });
  try {
    ready.get();
  } catch (...) {
    impl_->thread.join();
    throw;
  }
}

void LiveSession::stop() {
  impl_->stop = true;
  impl_->frame_cv.notify_all();  // record_stop() and wait_frame() end their waits
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::string LiveSession::gl_description() const {
  std::lock_guard lock(impl_->m);
  return impl_->gl;
}

void LiveSession::Impl::run() {
  std::optional<EglContext> context;
  std::optional<Renderer> renderer;
  std::unique_ptr<Simulation> sim;
  std::optional<JpegEncoder> jpeg;
  Scene now;
  {
    std::lock_guard lock(m);
    now = applied;
  }
  auto new_simulation = [&] {
    sim = std::make_unique<Simulation>(now.sim);
    sim->equilibrate([&](double) { return !stop.load(); });
  };
  try {
    context.emplace(device);
    const int samples = now.frames.msaa > 0 ? now.frames.msaa : context->software() ? 1 : 4;
    renderer.emplace(*context, now.render.width, now.render.height, samples);
    jpeg.emplace();
    new_simulation();
    std::lock_guard lock(m);
    gl = context->renderer() + " (" + context->platform() + ")";
  } catch (...) {
    ready.set_exception(std::current_exception());
    return;
  }
  ready.set_value();

  RenderSettings settings = now.render;
  settings.samples = renderer->samples();
  std::unique_ptr<Recording> rec;  // the recording that runs, if any
  // The plot's time axis at the start, against which a recording's curve is thinned.
  double plot_axis = now.render.overlay.plot_t_max;
  // The frames are made as every command makes them (LiveFrames, FrameBuilder): the trail
  // from states kept on the trail's sample grid, the plot's curve from E at log-spaced steps.
  LiveFrames view(now);
  // Steps asked for by /api/step and not taken yet: they carry over from frame to frame
  // (each frame steps for at most kStepBudget) until all are taken. step_seq: the sequence
  // number of the oldest step request not done; frames show at most the number before it.
  std::int64_t pending_steps = 0;
  std::uint64_t step_seq = 0;
  double carry = 0;             // fractional steps of run speed not taken yet
  std::uint64_t shown_seq = 0;  // the last command applied
  std::uint64_t frame_id = 0;
  bool is_paused = false, dirty = true, failed_now = false;
  double speed = kDefaultRunSpeed;
  auto last = Clock::now();
  double fps_estimate = 0;
  std::vector<std::uint8_t> rgba;

  // What the trail and the plot take of the state just reached.
  auto observe_state = [&] {
    if (view.observe(*sim) && rec) rec->history.log(sim->time(), sim->efficiency().value);
    if (rec && sim->step() == rec->next) {
      rec->due = true;
      rec->next += rec->every;
    }
  };
  // The frame of the state reached, made as every command makes it.
  auto make_frame = [&](const EfficiencyHistory& curve) {
    return view.frame(*sim, curve, now.render);
  };
  // A new simulation's frames: no trail or curve yet, the log steps from its start.
  auto new_frames = [&] {
    view.reset(now);
    observe_state();
  };
  new_frames();
  auto record_event = [&](const std::vector<std::pair<std::string, std::string>>& changes) {
    const double t = static_cast<double>(sim->step()) * now.sim.integrator.dt;
    std::lock_guard lock(m);
    if (events.empty() || events.back().time != t) events.push_back({t, {}});
    auto& set = events.back().set;
    for (const auto& c : changes) {
      auto it =
          std::find_if(set.begin(), set.end(), [&](const auto& e) { return e.first == c.first; });
      if (it != set.end())
        it->second = c.second;
      else
        set.push_back(c);
    }
    std::sort(set.begin(), set.end());
  };
  // The recording's frame of the current step, once the commands of this step are applied
  // (as the replay's events take effect at their step); then the caps.
  std::function<void()> record_frame;
  // Ends the recording that runs: the movie so far, finished and listed with its replay scene
  // beside it; `note` says why. A movie that cannot be finished (no frames yet, a full disk)
  // goes, its name with it.
  auto end_recording = [&](const std::string& note) {
    if (!rec) return;
    if (rec->due) record_frame();
    std::unique_ptr<Recording> r = std::move(rec);
    const std::string movie = record_dir + "/" + r->name;
    std::string outcome;
    try {
      const int frames = r->recorder->frames_in();
      r->recorder->finish(JobEnd::kComplete);
      if (frames == 0) throw std::runtime_error("no frame was recorded (the run was paused)");
      std::string replay;
      {
        std::lock_guard lock(m);
        replay = replay_toml(base, events, *r, frames);
      }
      write_file_atomic(movie.substr(0, movie.size() - 4) + ".toml", replay);
      outcome = note;
      std::lock_guard lock(m);
      finished.push_back(r->name);
    } catch (const std::exception& ex) {  // the session goes on without it
      outcome = std::string("failed: ") + ex.what();
      r.reset();  // (an unfinished movie's .part goes with its encoder)
      std::error_code ignored;
      std::filesystem::remove(movie, ignored);
    }
    if (!outcome.empty())
      std::fprintf(stderr, "floc serve: %s %s\n", r ? r->name.c_str() : movie.c_str(),
                   outcome.c_str());
    const std::string name = std::filesystem::path(movie).filename().string();
    std::lock_guard lock(m);
    if (!outcome.empty()) recording_note = name + " " + outcome;
    if (recording == name) recording.clear();  // (record_stop() may have named the next)
  };
  // A new start from `now`: a new simulation, no trail or history, no events, and the steps
  // asked for on the old start are void. A recording ends there (its replay is one start).
  auto new_start = [&] {
    end_recording("ended at the new start (a replay scene holds one start)");
    new_simulation();
    new_frames();
    pending_steps = 0;
    step_seq = 0;
    const int keep_samples = settings.samples;
    settings = now.render;
    settings.samples = keep_samples;
    plot_axis = now.render.overlay.plot_t_max;
    std::lock_guard lock(m);
    base = now;
    events.clear();
  };
  record_frame = [&] {
    rec->due = false;
    rec->history.add_frame(sim->time(), sim->efficiency().value, plot_axis);
    rec->recorder->consume(make_frame(rec->history), now.render);
    if (rec->first < 0) rec->first = sim->step();
    rec->last = sim->step();
    if (rec->recorder->failed()) {  // e.g. the disk is full: finishing says why
      end_recording("");
      return;
    }
    // The caps: the movie's length, the file's size so far.
    const double minutes =
        rec->recorder->frames_in() / static_cast<double>(rec->scene.frames.fps) / 60;
    std::error_code size_error;
    const auto size =
        std::filesystem::file_size(record_dir + "/" + rec->name + ".part", size_error);
    const double mib = size_error ? 0 : static_cast<double>(size) / (1 << 20);
    if (minutes >= limits.max_recording_minutes)
      end_recording("ended at the cap of " + shortest_float_text(limits.max_recording_minutes) +
                    " minutes (--max-recording-minutes)");
    else if (mib >= limits.max_recording_mb)
      end_recording("ended at the cap of " + shortest_float_text(limits.max_recording_mb) +
                    " MiB (--max-recording-mb)");
  };
  // The session stops stepping (the state is non-finite, or drawing failed): it says why in
  // state_json(), finishes its recording and takes only a restart from now on.
  auto fail = [&](const std::string& why) {
    failed_now = true;
    end_recording("was finished when the session failed");
    std::fprintf(stderr,
                 "floc serve: the session failed: %s (POST /api/restart, or restart on the page, "
                 "starts again from the scene)\n",
                 why.c_str());
    {
      std::lock_guard lock(m);
      failed = true;
      failure = why;
      steps_pending = 0;
    }
    pending_steps = 0;
    step_seq = 0;
    frame_cv.notify_all();
  };

  auto apply = [&](Command& c) {
    switch (c.kind) {
      case Command::kSet: {
        std::vector<std::pair<std::string, std::string>> scene_changes;
        bool restart = false;
        for (const auto& kv : c.changes) {
          if (kv.first == "run.speed")
            speed = std::stod(kv.second);
          else
            scene_changes.push_back(kv);
          restart = restart || restarts(kv.first);
        }
        if (!scene_changes.empty()) {
          const ModelParams before = now.sim.model;
          now = apply_changes(now, scene_changes, "POST /api/set", false);
          if (restart) {
            new_start();
          } else {
            const ModelParams& after = now.sim.model;
            if (after.noise != before.noise || after.delay != before.delay ||
                after.speed != before.speed || after.cutoff != before.cutoff ||
                after.repulsion != before.repulsion)
              sim->set_model(after);
            record_event(scene_changes);
          }
          const int keep_samples = settings.samples;
          settings = now.render;
          settings.samples = keep_samples;
          view.set_trail(now);
        }
        break;
      }
      case Command::kPause:
        is_paused = true;
        break;
      case Command::kResume:
        is_paused = false;
        carry = 0;
        break;
      case Command::kStep:
        if (pending_steps == 0) step_seq = c.seq;
        pending_steps +=
            c.steps > 0
                ? c.steps
                : std::max<std::int64_t>(1, std::llround(speed / kMaxFps / now.sim.integrator.dt));
        break;
      case Command::kRestart:
        now = start;
        speed = kDefaultRunSpeed;
        is_paused = false;
        carry = 0;
        failed_now = false;
        {
          std::lock_guard lock(m);
          failed = false;
          failure.clear();
        }
        new_start();
        break;
      case Command::kRecordStart: {
        end_recording("");  // (none runs: record_start() refuses a second)
        try {
          auto r = std::make_unique<Recording>();
          r->name = c.name;
          r->scene = now;
          r->scene.output.movie = c.name;
          r->scene.output.png = r->scene.output.still = false;
          // Frames on the trail's sample grid (where a frame is the one `floc render` draws),
          // as many per simulated second as the run speed at the start gives at frames.fps.
          const std::int64_t grid = view.trail().every();
          const double per_frame = speed / r->scene.frames.fps / now.sim.integrator.dt;
          r->every =
              grid * std::max<std::int64_t>(1, std::llround(per_frame / static_cast<double>(grid)));
          r->next = (sim->step() + grid - 1) / grid * grid;
          r->history = view.history();
          r->recorder = std::make_unique<Recorder>(r->scene, device, true);
          r->recorder->open(record_dir);
          rec = std::move(r);
          if (sim->step() == rec->next) {
            rec->due = true;
            rec->next += rec->every;
          }
        } catch (const std::exception& ex) {
          std::fprintf(stderr, "floc serve: cannot record: %s\n", ex.what());
          std::error_code ignored;  // the reserved name, still empty, goes
          std::filesystem::remove(record_dir + "/" + c.name, ignored);
          std::lock_guard lock(m);
          if (recording == c.name) recording.clear();
          recording_note = c.name + " could not start: " + ex.what();
        }
        break;
      }
      case Command::kRecordStop:
        end_recording("");
        break;
    }
    shown_seq = std::max(shown_seq, c.seq);
    dirty = true;
  };

  while (!stop) {
    const auto frame_start = Clock::now();
    // Controls, in the order they came.
    std::deque<Command> todo;
    {
      std::lock_guard lock(m);
      todo.swap(commands);
    }
    for (Command& c : todo) {
      // Changes accepted before the session failed are void: only a restart is taken.
      if (failed_now && c.kind != Command::kRestart) {
        if (c.kind == Command::kRecordStart) {  // its reserved name, still empty, goes
          std::error_code ignored;
          std::filesystem::remove(record_dir + "/" + c.name, ignored);
          std::lock_guard lock(m);
          if (recording == c.name) recording.clear();
        }
        shown_seq = std::max(shown_seq, c.seq);
        continue;
      }
      try {
        apply(c);
      } catch (const std::exception& ex) {
        fail(ex.what());
      }
    }
    if (!todo.empty()) {  // record_stop() waits for this
      {
        std::lock_guard lock(m);
        done_seq = shown_seq;
      }
      frame_cv.notify_all();
    }
    try {
      if (failed_now) {  // nothing to step or draw until a restart
        std::this_thread::sleep_for(std::chrono::milliseconds(15));
        continue;
      }

      // Steps: run speed x wall time and the steps asked for, within the step budget of a
      // frame; what is left of the steps asked for carries over to the next frames.
      const auto t_now = Clock::now();
      const double wall = std::min(0.1, std::chrono::duration<double>(t_now - last).count());
      last = t_now;
      std::int64_t want = pending_steps;
      const std::int64_t every = view.trail().every();
      if (!is_paused) {
        carry += speed * wall / now.sim.integrator.dt;
        // With a sample spacing or more to take, the frame lands on the trail's sample grid,
        // where it is the frame `floc snapshot` draws at that step; the rest carries over.
        const std::int64_t from = sim->step() + want;
        auto free = static_cast<std::int64_t>(carry);
        if (free >= every) free = (from + free) / every * every - from;
        want += free;
        carry -= static_cast<double>(free);
      }
      const std::int64_t first = sim->step();
      while (want > 0) {
        if (rec && rec->due) record_frame();
        const std::int64_t step = sim->step();
        std::int64_t k = std::min(want, view.next_due(step) - step);
        if (rec) k = std::min(k, rec->next - step);
        const StepStatus st = sim->advance(k);
        if (!st.ok) throw std::runtime_error(st.message());
        want -= k;
        pending_steps -= std::min(pending_steps, k);  // the steps asked for go first
        observe_state();
        if (std::chrono::duration<double>(Clock::now() - t_now).count() > kStepBudget) {
          carry = 0;  // the machine cannot keep up: the run speed falls behind
          break;
        }
      }
      if (pending_steps == 0) step_seq = 0;
      const bool stepped = sim->step() != first;
      if (!stepped && !dirty && is_paused) {
        std::this_thread::sleep_for(std::chrono::milliseconds(15));
        continue;
      }
      dirty = false;

      // The viewers' frame, made as every command makes it.
      const AgentState& st = sim->state();
      const Efficiency e = sim->efficiency();
      const FrameData frame = make_frame(view.history());
      renderer->render(frame, settings, frame.time);
      int w = 0, h = 0;
      renderer->read_pixels(rgba, &w, &h);
      auto bytes = std::make_shared<const std::string>(jpeg->encode(rgba.data(), w, h));
      const double seconds = std::chrono::duration<double>(Clock::now() - frame_start).count();
      const double interval = std::max(seconds, 1.0 / kMaxFps);
      fps_estimate = fps_estimate == 0 ? 1 / interval : 0.9 * fps_estimate + 0.1 / interval;
      // A frame shows every command applied, except a step request whose steps are not all
      // taken yet (and what came after it).
      const std::uint64_t seq = step_seq != 0 ? std::min(shown_seq, step_seq - 1) : shown_seq;
      {
        std::lock_guard lock(m);
        ++frame_id;
        latest.id = frame_id;
        latest.jpeg = std::move(bytes);
        nlohmann::json meta{{"frame", frame_id},
                            {"t", frame.time},
                            {"E", e.value},
                            {"seq", seq},
                            {"step", sim->step()}};
        latest.meta = meta.dump();
        latest_rgba = rgba;
        latest_w = w;
        latest_h = h;
        step_now = sim->step();
        time_now = frame.time;
        efficiency_now = e.value;
        fps = fps_estimate;
        run_speed = speed;
        paused = is_paused;
        steps_pending = pending_steps;
        applied = now;
        fingerprint = fingerprint_text(st);
        dt = now.sim.integrator.dt;
      }
      frame_cv.notify_all();
      const auto next = frame_start + std::chrono::duration<double>(1.0 / kMaxFps);
      std::this_thread::sleep_until(next);
    } catch (const std::exception& ex) {
      fail(ex.what());
    }
  }
  end_recording("");
  {  // recordings asked for that never started: their reserved names go
    std::lock_guard lock(m);
    for (const Command& c : commands) {
      std::error_code ignored;
      if (c.kind == Command::kRecordStart)
        std::filesystem::remove(record_dir + "/" + c.name, ignored);
    }
  }
}

std::uint64_t LiveSession::set(const std::vector<std::pair<std::string, std::string>>& changes) {
  Impl& d = *impl_;
  std::lock_guard lock(d.m);
  d.check_accepting(false);
  std::vector<std::pair<std::string, std::string>> scene_changes;
  double speed = d.validated_speed;
  for (const auto& [key, value] : changes) {
    if (key == "run.speed") {
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !std::isfinite(v) || v <= 0 || v > kMaxRunSpeed)
        throw SceneError("POST /api/set run.speed=" + value + ": run.speed = " + value +
                         " is out of range (allowed: 0 < run.speed <= 1e6 simulated seconds per "
                         "second)");
      speed = v;
      continue;
    }
    if (!is_live_key(key) && !restarts(key) && key != "camera.preset") {
      Scene probe = apply_changes(d.validated, {{key, value}}, "POST /api/set", false);
      (void)probe;  // a valid value of a key that cannot change live
      throw SceneError("POST /api/set " + key + "=" + value + ": " + key +
                       " cannot change in a live session (allowed: the live keys, model.agents, "
                       "model.box, run.speed)");
    }
    scene_changes.emplace_back(key, value);
  }
  if (!scene_changes.empty()) {
    Scene next = apply_changes(d.validated, scene_changes, "POST /api/set", false);
    check_fits_in_memory(next, true);
    check_color_columns(next, nullptr, "");
    d.validated = std::move(next);
  }
  d.validated_speed = speed;
  Command c{Command::kSet, changes, 0, d.next_seq++, {}};
  d.commands.push_back(c);
  return c.seq;
}

void LiveSession::pause() {
  std::lock_guard lock(impl_->m);
  impl_->check_accepting(false);
  impl_->commands.push_back({Command::kPause, {}, 0, impl_->next_seq++, {}});
}

void LiveSession::resume() {
  std::lock_guard lock(impl_->m);
  impl_->check_accepting(false);
  impl_->commands.push_back({Command::kResume, {}, 0, impl_->next_seq++, {}});
}

std::uint64_t LiveSession::step(std::int64_t steps) {
  std::lock_guard lock(impl_->m);
  impl_->check_accepting(false);
  const std::uint64_t seq = impl_->next_seq++;
  impl_->commands.push_back({Command::kStep, {}, steps, seq, {}});
  return seq;
}

std::uint64_t LiveSession::restart() {
  Impl& d = *impl_;
  std::lock_guard lock(d.m);
  d.check_accepting(true);
  // Later changes are checked against the scene the restart starts from.
  d.validated = d.start;
  d.validated_speed = kDefaultRunSpeed;
  d.failed = false;  // taken from here on; the session thread restarts before what follows
  d.failure.clear();
  const std::uint64_t seq = d.next_seq++;
  d.commands.push_back({Command::kRestart, {}, 0, seq, {}});
  return seq;
}

std::string LiveSession::state_json() const {
  const Impl& d = *impl_;
  std::lock_guard lock(d.m);
  nlohmann::ordered_json j;
  j["t"] = d.time_now;
  j["step"] = d.step_now;
  j["E"] = d.efficiency_now;
  j["N"] = d.applied.sim.model.agents;
  j["paused"] = d.paused;
  j["frames_per_second"] = std::round(d.fps * 10) / 10;
  j["frame"] = d.latest.id;
  j["run_speed"] = d.run_speed;
  j["recording"] = d.recording;
  j["recordings"] = d.finished;
  j["recording_note"] = d.recording_note;
  j["steps_pending"] = d.steps_pending;
  j["failed"] = d.failed;
  j["failure"] = d.failure;
  j["state_fingerprint"] = d.fingerprint;
  j["events"] = d.events.size();
  const nlohmann::json resolved = nlohmann::json::parse(resolved_json(d.applied));
  nlohmann::ordered_json live = nlohmann::ordered_json::object();
  for (const std::string& key : live_key_names()) {
    const std::string section = key.substr(0, key.find('.')), name = key.substr(key.find('.') + 1);
    if (resolved.contains(section) && resolved[section].contains(name))
      live[key] = resolved[section][name];
  }
  live["model.agents"] = d.applied.sim.model.agents;
  live["model.box"] = d.applied.sim.model.box;
  j["keys"] = live;
  nlohmann::ordered_json allowed = nlohmann::ordered_json::object();
  for (const auto& [key, value] : live.items()) allowed[key] = key_allowed(key);
  allowed["run.speed"] = "0 < run.speed <= 1e6 simulated seconds per second";
  j["allowed"] = allowed;
  j["parameters"] = resolved_toml(d.applied);
  return j.dump();
}

std::string LiveSession::scene_toml() const {
  const Impl& d = *impl_;
  std::lock_guard lock(d.m);
  Scene s = d.base;
  s.events = d.events;
  // The run up to the current step, as the session ran it.
  s.run.duration = std::max(static_cast<double>(d.step_now) * d.dt, d.dt);
  s.frames.end = 0;
  return "# floc serve session, replayable: floc run / floc render this file\n" + resolved_toml(s);
}

std::string LiveSession::frame_png() const {
  std::vector<std::uint8_t> rgba;
  int w = 0, h = 0;
  {
    std::lock_guard lock(impl_->m);
    rgba = impl_->latest_rgba;
    w = impl_->latest_w;
    h = impl_->latest_h;
  }
  if (rgba.empty()) return {};
  return encode_png(w, h, rgba.data(), false);  // in memory: no file anywhere
}

std::string LiveSession::record_start() {
  Impl& d = *impl_;
  std::lock_guard lock(d.m);
  d.check_accepting(false);
  for (const Command& c : d.commands)
    if (c.kind == Command::kRecordStart)
      throw ConflictError(
          "a recording is starting already (allowed: POST /api/record/stop once it runs)");
  if (!d.recording.empty())
    throw ConflictError("a recording is running already: " + d.recording +
                        " (allowed: POST /api/record/stop first)");
  const std::string name = reserve_recording(d.record_dir);
  d.commands.push_back({Command::kRecordStart, {}, 0, d.next_seq++, name});
  d.recording = name;
  d.recording_note.clear();
  return name;
}

std::string LiveSession::record_stop() {
  Impl& d = *impl_;
  std::unique_lock lock(d.m);
  if (d.failed) d.check_accepting(false);  // at once: the failure has finished the recording
  if (d.recording.empty())
    throw ConflictError("no recording is running (allowed: POST /api/record/start first)");
  d.check_accepting(false);
  const std::string name = d.recording;
  const std::uint64_t seq = d.next_seq++;
  d.commands.push_back({Command::kRecordStop, {}, 0, seq, name});
  d.recording.clear();
  // The movie is listed once the session thread has finished it (or failed meanwhile, which
  // finishes it too).
  d.frame_cv.wait_for(lock, std::chrono::seconds(20),
                      [&] { return d.done_seq >= seq || d.failed || d.stop.load(); });
  return name;
}

std::vector<std::string> LiveSession::recordings() const {
  std::lock_guard lock(impl_->m);
  return impl_->finished;
}

std::string LiveSession::recording_path(const std::string& name) const {
  std::lock_guard lock(impl_->m);
  for (const std::string& f : impl_->finished)
    if (f == name) return impl_->record_dir + "/" + f;
  return {};
}

LiveFrame LiveSession::wait_frame(std::uint64_t after, int timeout_ms) const {
  std::unique_lock lock(impl_->m);
  impl_->frame_cv.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                           [&] { return impl_->latest.id > after || impl_->stop.load(); });
  return impl_->latest;
}

}  // namespace floc
