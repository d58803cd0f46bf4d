#pragma once

#include <Eigen/Geometry>

#include "world/scene.h"

namespace uavrhc {

/// M_min of PAPER.md section 4: the fewest steps from `from` to exactly `to` (position and
/// velocity) ignoring obstacles, under the vehicle's limits (either norm), the sample time and
/// the map bounds. Exact for the discrete model: the smallest M whose obstacle-free LP is
/// feasible, scanned upwards from the bound ceil(|dp|_inf / (v_max dt)).
/// @throws Error when no M up to that bound + 1000 is feasible (e.g. a goal velocity beyond
///         the limits).
int minimum_steps_between(const State& from, const State& to, const Vehicle& vehicle, double dt,
                          const Eigen::AlignedBox3d& map);

/// M_min from the scene's start to its goal.
int minimum_steps(const Scene& scene);

}  // namespace uavrhc
