// The pipeline in process: schedules, the timeline, the job's lifecycle with a fake source and
// fake sinks and parts, a live source's steps, and the frames the frame sink hands on.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/frame_builder.h"
#include "pipeline/frame_sink.h"
#include "pipeline/live_frames.h"
#include "pipeline/live_source.h"
#include "pipeline/pipeline.h"
#include "pipeline/rolling_trail.h"
#include "pipeline/scene_timeline.h"
#include "pipeline/step_schedule.h"
#include "test_scratch.h"

namespace floc {
namespace {

std::string test_read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(StepSchedule, SortsDropsRepeatsAndPassesStepsOnce) {
  StepSchedule s({30, 10, 20, 10});
  EXPECT_EQ(s.steps(), (std::vector<std::int64_t>{10, 20, 30}));
  EXPECT_EQ(s.next(0), 10);
  EXPECT_EQ(s.next(11), 20);
  EXPECT_FALSE(s.take(5));    // not scheduled
  EXPECT_TRUE(s.take(10));    // scheduled: passed
  EXPECT_EQ(s.next(10), 20);  // a passed step is not asked for again
  EXPECT_FALSE(s.take(25));   // 20 was never shown: passed all the same
  EXPECT_EQ(s.cursor(), 2u);
  EXPECT_EQ(s.next(0), 30);
  EXPECT_TRUE(s.take(30));
  EXPECT_EQ(s.next(0), kNoStep);
  EXPECT_TRUE(s.set_cursor(1));
  EXPECT_EQ(s.next(0), 20);
  EXPECT_FALSE(s.set_cursor(4));
  EXPECT_EQ(StepSchedule().next(0), kNoStep);
}

Scene scene_with_events() {
  Scene scene;
  scene.file = "test.toml";
  scene.run.duration = 10;
  scene.sim.integrator.dt = 0.01;
  scene.events.push_back({2.0, {{"model.noise", "5"}}});
  scene.events.push_back({2.005, {{"render.trail", "0.5"}}});  // between steps 200 and 201
  scene.events.push_back({7.0, {{"model.noise", "9"}, {"camera.azimuth", "30"}}});
  return scene;
}

TEST(SceneTimeline, ResolvesEachEventOnceIntoTheSceneInForce) {
  const Scene scene = scene_with_events();
  const SceneTimeline t(scene, scene.sim.integrator.dt);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t.event_step(0), 200);
  EXPECT_EQ(t.event_step(1), 201);  // the first step at or after its time
  EXPECT_EQ(t.event_step(2), 700);
  EXPECT_EQ(t.applied_at_step(199), 0u);
  EXPECT_EQ(t.applied_at_step(200), 1u);
  EXPECT_EQ(t.applied_at_step(201), 2u);
  EXPECT_EQ(t.applied_at_step(1000), 3u);
  EXPECT_EQ(t.applied_at_time(2.004), 1u);
  EXPECT_EQ(t.applied_at_time(2.005), 2u);
  EXPECT_EQ(t.at_step(0).sim.model.noise, scene.sim.model.noise);
  EXPECT_EQ(t.at_step(200).sim.model.noise, 5);
  EXPECT_EQ(t.at_step(250).frames.trail, 0.5);
  EXPECT_EQ(t.at_step(250).sim.model.noise, 5);  // each on top of those before it
  EXPECT_EQ(t.at_step(700).sim.model.noise, 9);
  EXPECT_EQ(t.at_step(700).render.camera.azimuth, 30);
  EXPECT_TRUE(t.after(3).events.empty());
  EXPECT_EQ(t.next_event_step(1), 201);
  EXPECT_EQ(t.next_event_step(3), kNoStep);
}

// A source that shows the steps its sinks ask for, up to `last`, without a simulation.
class FakeSource : public Source {
 public:
  explicit FakeSource(std::int64_t last) {
    info_.live = true;
    info_.dt = 1;
    info_.end_time = static_cast<double>(last);
    info_.agents = 1;
    info_.box = 10;
    last_ = last;
    position_.x = {1};
    position_.y = {2};
    position_.z = {3};
    velocity_.x = {1};
    velocity_.y = {0};
    velocity_.z = {0};
  }
  const SourceInfo& info() const override { return info_; }
  JobEnd run(std::vector<Sink*>& sinks, const std::function<bool()>& keep_going,
             const std::function<void(double, double)>&,
             const std::function<void()>& safe_point) override {
    for (std::int64_t from = start_; from <= last_;) {
      std::int64_t want = last_;
      for (Sink* s : sinks) want = std::min(want, s->next_step(from));
      Snapshot snap{want, static_cast<double>(want), &position_, &velocity_, {}};
      for (Sink* s : sinks) s->observe(snap);
      shown.push_back(want);
      from = want + 1;
      start_ = from;
      if (!keep_going()) return want == last_ ? JobEnd::kComplete : JobEnd::kInterrupted;
      safe_point();
    }
    return JobEnd::kComplete;
  }
  bool can_checkpoint() const override { return true; }
  std::string save() const override { return std::to_string(start_); }
  void restore(const std::string& saved) override { start_ = std::stoll(saved); }
  std::string end_message() const override { return "stopped"; }
  RunFields report() const override { return {}; }
  std::string summary() const override { return "done"; }

