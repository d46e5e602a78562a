#pragma once
// The one producer of FrameData: a state of the flock, the trail samples before it and the
// E(t) history become everything one frame draws. `floc render`, `render --from`,
// `floc snapshot` and `floc serve` all make their frames here, so the same state, trail and
// history give the same FrameData, and the renderer the same pixels, in every command.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/pipeline.h"
#include "render/frame_data.h"
#include "render/render_settings.h"

namespace floc {

/// One state's positions as a trail keeps them: N interleaved (x, y, z) floats.
struct TrailSample {
  std::int64_t step = 0;
  double time = 0;
  std::vector<float> position;  ///< N x 3
  static TrailSample of(const Snapshot& state);
};

/// The plot's E(t) curve: points logged at chosen states (log-spaced steps, a file's stored
/// series) plus, optionally, the frames drawn so far, thinned so the curve stays small.
class EfficiencyHistory {
 public:
  /// A logged point; ignored unless later than the last point.
  void log(double t, double e);
  /// A drawn frame's point, kept when it is at least 0.2% later than the last point or a
  /// thousandth of `span` after it.
  void add_frame(double t, double e, double span);
  void clear();
  const std::vector<double>& t() const { return t_; }
  const std::vector<double>& e() const { return e_; }
  /// Checkpoints.
  void assign(std::vector<double> t, std::vector<double> e);

 private:
  std::vector<double> t_, e_;
};

/// How the agents of a frame are coloured (render.color and its keys), with what the
/// quantities need from the model.
struct AgentColoring {
  ColorMode mode = ColorMode::kHeading;
  ColorRange range;
  double cutoff = 0;   ///< R, for the neighbourhood quantities (m)
  std::string column;  ///< kColumn: the file's column, for the colour bar
  static AgentColoring of(const RenderSettings& render, double cutoff) {
    return {render.color_mode, render.color_range, cutoff, render.color_column};
  }
};

/// What one frame is made of, besides the history.
struct FrameInputs {
  double time = 0;                               ///< the state's time (s)
  Efficiency efficiency;                         ///< E and heading at that state
  std::vector<const TrailSample*> trail;         ///< oldest first, the last one "now"
  std::vector<float> age;                        ///< per trail sample, seconds before `time`
  const std::vector<float>* velocity = nullptr;  ///< N x 3 interleaved, the state's
  /// kColumn: the state's values of the file's column (N); none: every agent grey.
  const std::vector<float>* column = nullptr;
  std::vector<std::pair<std::string, std::string>> parameters;  ///< the text block
  AgentColoring coloring;
  CameraFrame view = CameraFrame::kLab;  ///< camera.frame
  std::vector<int> highlight;            ///< highlighted agents (sorted indices)
  double others_trail = 0;               ///< with highlights: the others' trail (s)
};

class FrameBuilder {
 public:
  /// `agents` and `box` of the source.
  FrameBuilder(int agents, double box) : agents_(agents), box_(box) {}
  /// The frame of `in` whose plot curve is `history` plus this frame's own point. Not const:
  /// a colour range "of the first frame" is the first built frame's, kept per quantity, and
  /// the flock frame follows the flock from the first frame built on.
  FrameData build(const FrameInputs& in, const EfficiencyHistory& history);

 private:
  void color_agents(const FrameInputs& in, FrameData& frame);
  void move_with_flock(const FrameInputs& in, FrameData& frame);

  int agents_;
  double box_;
  std::map<std::pair<int, std::string>, std::pair<double, double>> first_range_;
  /// The flock frame: the last frame's "now" sample, the flock's mean velocity then and its
  /// mean displacement since the first frame (m, modulo the box).
  struct FlockTrack {
    double time = 0;
    std::vector<float> position;
    std::array<double, 3> velocity{}, offset{};
  };
  std::optional<FlockTrack> track_;
};

}  // namespace floc
