#include "pipeline/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace floc {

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
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  // A terminal line is redrawn 4 times a second; a log gets a line every 30 s.
  if (since_last < (tty_ ? 0.25 : 30.0)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : NAN;
  char line[256];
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
  if (quiet_ || !printed_) return;
  if (tty_) std::fprintf(stderr, "\r\033[K");
  printed_ = false;
}

}  // namespace floc
