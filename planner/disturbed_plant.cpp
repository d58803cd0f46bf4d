#include "planner/disturbed_plant.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "world/error.h"

namespace uavrhc {

namespace {

constexpr double kPi = 3.14159265358979323846;

// I_k(H) = integral over [0, H] of u^k e^{-2u} du, k = 0, 1, 2: by its series where the closed
// form would cancel (small H), else in closed form.
double moment(int k, double big_h) {
  if (big_h < 0.5) {
    double sum = 0.0, term = 1.0;  // term = (-2)^n / n!
    for (int n = 0; n < 40; ++n) {
      sum += term * std::pow(big_h, n + k + 1) / (n + k + 1);
      term *= -2.0 / (n + 1);
    }
    return sum;
  }
  const double e = std::exp(-2.0 * big_h);
  switch (k) {
    case 0:
      return 0.5 * (1.0 - e);
    case 1:
      return 0.25 * (1.0 - e * (2.0 * big_h + 1.0));
    default:
      return 0.25 * (1.0 - e * (2.0 * big_h * big_h + 2.0 * big_h + 1.0));
  }
}

Eigen::Vector2d draw2(NormalSource& s) {
  const double a = s.next();
  return {a, s.next()};
}

}  // namespace

bool Disturbance::moves_vehicle() const {
  return !wind.isZero(0.0) || !gust_sigma.isZero(0.0) || !accel_bias.isZero(0.0) ||
         !accel_scale.isZero(0.0) || (!drag_compensated && drag_per_s != 0.0);
}

Eigen::Vector3d disturbance_bound(const Disturbance& d, double v_max, double a_max) {
  Eigen::Vector3d b;
  for (int i = 0; i < 3; ++i) {
    const double air =
        std::abs(d.wind[i]) + d.bound_sigmas * d.gust_sigma[i] + (d.drag_compensated ? 0.0 : v_max);
    b[i] = d.drag_per_s * air + std::abs(d.accel_scale[i]) * a_max + std::abs(d.accel_bias[i]);
  }
  return b;
}

bool Disturbance::measures_with_noise() const {
  return noise_position_m != 0.0 || noise_velocity_m_s != 0.0;
}

bool Disturbance::active() const { return moves_vehicle() || measures_with_noise(); }

double NormalSource::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Uniforms in (0, 1] from the top 53 bits, so that log() never sees 0.
  const auto uniform = [this] {
    return (static_cast<double>(engine_() >> 11) + 1.0) * (1.0 / 9007199254740992.0);
  };
  const double r = std::sqrt(-2.0 * std::log(uniform()));
  const double angle = 2.0 * kPi * uniform();
  spare_ = r * std::sin(angle);
  has_spare_ = true;
  return r * std::cos(angle);
}

DrydenAxis::DrydenAxis(Form form, double sigma, double length_m, double speed_m_s, double h,
                       NormalSource& source)
    : form_(form), sigma_(sigma), t_(length_m / speed_m_s), source_(&source) {
  if (!(sigma >= 0) || !(length_m > 0) || !(speed_m_s > 0) || !(h > 0)) {
    throw Error("Dryden gust: expected sigma >= 0, L > 0, V > 0 and a step > 0");
  }
  const double big_h = h / t_;
  const double decay = std::exp(-big_h);
  Eigen::Matrix2d stationary;
  if (form == Form::kLongitudinal) {
    // x' = -x / T + white noise: an AR(1) of unit variance.
    phi_ << decay, 0.0, 0.0, 0.0;
    noise_ << std::sqrt(-std::expm1(-2.0 * big_h)), 0.0, 0.0, 0.0;
    stationary << 1.0, 0.0, 0.0, 0.0;
    c_ << sigma, 0.0;
  } else {
    // Two first-order lags in cascade, x1 = n / (1 + T s), x2 = x1 / (1 + T s), and the output
    // sqrt(3) x1 + (1 - sqrt(3)) x2 = (1 + sqrt(3) T s) / (1 + T s)^2 n. Time in units of T:
    // the transition e^{-H} [[1, 0], [H, 1]], the noise's covariance over H the moments I_k,
    // the stationary covariance [[1/2, 1/4], [1/4, 1/4]] (the output's variance is then 1).
    phi_ << decay, 0.0, big_h * decay, decay;
    Eigen::Matrix2d q;
    q << moment(0, big_h), moment(1, big_h), moment(1, big_h), moment(2, big_h);
    noise_ = q.llt().matrixL();
    stationary << 0.5, 0.25, 0.25, 0.25;
    const double r3 = std::sqrt(3.0);
    c_ << r3, 1.0 - r3;
    c_ *= sigma / std::sqrt(c_.dot(stationary * c_));
  }
  x_ = Eigen::Matrix2d(stationary.llt().matrixL()) * draw2(source);
  if (form == Form::kLongitudinal) x_.y() = 0.0;
}

