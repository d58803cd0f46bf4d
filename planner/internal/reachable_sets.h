#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "planner/scene.h"
#include "world/mission.h"

namespace uavrhc {

/// Per-axis box of positions reachable exactly `i` steps after `current` (i = 0..horizon),
/// under |v_j| <= v_max and |a_j| <= a_max per axis, intersected with the map. A superset of
/// the true reachable set for both limit norms (`poly` is inside the per-axis box).
std::vector<Eigen::AlignedBox3d> reachable_boxes(const State& current, int horizon,
                                                 const Vehicle& vehicle, double dt,
                                                 const Eigen::AlignedBox3d& map);

/// The scene's reachable_boxes() for steps 0..n, raised at steps 1..n to the ground floor
/// `floor_z` (a terminal target's: the vehicle stays above it) where that is above the map.
std::vector<Eigen::AlignedBox3d> floored_reach(const Scene& scene, const State& current, int n,
                                               double floor_z);

}  // namespace uavrhc
