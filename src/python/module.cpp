// floc's Python module (`import floc`, the compiled part `floc._core`): scenes, simulations,
// off-screen frames, movies and trajectories, bound from the types every floc command uses.
// python/floc/__init__.py adds what is easier said in Python; docs/python.md is the API.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/start_state.h"
#include "io/checkpoint.h"
#include "io/trajectory.h"
#include "pipeline/output.h"
#include "pipeline/recorder.h"
#include "python/live_simulation.h"
#include "record/mp4_encoder.h"
#include "record/png_writer.h"
#include "render/data_dir.h"
#include "render/egl_context.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace py = pybind11;

namespace floc::python {
namespace {

// --- Python values as the TOML text --set reads ---------------------------------------------

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string toml_text(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v)) return quoted(v.cast<std::string>());
  const bool array = py::isinstance<py::array>(v) && v.attr("ndim").cast<int>() > 0;
  if (!array && py::hasattr(v, "__index__"))
    return py::str(py::int_(py::reinterpret_borrow<py::object>(v)));
  if (!array && py::hasattr(v, "__float__")) return shortest_float_text(v.cast<double>());
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) || array) {
    std::string out = "[";
    bool first = true;
    for (const py::handle item : v.attr("__iter__")()) {
      out += (first ? "" : ", ") + toml_text(item);
      first = false;
    }
    return out + "]";
  }
  throw py::type_error("a scene value is a bool, int, float, str or a list of them, not " +
                       std::string(py::str(v.get_type().attr("__name__"))));
}

// --- arrays ---------------------------------------------------------------------------------

py::array_t<double> to_array(const Vec3Array& v) {
  const auto n = static_cast<py::ssize_t>(v.size());
  py::array_t<double> a({n, py::ssize_t{3}});
  auto w = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    w(i, 0) = v.x[k];
    w(i, 1) = v.y[k];
    w(i, 2) = v.z[k];
  }
  return a;
}

// An (N, 3) array of finite numbers, as a Vec3Array; ValueError naming `what` otherwise.
Vec3Array from_array(const py::handle& obj, int agents, const char* what) {
  if (obj.is_none())
    throw py::type_error(std::string(what) + " must be an array of numbers, not None");
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw py::type_error(std::string(what) + " must be an array of numbers");
  if (a.ndim() != 2 || a.shape(0) != agents || a.shape(1) != 3)
    throw py::value_error(std::string(what) + " must have shape (" + std::to_string(agents) +
                          ", 3) (model.agents x 3), not " +
                          std::string(py::str(py::tuple(py::cast(
                              std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()))))));
  const auto r = a.unchecked<2>();
  Vec3Array v;
  v.resize(agents);
  for (py::ssize_t i = 0; i < agents; ++i) {
    const auto k = static_cast<std::size_t>(i);
    v.x[k] = r(i, 0);
    v.y[k] = r(i, 1);
    v.z[k] = r(i, 2);
    if (!std::isfinite(v.x[k]) || !std::isfinite(v.y[k]) || !std::isfinite(v.z[k]))
      throw py::value_error(std::string(what) + "[" + std::to_string(i) +
                            "] is not finite (allowed: finite numbers)");
  }
  return v;
}

py::array_t<std::uint8_t> image_array(std::vector<std::uint8_t>& rgba, int w, int h) {
  py::array_t<std::uint8_t> a({py::ssize_t{h}, py::ssize_t{w}, py::ssize_t{4}});
  std::memcpy(a.mutable_data(), rgba.data(), rgba.size());
  return a;
}

// --- the interpreter's part in long work ----------------------------------------------------

// A Ctrl-C (or any signal handler that raised) since the last look: true to go on. Takes
// the interpreter's lock (called with or without it).
bool no_signal() {
  py::gil_scoped_acquire lock;
  return PyErr_CheckSignals() == 0;
}

// Writing a file: the write errors (std::runtime_error "cannot write ...") as OSError.
template <class F>
auto writing(F&& f) {
  try {
    return f();
  } catch (const SceneError&) {
    throw;
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::runtime_error& e) {
    PyErr_SetString(PyExc_OSError, e.what());
    throw py::error_already_set();
  }
}

void without_gil(const std::function<void()>& work) {
  py::gil_scoped_release release;
  work();
}

// --- the bound classes ----------------------------------------------------------------------

struct PyScene {
  Scene scene;
};

