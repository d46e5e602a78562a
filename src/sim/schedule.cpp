#include "sim/schedule.h"

#include <algorithm>
#include <cmath>

namespace floc {

std::vector<double> frame_times(double start, double end, int count, bool geometric) {
  std::vector<double> t;
  if (count <= 1) return {end};
  t.reserve(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    const double f = static_cast<double>(k) / (count - 1);
    t.push_back(geometric ? start * std::pow(end / start, f) : start + f * (end - start));
  }
  t.back() = end;
  return t;
}

std::vector<double> trail_times(double t, double trail, int samples, double t_min) {
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(samples));
  for (int s = 0; s < samples; ++s) {
    const double age = samples > 1 ? trail * (samples - 1 - s) / (samples - 1) : 0.0;
    out.push_back(std::max(t_min, t - age));
  }
  return out;
}

}  // namespace floc
