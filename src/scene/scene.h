#pragma once
// Scene files (TOML) -> validated settings. Every key has a default, a range and a
// one-line doc (see `floc keys`); unknown keys and out-of-range values are errors that
// name the file, line, key, value and what is allowed.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/render_settings.h"
#include "sim/params.h"
#include "util/one_line.h"

namespace floc {

/// A scene that cannot be used; what() is one line "FILE:LINE: what is wrong (allowed: ...)".
class SceneError : public std::runtime_error {
 public:
  explicit SceneError(const std::string& what) : std::runtime_error(one_line(what)) {}
};

/// How long to run and how often to log.
struct RunSettings {
  double duration = 1e4;           ///< simulated seconds after t = 0
  int log_per_decade = 30;         ///< efficiency.tsv: points per decade of time
  double checkpoint_minutes = 10;  ///< wall-clock minutes between checkpoints; 0 = off
};

enum class FrameSpacing { kLinear, kLog };

/// When frames are taken and how much trail each one shows.
struct FrameSettings {
  int count = 300;  ///< render.frames
  int fps = 30;     ///< render.fps (movie playback rate)
  FrameSpacing spacing = FrameSpacing::kLinear;
  double start = 0;        ///< time of the first frame (s); log: > 0
  double end = 0;          ///< time of the last frame (s); 0 = run.duration
  double trail = 0.4;      ///< seconds of path behind each agent
  int trail_samples = 48;  ///< samples per trail
  /// MSAA samples; 0 = auto: 4 on a GPU, 1 on a software renderer (llvmpipe), where the
  /// shaders' own edge anti-aliasing looks the same at a quarter of the cost.
  int msaa = 0;
};

/// What is written.
struct OutputSettings {
  std::string movie = "movie.mp4";     ///< file name in the output dir; "" for none
  bool png = false;                    ///< also write numbered PNG frames
  int crf = 20;                        ///< x264 constant rate factor
  std::string preset = "veryfast";     ///< x264 preset
  std::string codec = "auto";          ///< "auto" (libx264, else built-in), "libx264", "mpeg4"
  bool still = false;                  ///< write still.png: early and late frames side by side
  bool still_letters = false;          ///< "(a)" and "(b)" above the still's panels
  int still_gap = 0;                   ///< pixels of background between the still's panels
  int png_compression = 1;             ///< zlib level of the PNG frames (0-9)
  std::string trajectory;              ///< "" = none; .h5 (H5MD) or .xyz (extended XYZ)
  double trajectory_every = 0;         ///< simulated seconds between states; 0 = "render"
  bool trajectory_compression = true;  ///< H5MD: deflate the positions and velocities
  bool structure = false;              ///< structure.tsv and gr.tsv (experiment/structure.h)
};

/// A start from a stored state instead of placement (and equilibration).
struct StartFrom {
  std::string path;  ///< a checkpoint.floc or a trajectory file; "" = a fresh start
  double time = -1;  ///< trajectories: the last state at or before this time; < 0 = the last
};

/// A scheduled change of live keys at a simulated time: `[[events]]` in a scene,
/// `t = 500.0` and `set = { "model.noise" = 30 }`. Validated like every key when the scene
/// is read (each event on top of the scene and the events before it).
struct SceneEvent {
  double time = 0;  ///< t (s), 0 <= t <= run.duration; takes effect at step event_step(t, dt)
  /// (key, value as TOML text) in key order, applied together; keys are live keys
  /// (is_live_key).
  std::vector<std::pair<std::string, std::string>> set;
};

/// A whole scene.
struct Scene {
  std::string file;  ///< path it was read from
  std::string name;  ///< file stem, for the default output dir
  SimConfig sim;
  RunSettings run;
  FrameSettings frames;
  RenderSettings render;
  OutputSettings output;
  StartFrom start_from;
  /// The keys the scene file and --set gave, in order (camera.preset not included).
  std::vector<std::string> given;
  /// Scheduled changes, in time order (ties in file order).
  std::vector<SceneEvent> events;
  /// Read for filming a trajectory (render --from): the agents render.highlight and
  /// overlay.labels name are checked against the file's count (check_agent_indices), not
  /// model.agents.
  bool agents_from_file = false;
};

/// The trail the frames keep: render.trail with render.trail_samples, or, with highlighted
/// agents and a longer render.highlight_trail, that long at the same sample spacing (at most
/// 4096 samples).
struct TrailWindow {
  double length = 0;  ///< s
  int samples = 2;
};
TrailWindow trail_window(const Scene& scene);

/// The highlighted agents' indices, sorted: render.highlight's ids, or its random ones drawn
/// by start.seed (the same on every machine).
std::vector<int> highlighted_agents(const Highlight& highlight, int agents, std::uint64_t seed);

/// Keys that may change while a run goes on (events, `floc serve`): model.noise, model.delay,
/// model.speed, model.cutoff, model.repulsion, render.trail, render.color, camera.* and
/// overlay.*.
bool is_live_key(const std::string& key);
std::vector<std::string> live_key_names();
/// What a key allows, as `floc keys` says it ("0 <= noise"); "" for an unknown key.
std::string key_allowed(const std::string& key);

/// The step at which an event at time `t` takes effect: the first step at or after t (a t
/// written as step * dt maps back to that step).
std::int64_t event_step(double t, double dt);

/// `scene` with `set` ((key, value as TOML text), as --set reads it) applied and everything
/// validated again, as a scene file would be; errors read "ORIGIN key=value: ...". With
/// `live_only`, keys that are not live are refused. Events are kept. Throws SceneError.
Scene apply_changes(const Scene& scene, const std::vector<std::pair<std::string, std::string>>& set,
                    const std::string& origin, bool live_only = true);

/// The scene as it stands at time `t`: every event with time <= t applied.
Scene scene_at(const Scene& scene, double t);

/// Reads `path` and applies `overrides` ("key=value", value read as TOML, or as a string
/// when it is not valid TOML). Throws SceneError.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {},
                 bool agents_from_file = false);

