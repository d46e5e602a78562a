#pragma once
// The experiments' figures, as the paper draws them, from their tables: each writes
// BASE.png, BASE.svg and BASE.pdf (plot/figure.h), in the FigureStyle given.

#include <string>
#include <vector>

#include "experiment/ensemble.h"

namespace floc {

/// How every figure of an experiment is set: `floc experiment ... --figure-size, --dpi,
/// --title`.
struct FigureStyle {
  std::string font;   ///< a TrueType file (the experiments': assets/DejaVuSans.ttf)
  std::string title;  ///< "" = each figure's own
  double width = 480, height = 330;  ///< pt (1/72 in)
  double dpi = 216;                  ///< the PNG's pixels per inch (SVG and PDF are vector)
};

/// Fig. 3: Delta I over (phi, d) as a heat map (white at 0) with its colour bar and the
/// Delta I = 0 contour. `delta_i[i * phis.size() + j]` is at (ds[i], phis[j]).
void encounter_figure(const std::vector<double>& ds, const std::vector<double>& phis,
                      const std::vector<double>& delta_i, const std::string& base,
                      const FigureStyle& style);

/// Fig. 4: every run's E(t) and their mean on a log time axis.
void ordering_figure(const std::vector<EfficiencySeries>& runs, const EnsembleStats& stats,
                     const std::string& base, const FigureStyle& style);

/// One system size's ensemble, for Fig. 5's inset.
struct BinderCurve {
  int agents;
  const EnsembleStats* stats;
};

/// Fig. 5: the distribution of E over log time as a heat map (fraction of runs per bin of
/// 0.01), with the Binder cumulant per agent, B/N, against time as an inset, one curve per
/// system size in `binder`. Returns false (and writes nothing) without a logged time > 0.
bool distribution_figure(const EnsembleStats& stats, const std::vector<BinderCurve>& binder,
                         const std::string& base, const FigureStyle& style);

/// One curve or set of points of a figure with a legend.
struct LabelledSeries {
  std::string label;
  std::vector<double> x, y, spread;
  bool dashed = false;
};

/// Fig. 6: final E (mean and spread) against xi, ordered and disordered starts.
void noise_figure(const std::vector<LabelledSeries>& starts, const std::string& base,
                  const FigureStyle& style);

/// The structure over time: curves against log t (labelled), values in [0, 1].
void structure_figure(const std::vector<LabelledSeries>& curves, const std::string& title,
                      const std::string& base, const FigureStyle& style);

/// g(r) of one state.
void pair_distribution_figure(const std::vector<double>& r, const std::vector<double>& g,
                              const std::string& title, const std::string& base,
                              const FigureStyle& style);

/// Fig. 7: per delay, the ordered starts' 1 - mean E (log) and, in an inset, the disordered
/// starts' mean E, against log t; each curve labelled with its delay.
void delay_figure(const std::vector<LabelledSeries>& curves, const std::string& base,
                  const FigureStyle& style);

}  // namespace floc
