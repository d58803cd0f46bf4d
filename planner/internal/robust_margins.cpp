#include "planner/internal/robust_margins.h"

#include <algorithm>
#include <cmath>

namespace uavrhc {

double RobustMargins::box_growth(const TurnedBox& box, int step) const {
  const Eigen::Vector3d& m = position[at(step)];
  const double horizontal = box.axis_aligned() ? std::max(m.x(), m.y()) : std::hypot(m.x(), m.y());
  return std::max(horizontal, m.z());
}

StepError step_error(const Scene& scene) {
  StepError e;
  const Disturbance& d = scene.disturbance;
  if (!d.active()) return e;
  const Vehicle& veh = scene.mission.vehicle;
  const double dt = scene.planner.dt;
  const Eigen::Vector3d accel = disturbance_bound(d, veh.v_max, veh.a_max);
  e.position = (0.5 * dt * dt * accel).array() + d.bound_sigmas * d.noise_position_m;
  e.velocity = (dt * accel).array() + d.bound_sigmas * d.noise_velocity_m_s;
  return e;
}

RobustMargins robust_margins(const Scene& scene) {
  RobustMargins r;
  if (!scene.planner.robust || !scene.disturbance.active()) return r;
  r.on = true;
  const double dt = scene.planner.dt;
  // The plans carry the controller's estimate of the disturbance, itself within the bound:
  // what they do not know is at most twice the bound.
  const StepError e = step_error(scene);
  const Eigen::Vector3d wp = 2.0 * e.position;
  const Eigen::Vector3d wv = 2.0 * e.velocity;
  r.position[1] = wp;
  r.position[2] = wp + 0.5 * wp + 0.25 * dt * wv;
  r.velocity[1] = wv;
  r.velocity[2] = wv + wp / dt + 0.5 * wv;
  r.input[1] = wp / (dt * dt) + 1.5 * wv / dt;
  r.input[2] = r.input[1] + wp / (dt * dt) + 0.5 * wv / dt;
  return r;
}

}  // namespace uavrhc
