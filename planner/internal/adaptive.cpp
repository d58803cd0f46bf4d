#include "planner/internal/adaptive.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "planner/internal/terminal_target.h"
#include "planner/min_steps.h"

namespace uavrhc {

int reference_horizon(const Scene& scene, int obstacle_count) {
  if (scene.planner.adaptive.n_ref) return *scene.planner.adaptive.n_ref;
  const double side = scene.world.map.sizes().maxCoeff();
  const int size = side <= 1000.0 ? 0 : side <= 5000.0 ? 1 : 2;
  static const int kTable[3][3] = {{20, 50, 100}, {50, 100, 200}, {100, 200, 500}};
  const int row = obstacle_count <= 5 ? 0 : obstacle_count <= 10 ? 1 : 2;
  return kTable[row][size];
}

FullPlan find_full_plan(const Scene& scene, const ObstacleSet& obstacles, int m_min, int n0,
                        const SolveContext& in_flight, const CostToGo* graph,
                        std::vector<SolveRecord>& solves) {
  FullPlan out;
  out.proven = true;
  SolveContext context = in_flight;
  const double budget = scene.planner.preflight_time_limit_s.value();
  double spent = 0.0;
  const auto& w = scene.planner.weights;
  const int retries = std::max(0, scene.planner.adaptive.n0_retries);
  const long cap_long = static_cast<long>(std::max(n0, 1)) << std::min(retries, 16);
  const int cap = static_cast<int>(std::min<long>(cap_long, 100000));
  const bool grow = w.c <= w.a;
  int horizon = std::max(1, grow ? m_min : n0);
  std::optional<HorizonPlan> previous;
  while (true) {
    std::vector<Eigen::Vector3d> guess =
        previous ? shifted_guess(*previous, 0, horizon) : std::vector<Eigen::Vector3d>{};
    if (!previous && graph != nullptr) {
      guess = path_guess(*graph, scene.mission.start.position, scene.mission.vehicle,
                         scene.planner.dt, horizon);
    }
    // Each solve has what the solves before it left of the budget.
    context.termination = Termination::after(budget - spent);
    HorizonSolve solved =
        solve_horizon(scene, obstacles, scene.mission.start, 0, horizon, {guess}, context);
    spent += solved.record.solve_s;
    solved.record.preflight = true;
    solves.push_back(solved.record);
    if (solved.record.status != SolveStatus::kOptimal &&
        solved.record.status != SolveStatus::kInfeasible) {
      out.proven = false;
    }
    if (!solved.plan) {
      out.reason = solved.record.status == SolveStatus::kInfeasible
                       ? "infeasible at k = 0 (N = " + std::to_string(horizon) +
                             "): no plan avoids the obstacles"
                       : to_string(solved.record.status) +
                             " in the M* solve at N = " + std::to_string(horizon);
      return out;
    }
    if (const auto arrival = plan_arrival(*solved.plan, scene)) {
      out.plan = std::move(solved.plan);
      out.m_star = *arrival;
      out.horizon = horizon;
      return out;
    }
    if (horizon >= cap) {
      out.reason = "no optimal plan reaches the goal within N = " + std::to_string(horizon) +
                   " (N_0 = " + std::to_string(n0) + " grown " + std::to_string(retries) +
                   " times)";
      return out;
    }
    int next = 2 * horizon;
    if (grow) {
      const State& last = solved.plan->states.back();
      const int missing = minimum_steps_between(last, scene.mission.goal, scene.mission.vehicle,
                                                scene.planner.dt, scene.world.map, *context.solver);
      next = horizon + std::max(1, missing);
    }
    horizon = std::min(next, cap);
    previous = std::move(solved.plan);
  }
}

AdaptiveUpdate adaptive_update(const Scene& scene, const ObstacleSet& obstacles,
                               const HorizonPlan& plan, int m_star, int n0) {
  AdaptiveUpdate u;
  const AdaptiveSettings& a = scene.planner.adaptive;
  const double dis = (scene.mission.goal.position - scene.mission.start.position).norm();
  const Eigen::Vector3d p = plan.states.front().position;
  const Eigen::Vector3d q = plan.states.back().position;
  u.rho_dis = dis > 0.0 ? (p - q).norm() / dis : 0.0;
  const double half = plan.horizon() * scene.planner.dt * scene.mission.vehicle.v_max;
  const Eigen::AlignedBox3d region(p.array() - half, p.array() + half);
  for (const ObstacleBox& b : obstacles.boxes) {
    if (b.inflated.meets(region)) ++u.region_obstacles;
  }
  const int total = static_cast<int>(obstacles.boxes.size());
  u.rho_obs = total > 0 ? static_cast<double>(u.region_obstacles) / total : 0.0;
  u.w_env = a.w_dis * u.rho_dis + a.w_obs * u.rho_obs;
  const int n = static_cast<int>(std::ceil(a.w_n * u.w_env * m_star - 1e-9));
  const HorizonClamp clamp = horizon_clamp(a, n0);
  u.next_horizon = std::clamp(n, clamp.floor, clamp.ceiling);
  return u;
}

HorizonClamp horizon_clamp(const AdaptiveSettings& a, int n0) {
  const int n_max = a.n_max.value_or(0);
  const int top = n_max > 0 ? std::min(n_max, std::max(1, n0)) : std::max(1, n0);
  return {std::clamp(a.n_min.value_or(1), 1, top), top};
}

int BudgetRule::next(int horizon, const SolveRecord& solved) const {
  int n = horizon;
  if (solved.status != SolveStatus::kOptimal || solved.binaries > shrink_above) {
    --n;  // near the budget, or past it: a smaller problem next
  } else if (solved.binaries <= grow_below) {
    ++n;  // well inside it: look further ahead
  }
  return std::clamp(n, floor, ceiling);
}

BudgetRule budget_rule(const Scene& scene, HorizonClamp clamp) {
  const double binaries = kBinariesPerSecond * scene.planner.time_limit_s.value();
  BudgetRule rule;
  rule.floor = clamp.floor;
  rule.ceiling = clamp.ceiling;
  rule.shrink_above = static_cast<int>(std::min(binaries, 1e9));
  rule.grow_below = rule.shrink_above / 2;
  return rule;
}

}  // namespace uavrhc
