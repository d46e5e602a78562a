#include "experiment/ensemble.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "sim/observables.h"

namespace floc {

EfficiencySeries read_efficiency_tsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  EfficiencySeries s;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1) {
      if (line.rfind("t\tE", 0) != 0)
        throw std::runtime_error(path + ":1: not an efficiency.tsv (expected the header t E ...)");
      continue;
    }
    double t = 0, e = 0;
    if (std::sscanf(line.c_str(), "%lf %lf", &t, &e) != 2)
      throw std::runtime_error(path + ":" + std::to_string(number) + ": expected t and E");
    s.t.push_back(t);
    s.e.push_back(e);
  }
  return s;
}

EnsembleStats ensemble_stats(const std::vector<EfficiencySeries>& runs) {
  if (runs.empty()) throw std::invalid_argument("an ensemble needs at least one run");
  EnsembleStats s;
  s.runs = static_cast<int>(runs.size());
  s.t = runs.front().t;
  for (const EfficiencySeries& r : runs)
    if (r.t != s.t)
      throw std::invalid_argument(
          "the runs of an ensemble must share their log times (the same "
          "run.duration, integrator.dt and run.log_per_decade)");
  const std::size_t times = s.t.size();
  std::vector<double> at(runs.size());
  for (std::size_t k = 0; k < times; ++k) {
    double sum = 0;
    std::array<int, kHistogramBins> h{};
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const double e = runs[r].e[k];
      at[r] = e;
      sum += e;
      const int bin =
          std::clamp(static_cast<int>(std::floor(e * kHistogramBins)), 0, kHistogramBins - 1);
      ++h[static_cast<std::size_t>(bin)];
    }
    const double n = static_cast<double>(runs.size());
    const double mean = sum / n;
    s.mean.push_back(mean);
    // From the deviations, not <E^2> - <E>^2, which cancels near E = 1 (all digits of E^2
    // agree there): the spread of runs at 1 - E ~ 1e-7 survives.
    double squares = 0;
    for (const double e : at) squares += (e - mean) * (e - mean);
    s.stddev.push_back(std::sqrt(squares / n));
    s.binder.push_back(binder_cumulant(at));
    s.histogram.push_back(h);
  }
  return s;
}

namespace {

// The shortest text that reads back to the same double.
std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

std::string ensemble_tsv(const EnsembleStats& s, int agents) {
  std::ostringstream out;
  out << "t\truns\tmean_E\tstd_E\tbinder\tbinder_per_agent\n";
  for (std::size_t k = 0; k < s.t.size(); ++k)
    out << shortest(s.t[k]) << '\t' << s.runs << '\t' << shortest(s.mean[k]) << '\t'
        << shortest(s.stddev[k]) << '\t' << shortest(s.binder[k]) << '\t'
        << shortest(s.binder[k] / agents) << '\n';
  return out.str();
}

std::string histogram_tsv(const EnsembleStats& s) {
  std::ostringstream out;
  out << "t";
  for (int b = 0; b < kHistogramBins; ++b) {
    char label[16];
    std::snprintf(label, sizeof label, "\tE_%.2f", b / static_cast<double>(kHistogramBins));
    out << label;
  }
  out << '\n';
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    out << shortest(s.t[k]);
    for (int c : s.histogram[k]) out << '\t' << c;
    out << '\n';
  }
  return out.str();
}

std::string ordering_tsv(const std::vector<EfficiencySeries>& runs,
                         const std::vector<std::string>& names) {
  std::ostringstream out;
  out << "run\tt_E_0.5\tt_E_0.9\tE_end\n";
  auto first_at = [](const EfficiencySeries& r, double level) -> std::string {
    for (std::size_t k = 0; k < r.t.size(); ++k)
      if (r.e[k] >= level) return shortest(r.t[k]);
    return "-";
  };
  for (std::size_t i = 0; i < runs.size(); ++i)
    out << (i < names.size() ? names[i] : std::to_string(i + 1)) << '\t'
        << first_at(runs[i], 0.5) << '\t' << first_at(runs[i], 0.9) << '\t'
        << (runs[i].e.empty() ? std::string("-") : shortest(runs[i].e.back())) << '\n';
  return out.str();
}

}  // namespace floc
