#include "pipeline/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "pipeline/output.h"

namespace floc {

namespace {
std::string& mirror_path() {
  static std::string path;
  return path;
}
}  // namespace

void Progress::mirror_to(std::string path) {
  mirror_path() = std::move(path);
}

void Progress::write_mirror(double fraction, double elapsed, double eta, bool force) {
  if (mirror_path().empty()) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && std::chrono::duration<double>(now - mirrored_).count() < 2.0) return;
  mirrored_ = now;
  nlohmann::json j{{"phase", label_},
                   {"fraction", std::isfinite(fraction) ? fraction : 0.0},
                   {"elapsed_s", elapsed},
                   {"eta_s", std::isfinite(eta) ? eta : -1.0}};
  try {
    write_file_atomic(mirror_path(), j.dump() + "\n");
  } catch (const std::exception&) {
    // Progress is advice: a file that cannot be written leaves the job alone.
  }
}

ProgressState read_progress_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return {};
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return {};
  ProgressState s;
  s.phase = j.value("phase", std::string());
  s.fraction = j.value("fraction", 0.0);
  s.elapsed_s = j.value("elapsed_s", 0.0);
  s.eta_s = j.value("eta_s", -1.0);
  return s;
}

Progress::Progress(std::string label, bool quiet)
    : label_(std::move(label)),
      quiet_(quiet),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

std::string format_duration(double s) {
  char buf[64];
  if (!std::isfinite(s)) return "?";
  const long t = std::lround(s);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ld h %02ld min", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ld min %02ld s", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

void Progress::update(double fraction, const std::string& detail, double rate,
                      const char* rate_unit) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : NAN;
  write_mirror(fraction, elapsed, eta, false);
  if (quiet_) return;
  const double since_last = std::chrono::duration<double>(now - last_).count();
  // A terminal line is redrawn 4 times a second; a log gets a line every 30 s.
  if (since_last < (tty_ ? 0.25 : 30.0)) return;
  last_ = now;
  char line[512];
  std::snprintf(line, sizeof line, "%s: %5.1f%%  %s  %.3g %s  elapsed %s  ETA %s", label_.c_str(),
                100 * fraction, detail.c_str(), rate, rate_unit, format_duration(elapsed).c_str(),
                format_duration(eta).c_str());
  if (tty_)
    std::fprintf(stderr, "\r\033[K%s", line);
  else
    std::fprintf(stderr, "%s\n", line);
  std::fflush(stderr);
  printed_ = true;
}

void Progress::done() {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  write_mirror(1.0, elapsed, 0.0, true);
  clear();
}

void Progress::clear() {
  if (quiet_ || !printed_) return;
  if (tty_) std::fprintf(stderr, "\r\033[K");
  printed_ = false;
}

}  // namespace floc
