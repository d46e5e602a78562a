#pragma once
// `floc compare`: snapshot tests for other projects' CI. Two PNG files, or two directories
// of them (files of the same name), compared per channel within tolerances.

#include <string>

namespace floc {

struct CompareOptions {
  /// Largest channel difference allowed (0 .. 255) and largest RMS channel difference; -1:
  /// not given. Neither given: the images must be equal; one given: only that one is checked.
  int max_diff = -1;
  double rms = -1;
  std::string diff;    ///< files: write the difference image here ("" = none)
  std::string report;  ///< directories: where report.html goes ("" = ACTUAL/compare-report)
};

/// Returns 0 within tolerance, 1 outside it (or files missing or extra in a directory), 2
/// when an image is missing, unreadable or of another size (the message says which).
int compare_command(const std::string& expected, const std::string& actual,
                    const CompareOptions& options);

}  // namespace floc
