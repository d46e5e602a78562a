#pragma once
// FrameData: everything needed to draw one frame, as plain arrays (the seam between
// the simulation and the renderer, like MuJoCo's mjvScene). No behaviour.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace floc {

/// The scale of a per-agent quantity that colours the agents, for the colour bar.
struct ColorScale {
  std::string label;      ///< the quantity and its unit, "speed (m/s)"
  double lo = 0, hi = 1;  ///< the values at the two ends of the colormap
  std::string note;       ///< how the range was chosen when it changes ("range of this frame")
};

/// One frame's worth of simulation output.
struct FrameData {
  double time = 0;  ///< simulated time of the frame (s)
  double box = 50;  ///< side L of the periodic cube (m)
  int agents = 0;   ///< N
  int samples = 0;  ///< trail samples per agent, S (>= 1; the last one is "now")

  /// Trail sample positions, wrapped into [0, L), oldest first (N x S x 3).
  /// Consecutive samples of one agent are closer than L/2 in minimum image, so a
  /// jump of about L between them means the agent crossed a face of the cube.
  std::vector<float> trail;
  /// Age of each trail sample in seconds before `time`, oldest first (S); last is 0.
  std::vector<float> trail_age;
  /// Current velocity of each agent (N x 3), m/s.
  std::vector<float> velocity;
  /// With render.color = a quantity: its value per agent (N; NaN = none, drawn grey) and the
  /// range the colormap spans. Empty otherwise.
  std::vector<float> color_value;
  ColorScale color_scale;
  /// With render.highlight: 1 for each highlighted agent (N), whose trail is all of
  /// trail_age, while the others' is the last `others_trail` seconds. Empty otherwise.
  std::vector<std::uint8_t> highlighted;
  float others_trail = 0;

  double efficiency = 0;            ///< E = |sum v| / (N v0) at `time`
  std::array<double, 3> heading{};  ///< unit vector of sum v (0 when E = 0)
  /// E history up to and including `time` (the values logged so far), for the plot.
  std::vector<double> history_t;  ///< times (s)
  std::vector<double> history_e;  ///< E at those times

  /// Model parameters for the text block, as (label, formatted value) pairs,
  /// e.g. {"N", "200"}, {"v0", "5 m/s"}; drawn in this order.
  std::vector<std::pair<std::string, std::string>> parameters;
};

}  // namespace floc
