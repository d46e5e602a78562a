#include "plot/ticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace floc {

double AxisScale::fraction(double v) const {
  if (log) return v > 0 ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) : 0;
  return (v - lo) / (hi - lo);
}

std::string format_tick(double v, double step) {
  if (v == 0) return "0";
  char buf[32];
  const double mag = std::abs(v);
  if (mag >= 1e5 || mag < 1e-3) {
    const int exponent = static_cast<int>(std::floor(std::log10(mag)));
    double mantissa = v / std::pow(10.0, exponent);
    mantissa = std::round(mantissa * 100) / 100;
    std::snprintf(buf, sizeof buf, "%ge%d", mantissa, exponent);
  } else {
    const int decimals = std::clamp(-static_cast<int>(std::floor(std::log10(step))), 0, 6);
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  }
  return buf;
}

double nice_step(double span, double count) {
  const double raw = span / std::max(count, 1.0);
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / decade;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * decade;
}

std::vector<Tick> linear_ticks(double lo, double hi, double count) {
  std::vector<Tick> ticks;
  const double step = nice_step(hi - lo, count);
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first; k * step <= hi + 1e-9 * step && ticks.size() < 64; ++k) {
    const double v = k * step;
    ticks.push_back({v, format_tick(v, step)});
  }
  return ticks;
}

std::vector<Tick> log_ticks(double lo, double hi, double max_labels) {
  const int first = static_cast<int>(std::ceil(std::log10(lo) - 1e-9));
  const int last = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
  if (last - first < 1) return linear_ticks(lo, hi, std::min(max_labels, 4.0));
  const int decades = last - first + 1;
  const int every = static_cast<int>(std::ceil(decades / std::max(max_labels, 1.0)));
  std::vector<Tick> ticks;
  for (int k = first - 1; k <= last; ++k) {
    const double decade = std::pow(10.0, k);
    if (k >= first && (k - first) % every == 0) ticks.push_back({decade, "1e" + std::to_string(k)});
    // Minor ticks would crowd a long axis; skip them when decades are narrow.
    if (decades <= 8)
      for (int m = 2; m <= 9; ++m)
        if (m * decade >= lo && m * decade <= hi) ticks.push_back({m * decade, ""});
  }
  return ticks;
}

std::vector<Tick> fitted_ticks(const AxisScale& axis, double length, double em,
                               const std::function<double(const std::string&)>& extent,
                               double most) {
  std::vector<Tick> ticks;
  auto at = [&](double v) { return std::clamp(axis.fraction(v), 0.0, 1.0) * length; };
  for (double count = std::clamp(std::floor(length / (3.0 * em)), 1.0, most);; --count) {
    ticks = axis.log ? log_ticks(axis.lo, axis.hi, count) : linear_ticks(axis.lo, axis.hi, count);
    double widest = 0, closest = length, last = -1e300;
    for (const Tick& t : ticks) {
      if (t.label.empty()) continue;
      widest = std::max(widest, extent(t.label));
      closest = std::min(closest, at(t.value) - last);
      last = at(t.value);
    }
    if (count <= 1 || widest + 1.5 * em <= closest) break;
  }
  return ticks;
}

}  // namespace floc
