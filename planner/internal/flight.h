#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "planner/internal/adaptive.h"
#include "planner/internal/cost_to_go.h"
#include "planner/internal/receding_horizon.h"
#include "planner/strategy.h"

namespace uavrhc {

/// One run of one strategy: the query, the shared solve settings, the cost-to-go (built at
/// most once) and the result the strategy writes. Strategy::run() makes it, fly() uses it.
struct Strategy::Flight {
  /// The query's scene, with what it left out chosen as the flight needs it (defaults.h): every
  /// part of the flight reads this copy.
  Scene scene;
  const ObstacleSet& obstacles;
  const RunOptions& options;
  SolveContext context;
  RunResult result;
  std::optional<CostToGo> graph;
  bool grounded = false;  ///< no M*: the vehicle never took off (the reason says why)
  /// avoidance_boxes() of the query, made once (context.boxes points here).
  std::vector<TurnedBox> boxes;
  /// The run's own solver when RunOptions::solver is null (context.solver points at one).
  std::unique_ptr<MilpSolver> own_solver;

  /// The cost-to-go, built on first use (its build statistics go into the result).
  const CostToGo& cost_to_go();

  /// How the strategy chooses its horizon (planner.horizon_rule), chosen on first use with the
  /// horizon's bounds.
  HorizonRule horizon_rule();
  /// The adaptive horizon's bounds for N_0 = `n0`, n_min and n_max chosen on first use.
  HorizonClamp horizon_bounds(int n0);

  /// Flies Algorithm 1 from the start with `initial_horizon`, then `update`.
  void fly(int initial_horizon, const HorizonUpdate& update);

  /// The pre-flight search for the optimal plan: sets m_star, n0 and m_star_source of the
  /// result and records its solves as pre-flight. With `graph_fallback`, M* comes from the
  /// cost-to-go graph where the search cannot prove it; without, any plan the search found
  /// gives M*. Returns the search's outcome, or nothing (grounded; the result's reason says
  /// why) when there is no M*.
  std::optional<FullPlan> optimum(bool graph_fallback);
};

}  // namespace uavrhc
