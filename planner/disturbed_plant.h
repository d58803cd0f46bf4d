#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "planner/closed_loop.h"
#include "planner/disturbance.h"
#include "world/mission.h"

namespace uavrhc {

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
