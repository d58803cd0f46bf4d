#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "planner/internal/cost_to_go.h"
#include "planner/internal/horizon_problem.h"
#include "planner/scene.h"

namespace uavrhc {

/// The candidate nodes of P(k, N)'s terminal tie: the goal when the horizon can reach it, the
/// node of the previous plan (`previous`: so the shifted previous plan, held at rest, stays
/// feasible), and the waypoints near the reachable terminal region that the guess's end (or
/// the current position) sees, least metric distance + cost-to-go first.
TerminalTarget terminal_target(const CostToGo& graph, const Scene& scene, const State& current,
                               int horizon, const std::vector<Eigen::Vector3d>& guess,
                               const std::optional<CostToGo::Node>& previous);

/// The ground floor of P(k, N): the highest top of the boxes that stand on the map's floor,
/// meet the reachable region and lie below the current position, every guessed position, the
/// goal and every step's highest reachable altitude (-inf: none). Above it those boxes need no
/// binaries; it cuts no guessed plan, so the shifted previous plan stays feasible.
double ground_floor(const std::vector<TurnedBox>& boxes, const Scene& scene,
                    const std::vector<Eigen::AlignedBox3d>& reach,
                    const std::vector<Eigen::Vector3d>& guess, const State& current);

/// Positions p[k+i|k], i = 0..horizon, for a horizon that starts at rest at `p`: along the
/// graph's path from p (shortcut), as far as a flight from rest to rest at `speed_factor` of
/// the limits (lengths in the limits' norm) goes in `horizon` steps (the whole path, to the goal,
/// when it is shorter), accelerating, cruising and braking (a MIP start). A step that would cut a
/// corner of the path ends at the corner, and the rest is later: every step's two samples are
/// outside one face of every box (CostToGo::sees). Empty when p has no path.
std::vector<Eigen::Vector3d> path_guess(const CostToGo& graph, const Eigen::Vector3d& p,
                                        const Vehicle& vehicle, double dt, int horizon,
                                        double speed_factor = 0.8);

/// Steps to cover metric length `length` from rest to rest at the limits (v_max, a_max).
int steps_at_limits(double length, const Vehicle& vehicle, double dt);

}  // namespace uavrhc
