#include "sim/observables.h"

#include <cstdio>
#include <cstring>

#include <algorithm>
#include <cmath>

namespace floc {

Efficiency efficiency(const Vec3Array& v, double speed) {
  double sx = 0, sy = 0, sz = 0;
  for (std::size_t i = 0; i < v.x.size(); ++i) {
    sx += v.x[i];
    sy += v.y[i];
    sz += v.z[i];
  }
  Efficiency e;
  const double norm = std::sqrt(sx * sx + sy * sy + sz * sz);
  e.value = norm / (static_cast<double>(v.x.size()) * speed);
  if (norm > 0) e.heading = {sx / norm, sy / norm, sz / norm};
  return e;
}

std::vector<std::int64_t> log_steps(double dt, std::int64_t total_steps, int per_decade) {
  std::vector<std::int64_t> steps{0};
  const double t_end = static_cast<double>(total_steps) * dt;
  // Start at the first decade point not before dt, so the list never grows without bound.
  const auto first = static_cast<long>(std::floor(per_decade * std::log10(dt)));
  for (long i = first;; ++i) {
    const double t = std::pow(10.0, static_cast<double>(i) / per_decade);
    if (t > t_end * (1 + 1e-12)) break;
    // First step at or after t (a relative tolerance keeps 10^(i/n) = k dt on k).
    auto s = static_cast<std::int64_t>(std::ceil(t / dt * (1 - 1e-12)));
    s = std::clamp<std::int64_t>(s, 0, total_steps);
    if (s != steps.back()) steps.push_back(s);
  }
  if (steps.back() != total_steps) steps.push_back(total_steps);
  return steps;
}

double binder_cumulant(const std::vector<double>& e) {
  double m2 = 0, m4 = 0;
  for (double x : e) {
    m2 += x * x;
    m4 += x * x * x * x;
  }
  const double n = static_cast<double>(e.size());
  m2 /= n;
  m4 /= n;
  return 1 - m4 / (3 * m2 * m2);
}

std::uint64_t state_fingerprint(const AgentState& state) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const AlignedDoubles* v : {&state.position.x, &state.position.y, &state.position.z,
                                  &state.velocity.x, &state.velocity.y, &state.velocity.z})
    for (double d : *v) {
      unsigned char bytes[sizeof d];
      std::memcpy(bytes, &d, sizeof d);
      for (unsigned char b : bytes) h = (h ^ b) * 0x100000001b3ull;
    }
  return h;
}

std::string fingerprint_text(const AgentState& state) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx",
                static_cast<unsigned long long>(state_fingerprint(state)));
  return buf;
}

}  // namespace floc
