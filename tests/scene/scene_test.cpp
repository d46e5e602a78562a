// Scene files: defaults, overrides, and a table of broken inputs with their exact errors.

#include "scene/scene.h"

#include <gtest/gtest.h>

#include <cctype>

#include <filesystem>

namespace floc {
namespace {

TEST(Scene, DefaultsAreThePapers) {
  const Scene s = parse_scene("", "empty.toml");
  EXPECT_EQ(s.sim.model.agents, 200);
  EXPECT_EQ(s.sim.model.box, 50);
  EXPECT_EQ(s.sim.model.cutoff, 10);
  EXPECT_EQ(s.sim.model.speed, 5);
  EXPECT_EQ(s.sim.integrator.dt, 1e-3);
  EXPECT_EQ(s.sim.integrator.method, Method::kMidpoint);
  EXPECT_EQ(s.sim.model.noise_convention, NoiseConvention::kPaper);
  EXPECT_EQ(s.run.log_per_decade, 30);
  EXPECT_EQ(s.name, "empty");
}

TEST(Scene, ReadsValuesAndOverrides) {
  const Scene s =
      parse_scene("[model]\nnoise = 10\nagents = 50\n[start]\nstate = \"ordered\"\n", "a.toml",
                  {"model.noise=50", "start.state=disordered", "integrator.method=euler",
                   "model.delay=0.002", "output.movie="});
  EXPECT_EQ(s.sim.model.noise, 50);  // --set wins over the file
  EXPECT_EQ(s.sim.model.agents, 50);
  EXPECT_EQ(s.sim.start.state, StartState::kDisordered);  // a bare word is a string
  EXPECT_EQ(s.sim.integrator.method, Method::kEuler);
  EXPECT_EQ(s.sim.model.delay, 0.002);
  EXPECT_EQ(s.output.movie, "");
}

TEST(Scene, AgentsPlacedByHandReadBackAndAreCheckedAgainstTheCount) {
  const Scene s = parse_scene(
      "[model]\nagents = 2\n[start]\npositions = [[1, 2, 3.5], [4, 5, 6]]\n"
      "velocities = [[0.0, 1.0, 0.0], [-1, 0, 0]]\n",
      "a.toml");
  ASSERT_EQ(s.sim.start.positions.size(), 2u);
  EXPECT_EQ(s.sim.start.positions[0][2], 3.5);
  EXPECT_EQ(s.sim.start.velocities[1][0], -1);
  const Scene back = parse_scene(resolved_toml(s), "resolved.toml");
  EXPECT_EQ(back.sim.start.positions, s.sim.start.positions);
  EXPECT_EQ(back.sim.start.velocities, s.sim.start.velocities);
  EXPECT_TRUE(parse_scene("", "a.toml").sim.start.positions.empty());

  auto error = [](const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
      parse_scene(text, "a.toml", sets);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("[model]\nagents = 3\n[start]\npositions = [[1, 2, 3], [4, 5, 6]]\n"),
            "a.toml:4: start.positions has 2 entries for model.agents = 3 (allowed: none, or "
            "one [x, y, z] per agent)");
  EXPECT_EQ(error("[model]\nagents = 2\n", {"start.velocities=[[1, 2], [3, 4, 5]]"}),
            "--set start.velocities=[[1, 2], [3, 4, 5]]: start.velocities = [[1, 2], [3, 4, 5]] "
            "has entry 1 that is not [x, y, z] of 3 numbers (allowed: [] or [[x, y, z], ...], "
            "one per agent)");
  EXPECT_EQ(error("[start]\npositions = 3\n"),
            "a.toml:2: start.positions = 3 must be an array of [x, y, z] arrays (allowed: [] "
            "or [[x, y, z], ...], one per agent)");
  EXPECT_EQ(error("[model]\nagents = 1\n[start]\nvelocities = [[1e300, 0, 0]]\n"),
            "a.toml:4: start.velocities of agent 1 has 1e+300 (allowed: finite, |value| <= "
            "1e100)");
  EXPECT_EQ(error("[model]\nagents = 1\n[output]\nstructure = true\n"),
            "a.toml:4: output.structure = true needs model.agents >= 2 (the structure is of "
            "pairs and neighbours)");
  // A long list is shortened in the message, so that it stays one readable line.
  std::string many = "[start]\npositions = [";
  for (int i = 0; i < 50; ++i) many += "[1, 2, 3], ";
  many += "[1, 2]]\n";
  EXPECT_EQ(error(many),
            "a.toml:2: start.positions = [[1, 2, 3], [1, 2, 3], [1, 2, 3], ... (51 entries)] has "
            "entry 51 that is not [x, y, z] of 3 numbers (allowed: [] or [[x, y, z], ...], one "
            "per agent)");
}

TEST(Scene, IntegersAreAcceptedForReals) {
  const Scene s = parse_scene("[model]\nbox = 60\n", "a.toml");
  EXPECT_EQ(s.sim.model.box, 60.0);
}

TEST(Scene, CameraPresetThenExplicitKeys) {
  Scene s = parse_scene("[camera]\npreset = \"top\"\n", "a.toml");
  EXPECT_EQ(s.render.camera.elevation, 90);
  s = parse_scene("[camera]\npreset = \"top\"\nelevation = 60\n", "a.toml");
  EXPECT_EQ(s.render.camera.elevation, 60);
}

TEST(Scene, ResolvedJsonHasEveryKey) {
  const std::string json = resolved_json(parse_scene("[model]\nnoise = 3.5\n", "a.toml"));
  EXPECT_NE(json.find("\"noise\": 3.5"), std::string::npos) << json;
  EXPECT_NE(json.find("\"relaxation_time\""), std::string::npos);
  EXPECT_NE(json.find("\"noise_convention\": \"paper\""), std::string::npos);
  // And the resolved TOML reads back to the same scene.
  const Scene again =
      parse_scene(resolved_toml(parse_scene("[model]\nnoise = 3.5\n", "a.toml")), "b.toml");
  EXPECT_EQ(again.sim.model.noise, 3.5);
}

struct Broken {
  const char* text;
  std::vector<std::string> sets;
  const char* error;
};

void PrintTo(const Broken& b, std::ostream* os) {
  *os << b.error;
}

class BrokenScene : public ::testing::TestWithParam<Broken> {};

TEST_P(BrokenScene, GivesExactError) {
  const Broken& b = GetParam();
  try {
    parse_scene(b.text, "bad.toml", b.sets);
    FAIL() << "accepted: " << b.text;
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), b.error);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Table, BrokenScene,
    ::testing::Values(
        Broken{"[model]\nagents = 0\n",
               {},
               "bad.toml:2: model.agents = 0 is out of range (allowed: 1 <= agents <= 10000000)"},
        Broken{"[model]\n\nnoise = -3\n",
               {},
               "bad.toml:3: model.noise = -3 is out of range (allowed: 0 <= noise)"},
        Broken{"[model]\nnois = 3\n",
               {},
               "bad.toml:2: unknown key 'model.nois' (did you mean 'model.noise'?; `floc keys` "
               "lists them all)"},
        Broken{"[modle]\nnoise = 3\n",
               {},
               "bad.toml:2: unknown key 'modle.noise' (did you mean 'model.noise'?; `floc keys` "
               "lists them all)"},
        Broken{"[model]\nagents = \"many\"\n",
               {},
               "bad.toml:2: model.agents = \"many\" must be an integer (allowed: 1 <= agents <= "
               "10000000)"},
        Broken{"[model]\nagents = 2.5\n",
               {},
               "bad.toml:2: model.agents = 2.5 must be an integer (allowed: 1 <= agents <= "
               "10000000)"},
        Broken{"[model]\nbox = 0\n",
               {},
               "bad.toml:2: model.box = 0 is out of range (allowed: 0 < box)"},
        Broken{"[integrator]\nmethod = \"rk4\"\n",
               {},
               "bad.toml:2: integrator.method = \"rk4\" is not allowed (allowed: one of "
               "\"midpoint\", \"euler\")"},
        Broken{"[model]\ndelay = 0.0015\n",
               {},
               "bad.toml:2: model.delay = 0.0015 is not a whole multiple of integrator.dt = 0.001"},
        Broken{"",
               {"model.noise=-1"},
               "--set model.noise=-1: model.noise = -1 is out of range (allowed: 0 <= noise)"},
        Broken{"",
               {"model.noize=1"},
               "--set model.noize=1: unknown key 'model.noize' (did you mean 'model.noise'?; "
               "`floc keys` lists them all)"},
        Broken{"",
               {"model.noise"},
               "--set model.noise: expected key=value, e.g. --set model.noise=50"},
        Broken{"",
               {"start.state=sideways"},
               "--set start.state=sideways: start.state = \"sideways\" is not allowed (allowed: "
               "one of \"disordered\", \"ordered\")"},
        Broken{"[model\nagents = 3\n",
               {},
               "bad.toml:1: Error while parsing table header: expected ']', saw '\\n'"},
        Broken{"[render]\nwidth = 321\n",
               {},
               "bad.toml:2: render.width x render.height = 321x720 must both be even (H.264 "
               "yuv420p)"},
        Broken{"[output]\nmovie = \"../x.mp4\"\n",
               {},
               "bad.toml:2: output.movie = \"../x.mp4\" is not allowed (allowed: a file name "
               "ending in .mp4, or \"\" for none)"},
        Broken{"[render]\nbackground = [0.1, 2, 0]\n",
               {},
               "bad.toml:2: render.background = [0.1, 2, 0] is out of range (allowed: [r, g, b] "
               "with 0 <= r, g, b <= 1, or \"theme\" (render.theme's))"},
        Broken{"[render]\ncube_color = \"black\"\n",
               {},
               "bad.toml:2: render.cube_color = \"black\" is not a colour (allowed: [r, g, b] "
               "with 0 <= r, g, b <= 1, or \"theme\" (render.theme's))"},
        Broken{"[render]\ncolor_range = [3, 1]\n",
               {},
               "bad.toml:2: render.color_range = [3, 1] is not allowed (allowed: \"auto\", "
               "\"frame\", \"first\" or [lo, hi] with lo < hi)"},
        Broken{"[render]\ncolor = \"sped\"\n",
               {},
               "bad.toml:2: render.color = \"sped\" is not allowed (allowed: one of \"heading\", "
               "\"palette\", \"speed\", \"z\", \"neighbours\", \"order\", \"nearest\", or "
               "\"column:NAME\")"},
        Broken{"[[overlay.labels]]\nfrom = 1\n",
               {},
               "bad.toml:1: overlay.labels = [{from = 1}] has a label 1 without a text (allowed: [[overlay.labels]] tables, each with text (1..200 printable ASCII characters) and any of from and to (simulated s, from < to), corner (top-left, top-right, bottom-left, bottom-right) or agent (an agent's index, to pin the text to it))"},
        Broken{"[[overlay.labels]]\ntext = \"a\"\nagent = 2\ncorner = \"top-left\"\n",
               {},
               "bad.toml:1: overlay.labels = [{agent = 2, corner = \"top-left\", text = \"a\"}] has a label 1 with both a corner and an agent (one place each) (allowed: [[overlay.labels]] tables, each with text (1..200 printable ASCII characters) and any of from and to (simulated s, from < to), corner (top-left, top-right, bottom-left, bottom-right) or agent (an agent's index, to pin the text to it))"},
        Broken{"[[overlay.labels]]\ntext = \"a\"\nfrom = 3\nto = 2\n",
               {},
               "bad.toml:1: overlay.labels = [{from = 3, text = \"a\", to = 2}] has a label 1 whose from is not before its to (allowed: [[overlay.labels]] tables, each with text (1..200 printable ASCII characters) and any of from and to (simulated s, from < to), corner (top-left, top-right, bottom-left, bottom-right) or agent (an agent's index, to pin the text to it))"},
        Broken{"[render]\ncolor = \"column:\"\n",
               {},
               "bad.toml:2: render.color = \"column:\" names no column (allowed: one of "
               "\"heading\", \"palette\", \"speed\", \"z\", \"neighbours\", \"order\", "
               "\"nearest\", or \"column:NAME\")"},
        Broken{"[[camera.keys]]\ntime = 2\n[[camera.keys]]\ntime = 1\nazimuth = 3\n",
               {},
               "bad.toml:1: camera.keys = [{time = 2}, {azimuth = 3, time = 1}] has a key 2 at "
               "time 1 that is not after the key before it (keys go in time order) (allowed: "
               "[[camera.keys]] tables in time order, each with time (s) and any of azimuth "
               "(degrees), elevation (-90..90), distance (0.5..100, units of L), fov (1..120), "
               "ortho (0..1), target ([x, y, z] m))"},
        Broken{"[render]\nhighlight = [3, 250]\n",
               {},
               "bad.toml:2: render.highlight names agent 250 (allowed: 0 to model.agents - 1 = "
               "199)"},
        Broken{"[render]\nhighlight = \"random:x\"\n",
               {},
               "bad.toml:2: render.highlight = \"random:x\" is not allowed (allowed: [] (none), "
               "[i, j, ...] (agents 0 to N-1), or \"random:K\" (K agents by start.seed))"},
        Broken{"[overlay]\npanel = \"grey\"\n",
               {},
               "bad.toml:2: overlay.panel = \"grey\" is not allowed (allowed: \"theme\", \"none\" "
               "or [r, g, b] with 0 <= r, g, b <= 1)"},
        Broken{"[render]\nschedule = \"log\"\nstart = 0\n",
               {},
               "bad.toml:3: render.start = 0 must be > 0 for render.schedule = \"log\""},
        Broken{"model = 3\n",
               {},
               "bad.toml:1: unknown key 'model' (`floc keys` lists the allowed keys)"}),
    // "03_model_agents_0_is_out_of_range": the case's number and the start of its error.
    [](const ::testing::TestParamInfo<Broken>& p) {
      std::string error = p.param.error;
      if (error.rfind("bad.toml:", 0) == 0) error = error.substr(error.find(' ') + 1);
      std::string name = (p.index < 10 ? "0" : "") + std::to_string(p.index);
      for (char c : error) {
        if (name.size() >= 40) break;
        if (std::isalnum(static_cast<unsigned char>(c)) != 0)
          name.push_back(c);
        else if (name.back() != '_')
          name.push_back('_');
      }
      while (name.back() == '_') name.pop_back();
      return name;
    });

}  // namespace
}  // namespace floc

