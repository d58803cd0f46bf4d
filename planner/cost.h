#pragma once

#include "planner/scene.h"
#include "world/trajectory.h"

namespace uavrhc {

/// PAPER.md section 5's cost of an executed trajectory with M = trajectory.steps():
/// a * sum_{k=1..M} ||x_k - x_f||_1 + b * sum_{k=0..M-1} ||u_k||_1, x = [p; v].
double trajectory_cost(const Trajectory& trajectory, const State& goal, const CostWeights& weights);

}  // namespace uavrhc