Scene changed(const Scene& scene, const std::string& key, const py::handle& value, bool live_only,
              const char* origin) {
  return apply_changes(scene, {{key, toml_text(value)}}, origin, live_only);
}

// A scene value as Python: looked up in the resolved scene's JSON.
py::object scene_value(const Scene& scene, const std::string& key) {
  const auto names = scene_key_names();
  if (key == "camera.preset")
    throw SceneError(
        "camera.preset is not kept: it sets camera.azimuth and camera.elevation "
        "(get those)");
  if (std::find(names.begin(), names.end(), key) == names.end())
    throw SceneError("unknown key '" + key + "' (allowed: the keys of `floc keys`)");
  py::object value = py::module_::import("json").attr("loads")(resolved_json(scene));
  std::size_t from = 0;
  for (;;) {
    const std::size_t dot = key.find('.', from);
    value = value[py::str(key.substr(from, dot - from))];
    if (dot == std::string::npos) return value;
    from = dot + 1;
  }
}

class PySimulation {
 public:
  explicit PySimulation(const PyScene& scene) {
    try {
      live_ = std::make_unique<LiveSimulation>(scene.scene, no_signal, without_gil);
    } catch (const Stopped&) {
      throw py::error_already_set();  // the KeyboardInterrupt the signal check raised
    }
  }
  explicit PySimulation(std::unique_ptr<LiveSimulation> live) : live_(std::move(live)) {}

  void step(std::int64_t n) {
    if (n < 0) throw py::value_error("n = " + std::to_string(n) + " (allowed: n >= 0)");
    const std::int64_t now = live().sim().step();
    if (n > std::numeric_limits<std::int64_t>::max() / 2 - now)
      throw py::value_error("n = " + std::to_string(n) + " steps from step " + std::to_string(now) +
                            " (allowed: at most 2^62 steps in all)");
    go_to(now + n);
  }
  void run(double until) {
    const Simulation& sim = live().sim();
    if (!std::isfinite(until) || until < sim.time())
      throw py::value_error("until = " + shortest_float_text(until) +
                            " s (allowed: a time at or after the simulation's, t = " +
                            shortest_float_text(sim.time()) + " s)");
    const double steps = until / sim.config().integrator.dt;
    if (steps > 4.6e18)
      throw py::value_error("until = " + shortest_float_text(until) + " s is " +
                            shortest_float_text(steps) +
                            " steps of integrator.dt (allowed: at most 2^62 steps)");
    go_to(live_->step_of(until));
  }
  // The simulation for a call that holds the interpreter's lock throughout; a simulation that
  // another thread is stepping (without the lock) is refused, not changed under it.
  LiveSimulation& live() {
    if (busy_) throw std::runtime_error("the simulation is stepping in another thread");
    return *live_;
  }
  const LiveSimulation& live() const { return const_cast<PySimulation*>(this)->live(); }

 private:
  void go_to(std::int64_t target) {
    LiveSimulation& l = live();
    busy_ = true;
    struct Free {
      std::atomic<bool>& busy;
      ~Free() { busy = false; }
    } free{busy_};
    if (!l.advance_to(target, no_signal, without_gil)) throw py::error_already_set();
  }
  std::unique_ptr<LiveSimulation> live_;
  std::atomic<bool> busy_{false};
};

class PyRenderer {
 public:
  PyRenderer(const PyScene& scene, std::optional<std::pair<int, int>> size,
             const std::string& egl_device) {
    const Scene& s = scene.scene;
    const auto [w, h] = size.value_or(std::pair{s.render.width, s.render.height});
    // The same limits as render.width and render.height.
    Scene sized = apply_changes(
        s, {{"render.width", std::to_string(w)}, {"render.height", std::to_string(h)}},
        "Renderer size", false);
    width_ = sized.render.width;
    height_ = sized.render.height;
    if (const std::string problem = egl_device_problem(egl_device); !problem.empty())
      throw py::value_error("egl_device = \"" + egl_device + "\": " + problem);
    context_ = std::make_unique<EglContext>(egl_device);
    const int msaa = s.frames.msaa > 0 ? s.frames.msaa : context_->software() ? 1 : 4;
    renderer_ = std::make_unique<Renderer>(*context_, width_, height_, msaa);
  }