namespace floc {
namespace {

TEST(Scene, EveryShippedSceneLoads) {
  int count = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(FLOC_SOURCE_DIR) + "/scenes")) {
    if (e.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(load_scene(e.path().string())) << e.path();
    ++count;
  }
  EXPECT_GE(count, 2);
}

}  // namespace
}  // namespace floc

namespace floc {
namespace {

// `floc scene` prints resolved_toml(): floc reads it back to the very same scene.
// Colours left to the theme say so ("theme"), read back as they were written, and a colour
// given wins; the print theme is one key.
TEST(Scene, ThemeAndThemedColoursRoundTrip) {
  const Scene d = parse_scene("", "x.toml");
  EXPECT_EQ(d.render.theme, Theme::kDark);
  EXPECT_FALSE(d.render.background.has_value());
  const std::string toml = resolved_toml(d);
  EXPECT_NE(toml.find("background = \"theme\""), std::string::npos) << toml;
  EXPECT_NE(toml.find("panel = \"theme\""), std::string::npos) << toml;
  const Scene p = parse_scene(
      "[render]\ntheme = \"print\"\ncube_color = [0, 0, 0.5]\n", "p.toml",
      {"overlay.panel=none", "overlay.text_color=[0.1, 0.2, 0.3]", "render.background=theme"});
  EXPECT_EQ(p.render.theme, Theme::kPrint);
  EXPECT_EQ(p.render.cube_color, (Rgb{0, 0, 0.5f}));
  EXPECT_FALSE(p.render.background.has_value());
  EXPECT_EQ(p.render.overlay.panel.kind, PanelFill::Kind::kNone);
  EXPECT_EQ(p.render.overlay.text_color, (Rgb{0.1f, 0.2f, 0.3f}));
  const Scene q = parse_scene(resolved_toml(p), "q.toml");
  EXPECT_EQ(resolved_toml(q), resolved_toml(p));
  EXPECT_EQ(q.render.overlay.panel.kind, PanelFill::Kind::kNone);
  const Scene r = parse_scene("[render]\ncolor = \"order\"\ncolormap = \"magma\"\n", "r.toml",
                              {"render.color_range=[-1, 2.5]"});
  EXPECT_EQ(r.render.color_mode, ColorMode::kLocalOrder);
  EXPECT_EQ(r.render.colormap, Colormap::kMagma);
  EXPECT_EQ(r.render.color_range, (ColorRange{ColorRange::Kind::kFixed, -1, 2.5}));
  EXPECT_EQ(parse_scene(resolved_toml(r), "r2.toml").render.color_range, r.render.color_range);
  EXPECT_EQ(parse_scene("", "x.toml", {"render.color_range=first"}).render.color_range.kind,
            ColorRange::Kind::kFirst);
  // Camera keys read back as written, from a file or from --set.
  const Scene k = parse_scene(
      "[[camera.keys]]\ntime = 0\nazimuth = 10\n[[camera.keys]]\ntime = 4\ndistance = 1.5\n"
      "target = [1, 2, 3]\northo = 0.5\n",
      "k.toml", {"camera.key_clock=simulated"});
  ASSERT_EQ(k.render.camera.keys.size(), 2u);
  EXPECT_EQ(k.render.camera.keys[1].target, (std::array<double, 3>{1, 2, 3}));
  EXPECT_FALSE(k.render.camera.keys[1].azimuth.has_value());
  EXPECT_EQ(k.render.camera.key_clock, KeyClock::kSimulated);
  const Scene k2 = parse_scene(resolved_toml(k), "k2.toml");
  EXPECT_EQ(k2.render.camera.keys, k.render.camera.keys);
  EXPECT_EQ(
      parse_scene("", "x.toml", {"camera.keys=[{time = 1, fov = 20}]"}).render.camera.keys[0].fov,
      20);
  // floc serve's page changes each of these while a run goes on.
  for (const char* key : {"render.theme", "render.background", "render.colormap",
                          "render.color_range", "render.color", "camera.frame", "overlay.panel"})
    EXPECT_TRUE(is_live_key(key)) << key;
  const Scene c = parse_scene("[overlay]\npanel = [0.2, 0.2, 0.2]\n", "c.toml");
  EXPECT_EQ(c.render.overlay.panel, (PanelFill{PanelFill::Kind::kColor, {0.2f, 0.2f, 0.2f}}));
}

// Highlighted agents: by index or drawn by the seed (the same set on every machine), with a
// longer trail kept at the same sample spacing.
TEST(Scene, HighlightsAndTheTrailTheyKeep) {
  const Scene s =
      parse_scene("[render]\nhighlight = [17, 3, 3]\nhighlight_trail = 4.0\n", "h.toml");
  EXPECT_EQ(s.render.highlight.ids, (std::vector<int>{3, 17}));
  EXPECT_EQ(highlighted_agents(s.render.highlight, 200, 1), (std::vector<int>{3, 17}));
  const TrailWindow w = trail_window(s);  // render.trail: 0.4 s in 48 samples; 10 times as long
  EXPECT_EQ(w.length, 4.0);
  EXPECT_EQ(w.samples, 471);
  EXPECT_EQ(trail_window(parse_scene("", "x.toml")).samples, 48);
  const Scene r = parse_scene("", "r.toml", {"render.highlight=\"random:5\""});
  const auto a = highlighted_agents(r.render.highlight, 200, 7);
  EXPECT_EQ(a.size(), 5u);
  EXPECT_EQ(highlighted_agents(r.render.highlight, 200, 7), a);
  EXPECT_NE(highlighted_agents(r.render.highlight, 200, 8), a);
  EXPECT_EQ(parse_scene(resolved_toml(r), "r2.toml").render.highlight, r.render.highlight);
  for (int i : a) EXPECT_LT(i, 200);
}

TEST(SceneRoundTrip, ResolvedTomlReadsBackToTheSameScene) {
  for (const char* name : {"fig2.toml", "fig2-still.toml", "paper-n200.toml", "fig4-ordering.toml",
                           "fig6-noise-ordered.toml", "fig7-delay.toml"}) {
    const Scene a = load_scene(std::string(FLOC_SOURCE_DIR) + "/scenes/" + name,
                               {"output.trajectory=t.h5", "output.trajectory_every=0.5"});
    const std::string text = resolved_toml(a);
    const Scene b = parse_scene(text, "resolved.toml");
    EXPECT_EQ(resolved_toml(b), text) << name;
    EXPECT_EQ(resolved_json(b), resolved_json(a)) << name;
  }
  // Numbers as written: the shortest form that reads back exactly.
  const Scene d = parse_scene("", "x.toml");
  const std::string toml = resolved_toml(d), json = resolved_json(d), keys = describe_keys();
  EXPECT_NE(toml.find("palette_color = [ 0.95, 0.55, 0.15 ]"), std::string::npos) << toml;
  EXPECT_NE(toml.find("dt = 0.001\n"), std::string::npos) << toml;
  EXPECT_NE(toml.find("distance = 2.9\n"), std::string::npos) << toml;
  EXPECT_NE(json.find("\"distance\": 2.9,"), std::string::npos) << json;
  EXPECT_NE(keys.find("render.palette_color = [0.95, 0.55, 0.15]"), std::string::npos) << keys;
  EXPECT_EQ(shortest_float_text(2.0), "2.0");
  EXPECT_EQ(shortest_float_text(1e-5), "1e-05");
}

}  // namespace
}  // namespace floc