  std::vector<std::int64_t> shown;

 private:
  SourceInfo info_;
  std::int64_t last_ = 0, start_ = 0;
  Vec3Array position_, velocity_;
};

// Records every lifecycle call, in order, in a shared log.
class LoggingPart : public JobPart {
 public:
  LoggingPart(std::string name, std::vector<std::string>& log)
      : name_(std::move(name)), log_(log) {}
  void finish(JobEnd) override { log_.push_back(name_ + ".finish"); }
  std::string name() const override { return name_; }
  std::string save() override {
    log_.push_back(name_ + ".save");
    return name_ + "-position";
  }
  void restore(const std::string& saved) override { log_.push_back(name_ + ".restore " + saved); }
  void commit() override { log_.push_back(name_ + ".commit"); }
  bool failed() const override { return fail; }
  bool fail = false;

 protected:
  std::string name_;
  std::vector<std::string>& log_;
};

class LoggingSink : public Sink {
 public:
  LoggingSink(std::string name, std::vector<std::string>& log, std::vector<std::int64_t> steps)
      : part_(std::move(name), log), log_(log), schedule_(std::move(steps)) {}
  void start(const SourceInfo&) override { log_.push_back(part_.name() + ".start"); }
  std::int64_t next_step(std::int64_t step) const override { return schedule_.next(step); }
  void observe(const Snapshot& s) override {
    if (schedule_.take(s.step)) taken.push_back(s.step);
    if (throw_at == s.step) throw std::runtime_error("observe failed at " + std::to_string(s.step));
  }
  void finish(JobEnd end) override { part_.finish(end); }
  std::string name() const override { return part_.name(); }
  std::string save() override { return part_.save(); }
  void restore(const std::string& saved) override { part_.restore(saved); }
  void commit() override { part_.commit(); }

  std::vector<std::int64_t> taken;
  std::int64_t throw_at = -1;