  py::array_t<std::uint8_t> render(PySimulation& sim, const py::dict& set, double movie_time) {
    LiveSimulation& live = sim.live();
    RenderSettings settings = live.render_settings();
    if (!set.empty()) {
      std::vector<std::pair<std::string, std::string>> changes;
      for (const auto& [key, value] : set) changes.emplace_back(py::str(key), toml_text(value));
      Scene s = apply_changes(live.scene(), changes, "Renderer.render", true);
      check_color_columns(s, nullptr, "");
      settings = s.render;
      if (settings.overlay.plot_t_max <= 0) settings.overlay.plot_t_max = s.run.duration;
    }
    settings.width = width_;
    settings.height = height_;
    settings.samples = renderer_->samples();
    const FrameData frame = live.frames().frame(live.sim(), settings);
    std::vector<std::uint8_t> rgba;
    int w = 0, h = 0;
    {
      py::gil_scoped_release release;
      context_->make_current();
      renderer_->render(frame, settings, movie_time);
      renderer_->read_pixels(rgba, &w, &h);
    }
    return image_array(rgba, w, h);
  }
  int width() const { return width_; }
  int height() const { return height_; }
  std::string gl() const { return renderer_->vendor() + " " + renderer_->renderer(); }

 private:
  int width_ = 0, height_ = 0;
  std::unique_ptr<EglContext> context_;
  std::unique_ptr<Renderer> renderer_;
};

class PyMovie {
 public:
  PyMovie(const std::string& path, const PyScene& scene, const std::string& egl_device)
      : scene_(scene.scene) {
    const std::filesystem::path p(path);
    std::string ext = p.extension().string();
    if (ext != ".mp4")
      throw py::value_error("movie " + path + ": floc writes MP4 (allowed: a name ending in .mp4)");
    scene_.output.movie = p.filename().string();
    scene_.output.png = false;
    scene_.output.still = false;
    scene_.output.trajectory.clear();
    dir_ = p.parent_path().empty() ? "." : p.parent_path().string();
    path_ = path;
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec) throw OutputError("cannot create " + dir_ + ": " + ec.message());
    recorder_ = std::make_unique<Recorder>(scene_, egl_device, true);
    writing([&] { recorder_->open(dir_); });
  }
  void add(PySimulation& sim) {
    if (!recorder_) throw py::value_error("the movie " + path_ + " is closed");
    LiveSimulation& live = sim.live();
    if (live.sim().config().model.agents != scene_.sim.model.agents)
      throw py::value_error(
          "the simulation has " + std::to_string(live.sim().config().model.agents) +
          " agents, the movie's scene " + std::to_string(scene_.sim.model.agents));
    RenderSettings settings = live.render_settings();
    settings.width = scene_.render.width;
    settings.height = scene_.render.height;
    FrameData frame = live.frames().frame(live.sim(), settings);
    writing([&] {
      py::gil_scoped_release release;
      recorder_->consume(std::move(frame), settings);
    });
  }
  // Finishes the movie; `ok` = false (an exception in the with-block) leaves no movie.
  std::string close(bool ok) {
    if (!recorder_) return path_;
    std::unique_ptr<Recorder> r = std::move(recorder_);
    const int frames = closed_frames_ = r->frames_in();
    if (!ok || frames == 0) {
      r.reset();  // an unfinished movie's .part goes with its encoder
      if (ok) throw py::value_error("the movie " + path_ + " has no frame (add(sim) adds one)");
      return path_;
    }
    writing([&] {
      py::gil_scoped_release release;
      r->finish(JobEnd::kComplete);
    });
    if (r->failed()) {
      PyErr_SetString(PyExc_OSError, ("the movie " + path_ + " could not be written").c_str());
      throw py::error_already_set();
    }
    return path_;
  }
  int frames() const { return recorder_ ? recorder_->frames_in() : closed_frames_; }

 private:
  int closed_frames_ = 0;
  Scene scene_;
  std::string dir_, path_;
  std::unique_ptr<Recorder> recorder_;
};

struct State {
  std::int64_t step;
  double time;
  py::array_t<double> positions, velocities;
  double box;
};

class PyTrajectory {
 public:
  PyTrajectory(const std::string& path, double dt) : reader_(open_trajectory(path, dt)) {}
  std::optional<State> next() {
    TrajectoryFrame frame;
    bool more = false;
    {
      py::gil_scoped_release release;
      more = reader_->next(frame);
    }
    if (!more) return std::nullopt;
    return State{frame.step, frame.time, to_array(frame.position), to_array(frame.velocity),
                 reader_->header().box};
  }
  const TrajectoryHeader& header() const { return reader_->header(); }

