#pragma once
// Progress on stderr: one updating line on a terminal, an occasional plain line otherwise.

#include <chrono>
#include <string>

namespace floc {

class Progress {
 public:
  /// `label` starts each line ("run", "equilibrate"); `quiet` silences everything.
  Progress(std::string label, bool quiet);
  /// Reports `fraction` done; `detail` is shown after the percentage (e.g. "t = 12 s").
  /// Cheap to call often: it prints at most a few times a second.
  void update(double fraction, const std::string& detail, double rate, const char* rate_unit);
  /// Ends the updating line.
  void done();

 private:
  std::string label_;
  bool quiet_, tty_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

/// "1 h 02 min", "3 min 05 s", "12 s".
std::string format_duration(double seconds);

}  // namespace floc
