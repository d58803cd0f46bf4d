#include "planner/internal/reachable_sets.h"

#include <algorithm>

namespace uavrhc {

std::vector<Eigen::AlignedBox3d> reachable_boxes(const State& current, int horizon,
                                                 const Vehicle& vehicle, double dt,
                                                 const Eigen::AlignedBox3d& map) {
  std::vector<Eigen::AlignedBox3d> out(static_cast<std::size_t>(horizon) + 1);
  Eigen::Vector3d p_hi = current.position, p_lo = current.position;
  Eigen::Vector3d v_hi = current.velocity, v_lo = current.velocity;
  out[0] = Eigen::AlignedBox3d(current.position, current.position);
  const double dv = vehicle.a_max * dt;
  for (int i = 1; i <= horizon; ++i) {
    for (int j = 0; j < 3; ++j) {
      // Greedy: the largest velocity at every step maximises every later position (the
      // position is the trapezoidal sum of the velocities).
      const double v_hi_next = std::min(v_hi[j] + dv, vehicle.v_max);
      const double v_lo_next = std::max(v_lo[j] - dv, -vehicle.v_max);
      p_hi[j] += 0.5 * (v_hi[j] + v_hi_next) * dt;
      p_lo[j] += 0.5 * (v_lo[j] + v_lo_next) * dt;
      v_hi[j] = v_hi_next;
      v_lo[j] = v_lo_next;
    }
    Eigen::AlignedBox3d box(p_lo.cwiseMax(map.min()).cwiseMin(map.max()),
                            p_hi.cwiseMin(map.max()).cwiseMax(map.min()));
    out[static_cast<std::size_t>(i)] = box;
  }
  return out;
}

std::vector<Eigen::AlignedBox3d> floored_reach(const Scene& scene, const State& current, int n,
                                               double floor_z) {
  auto reach =
      reachable_boxes(current, n, scene.mission.vehicle, scene.planner.dt, scene.world.map);
  if (floor_z > scene.world.map.min().z()) {
    // The ground floor: positions at steps 1..N stay above it (terminal_target keeps it below
    // the vehicle, its guess, the goal and the highest reachable altitude of every step).
    for (int i = 1; i <= n; ++i) {
      auto& r = reach[static_cast<std::size_t>(i)];
      r.min().z() = std::min(std::max(r.min().z(), floor_z), r.max().z());
    }
  }
  return reach;
}

}  // namespace uavrhc
