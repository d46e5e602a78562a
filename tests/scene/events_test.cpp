// [[events]] in scenes, apply_changes and scene_at: scheduled changes of live keys,
// validated like every key.

#include <gtest/gtest.h>

#include "scene/scene.h"

namespace floc {
namespace {

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    parse_scene(text, "s.toml", sets);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Events, AreReadInTimeOrderWithTheirValues) {
  const Scene s = parse_scene(
      "[run]\nduration = 100\n"
      "[[events]]\nt = 50.0\nset = { \"model.noise\" = 30, \"camera.azimuth\" = 90 }\n"
      "[[events]]\nt = 10\nset = { \"render.color\" = \"palette\" }\n"
      "[[events]]\nt = 50.0\nset = { model = { delay = 0.01 } }\n",
      "s.toml");
  ASSERT_EQ(s.events.size(), 3u);
  EXPECT_EQ(s.events[0].time, 10);
  EXPECT_EQ(s.events[0].set,
            (std::vector<std::pair<std::string, std::string>>{{"render.color", "\"palette\""}}));
  EXPECT_EQ(s.events[1].time, 50);  // ties keep file order
  EXPECT_EQ(s.events[1].set, (std::vector<std::pair<std::string, std::string>>{
                                 {"camera.azimuth", "90"}, {"model.noise", "30"}}));
  EXPECT_EQ(s.events[2].set[0], (std::pair<std::string, std::string>{"model.delay", "0.01"}));
  EXPECT_EQ(s.sim.model.noise, 0);  // the scene itself starts without them
}

TEST(Events, SceneAtAppliesThoseDueByThen) {
  const Scene s = parse_scene(
      "[run]\nduration = 100\n"
      "[[events]]\nt = 10\nset = { \"model.noise\" = 30 }\n"
      "[[events]]\nt = 20\nset = { \"model.noise\" = 5, \"camera.preset\" = \"top\" }\n",
      "s.toml");
  EXPECT_EQ(scene_at(s, 9.999).sim.model.noise, 0);
  EXPECT_EQ(scene_at(s, 10).sim.model.noise, 30);
  const Scene late = scene_at(s, 20);
  EXPECT_EQ(late.sim.model.noise, 5);
  EXPECT_EQ(late.render.camera.elevation, 90);
  EXPECT_EQ(late.events.size(), 2u);
}

TEST(Events, ResolvedTomlReadsBackToTheSameScene) {
  const Scene s = parse_scene(
      "[run]\nduration = 100\n"
      "[[events]]\nt = 0.1\nset = { \"render.color\" = \"palette\", \"model.noise\" = 30.5 }\n"
      "[[events]]\nt = 7\nset = { \"camera.distance\" = 3 }\n",
      "s.toml");
  const std::string text = resolved_toml(s);
  EXPECT_NE(text.find("[[events]]\nt = 0.1\nset = { \"model.noise\" = 30.5, "
                      "\"render.color\" = \"palette\" }\n"),
            std::string::npos)
      << text;
  const Scene back = parse_scene(text, "back.toml");
  ASSERT_EQ(back.events.size(), 2u);
  EXPECT_EQ(back.events[0].set, s.events[0].set);
  EXPECT_EQ(back.events[1].time, 7);
  EXPECT_EQ(resolved_toml(back), text);
  EXPECT_NE(resolved_json(s).find("\"events\""), std::string::npos);
}

TEST(Events, BadEventsAreOneLineErrorsNamingTheEvent) {
  const std::string head = "[run]\nduration = 100\n";
  EXPECT_EQ(error_of(head + "[[events]]\nt = 5\nset = { \"model.noise\" = -1 }\n"),
            "s.toml (event at t = 5) model.noise=-1: model.noise = -1 is out of range "
            "(allowed: 0 <= noise)");
  EXPECT_EQ(error_of(head + "[[events]]\nt = 5\nset = { \"model.agents\" = 10 }\n"),
            "s.toml:5: events: model.agents cannot change during a run (allowed: the live keys "
            "of `floc keys`)");
  EXPECT_EQ(error_of(head + "[[events]]\nt = 5\nset = { \"model.nois\" = 1 }\n"),
            "s.toml:5: events: unknown key 'model.nois' (did you mean 'model.noise'?; `floc "
            "keys` lists them all)");
  EXPECT_EQ(error_of(head + "[[events]]\nt = 500\nset = { \"model.noise\" = 1 }\n"),
            "s.toml: events: t = 500 is after run.duration = 100");
  EXPECT_EQ(error_of(head + "[[events]]\nt = -1\nset = { \"model.noise\" = 1 }\n"),
            "s.toml:4: events: t must be a number >= 0 (allowed: [[events]] with t = SECONDS "
            "and set = { \"model.noise\" = 30 })");
  EXPECT_EQ(error_of(head + "[[events]]\nt = 1\n"),
            "s.toml:3: events: set must be a table of keys and values (allowed: [[events]] "
            "with t = SECONDS and set = { \"model.noise\" = 30 })");
  EXPECT_EQ(error_of(head + "[[events]]\nt = 1\nwhen = 2\nset = { \"model.noise\" = 1 }\n"),
            "s.toml:5: events: unknown key 'when' (allowed: [[events]] with t = SECONDS and "
            "set = { \"model.noise\" = 30 })");
  EXPECT_EQ(error_of("events = 3\n" + head),
            "s.toml:1: events must be an array of tables (allowed: [[events]] with t = "
            "SECONDS and set = { \"model.noise\" = 30 })");
  // The delay must stay a whole number of steps, checked with the events before it.
  EXPECT_EQ(error_of(head + "[[events]]\nt = 1\nset = { \"model.delay\" = 0.0015 }\n"),
            "s.toml (event at t = 1) model.delay=0.0015: model.delay = 0.0015 is not a whole "
            "multiple of integrator.dt = 0.001");
}

TEST(Events, ApplyChangesValidatesLikeASceneAndKeepsTheRest) {
  const Scene s = parse_scene("[model]\nnoise = 3\n", "s.toml");
  const Scene t =
      apply_changes(s, {{"model.noise", "40"}, {"camera.preset", "\"side\""}}, "POST /api/set");
  EXPECT_EQ(t.sim.model.noise, 40);
  EXPECT_EQ(t.render.camera.azimuth, 90);
  EXPECT_EQ(t.file, "s.toml");
  try {
    apply_changes(s, {{"model.speed", "0"}}, "POST /api/set");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              "POST /api/set model.speed=0: model.speed = 0 is out of range (allowed: "
              "0 < speed)");
  }
  EXPECT_THROW(apply_changes(s, {{"model.agents", "10"}}, "api"), SceneError);
  EXPECT_EQ(apply_changes(s, {{"model.agents", "10"}}, "api", false).sim.model.agents, 10);
}

TEST(Overrides, ASetThroughAValueOfTheSceneIsAnError) {
  // Found by fuzz_scene: `model = 3` and --set model.box=... crashed in the table insert.
  EXPECT_EQ(error_of("model = 3\n", {"model.box=40"}),
            "--set model.box=40: 'model' is a value in the scene, not a table of keys");
}

TEST(Events, EventStepMapsStepTimesBackToTheirSteps) {
  for (double dt : {1e-3, 1e-4, 0.37e-3})
    for (std::int64_t k : {0LL, 1LL, 7LL, 1000LL, 123457LL, 99999999LL})
      EXPECT_EQ(event_step(static_cast<double>(k) * dt, dt), k);
  EXPECT_EQ(event_step(0.00105, 1e-3), 2);  // between steps: the next one
}

}  // namespace
}  // namespace floc
