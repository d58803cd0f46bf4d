#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "world/trajectory.h"

namespace uavrhc {

/// What a flown trajectory must respect besides the buildings.
struct FlightLimits {
  /// The samples must lie in this box, and the parabola between them within it grown by
  /// |a_j| dt^2 / 8 per axis (the planner's constraints hold at the samples).
  Eigen::AlignedBox3d map;
  /// |v| <= v_max (1 + 1e-6) at every sample (velocity is linear between samples), per axis or
  /// in the 2-norm with `speed_norm_2`.
  double v_max = 0.0;
  bool speed_norm_2 = false;
};

/// The first violation of `limits` in step order (the speed at a sample, then the map along
/// the step's parabola), as a sentence naming the step, the time and the value; none when the
/// trajectory respects them. Checks no collision (collision_check.h does).
std::optional<std::string> first_limit_violation(const Trajectory& trajectory,
                                                 const FlightLimits& limits);

}  // namespace uavrhc
