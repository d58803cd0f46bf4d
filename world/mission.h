#pragma once

#include <Eigen/Core>
#include <string>

#include "world/enum_names.h"

namespace uavrhc {

/// Full state of the double integrator: position and velocity (ENU metres, m/s).
struct State {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

/// How the velocity and acceleration limits are measured.
enum class LimitNorm {
  kInf,   ///< per axis: |v_i| <= v_max, |a_i| <= a_max (the paper's numbers)
  kPoly,  ///< inscribed polyhedral approximation of the 2-norm ball
};
inline constexpr EnumName<LimitNorm> kLimitNormNames[] = {{LimitNorm::kInf, "inf"},
                                                          {LimitNorm::kPoly, "poly"}};
inline std::string to_string(LimitNorm norm) { return name_of(kLimitNormNames, norm); }

struct Vehicle {
  double radius = 0.5;  ///< safety radius r, m: obstacles are inflated by it
  double v_max = 10.0;  ///< m/s
  double a_max = 5.0;   ///< m/s^2
  LimitNorm limit_norm = LimitNorm::kInf;
  int poly_facets = 8;  ///< facets per great circle of the `poly` approximation (>= 4)
};

/// What is to be flown: the vehicle, where it starts and where it must arrive (OMPL's
/// ProblemDefinition without the objective: that is the planner's).
struct Mission {
  Vehicle vehicle;
  State start;
  State goal;
};

}  // namespace uavrhc
