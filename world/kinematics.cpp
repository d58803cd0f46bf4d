#include "world/kinematics.h"

#include <algorithm>
#include <cmath>

namespace uavrhc {

int steps_lower_bound(const State& from, const State& to, const Vehicle& vehicle, double dt,
                      int limit) {
  const double v_max = vehicle.v_max;
  const double dv_step = vehicle.a_max * dt;
  int bound = 0;
  for (int j = 0; j < 3; ++j) {
    const double dv = std::abs(to.velocity[j] - from.velocity[j]);
    const double dp = std::abs(to.position[j] - from.position[j]);
    // Velocity: at most a_max dt per step.
    const double by_velocity = std::ceil(dv / dv_step - 1e-9);
    if (!(by_velocity <= limit)) return limit + 1;
    bound = std::max(bound, static_cast<int>(by_velocity));
    // Distance: step i moves (v_i + v_{i+1}) dt / 2 with |v_i| <= min(v_max, |v_0| + i a dt).
    const double v0 = std::abs(from.velocity[j]);
    // v_0 is given (it may exceed v_max by the solver's tolerance); v_i, i >= 1, obeys v_max.
    const auto speed = [&](int i) { return i == 0 ? v0 : std::min(v_max, v0 + i * dv_step); };
    double reach = 0.0;
    int m = 0;
    while (reach < dp * (1 - 1e-12) - 1e-12) {
      if (m >= limit) return limit + 1;
      reach += 0.5 * (speed(m) + speed(m + 1)) * dt;
      ++m;
      if (speed(m) >= v_max) {  // cruising from here on: the rest in closed form
        const double rest = dp - reach;
        if (rest > 0) {
          const double more = std::ceil(rest / (v_max * dt) - 1e-9);
          if (!(m + more <= limit)) return limit + 1;
          m += static_cast<int>(more);
        }
        break;
      }
    }
    bound = std::max(bound, m);
  }
  return bound;
}

}  // namespace uavrhc
