#pragma once

#include <Eigen/Core>

namespace uavrhc {

/// Position at time `tau` after the state (p, v) under the constant acceleration `a`:
/// p + v tau + a tau^2 / 2, the motion between two trajectory samples. Every part of the
/// program evaluates the parabola here, in this one operation order, so that the planner's
/// next state, the collision check and the trajectory reader agree to the last bit.
inline Eigen::Vector3d parabola_position(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                         const Eigen::Vector3d& a, double tau) {
  return p + v * tau + 0.5 * tau * tau * a;
}

/// Velocity at time `tau` after the state (p, v) under the constant acceleration `a`: v + a tau.
inline Eigen::Vector3d parabola_velocity(const Eigen::Vector3d& v, const Eigen::Vector3d& a,
                                         double tau) {
  return v + a * tau;
}

}  // namespace uavrhc
