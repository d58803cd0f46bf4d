#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "planner/closed_loop.h"
#include "world/mission.h"

namespace uavrhc {

/// What the flown vehicle meets that the planner's model does not know (issue 32). Every
/// field off by default: a default Disturbance is no disturbance (`active()` false), and the
/// flight is the exact double integrator's.
///
/// The vehicle's true state is its position and velocity in the world frame. Its autopilot
/// applies the commanded acceleration u with a per-axis scale error and bias, and the air
/// pulls it by linear drag toward the air's velocity w(t) = wind + gust(t):
///
///     dv/dt = (1 + scale) u + bias + drag (w(t) - v),     dp/dt = v
///
/// A steady wind therefore acts through the drag (a point mass with drag 0 feels no wind),
/// as on a real airframe: with drag 0.3 1/s a 5 m/s crosswind pushes a hovering vehicle at
/// 1.5 m/s^2. Each fine step of `step_s` holds u and the gust constant and is integrated in
/// closed form (exact for a constant-coefficient linear ODE), so that with every field at 0 a
/// step is the planner's own parabola to rounding.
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
  double drag_per_s = 0.0;  ///< linear drag rate, 1/s (0: none; the wind then acts not at all)
  double noise_position_m = 0.0;    ///< measurement noise, standard deviation per axis
  double noise_velocity_m_s = 0.0;  ///< measurement noise, standard deviation per axis
  std::uint64_t seed = 1;           ///< the gusts' and the noise's
  double step_s = 0.01;             ///< the fine integration step (at most dt)

  bool moves_vehicle() const;  ///< anything but the measurement noise is on
  bool active() const;         ///< anything is on
};

/// Standard normal numbers from a seeded 64-bit Mersenne Twister by Box-Muller: the same
/// sequence on every platform (std::normal_distribution's algorithm is the library's own).
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : engine_(seed) {}
  double next();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// One axis of Dryden turbulence, sampled every `h` seconds by the exact discretisation of its
/// forming filter, started in its stationary distribution. With T = L / V:
///   longitudinal: H(s) ~ 1 / (1 + T s),                  R(tau) = sigma^2 e^{-tau/T}
///   vertical / lateral: H(s) ~ (1 + sqrt(3) T s) / (1 + T s)^2,
///                                                R(tau) = sigma^2 (1 - tau / (2 T)) e^{-tau/T}
/// Exact: the sampled sequence has these autocorrelations at every lag n h.
class DrydenAxis {
 public:
  enum class Form { kLongitudinal, kVertical };
  DrydenAxis(Form form, double sigma, double length_m, double speed_m_s, double h,
             NormalSource& source);
  double value() const;  ///< the gust now, m/s
  void advance();        ///< one step of h
  /// The closed-form autocorrelation R(tau) of this axis's form (the test's reference).
  double autocorrelation(double tau) const;

 private:
  Form form_;
  double sigma_, t_;
  NormalSource* source_;
  Eigen::Matrix2d phi_;    ///< state transition over h
  Eigen::Matrix2d noise_;  ///< Cholesky factor of the state noise's covariance over h
  Eigen::Vector2d c_;      ///< output weights (scaled to the variance sigma^2)
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();
};

/// A state at a time of the fine integration (the dense flown path).
struct TimedState {
  double t = 0.0;
  State state;
};

/// The vehicle under a Disturbance (the plant of the closed loop).
class DisturbedPlant final : public Plant {
 public:
  explicit DisturbedPlant(const Disturbance& disturbance);
  DisturbedPlant(const DisturbedPlant&) = delete;  // its gusts draw from its own source
  DisturbedPlant& operator=(const DisturbedPlant&) = delete;
  void reset(const State& start) override;
  State state() const override { return x_; }
  void step(const Eigen::Vector3d& u, double dt) override;
  /// Every fine step's state since reset(), t from 0.
  const std::vector<TimedState>& dense() const { return dense_; }
  /// The air's velocity (wind and gust) now.
  Eigen::Vector3d air() const;

 private:
  Disturbance d_;
  NormalSource source_;
  std::vector<DrydenAxis> gusts_;
  State x_;
  double t_ = 0.0;
  std::vector<TimedState> dense_;
};

/// The true state plus seeded Gaussian noise (Disturbance::noise_*), per axis.
class NoisySensing final : public Sensing {
 public:
  explicit NoisySensing(const Disturbance& disturbance);
  Observation observe(int k, const Plant& plant) override;

 private:
  double sigma_p_, sigma_v_;
  NormalSource source_;
};

/// The state after `h` seconds of dv/dt = a + drag (w - v) from `x` (a, w constant), in
/// closed form; drag 0 is the constant-acceleration parabola.
State drag_step(const State& x, const Eigen::Vector3d& a, const Eigen::Vector3d& w, double drag,
                double h);

}  // namespace uavrhc
