#pragma once
// Shared by render_bench and viewer_bench: the clock, and the flown paths they draw.

#include <Eigen/Core>
#include <chrono>
#include <cstddef>
#include <string>
#include <utility>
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

// Seven made-up paths from `start` to `goal`, labelled like the strategies of a comparison,
// fanned out sideways and in altitude.
inline std::vector<std::pair<std::string, Trajectory>> seven_paths(const Eigen::Vector3d& start,
                                                                   const Eigen::Vector3d& goal) {
  const Eigen::Vector3d& s = start;
  const Eigen::Vector3d d = goal - s;
  const Eigen::Vector3d side = Eigen::Vector3d(-d.y(), d.x(), 0.0).normalized();
  const char* labels[] = {"N = 5", "N = 8", "N = 10", "N = 14", "N = 19", "Adaptive", "Full"};
  std::vector<std::pair<std::string, Trajectory>> paths;
  for (int i = 0; i < 7; ++i) {
    const double offset = (i - 3) * 0.12 * d.norm();
    const double altitude = 12.0 + 3.0 * i;
    const Eigen::Vector3d lift(0, 0, altitude - s.z());
    paths.emplace_back(labels[i], fly_through({s, s + 0.35 * d + side * offset + lift,
                                               s + 0.7 * d + side * (0.6 * offset) + lift, goal}));
  }
  return paths;
}

}  // namespace uavrhc::bench
