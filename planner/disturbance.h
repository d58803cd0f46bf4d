#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace uavrhc {

/// What the flown vehicle meets that the planner's model does not know (issue 32). Every
/// field off by default: a default Disturbance is no disturbance (`active()` false), and the
/// flight is the exact double integrator's.
///
/// The vehicle's true state is its position and velocity in the world frame. Its autopilot
/// applies the commanded acceleration u with a per-axis scale error and bias. The air pulls
/// the airframe by linear drag toward the air's velocity w(t) = wind + gust(t), at the rate
/// `drag_per_s`; the autopilot cancels the drag of its own velocity (it knows its airframe, not
/// the wind), so what is left is the wind's push:
///
///     dv/dt = (1 + scale) u + bias + drag w(t)                 (drag_compensated, the default)
///     dv/dt = (1 + scale) u + bias + drag (w(t) - v)           (drag_compensated false)
///
/// With drag 0.3 1/s a 5 m/s crosswind pushes at 1.5 m/s^2. Each fine step of `step_s` holds
/// u and the gust constant and is integrated in closed form (exact for this linear ODE), so
/// that with nothing on a step is the planner's own parabola to rounding.
struct Disturbance {
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();  ///< mean air velocity, m/s
  /// Dryden gusts (MIL-F-8785C, MIL-HDBK-1797) per world axis: x and y with the longitudinal
  /// form, z with the vertical form; intensity sigma (m/s, 0: no gust on that axis) and
  /// scale length L (m). The field is taken as convected past the vehicle at `gust_speed_m_s`
  /// (Taylor's frozen turbulence at a fixed reference speed: a hovering multirotor would
  /// otherwise see a field that never changes), so the forms' time constant is T = L / V.
  Eigen::Vector3d gust_sigma = Eigen::Vector3d::Zero();
  Eigen::Vector3d gust_length = Eigen::Vector3d::Constant(200.0);
  double gust_speed_m_s = 5.0;
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();   ///< m/s^2
  Eigen::Vector3d accel_scale = Eigen::Vector3d::Zero();  ///< fraction: 0.05 is 5 % too much
  double drag_per_s = 0.3;          ///< the airframe's linear drag rate, 1/s (a small multirotor)
  bool drag_compensated = true;     ///< false: the autopilot leaves its own drag uncancelled
  double noise_position_m = 0.0;    ///< measurement noise, standard deviation per axis
  double noise_velocity_m_s = 0.0;  ///< measurement noise, standard deviation per axis
  std::uint64_t seed = 1;           ///< the gusts' and the noise's
  double step_s = 0.01;             ///< the fine integration step (at most dt)
  /// The bound the planner assumes of a gust (robust tightening, the goal's tolerance): this
  /// many standard deviations; beyond it the flight meets what it did not plan for.
  double bound_sigmas = 3.0;

  bool moves_vehicle() const;        ///< anything but the measurement noise is on
  bool measures_with_noise() const;  ///< the measurement noise is on
  bool active() const;               ///< anything is on
};

/// Per axis, the largest acceleration the disturbance adds to the command (m/s^2), for a
/// vehicle that commands at most a_max and flies at most v_max: drag (|wind| + bound_sigmas
/// sigma) (+ drag v_max uncompensated) + |scale| a_max + |bias|. Gusts past bound_sigmas
/// exceed it (probability about 0.27 % a sample per axis at 3 sigma, a Gaussian's tail).
Eigen::Vector3d disturbance_bound(const Disturbance& d, double v_max, double a_max);

}  // namespace uavrhc