 private:
  std::unique_ptr<TrajectoryReader> reader_;
};

class PyTrajectoryWriter {
 public:
  PyTrajectoryWriter(const std::string& path, const PyScene& scene, bool compress) : path_(path) {
    if (!trajectory_extension_known(path))
      throw py::value_error("trajectory " + path +
                            ": unknown format (allowed: a name ending in .h5 or .xyz)");
    const Scene& s = scene.scene;
    TrajectoryMeta meta;
    meta.agents = s.sim.model.agents;
    meta.box = s.sim.model.box;
    meta.dt = s.sim.integrator.dt;
    meta.speed = s.sim.model.speed;
    meta.scene_toml = resolved_toml(s);
    meta.creator_version = FLOC_VERSION;
    meta.compress = compress;
    agents_ = meta.agents;
    writer_ = writing([&] { return open_trajectory_writer(path, meta); });
  }
  void write_simulation(const PySimulation& sim) {
    const Simulation& s = sim.live().sim();
    check_open();
    if (s.config().model.agents != agents_)
      throw py::value_error("the simulation has " + std::to_string(s.config().model.agents) +
                            " agents, the trajectory " + std::to_string(agents_));
    check_next(s.step(), s.time());
    writing([&] {
      writer_->write(s.step(), s.time(), s.state().position, s.state().velocity,
                     s.efficiency().value);
    });
    last_time_ = s.time();
    ++frames_;
  }
  void write_arrays(std::int64_t step, double time, const py::handle& positions,
                    const py::handle& velocities) {
    check_open();
    check_next(step, time);
    const Vec3Array x = from_array(positions, agents_, "positions");
    const Vec3Array v = from_array(velocities, agents_, "velocities");
    writing([&] { writer_->write(step, time, x, v, std::nan("")); });
    last_time_ = time;
    ++frames_;
  }
  void close(bool ok) {
    if (!writer_) return;
    std::unique_ptr<TrajectoryWriter> w = std::move(writer_);
    if (ok && frames_ == 0) {
      w->close_incomplete();
      std::error_code ec;
      std::filesystem::remove(path_ + ".part", ec);
      throw py::value_error("the trajectory " + path_ + " has no state (write(sim) adds one)");
    }
    writing([&] {
      if (ok) {
        w->close(path_);
      } else {
        w->close_incomplete();
      }
    });
  }

 private:
  void check_open() const {
    if (!writer_) throw py::value_error("the trajectory " + path_ + " is closed");
  }
  // What a reader accepts: steps from 0, finite times, each after the one before.
  void check_next(std::int64_t step, double time) const {
    if (step < 0) throw py::value_error("step = " + std::to_string(step) + " (allowed: step >= 0)");
    if (!std::isfinite(time))
      throw py::value_error("time = " + shortest_float_text(time) + " (allowed: a finite time)");
    if (frames_ > 0 && !(time > last_time_))
      throw py::value_error("time = " + shortest_float_text(time) +
                            " s is not after the last "
                            "state's " +
                            shortest_float_text(last_time_) + " s (allowed: increasing times)");
  }
  std::string path_;
  int agents_ = 0;
  int frames_ = 0;
  double last_time_ = 0;
  std::unique_ptr<TrajectoryWriter> writer_;
};

}  // namespace
}  // namespace floc::python