 private:
  LoggingPart part_;
  std::vector<std::string>& log_;
  StepSchedule schedule_;
};

struct JobFixture {
  std::vector<std::string> log;
  JobOutputs outputs;
  LoggingSink* a = nullptr;
  LoggingSink* b = nullptr;
  LoggingPart* part = nullptr;
  JobFixture() {
    // Made first, finished last: the job finishes every sink before any part.
    auto p = std::make_unique<LoggingPart>("part", log);
    part = p.get();
    outputs.parts.push_back(std::move(p));
    auto sa = std::make_unique<LoggingSink>("a", log, std::vector<std::int64_t>{0, 5, 9});
    auto sb = std::make_unique<LoggingSink>("b", log, std::vector<std::int64_t>{3, 5, 20});
    a = sa.get();
    b = sb.get();
    outputs.sinks.push_back(std::move(sa));
    outputs.sinks.push_back(std::move(sb));
  }
};

TEST(Job, ShowsTheUnionOfTheSchedulesAndFinishesSinksBeforeParts) {
  const auto dir = test::scratch_dir("pipeline");
  JobFixture f;
  FakeSource source(12);
  JobOptions options;
  options.quiet = true;
  JobCheckpoints checkpoints;
  checkpoints.path = (dir / "checkpoint.floc").string();
  checkpoints.job = "test";
  const Scene scene;
  testing::internal::CaptureStdout();
  EXPECT_EQ(run_job("test", scene, source, f.outputs, dir.string(), options, {}, checkpoints),
            kExitOk);
  testing::internal::GetCapturedStdout();
  EXPECT_EQ(source.shown, (std::vector<std::int64_t>{0, 3, 5, 9, 12}));
  EXPECT_EQ(f.a->taken, (std::vector<std::int64_t>{0, 5, 9}));
  EXPECT_EQ(f.b->taken, (std::vector<std::int64_t>{3, 5}));
  // A complete job's checkpoint holds no positions, so no save(); commit after it.
  EXPECT_EQ(f.log,
            (std::vector<std::string>{"a.start", "b.start", "a.finish", "b.finish", "part.finish",
                                      "a.commit", "b.commit", "part.commit"}));
  EXPECT_TRUE(std::filesystem::exists(dir / "run.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "checkpoint.floc"));
}

TEST(Job, ResumesEveryPartFromItsSectionAfterStart) {
  const auto dir = test::scratch_dir("pipeline");
  JobFixture f;
  FakeSource source(12);
  const std::map<std::string, std::string> saved{
      {"source", "6"}, {"sink:a", "A"}, {"sink:b", "B"}, {"sink:part", "P"}};
  JobOptions options;
  options.quiet = true;
  JobCheckpoints checkpoints;
  checkpoints.path = (dir / "checkpoint.floc").string();
  checkpoints.resume = &saved;
  const Scene scene;
  testing::internal::CaptureStdout();
  EXPECT_EQ(run_job("test", scene, source, f.outputs, dir.string(), options, {}, checkpoints),
            kExitOk);
  testing::internal::GetCapturedStdout();
  EXPECT_EQ(source.shown, (std::vector<std::int64_t>{9, 12}));  // from the saved step on
  const std::vector<std::string> first(f.log.begin(), f.log.begin() + 5);
  EXPECT_EQ(first, (std::vector<std::string>{"a.start", "b.start", "a.restore A", "b.restore B",
                                             "part.restore P"}));
}

TEST(Job, AFailingSinkStillFinishesEveryPartAndWritesRunJson) {
  const auto dir = test::scratch_dir("pipeline");
  JobFixture f;
  f.b->throw_at = 5;
  FakeSource source(12);
  JobOptions options;
  options.quiet = true;
  const Scene scene;
  EXPECT_THROW(run_job("test", scene, source, f.outputs, dir.string(), options, {}),
               std::runtime_error);
  EXPECT_EQ(source.shown, (std::vector<std::int64_t>{0, 3}));  // 5 threw while shown
  EXPECT_EQ(f.log, (std::vector<std::string>{"a.start", "b.start", "a.finish", "b.finish",
                                             "part.finish"}));  // no commit
  const std::string json = test_read(dir / "run.json");
  EXPECT_NE(json.find("\"status\": \"failed\""), std::string::npos) << json;
  EXPECT_NE(json.find("observe failed at 5"), std::string::npos) << json;
}

TEST(Job, AFailedPartStopsTheSource) {
  const auto dir = test::scratch_dir("pipeline");
  JobFixture f;
  f.part->fail = true;
  FakeSource source(12);
  JobOptions options;
  options.quiet = true;
  const Scene scene;
  testing::internal::CaptureStderr();
  run_job("test", scene, source, f.outputs, dir.string(), options, {});
  testing::internal::GetCapturedStderr();
  EXPECT_EQ(source.shown, (std::vector<std::int64_t>{0}));
}

// A live source of a real simulation shows exactly the steps its sinks ask for, the events'
// model in force from their step on.
TEST(LiveSource, ShowsTheScheduledStepsAndAppliesEventsFromTheTimeline) {
  Scene scene;
  scene.file = "test.toml";
  scene.sim.model.agents = 20;
  scene.sim.model.box = 30;
  scene.run.duration = 0.1;
  scene.sim.integrator.dt = 0.01;
  scene.events.push_back({0.05, {{"model.noise", "3"}}});
  const SceneTimeline timeline(scene, scene.sim.integrator.dt);
  Simulation sim(scene.sim);
  LiveSource source(sim, scene, timeline, true);
  std::vector<std::string> log;
  LoggingSink sink("s", log, {2, 5, 7});
  struct Noise : Sink {
    Simulation& sim;
    std::vector<std::pair<std::int64_t, double>> seen;
    explicit Noise(Simulation& s) : sim(s) {}
    void start(const SourceInfo&) override {}
    std::int64_t next_step(std::int64_t) const override { return kNoStep; }
    void observe(const Snapshot& s) override { seen.push_back({s.step, sim.config().model.noise}); }
    void finish(JobEnd) override {}
    std::string name() const override { return "noise"; }
  } noise(sim);
  std::vector<Sink*> sinks{&sink, &noise};
  sink.start(source.info());
  const JobEnd end = source.run(
      sinks, [] { return true; }, [](double, double) {}, [] {});
  EXPECT_EQ(end, JobEnd::kComplete);
  EXPECT_EQ(sink.taken, (std::vector<std::int64_t>{2, 5, 7}));
  EXPECT_EQ(noise.seen, (std::vector<std::pair<std::int64_t, double>>{
                            {2, 0}, {5, 3}, {7, 3}, {10, 3}}));  // and the last step
}

TEST(FrameBuilder, LaysTrailsOutAgentMajorAndEndsTheCurveAtTheFrame) {
  TrailSample s0{0, 0.0, {1, 2, 3, 4, 5, 6}}, s1{1, 0.5, {7, 8, 9, 10, 11, 12}};
  const std::vector<float> velocity{1, 0, 0, 0, 1, 0};
  FrameInputs in;
  in.time = 0.5;
  in.efficiency.value = 0.25;
  in.trail = {&s0, &s1};
  in.age = {0.5f, 0.0f};
  in.velocity = &velocity;
  in.parameters = {{"N", "2"}};
  EfficiencyHistory history;
  history.log(0.1, 0.5);
  history.log(0.05, 0.9);  // earlier than the last point: ignored
  const FrameData f = FrameBuilder(2, 10).build(in, history);
  EXPECT_EQ(f.agents, 2);
  EXPECT_EQ(f.samples, 2);
  EXPECT_EQ(f.box, 10);
  // Agent 0's two samples, then agent 1's.
  EXPECT_EQ(f.trail, (std::vector<float>{1, 2, 3, 7, 8, 9, 4, 5, 6, 10, 11, 12}));
  EXPECT_EQ(f.velocity, velocity);
  EXPECT_EQ(f.history_t, (std::vector<double>{0.1, 0.5}));
  EXPECT_EQ(f.history_e, (std::vector<double>{0.5, 0.25}));
  EXPECT_EQ(f.parameters.size(), 1u);
}

// A state sampled twice in a row (a trail of 0 s: every sample is "now"; samples closer than
// the states kept) is laid out once: a copy draws nothing, and at 10^5 agents and 48 samples
// the copies cost a dense movie most of its frame time.
TEST(FrameBuilder, EachStateOnceWhenTheTrailSamplesItTwice) {
  TrailSample s0{0, 0.0, {1, 2, 3}}, s1{1, 0.5, {4, 5, 6}};
  FrameInputs in;
  in.time = 0.5;
  in.trail = {&s0, &s0, &s1, &s1, &s1};
  in.age = {0.5f, 0.5f, 0.0f, 0.0f, 0.0f};
  const FrameData f = FrameBuilder(1, 10).build(in, EfficiencyHistory{});
  EXPECT_EQ(f.samples, 2);
  EXPECT_EQ(f.trail, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(f.trail_age, (std::vector<float>{0.5f, 0.0f}));
  in.trail = {&s1, &s1, &s1};
  in.age = {0, 0, 0};
  EXPECT_EQ(FrameBuilder(1, 10).build(in, EfficiencyHistory{}).samples, 1);
}

// Colouring by a quantity: its values per agent and the range the colormap spans, as
// render.color_range says; a range "of the first frame" stays for later frames.
TEST(FrameBuilder, ColoursByAQuantityOverTheRangeAsked) {
  TrailSample now{0, 1.0, {1, 2, 3, 4, 5, 45, 30, 30, 30}};
  const std::vector<float> velocity{3, 4, 0, 0, 0, 1, 0, 2, 0};
  FrameInputs in;
  in.time = 1;
  in.trail = {&now};
  in.age = {0.0f};
  in.velocity = &velocity;
  FrameBuilder builder(3, 50);
  const EfficiencyHistory history;
  in.coloring = {ColorMode::kSpeed, {ColorRange::Kind::kAuto}, 10, ""};
  FrameData f = builder.build(in, history);
  EXPECT_EQ(f.color_value, (std::vector<float>{5, 1, 2}));
  EXPECT_EQ(f.color_scale.label, "speed (m/s)");
  EXPECT_EQ(f.color_scale.lo, 1);
  EXPECT_EQ(f.color_scale.hi, 5);
  EXPECT_EQ(f.color_scale.note, "range of this frame");
  in.coloring.mode = ColorMode::kZ;  // auto: the cube's height
  f = builder.build(in, history);
  EXPECT_EQ(f.color_value, (std::vector<float>{3, 45, 30}));
  EXPECT_EQ(f.color_scale.lo, 0);
  EXPECT_EQ(f.color_scale.hi, 50);
  EXPECT_EQ(f.color_scale.note, "");
  in.coloring.mode = ColorMode::kNeighbours;  // agents 0 and 1: 42 m apart, 8 through z = 0
  f = builder.build(in, history);
  EXPECT_EQ(f.color_value, (std::vector<float>{1, 1, 0}));
  in.coloring.range = {ColorRange::Kind::kFixed, -1, 7};
  f = builder.build(in, history);
  EXPECT_EQ(f.color_scale.lo, -1);
  EXPECT_EQ(f.color_scale.hi, 7);
  // The first frame's range holds when the values change.
  in.coloring = {ColorMode::kSpeed, {ColorRange::Kind::kFirst}, 10, ""};
  f = builder.build(in, history);
  EXPECT_EQ(f.color_scale.hi, 5);
  const std::vector<float> faster{30, 40, 0, 0, 0, 1, 0, 2, 0};
  in.velocity = &faster;
  f = builder.build(in, history);
  EXPECT_EQ(f.color_value[0], 50);
  EXPECT_EQ(f.color_scale.hi, 5);
  EXPECT_EQ(f.color_scale.note, "range of the first frame");
  // Heading and palette frames carry no values.
  in.coloring.mode = ColorMode::kHeading;
  EXPECT_TRUE(builder.build(in, history).color_value.empty());
}

// The flock frame: positions moved back by the flock's mean displacement since the first
// frame, through the trail, across a gap no wider than the trail can tell (minimum images),
// and across a wide one (the mean velocities).
TEST(FrameBuilder, TheFlockFrameMovesWithTheFlock) {
  // Two agents moving together at (1, 0, 0) m/s, through the x = 10 face.
  auto at = [](double t) {
    const auto x = [&](double x0) { return static_cast<float>(std::fmod(x0 + t, 10.0)); };
    return TrailSample{static_cast<std::int64_t>(t * 10), t, {x(2), 1, 1, x(7), 2, 2}};
  };
  const std::vector<float> velocity{1, 0, 0, 1, 0, 0};
  FrameBuilder builder(2, 10);
  const EfficiencyHistory history;
  auto frame = [&](std::vector<double> times) {
    std::vector<TrailSample> samples;
    for (double t : times) samples.push_back(at(t));
    FrameInputs in;
    in.time = times.back();
    for (const TrailSample& s : samples) in.trail.push_back(&s);
    for (double t : times) in.age.push_back(static_cast<float>(times.back() - t));
    in.velocity = &velocity;
    in.view = CameraFrame::kFlock;
    return builder.build(in, history).trail;
  };
  // The first frame's "now" stays where it is; its trail is moved onto it.
  const std::vector<float> first = frame({0.0, 0.5, 1.0});
  EXPECT_NEAR(first[0], 3.0f, 1e-5f);  // agent 0's oldest sample (it was at x = 2)
  EXPECT_NEAR(first[6], 3.0f, 1e-5f);  // agent 0 now
  EXPECT_NEAR(first[9], 8.0f, 1e-5f);  // agent 1's oldest sample
  for (const auto& times : {std::vector<double>{1.5, 2.0}, {4.0, 4.5}, {30.0, 30.5}}) {
    const std::vector<float> f = frame(times);
    EXPECT_NEAR(f[0], 3.0f, 1e-4f) << times.back();  // agent 0, both samples
    EXPECT_NEAR(f[3], 3.0f, 1e-4f) << times.back();
    EXPECT_NEAR(f[6], 8.0f, 1e-4f) << times.back();  // agent 1, both samples
    EXPECT_NEAR(f[9], 8.0f, 1e-4f) << times.back();
    EXPECT_EQ(f[1], 1.0f);
  }
}

// The frame sink asks for each frame's step and its trail samples' steps, and hands on one
// frame per frame time with the trail ages the samples have.
TEST(FrameSink, AsksForFramesAndTrailSamplesAndHandsOnEachFrame) {
  Scene scene;
  scene.run.duration = 1;
  scene.frames.count = 3;
  scene.frames.start = 0.5;
  scene.frames.end = 1;
  scene.frames.trail = 0.2;
  scene.frames.trail_samples = 3;
  scene.render.overlay.plot = false;
  const SceneTimeline timeline(scene, 0.01);
  struct Collect : FrameConsumer {
    std::vector<FrameData> frames;
    void consume(FrameData&& f, const RenderSettings&) override { frames.push_back(std::move(f)); }
  } out;
  FrameSink sink(scene, timeline, out);
  SourceInfo info;
  info.dt = 0.01;
  info.end_time = 1;
  info.agents = 1;
  info.box = 10;
  sink.start(info);
  Vec3Array p, v;
  p.x = {1};
  p.y = {1};
  p.z = {1};
  v = p;
  std::vector<std::int64_t> asked;
  for (std::int64_t from = 0;;) {
    const std::int64_t step = sink.next_step(from);
    if (step == kNoStep) break;
    asked.push_back(step);
    p.x[0] = static_cast<double>(step);
    sink.observe({step, static_cast<double>(step) * 0.01, &p, &v, {}});
    from = step + 1;
  }
  sink.finish(JobEnd::kComplete);
  EXPECT_EQ(asked, (std::vector<std::int64_t>{30, 40, 50, 55, 65, 75, 80, 90, 100}));
  ASSERT_EQ(out.frames.size(), 3u);
  const FrameData& f = out.frames[1];  // t = 0.75
  EXPECT_DOUBLE_EQ(f.time, 0.75);
  ASSERT_EQ(f.samples, 3);
  EXPECT_EQ(f.trail[0], 55);  // x of the oldest sample is its step
  EXPECT_EQ(f.trail[3], 65);
  EXPECT_EQ(f.trail[6], 75);
  EXPECT_NEAR(f.trail_age[0], 0.2, 1e-6);
  EXPECT_EQ(f.trail_age[2], 0);
}

// Highlights by an event: frames from its time on pick the agent out and keep the longer
// trail at the same spacing (render.highlight and render.highlight_trail are live keys).
TEST(FrameSink, AnEventPicksAgentsOutWithTheirLongerTrail) {
  Scene scene;
  scene.run.duration = 1;
  scene.frames.count = 3;
  scene.frames.start = 0.5;
  scene.frames.end = 1;
  scene.frames.trail = 0.2;
  scene.frames.trail_samples = 3;
  scene.render.overlay.plot = false;
  scene.events.push_back({0.7, {{"render.highlight", "[1]"}, {"render.highlight_trail", "0.4"}}});
  EXPECT_TRUE(is_live_key("render.highlight"));
  EXPECT_TRUE(is_live_key("render.highlight_trail"));
  EXPECT_TRUE(is_live_key("render.others_alpha"));
  const SceneTimeline timeline(scene, 0.01);
  struct Collect : FrameConsumer {
    std::vector<FrameData> frames;
    void consume(FrameData&& f, const RenderSettings&) override { frames.push_back(std::move(f)); }
  } out;
  FrameSink sink(scene, timeline, out);
  SourceInfo info;
  info.dt = 0.01;
  info.end_time = 1;
  info.agents = 2;
  info.box = 100;
  info.live = true;
  sink.start(info);
  Vec3Array p, v;
  p.x = {1, 2};
  p.y = {1, 2};
  p.z = {1, 2};
  v = p;
  for (std::int64_t from = 0;;) {
    const std::int64_t step = sink.next_step(from);
    if (step == kNoStep) break;
    p.x[0] = p.x[1] = static_cast<double>(step) * 0.1;
    sink.observe({step, static_cast<double>(step) * 0.01, &p, &v, {}});
    from = step + 1;
  }
  sink.finish(JobEnd::kComplete);
  ASSERT_EQ(out.frames.size(), 3u);
  EXPECT_TRUE(out.frames[0].highlighted.empty());
  EXPECT_EQ(out.frames[0].samples, 3);
  for (int k : {1, 2}) {
    const FrameData& f = out.frames[static_cast<std::size_t>(k)];
    EXPECT_EQ(f.highlighted, (std::vector<std::uint8_t>{0, 1})) << k;
    ASSERT_EQ(f.samples, 5) << k;  // 0.4 s at the 0.1 s spacing of 0.2 s in 3
    EXPECT_NEAR(f.trail_age[0], 0.4, 1e-6) << k;
    EXPECT_NEAR(f.trail_age[1], 0.3, 1e-6) << k;
    EXPECT_NEAR(f.trail[0], 0.1 * (f.time * 100 - 40), 1e-4) << k;  // x is a tenth of the step
    EXPECT_NEAR(f.others_trail, 0.2, 1e-6) << k;
  }
}

// A live view (floc serve, the Python module) takes render.highlight from the settings of
// each frame, and a longer highlight trail set while it runs fills in from then on.
TEST(LiveFrames, HighlightsChangeWhileTheViewRuns) {
  Scene scene;
  scene.file = "live.toml";
  scene.sim.model.agents = 6;
  scene.sim.model.box = 30;
  scene.sim.integrator.dt = 0.01;
  scene.frames.trail = 0.2;
  scene.frames.trail_samples = 3;
  Simulation sim(scene.sim);
  LiveFrames view(scene);
  view.observe(sim);
  auto run_to = [&](std::int64_t step) {
    while (sim.step() < step) {
      sim.advance(view.next_due(sim.step()) - sim.step());
      view.observe(sim);
    }
  };
  run_to(100);
  EXPECT_TRUE(view.frame(sim, scene.render).highlighted.empty());
  Scene picked = scene;
  picked.render.highlight = {{2, 4}, 0};
  picked.render.highlight_trail = 0.4;
  view.set_trail(picked);
  FrameData f = view.frame(sim, picked.render);
  EXPECT_EQ(f.highlighted, (std::vector<std::uint8_t>{0, 0, 1, 0, 1, 0}));
  EXPECT_NEAR(f.others_trail, 0.2, 1e-6);
  run_to(200);
  f = view.frame(sim, picked.render);
  ASSERT_EQ(f.samples, 5);  // the longer trail, at the same spacing
  EXPECT_NEAR(f.trail_age[0], 0.4, 1e-6);
  EXPECT_TRUE(view.frame(sim, scene.render).highlighted.empty());
}

// A live view's trail: the frame sink's sample steps, exactly when the frame falls on the
// sample grid, else the kept states just before them.
TEST(RollingTrail, PicksTheFrameSinksSampleSteps) {
  RollingTrail trail(0.01, 0.2, 3);
  ASSERT_EQ(trail.every(), 10);
  EXPECT_EQ(trail.next_sample(0), 10);
  EXPECT_EQ(trail.next_sample(15), 20);
  Vec3Array p, v;
  p.x = {0};
  p.y = {0};
  p.z = {0};
  v = p;
  for (std::int64_t step = 0; step <= 80; ++step) {
    p.x[0] = static_cast<double>(step);
    trail.observe({step, static_cast<double>(step) * 0.01, &p, &v, {}});
  }
  std::vector<const TrailSample*> samples;
  std::vector<float> age;
  TrailSample now{80, 0.8, {80, 0, 0}};
  trail.frame_trail(now, samples, age);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[0]->step, 60);  // as FrameSink's frame at step 80: 60, 70, 80
  EXPECT_EQ(samples[1]->step, 70);
  EXPECT_EQ(samples[2], &now);
  EXPECT_NEAR(age[0], 0.2, 1e-6);
  TrailSample between{75, 0.75, {75, 0, 0}};
  trail.frame_trail(between, samples, age);
  EXPECT_EQ(samples[0]->step, 50);  // 55 and 65 wanted: the kept states before them
  EXPECT_EQ(samples[1]->step, 60);
  EXPECT_EQ(samples[2], &between);
  TrailSample early{4, 0.04, {4, 0, 0}};
  trail.reset(0.2);
  p.x[0] = 0;
  trail.observe({0, 0.0, &p, &v, {}});
  trail.frame_trail(early, samples, age);
  EXPECT_EQ(samples[0]->step, 0);  // clamped at the start, as trail_times is
  EXPECT_EQ(samples[1]->step, 0);
}

}  // namespace
}  // namespace floc
