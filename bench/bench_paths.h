#pragma once
// Shared by render_bench and viewer_bench: the clock, and the flown paths they draw.

#include <Eigen/Core>
#include <chrono>
#include <cstddef>
#include <vector>

#include "world/trajectory.h"

namespace uavrhc::bench {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A double-integrator path through waypoints (PD law, 2-norm acceleration limit, exact
// integration), so the drawn parabolas are the flown ones.
inline Trajectory fly_through(const std::vector<Eigen::Vector3d>& waypoints) {
  Trajectory t;
  t.dt = 1.0;
  Eigen::Vector3d p = waypoints.front(), v = Eigen::Vector3d::Zero();
  std::size_t target = 1;
  for (int k = 0; k < 400; ++k) {
    const bool final_leg = target + 1 == waypoints.size();
    const Eigen::Vector3d goal = waypoints[target];
    Eigen::Vector3d a = 0.5 * (goal - p) - 1.3 * v;
    if (a.norm() > 4.0) a *= 4.0 / a.norm();
    const bool arrived = final_leg && (goal - p).norm() < 0.05 && v.norm() < 0.05;
    if (arrived) a.setZero();
    t.samples.push_back({k, k * t.dt, p, v, a});
    if (arrived) break;
    p += v * t.dt + 0.5 * a * t.dt * t.dt;
    v += a * t.dt;
    if (!final_leg && (goal - p).norm() < 8.0) ++target;
  }
  return t;
}

}  // namespace uavrhc::bench
