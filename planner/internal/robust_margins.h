// Internal (not installed): robust tightening along the horizon (issue 32; Richards & How,
// "Robust variable horizon model predictive control for vehicle maneuvering", IJRNC 2006).
#pragma once

#include <Eigen/Core>
#include <array>

#include "planner/scene.h"
#include "world/turned_box.h"

namespace uavrhc {

/// How much the constraints of P(k, N) are tightened at each step of the horizon, so that
/// every later problem stays feasible and the vehicle clear under any disturbance within the
/// bound (planner/disturbance.h's disturbance_bound, plus bound_sigmas of the measurement
/// noise).
///
/// Per axis, a step's error w = (w_p, w_v) with w_p = 2 (d dt^2 / 2 + n_p), w_v = 2 (d dt + n_v)
/// (d the acceleration bound, n the noise's bound; twice: the plans carry the controller's
/// estimate of the disturbance, itself within the bound, so what they miss is within twice it). The
/// candidate that proves feasibility is the shifted plan corrected by the double integrator's
/// deadbeat feedback K = -[1 / dt^2, 3 / (2 dt)], for which P_1 = A + B K = [[1/2, dt/4], [-1/dt,
/// -1/2]] and P_j = 0 for j >= 2. The tightening of step j is the sum of |P_i w| for i < j, so it
/// stops growing at step 2:
///   positions:  0, w_p, w_p + w_p / 2 + dt w_v / 4
///   velocities: 0, w_v, w_v + w_p / dt + w_v / 2
///   inputs u_j: 0 (the input flown now), |K w|, |K w| + |K P_1 w|
/// Step 0 (the measured state) is not tightened; every step from 2 on is tightened as step 2.
struct RobustMargins {
  std::array<Eigen::Vector3d, 3> position{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                          Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 3> velocity = position;
  std::array<Eigen::Vector3d, 3> input = position;  ///< input[j] tightens u_j
  bool on = false;

  static std::size_t at(int step) { return static_cast<std::size_t>(step < 2 ? step : 2); }
  /// How far a box is grown at `step`: its faces' largest world-frame margin (a turned box's
  /// horizontal faces meet the x and y margins together).
  double box_growth(const TurnedBox& box, int step) const;
};

/// The largest error one step of the scene's disturbance can leave between the flown state and
/// its plan, per axis, at its bound (zero without a disturbance).
struct StepError {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< w_p, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< w_v, m/s
};
StepError step_error(const Scene& scene);

/// The scene's margins: all zero unless planner.robust is on and a disturbance is.
RobustMargins robust_margins(const Scene& scene);

}  // namespace uavrhc