PYBIND11_MODULE(_core, m) {
  using namespace floc;
  using namespace floc::python;
  m.doc() = "floc's engine, renderer and trajectories (the compiled part of `import floc`)";
  set_ffmpeg_log_verbose(false);  // the encoder's statistics are not the caller's output

  // Errors carry floc's one-line messages.
  static py::exception<SceneError> scene_error(m, "SceneError", PyExc_ValueError);
  static py::exception<NonFiniteError> non_finite(m, "NonFiniteError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SceneError& e) {
      scene_error(e.what());
    } catch (const NonFiniteError& e) {
      non_finite(e.what());
    } catch (const TrajectoryError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const CheckpointError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const PlacementError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const OutputError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  py::class_<PyScene>(m, "Scene")
      .def(py::init([] { return PyScene{parse_scene("", "<defaults>")}; }),
           "A scene with every key at its default.")
      .def_static(
          "load",
          [](const std::string& path, const std::vector<std::string>& set) {
            return PyScene{load_scene(path, set)};
          },
          py::arg("path"), py::arg("set") = std::vector<std::string>{},
          "Reads a scene file; `set`: \"key=value\" overrides, as --set.")
      .def_static(
          "from_toml",
          [](const std::string& text, const std::string& origin) {
            return PyScene{parse_scene(text, origin)};
          },
          py::arg("text"), py::arg("origin") = "<string>",
          "A scene from TOML text; `origin` names it in errors.")
      .def(
          "set",
          [](PyScene& s, const std::string& key, const py::handle& value) -> PyScene& {
            s.scene = changed(s.scene, key, value, false, "Scene.set");
            return s;
          },
          py::arg("key"), py::arg("value"),
          "Sets a key, validated as --set (SceneError, one line); returns the scene.")
      .def(
          "get", [](const PyScene& s, const std::string& key) { return scene_value(s.scene, key); },
          py::arg("key"), "A key's value in the resolved scene.")
      .def(
          "toml", [](const PyScene& s) { return resolved_toml(s.scene); },
          "The resolved scene as TOML (every key, its events).")
      .def_property_readonly("name", [](const PyScene& s) { return s.scene.name; })
      .def_property_readonly("file", [](const PyScene& s) { return s.scene.file; })
      .def_static(
          "keys", [] { return scene_key_names(); }, "Every key's name, as `floc keys`.")
      .def("copy", [](const PyScene& s) { return PyScene{s.scene}; });

  m.def("describe_keys", &describe_keys, py::arg("prefix") = "", py::arg("live_only") = false,
        "`floc keys`: each key with its default, range and meaning; (live) keys marked.");
  m.def("live_keys", &live_key_names, "The keys Simulation.set and [[events]] may change.");
  m.def("shipped_scene_dir",
        [] { return data_directory("scenes", "FLOC_SCENE_DIR", FLOC_SCENE_DIR); });

  py::class_<PySimulation>(m, "Simulation")
      .def(py::init<const PyScene&>(), py::arg("scene"),
           "The start `floc run` makes of the scene (an ordered start equilibrated).")
      .def_static(
          "from_checkpoint",
          [](const std::string& path) {
            return std::make_unique<PySimulation>(LiveSimulation::from_checkpoint(path));
          },
          py::arg("path"), "The state a checkpoint.floc holds (floc run's, or save_checkpoint's).")
      .def("step", &PySimulation::step, py::arg("n") = 1, "Advances n steps.")
      .def("run", &PySimulation::run, py::arg("until"),
           "Advances to the step nearest the time `until` (s).")
      .def_property_readonly("time", [](const PySimulation& s) { return s.live().sim().time(); })
      .def_property_readonly("steps", [](const PySimulation& s) { return s.live().sim().step(); })
      .def_property_readonly(
          "agents", [](const PySimulation& s) { return s.live().sim().config().model.agents; })
      .def_property_readonly(
          "box", [](const PySimulation& s) { return s.live().sim().config().model.box; })
      .def_property_readonly(
          "positions",
          [](const PySimulation& s) { return to_array(s.live().sim().state().position); },
          "(N, 3) float64, agent order, wrapped into [0, L): a copy.")
      .def_property_readonly(
          "velocities",
          [](const PySimulation& s) { return to_array(s.live().sim().state().velocity); },
          "(N, 3) float64, agent order: a copy.")
      .def(
          "set_positions",
          [](PySimulation& s, const py::handle& a) {
            s.live().set_positions(
                from_array(a, s.live().sim().config().model.agents, "positions"));
          },
          py::arg("positions"), "(N, 3) finite numbers; wrapped into the cube.")
      .def(
          "set_velocities",
          [](PySimulation& s, const py::handle& a) {
            s.live().set_velocities(
                from_array(a, s.live().sim().config().model.agents, "velocities"));
          },
          py::arg("velocities"), "(N, 3) finite numbers.")
      .def(
          "efficiency", [](const PySimulation& s) { return s.live().sim().efficiency().value; },
          "E = |sum v| / (N v0).")
      .def(
          "heading",
          [](const PySimulation& s) {
            const auto h = s.live().sim().efficiency().heading;
            py::array_t<double> a(3);
            std::copy(h.begin(), h.end(), a.mutable_data());
            return a;
          },
          "The flock's mean heading, a unit vector.")
      .def(
          "set",
          [](PySimulation& s, const std::string& key, const py::handle& value) {
            s.live().set(key, toml_text(value));
          },
          py::arg("key"), py::arg("value"), "Changes a live key from now on, as an [[event]].")
      .def(
          "get",
          [](const PySimulation& s, const std::string& key) {
            return scene_value(s.live().scene(), key);
          },
          py::arg("key"), "A key's value in the scene in force now.")
      .def_property_readonly(
          "scene", [](const PySimulation& s) { return PyScene{s.live().scene()}; },
          "The scene in force now (a copy).")
      .def(
          "save_checkpoint",
          [](const PySimulation& s, const std::string& path) {
            writing([&] { s.live().save_checkpoint(path); });
          },
          py::arg("path"), "Writes a checkpoint that start.from and from_checkpoint read.");

  py::class_<PyRenderer>(m, "Renderer")
      .def(py::init<const PyScene&, std::optional<std::pair<int, int>>, const std::string&>(),
           py::arg("scene"), py::arg("size") = py::none(), py::arg("egl_device") = "",
           "An off-screen renderer (EGL) of frames of the scene's size, or (width, height).")
      .def("render", &PyRenderer::render, py::arg("sim"), py::arg("set") = py::dict(),
           py::arg("movie_time") = 0.0,
           "The frame of the simulation's state: (H, W, 4) uint8 RGBA, rows top-down. `set`: "
           "live keys for this frame ({\"camera.azimuth\": 30}).")
      .def_property_readonly("width", &PyRenderer::width)
      .def_property_readonly("height", &PyRenderer::height)
      .def_property_readonly("gl", &PyRenderer::gl);

  py::class_<PyMovie>(m, "MovieWriter")
      .def(py::init<const std::string&, const PyScene&, const std::string&>(), py::arg("path"),
           py::arg("scene"), py::arg("egl_device") = "")
      .def("add", &PyMovie::add, py::arg("sim"))
      .def("close", &PyMovie::close, py::arg("ok") = true)
      .def_property_readonly("frames", &PyMovie::frames);

  py::class_<State>(m, "State")
      .def_readonly("step", &State::step)
      .def_readonly("time", &State::time)
      .def_readonly("positions", &State::positions)
      .def_readonly("velocities", &State::velocities)
      .def_readonly("box", &State::box)
      .def("__repr__", [](const State& s) {
        return "<floc.State t = " + shortest_float_text(s.time) + " s, step " +
               std::to_string(s.step) + ">";
      });

  py::class_<PyTrajectory>(m, "TrajectoryReader")
      .def(py::init<const std::string&, double>(), py::arg("path"), py::arg("dt") = 0.0)
      .def("next", &PyTrajectory::next)
      .def_property_readonly("format", [](const PyTrajectory& t) { return t.header().format; })
      .def_property_readonly("agents", [](const PyTrajectory& t) { return t.header().agents; })
      .def_property_readonly("box", [](const PyTrajectory& t) { return t.header().box; })
      .def_property_readonly("dt", [](const PyTrajectory& t) { return t.header().dt; })
      .def_property_readonly("scene_toml",
                             [](const PyTrajectory& t) { return t.header().scene_toml; });

  py::class_<PyTrajectoryWriter>(m, "TrajectoryWriter")
      .def(py::init<const std::string&, const PyScene&, bool>(), py::arg("path"), py::arg("scene"),
           py::arg("compress") = true)
      .def("write", &PyTrajectoryWriter::write_simulation, py::arg("sim"))
      .def("write_arrays", &PyTrajectoryWriter::write_arrays, py::arg("step"), py::arg("time"),
           py::arg("positions"), py::arg("velocities"))
      .def("close", &PyTrajectoryWriter::close, py::arg("ok") = true);

  m.def(
      "encode_png",
      [](const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& a) {
        if (a.ndim() != 3 || a.shape(2) != 4 || a.shape(0) < 1 || a.shape(1) < 1)
          throw py::value_error("an image is an (H, W, 4) uint8 array with H, W >= 1");
        const std::string png =
            encode_png(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)), a.data(), false);
        return py::bytes(png);
      },
      py::arg("rgba"), "PNG bytes of an (H, W, 4) RGBA image.");
  m.attr("version") = FLOC_VERSION;
  m.attr("built_exe") = FLOC_BUILT_EXE;  // the build tree's floc, for the jobs
}
