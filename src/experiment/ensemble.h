#pragma once
// Ensemble statistics of E(t) (Figs. 4 and 5): runs of the same scene with different seeds
// share the log-spaced schedule of efficiency.tsv, and at each logged time the ensemble gives
// the mean and spread of E, its histogram (bins of 0.01) and the Binder cumulant. Reads the
// runs' files; never changes them.

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace floc {

/// E(t) of one run: efficiency.tsv's first two columns.
struct EfficiencySeries {
  std::vector<double> t, e;
};

/// Reads an efficiency.tsv; throws std::runtime_error naming the file and line.
EfficiencySeries read_efficiency_tsv(const std::string& path);

inline constexpr int kHistogramBins = 100;  ///< E in [0, 1] by 0.01 (1.0 in the last bin)

struct EnsembleStats {
  int runs = 0;
  std::vector<double> t;                                   ///< the shared log times
  std::vector<double> mean;                                ///< <E>
  std::vector<double> stddev;                              ///< sqrt(<E^2> - <E>^2), over the runs
  std::vector<double> binder;                              ///< B = 1 - <E^4> / (3 <E^2>^2)
  std::vector<std::array<int, kHistogramBins>> histogram;  ///< runs per E bin, per time
};

/// The statistics at each time of the runs' shared schedule. Throws std::invalid_argument
/// if there are no runs or their times differ.
EnsembleStats ensemble_stats(const std::vector<EfficiencySeries>& runs);

/// ensemble.tsv: "t runs mean_E std_E binder binder_per_agent" (B / N for comparing system
/// sizes, as the paper's Fig. 5 inset does), one line per time.
std::string ensemble_tsv(const EnsembleStats& s, int agents);

/// histogram.tsv: "t" then the run count in each of the 100 bins of E (E_0.00 .. E_0.99).
std::string histogram_tsv(const EnsembleStats& s);

/// When each run ordered: "run  t_E_0.5  t_E_0.9  E_end", the first logged time at which its
/// E reached 0.5 and 0.9 ("-" if it never did), one line per run named by `names`.
std::string ordering_tsv(const std::vector<EfficiencySeries>& runs,
                         const std::vector<std::string>& names);

}  // namespace floc
