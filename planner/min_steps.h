#pragma once

#include <Eigen/Geometry>

#include "planner/milp_solver.h"
#include "planner/scene.h"

namespace uavrhc {

/// M_min of PAPER.md section 4: the fewest steps from `from` to exactly `to` (position and
/// velocity) ignoring obstacles, under the vehicle's limits (either norm), the sample time and
/// the map bounds. Exact for the discrete model: the smallest M whose obstacle-free LP is
/// feasible, scanned upwards from the kinematic bound steps_lower_bound() (never below
/// ceil(|dp|_inf / (v_max dt))).
/// @throws Error when no M up to `max_steps` (when > 0; else that bound + 1000) is feasible
///         (e.g. a goal velocity beyond the limits), checked by the bound before any LP.
/// The LPs are solved by `solver`.
int minimum_steps_between(const State& from, const State& to, const Vehicle& vehicle, double dt,
                          const Eigen::AlignedBox3d& map, MilpSolver& solver, int max_steps = 0);

/// minimum_steps_between() with a CBC solver of its own (a worker process started for the
/// call; pass a solver to reuse one).
int minimum_steps_between(const State& from, const State& to, const Vehicle& vehicle, double dt,
                          const Eigen::AlignedBox3d& map, int max_steps = 0);

/// M_min from the scene's start to its goal, at most planner.max_steps.
int minimum_steps(const Scene& scene, MilpSolver& solver);

/// minimum_steps() with a CBC solver of its own.
int minimum_steps(const Scene& scene);

}  // namespace uavrhc
