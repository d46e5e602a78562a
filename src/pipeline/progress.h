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
  /// The work is done: ends the updating line (and says so in the mirror file).
  void done();
  /// Clears the updating line, so that another line can be printed; goes on after it.
  void clear();

  /// Every Progress of this process also keeps `path` up to date (quiet or not), at most
  /// every two seconds: one JSON object {"phase": label, "fraction", "elapsed_s", "eta_s"},
  /// replaced atomically. `floc run --progress-file` sets it; the experiments read their
  /// runs' files for their own progress line. "" turns it off.
  static void mirror_to(std::string path);

 private:
  void write_mirror(double fraction, double elapsed, double eta, bool force);

  std::string label_;
  bool quiet_, tty_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point start_, last_, mirrored_{};
};

/// A progress file as mirror_to() writes it; phase "" when it cannot be read (not yet
/// written, or being replaced).
struct ProgressState {
  std::string phase;
  double fraction = 0, elapsed_s = 0, eta_s = -1;
};
ProgressState read_progress_file(const std::string& path);

/// "1 h 02 min", "3 min 05 s", "12 s".
std::string format_duration(double seconds);

}  // namespace floc
