#include "pipeline/frame_builder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "analysis/neighbourhood.h"

namespace floc {

TrailSample TrailSample::of(const Snapshot& state) {
  TrailSample out{state.step, state.time, {}};
  interleave(*state.position, out.position);
  return out;
}

void EfficiencyHistory::log(double t, double e) {
  if (t_.empty() || t > t_.back()) {
    t_.push_back(t);
    e_.push_back(e);
  }
}

void EfficiencyHistory::add_frame(double t, double e, double span) {
  if (t_.empty() || (t > t_.back() && (t >= 1.002 * t_.back() || t - t_.back() >= 1e-3 * span))) {
    t_.push_back(t);
    e_.push_back(e);
  }
}

void EfficiencyHistory::clear() {
  t_.clear();
  e_.clear();
}

void EfficiencyHistory::assign(std::vector<double> t, std::vector<double> e) {
  t_ = std::move(t);
  e_ = std::move(e);
}

namespace {

const char* quantity_label(ColorMode mode) {
  switch (mode) {
    case ColorMode::kSpeed:
      return "speed (m/s)";
    case ColorMode::kZ:
      return "z (m)";
    case ColorMode::kNeighbours:
      return "neighbours within R";
    case ColorMode::kLocalOrder:
      return "local order";
    case ColorMode::kNearest:
      return "nearest neighbour (m)";
    default:
      return "";
  }
}

// The finite values' smallest and largest; (0, 1) when there are none. A single value v is
// widened to (v - 0.5, v + 0.5) so that it sits mid-scale.
std::pair<double, double> span_of(const std::vector<float>& v) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (float x : v)
    if (std::isfinite(x)) {
      lo = std::min(lo, static_cast<double>(x));
      hi = std::max(hi, static_cast<double>(x));
    }
  if (!(lo <= hi)) return {0, 1};
  if (lo == hi) return {lo - 0.5, hi + 0.5};
  return {lo, hi};
}

using Vec3d = std::array<double, 3>;

// The mean over the agents of each one's minimum-image step from `a` to `b` (N x 3 each).
Vec3d mean_step(const std::vector<float>& a, const std::vector<float>& b, double box) {
  Vec3d sum{};
  const std::size_t n = std::min(a.size(), b.size()) / 3;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < 3; ++c) {
      const double d = static_cast<double>(b[3 * i + c]) - a[3 * i + c];
      sum[c] += d - box * std::round(d / box);
    }
  for (double& x : sum) x /= static_cast<double>(std::max<std::size_t>(n, 1));
  return sum;
}

}  // namespace

void FrameBuilder::move_with_flock(const FrameInputs& in, FrameData& frame) {
  const std::size_t S = in.trail.size();
  if (S == 0) return;
  const TrailSample& now = *in.trail.back();
  const auto n = static_cast<std::size_t>(agents_);
  // Where the flock was at each trail sample relative to now: the samples are close in time
  // (every agent's step between two is far less than half the box), so minimum images add up
  // to the flock's path.
  std::vector<Vec3d> rel(S);
  for (std::size_t s = S - 1; s-- > 0;) {
    const Vec3d d = mean_step(in.trail[s]->position, in.trail[s + 1]->position, box_);
    for (std::size_t c = 0; c < 3; ++c) rel[s][c] = rel[s + 1][c] - d[c];
  }
  Vec3d velocity{};
  double fastest = 0;
  if (in.velocity && in.velocity->size() >= 3 * n) {
    for (std::size_t i = 0; i < n; ++i) {
      const float* v = in.velocity->data() + 3 * i;
      for (std::size_t c = 0; c < 3; ++c) velocity[c] += v[c] / static_cast<double>(n);
      fastest = std::max(
          fastest, std::sqrt(static_cast<double>(v[0]) * v[0] + static_cast<double>(v[1]) * v[1] +
                             static_cast<double>(v[2]) * v[2]));
    }
  }
  // The displacement since the first frame, at "now": from the last frame's, through this
  // frame's trail when it reaches back to the last frame's "now"; across a gap wider than the
  // trail by minimum images when no agent can have moved half the box, else by the mean
  // velocities at both ends (an ordered flock's hardly changes).
  Vec3d offset{};
  if (track_ && track_->time <= now.time) {
    std::size_t k = S;
    for (std::size_t s = 0; s < S; ++s)
      if (in.trail[s]->time == track_->time) k = s;
    if (k < S) {
      for (std::size_t c = 0; c < 3; ++c) offset[c] = track_->offset[c] - rel[k][c];
    } else {
      const TrailSample& first = *in.trail.front();
      const double gap = first.time - track_->time;
      Vec3d d{};
      if (gap * fastest < 0.45 * box_) {
        d = mean_step(track_->position, first.position, box_);
      } else {
        for (std::size_t c = 0; c < 3; ++c) d[c] = 0.5 * gap * (track_->velocity[c] + velocity[c]);
      }
      for (std::size_t c = 0; c < 3; ++c) offset[c] = track_->offset[c] + d[c] - rel[0][c];
    }
  }
  for (double& x : offset) x -= box_ * std::floor(x / box_);
  track_ = FlockTrack{now.time, now.position, velocity, offset};
  // Every sample moved back by where the flock was then, and wrapped into the cube again.
  const auto box = static_cast<float>(box_);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t s = 0; s < S; ++s)
      for (std::size_t c = 0; c < 3; ++c) {
        float& p = frame.trail[(i * S + s) * 3 + c];
        const double q = static_cast<double>(p) - (offset[c] + rel[s][c]);
        const auto w = static_cast<float>(q - box_ * std::floor(q / box_));
        p = w < box ? w : 0.0f;
      }
}

