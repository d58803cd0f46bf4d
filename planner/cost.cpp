#include "planner/cost.h"

namespace uavrhc {

double trajectory_cost(const Trajectory& trajectory, const State& goal,
                       const CostWeights& weights) {
  double cost = 0.0;
  const auto& s = trajectory.samples;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (k > 0) {
      cost += weights.a * ((s[k].position - goal.position).lpNorm<1>() +
                           (s[k].velocity - goal.velocity).lpNorm<1>());
    }
    if (k + 1 < s.size()) cost += weights.b * s[k].acceleration.lpNorm<1>();
  }
  return cost;
}

}  // namespace uavrhc
