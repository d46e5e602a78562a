#pragma once
// Axis ticks and their labels, one layout for every plot floc draws: the in-frame E(t)
// overlay (src/render/overlay.cpp) and the experiments' figures (src/plot/figure.cpp).

#include <functional>
#include <string>
#include <vector>

namespace floc {

struct Tick {
  double value;
  std::string label;  ///< empty: a minor tick
};

/// A linear or log axis from lo to hi.
struct AxisScale {
  bool log = false;
  double lo = 0, hi = 1;
  /// Fraction of the axis at v: 0 at lo, 1 at hi; v <= 0 on a log axis is at 0.
  double fraction(double v) const;
};

/// A tick value, compact: "0", "0.5", "250", "2e5", "1.5e-3".
std::string format_tick(double v, double step);

/// A round step (1, 2 or 5 times a power of ten) giving about `count` intervals over `span`.
double nice_step(double span, double count);

/// Round ticks from lo to hi, about `count` intervals.
std::vector<Tick> linear_ticks(double lo, double hi, double count);

/// Decades (labelled "1e2") with unlabelled minor ticks at 2..9 times each decade; ranges
/// shorter than two decades get linear round ticks instead, which read better there.
std::vector<Tick> log_ticks(double lo, double hi, double max_labels);

/// As many labelled ticks as fit along an axis `length` long (in the unit `extent` measures a
/// label's size along the axis in), with at least 1.5 `em` between neighbouring labels, and
/// at most `most` labels.
std::vector<Tick> fitted_ticks(const AxisScale& axis, double length, double em,
                               const std::function<double(const std::string&)>& extent,
                               double most = 10);

}  // namespace floc