/// Throws SceneError when render.highlight or overlay.labels (in the scene or an event) name
/// an agent a trajectory of `agents` agents (`from` its path) does not have.
void check_agent_indices(const Scene& scene, int agents, const std::string& from);

/// Throws SceneError when render.color = "column:NAME" (in the scene or an event) names no
/// per-agent column of the trajectory rendered: `file_columns` are its columns (`from` its
/// path), or null for a simulation, which has none.
void check_color_columns(const Scene& scene, const std::vector<std::string>* file_columns,
                         const std::string& from);

/// Throws SceneError, with the estimate and the keys that drive it, when a job of `scene`
/// would not fit in this machine's memory (`renders`: with frames and trails). Called before
/// anything starts.
void check_fits_in_memory(const Scene& scene, bool renders);

/// A scene on top of another: `base_toml` (a resolved scene, e.g. the one a trajectory file
/// stores; errors name `base_origin`), then the keys of the scene file `path` (none if
/// empty), then `overrides`. The name is the stem of `path`, else of `base_origin`.
Scene load_scene_onto(const std::string& base_toml, const std::string& base_origin,
                      const std::string& path, const std::vector<std::string>& overrides);

/// Parses scene text (for tests); `origin` is used as the file name in errors.
Scene parse_scene(const std::string& text, const std::string& origin,
                  const std::vector<std::string>& overrides = {}, bool agents_from_file = false);

/// The fully resolved scene, every key with its value, as a JSON object.
std::string resolved_json(const Scene& scene);

/// The fully resolved scene as TOML.
std::string resolved_toml(const Scene& scene);

/// A double in its shortest exact decimal form, with a point or an exponent ("0.95",
/// "2.0", "1e-05").
std::string shortest_float_text(double v);

/// `floc keys`: every key whose name starts with `prefix` ("" for all; a section such as
/// "render", or the start of a key) with its default, doc and range; the live keys marked
/// "(live)". `live_only`: only those. "" when no key matches.
std::string describe_keys(const std::string& prefix = "", bool live_only = false);
/// Edit distance (insertions, deletions, substitutions) between two names, for "did you
/// mean".
std::size_t edit_distance(const std::string& a, const std::string& b);
/// The sections of the scene format, in order ("camera", "model", ...).
std::vector<std::string> key_sections();

/// The names of all keys ("model.agents", ...), in `floc keys` order.
std::vector<std::string> scene_key_names();

}  // namespace floc
