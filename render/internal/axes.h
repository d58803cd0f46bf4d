#pragma once

// Internal to the render module: "nice" axis ticks (1, 2, 5 times a power of ten).

#include <string>
#include <vector>

namespace uavrhc::render_detail {

struct Ticks {
  std::vector<double> values;
  double step = 1.0;
  /// The value printed with as many decimals as the step needs ("-0" printed as "0").
  std::string label(double value) const;
};

/// Ticks inside [lo, hi], about `target` of them.
Ticks nice_ticks(double lo, double hi, int target);
/// The smallest nice value >= v (v > 0), and a step that divides it into about `target` parts.
Ticks nice_ticks_from_zero(double max_value, int target);
/// A value printed with about three significant figures, no exponent for ordinary sizes.
std::string format_value(double value);

}  // namespace uavrhc::render_detail
