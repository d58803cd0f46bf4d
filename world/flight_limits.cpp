#include "world/flight_limits.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "world/parabola.h"

namespace uavrhc {
namespace {

// The speed at sample k over v_max: velocity is linear in time between samples, so its norm
// peaks at a sample.
std::optional<std::string> speed_violation(const TrajectorySample& s, std::size_t k,
                                           const FlightLimits& limits) {
  const double v_max = limits.v_max;
  const double speed =
      limits.speed_norm_2 ? s.velocity.norm() : s.velocity.lpNorm<Eigen::Infinity>();
  if (speed > v_max * (1 + 1e-6) + 1e-9) {
    return fmt::format("speed {:.6g} m/s at step {} (t = {:.3f} s) exceeds v_max = {} m/s ({})",
                       speed, k, s.t, v_max, limits.speed_norm_2 ? "2-norm" : "per axis");
  }
  return std::nullopt;
}

// Step k's motion along axis j outside the map. Extremes of p_j(tau) = p + v tau + a tau^2 / 2
// on [0, dt] (the sample alone on the last row). Samples must lie in the map; the parabola may
// bulge out of it by its largest distance from the chord, |a| dt^2 / 8, as the planner's (its
// map constraints hold at the samples).
std::optional<std::string> map_violation(const TrajectorySample& s, std::size_t k, bool last,
                                         double dt, int j, const Eigen::AlignedBox3d& map) {
  double lo = s.position[j];
  double hi = lo;
  double slack = 1e-6;
  if (!last) {
    const double p1 = parabola_position(s.position, s.velocity, s.acceleration, dt)[j];
    lo = std::min(lo, p1);
    hi = std::max(hi, p1);
    if (s.acceleration[j] != 0.0) {
      const double tau = -s.velocity[j] / s.acceleration[j];
      if (tau > 0 && tau < dt) {
        const double pe = parabola_position(s.position, s.velocity, s.acceleration, tau)[j];
        lo = std::min(lo, pe);
        hi = std::max(hi, pe);
      }
    }
    slack += std::abs(s.acceleration[j]) * dt * dt / 8;
  }
  const bool sample_out =
      s.position[j] < map.min()[j] - 1e-6 || s.position[j] > map.max()[j] + 1e-6;
  if (sample_out || lo < map.min()[j] - slack || hi > map.max()[j] + slack) {
    return fmt::format(
        "the trajectory leaves the map at step {} (t = {:.3f} s): {} {:.6g} .. {:.6g} "
        "outside [{}, {}]",
        k, s.t, "xyz"[j], lo, hi, map.min()[j], map.max()[j]);
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> first_limit_violation(const Trajectory& trajectory,
                                                 const FlightLimits& limits) {
  const auto& samples = trajectory.samples;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const TrajectorySample& s = samples[k];
    if (auto speed = speed_violation(s, k, limits)) return speed;
    const bool last = k + 1 == samples.size();
    for (int j = 0; j < 3; ++j) {
      if (auto out = map_violation(s, k, last, trajectory.dt, j, limits.map)) return out;
    }
  }
  return std::nullopt;
}

}  // namespace uavrhc