void FrameBuilder::color_agents(const FrameInputs& in, FrameData& frame) {
  const AgentColoring& c = in.coloring;
  if (!colors_by_quantity(c.mode) || in.trail.empty()) return;
  const std::vector<float>& p = in.trail.back()->position;
  const std::vector<float> none;
  const std::vector<float>& v = in.velocity ? *in.velocity : none;
  const auto n = static_cast<std::size_t>(agents_);
  std::vector<float>& out = frame.color_value;
  switch (c.mode) {
    case ColorMode::kSpeed:
      out.assign(n, std::numeric_limits<float>::quiet_NaN());
      if (v.size() >= 3 * n)
        for (std::size_t i = 0; i < n; ++i)
          out[i] = std::sqrt(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] +
                             v[3 * i + 2] * v[3 * i + 2]);
      break;
    case ColorMode::kZ:
      out.resize(n);
      for (std::size_t i = 0; i < n; ++i) out[i] = p[3 * i + 2];
      break;
    case ColorMode::kNeighbours:
      out = neighbour_counts(p, box_, c.cutoff);
      break;
    case ColorMode::kLocalOrder:
      out = local_order(p, v, box_, c.cutoff);
      break;
    case ColorMode::kNearest:
      out = nearest_distances(p, box_);
      break;
    case ColorMode::kColumn:
      out.assign(n, std::numeric_limits<float>::quiet_NaN());
      if (in.column && in.column->size() >= n)
        std::copy(in.column->begin(), in.column->begin() + static_cast<std::ptrdiff_t>(n),
                  out.begin());
      break;
    default:
      return;
  }
  ColorScale& scale = frame.color_scale;
  scale.label = c.mode == ColorMode::kColumn ? c.column : quantity_label(c.mode);
  std::pair<double, double> range = span_of(out);
  // A range per quantity, and per column of a file.
  const std::pair<int, std::string> which{static_cast<int>(c.mode), c.column};
  switch (c.range.kind) {
    case ColorRange::Kind::kFixed:
      range = {c.range.lo, c.range.hi};
      break;
    case ColorRange::Kind::kFrame:
      scale.note = "range of this frame";
      break;
    case ColorRange::Kind::kFirst:
      range = first_range_.try_emplace(which, range).first->second;
      scale.note = "range of the first frame";
      break;
    case ColorRange::Kind::kAuto:
      if (c.mode == ColorMode::kZ) {
        range = {0, box_};
      } else if (c.mode == ColorMode::kLocalOrder) {
        range = {0, 1};
      } else if (c.mode == ColorMode::kNeighbours) {
        range = {0, std::max(1.0, range.second)};
        scale.note = "range of this frame";
      } else {
        scale.note = "range of this frame";
      }
      break;
  }
  scale.lo = range.first;
  scale.hi = range.second;
}

FrameData FrameBuilder::build(const FrameInputs& given, const EfficiencyHistory& history) {
  // A sample taken twice (a trail of 0 s, or samples closer together than the states kept)
  // draws nothing the first one does not: each state once.
  const FrameInputs* inputs = &given;
  FrameInputs unique;
  for (std::size_t s = 1; s < given.trail.size(); ++s)
    if (given.trail[s] == given.trail[s - 1]) {
      unique = given;
      unique.trail.clear();
      unique.age.clear();
      for (std::size_t k = 0; k < given.trail.size(); ++k)
        if (k == 0 || given.trail[k] != given.trail[k - 1]) {
          unique.trail.push_back(given.trail[k]);
          unique.age.push_back(given.age[k]);
        }
      inputs = &unique;
      break;
    }
  const FrameInputs& in = *inputs;
  FrameData frame;
  const auto n = static_cast<std::size_t>(agents_);
  const std::size_t S = in.trail.size();
  frame.time = in.time;
  frame.box = box_;
  frame.agents = agents_;
  frame.samples = static_cast<int>(S);
  // Agent-major: each agent's samples side by side, as the trail geometry reads them.
  frame.trail.resize(n * S * 3);
  for (std::size_t s = 0; s < S; ++s) {
    const std::vector<float>& p = in.trail[s]->position;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < 3; ++c) frame.trail[(i * S + s) * 3 + c] = p[3 * i + c];
  }
  frame.trail_age = in.age;
  if (in.velocity) frame.velocity = *in.velocity;
  frame.efficiency = in.efficiency.value;
  frame.heading = in.efficiency.heading;
  frame.history_t = history.t();
  frame.history_e = history.e();
  if (frame.history_t.empty() || frame.history_t.back() < in.time) {
    frame.history_t.push_back(in.time);
    frame.history_e.push_back(in.efficiency.value);
  }
  frame.parameters = in.parameters;
  if (!in.highlight.empty()) {
    frame.highlighted.assign(n, 0);
    for (int i : in.highlight)
      if (i >= 0 && static_cast<std::size_t>(i) < n)
        frame.highlighted[static_cast<std::size_t>(i)] = 1;
    frame.others_trail = static_cast<float>(in.others_trail);
  }
  color_agents(in, frame);  // of the agents where they are, before any change of frame
  if (in.view == CameraFrame::kFlock)
    move_with_flock(in, frame);
  else
    track_.reset();  // a later switch to the flock frame starts from that frame
  return frame;
}

}  // namespace floc