double DrydenAxis::value() const { return c_.dot(x_); }

void DrydenAxis::advance() { x_ = phi_ * x_ + noise_ * draw2(*source_); }

double DrydenAxis::autocorrelation(double tau) const {
  const double r = std::abs(tau) / t_;
  return form_ == Form::kLongitudinal ? sigma_ * sigma_ * std::exp(-r)
                                      : sigma_ * sigma_ * (1.0 - 0.5 * r) * std::exp(-r);
}

State drag_step(const State& x, const Eigen::Vector3d& a, const Eigen::Vector3d& w, double drag,
                double h) {
  if (drag * h < 1e-12) return step_dynamics(x, a, h);  // the planner's own parabola
  State next;
  // v -> v_inf = a / drag + w with rate drag; p integrates it.
  const Eigen::Vector3d v_inf = a / drag + w;
  const double decayed = -std::expm1(-drag * h);  // 1 - e^{-drag h}
  next.velocity = v_inf + (x.velocity - v_inf) * (1.0 - decayed);
  next.position = x.position + h * v_inf + (x.velocity - v_inf) * (decayed / drag);
  return next;
}

DisturbedPlant::DisturbedPlant(const Disturbance& disturbance)
    : d_(disturbance), source_(disturbance.seed) {
  if (!(d_.step_s > 0)) throw Error("disturbance: expected a fine step > 0");
}

void DisturbedPlant::reset(const State& start) {
  source_ = NormalSource(d_.seed);
  gusts_.clear();
  x_ = start;
  t_ = 0.0;
  dense_.assign(1, {0.0, start});
}

Eigen::Vector3d DisturbedPlant::air() const {
  Eigen::Vector3d w = d_.wind;
  for (std::size_t i = 0; i < gusts_.size(); ++i) w[static_cast<int>(i)] += gusts_[i].value();
  return w;
}

void DisturbedPlant::step(const Eigen::Vector3d& u, double dt) {
  const int n = std::max(1, static_cast<int>(std::ceil(dt / d_.step_s - 1e-9)));
  const double h = dt / n;
  if (gusts_.empty() && !d_.gust_sigma.isZero(0.0)) {
    for (int axis = 0; axis < 3; ++axis) {
      gusts_.emplace_back(axis < 2 ? DrydenAxis::Form::kLongitudinal : DrydenAxis::Form::kVertical,
                          d_.gust_sigma[axis], d_.gust_length[axis], d_.gust_speed_m_s, h, source_);
    }
  }
  const Eigen::Vector3d a =
      (Eigen::Vector3d::Ones() + d_.accel_scale).cwiseProduct(u) + d_.accel_bias;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d w = air();
    x_ = d_.drag_compensated ? drag_step(x_, a + d_.drag_per_s * w, w, 0.0, h)
                             : drag_step(x_, a, w, d_.drag_per_s, h);
    t_ += h;
    dense_.push_back({t_, x_});
    for (DrydenAxis& g : gusts_) g.advance();
  }
}

NoisySensing::NoisySensing(const Disturbance& disturbance)
    : sigma_p_(disturbance.noise_position_m),
      sigma_v_(disturbance.noise_velocity_m_s),
      source_(disturbance.seed ^ 0x9E3779B97F4A7C15ull) {}

Observation NoisySensing::observe(int k, const Plant& plant) {
  Observation o{k, plant.state()};
  for (int i = 0; i < 3; ++i) {
    if (sigma_p_ > 0) o.state.position[i] += sigma_p_ * source_.next();
    if (sigma_v_ > 0) o.state.velocity[i] += sigma_v_ * source_.next();
  }
  return o;
}

}  // namespace uavrhc
