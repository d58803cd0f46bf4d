#include "render/internal/axes.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace uavrhc::render_detail {

namespace {

double nice_step(double range, int target) {
  const double raw = range / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double n = raw / mag;
  const double f = n < 1.5 ? 1.0 : (n < 3.0 ? 2.0 : (n < 7.0 ? 5.0 : 10.0));
  return f * mag;
}

}  // namespace

std::string Ticks::label(double value) const {
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  std::string s = fmt::format("{:.{}f}", value, decimals);
  if (s.find_first_not_of("-0.") == std::string::npos)
    s = decimals == 0 ? "0" : s.substr(s[0] == '-');
  return s;
}

Ticks nice_ticks(double lo, double hi, int target) {
  Ticks t;
  if (!(hi > lo)) {
    t.values = {lo};
    return t;
  }
  t.step = nice_step(hi - lo, target);
  const double first = std::ceil(lo / t.step - 1e-9) * t.step;
  for (int i = 0;; ++i) {
    const double v = first + i * t.step;
    if (v > hi + 1e-9 * t.step) break;
    t.values.push_back(std::abs(v) < 1e-12 * t.step ? 0.0 : v);
  }
  return t;
}

Ticks nice_ticks_from_zero(double max_value, int target) {
  Ticks t;
  if (!(max_value > 0.0)) max_value = 1.0;
  t.step = nice_step(max_value, target);
  const int n = static_cast<int>(std::ceil(max_value / t.step - 1e-9));
  for (int i = 0; i <= n; ++i) t.values.push_back(i * t.step);
  return t;
}

std::string format_value(double value) {
  const double a = std::abs(value);
  if (a >= 1e6 || (a > 0.0 && a < 1e-3)) return fmt::format("{:.3g}", value);
  if (a >= 100.0) return fmt::format("{:.0f}", value);
  if (a >= 10.0) return fmt::format("{:.1f}", value);
  if (a >= 1.0) return fmt::format("{:.2f}", value);
  return fmt::format("{:.3f}", value);
}

}  // namespace uavrhc::render_detail
