#include "planner/planner.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "planner/adaptive.h"
#include "planner/internal/terminal_target.h"
#include "planner/receding_horizon.h"
#include "world/error.h"

namespace uavrhc {

std::string to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::kOptimal:
      return "optimal";
    case SolveStatus::kFeasibleTimeLimit:
      return "feasible_time_limit";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kNoSolutionTimeLimit:
      return "no_solution_time_limit";
    case SolveStatus::kError:
      return "error";
  }
  return "error";
}

std::string to_string(StrategyKind strategy) {
  switch (strategy) {
    case StrategyKind::kFull:
      return "full";
    case StrategyKind::kFixed:
      return "fixed";
    case StrategyKind::kAdaptive:
      return "adaptive";
    case StrategyKind::kFuel:
      return "fuel";
    case StrategyKind::kRealtime:
      return "realtime";
  }
  return "adaptive";
}

int RunResult::solves_count() const { return static_cast<int>(solves.size()); }

double RunResult::total_solve_s() const {
  double t = 0.0;
  for (const auto& s : solves) t += s.solve_s;
  return t;
}

double RunResult::mean_solve_s() const {
  return solves.empty() ? 0.0 : total_solve_s() / static_cast<double>(solves.size());
}

double RunResult::max_solve_s() const {
  double t = 0.0;
  for (const auto& s : solves) t = std::max(t, s.solve_s);
  return t;
}

int RunResult::inflight_count() const {
  return static_cast<int>(std::count_if(solves.begin(), solves.end(),
                                        [](const SolveRecord& s) { return !s.preflight; }));
}

double RunResult::inflight_total_s() const {
  double t = 0.0;
  for (const auto& s : solves) {
    if (!s.preflight) t += s.solve_s;
  }
  return t;
}

double RunResult::inflight_mean_s() const {
  const int n = inflight_count();
  return n == 0 ? 0.0 : inflight_total_s() / n;
}

double RunResult::inflight_max_s() const {
  double t = 0.0;
  for (const auto& s : solves) {
    if (!s.preflight) t = std::max(t, s.solve_s);
  }
  return t;
}

double RunResult::total_cpu_s() const {
  double t = 0.0;
  for (const auto& s : solves) t += s.cpu_s;
  return t;
}

long RunResult::total_nodes() const {
  long n = 0;
  for (const auto& s : solves) n += s.nodes;
  return n;
}

namespace {

Trajectory execute_plan(const Scene& scene, const HorizonPlan& plan, int steps) {
  Trajectory t;
  t.dt = scene.planner.dt;
  State x = scene.start;
  for (int k = 0; k <= steps; ++k) {
    TrajectorySample s;
    s.k = k;
    s.t = k * t.dt;
    s.position = x.position;
    s.velocity = x.velocity;
    if (k < steps) {
      s.acceleration = plan.inputs[static_cast<std::size_t>(k)];
      x = step_dynamics(x, s.acceleration, t.dt);
    }
    t.samples.push_back(s);
  }
  return t;
}

Trajectory start_only(const Scene& scene) {
  Trajectory t;
  t.dt = scene.planner.dt;
  TrajectorySample s;
  s.position = scene.start.position;
  s.velocity = scene.start.velocity;
  t.samples.push_back(s);
  return t;
}

void take_run(RunResult& r, RecedingRun&& run) {
  r.trajectory = std::move(run.trajectory);
  r.reached = run.reached;
  r.arrival_step = run.arrival_step;
  if (!run.reason.empty()) {
    if (!r.reason.empty()) r.reason += "; ";
    r.reason += run.reason;
  }
  r.solves.insert(r.solves.end(), run.solves.begin(), run.solves.end());
}

}  // namespace

RunResult run_strategy(const Scene& scene, const ObstacleSet& obstacles,
                       const RunOptions& options) {
  validate_query(scene, obstacles);
  if (options.strategy == StrategyKind::kFixed && options.horizon < 1) {
    throw Error("run: the fixed strategy needs a horizon N >= 1 (--horizon), got " +
                std::to_string(options.horizon));
  }
  RunResult r;
  r.strategy = options.strategy;
  SolveContext context;
  context.verbose = options.verbose;
  context.export_model_dir = options.export_model_dir;
  context.levers = options.levers;
  r.m_min = minimum_steps(scene);
  auto fixed = [](int n) { return [n](int, int, const HorizonPlan&) { return n; }; };

  if (at_goal(scene.start, scene)) {
    r.trajectory = start_only(scene);
    r.reached = true;
    r.arrival_step = 0;
    r.m_star = 0;
    if (options.strategy == StrategyKind::kFixed) r.horizon = options.horizon;
    r.reason = "the start is already at the goal";
    return r;
  }

  // The cost-to-go: built once, for the terminal tie, or later for the M* fallback.
  std::optional<CostToGo> graph;
  auto build_graph = [&]() -> const CostToGo& {
    if (!graph) {
      graph.emplace(scene, avoidance_boxes(scene, obstacles, options.levers));
      r.graph_built = true;
      r.graph_build_s = graph->stats().build_s;
      r.graph_nodes = graph->stats().reached_points;
      r.graph_waypoints = graph->stats().waypoints;
      r.graph_cell_m = graph->stats().cell_m;
    }
    return *graph;
  };
  if (scene.planner.terminal_cost == TerminalCost::kCostToGo) {
    context.cost_to_go = &build_graph();
  }

  if (options.strategy == StrategyKind::kFixed) {
    r.horizon = options.horizon;
    take_run(r, run_receding_horizon(scene, obstacles, options.horizon, fixed(options.horizon),
                                     context));
    r.cost = trajectory_cost(r.trajectory, scene.goal, scene.planner.weights);
    return r;
  }

  // Every other strategy needs M*: the pre-flight search for the optimal plan.
  int n0 = r.m_min + reference_horizon(scene, static_cast<int>(obstacles.boxes.size()));
  FullPlan full = find_full_plan(scene, obstacles, r.m_min, n0, context,
                                 graph ? &*graph : nullptr);
  for (std::size_t i = 0; i < full.solves.size(); ++i) {
    SolveRecord s = full.solves[i];
    // The full strategy flies the last plan: that solve is its in-flight one.
    s.preflight =
        !(options.strategy == StrategyKind::kFull && full.plan && i + 1 == full.solves.size());
    if (s.preflight) r.preflight_solve_s += s.solve_s;
    r.solves.push_back(s);
  }
  int m_star = 0;
  if (full.plan && (full.proven || options.strategy == StrategyKind::kFull)) {
    m_star = *full.m_star;
    r.m_star_source = "search";
  } else if (options.strategy == StrategyKind::kFull) {
    r.trajectory = start_only(scene);
    r.reason = full.reason;
    return r;
  } else {
    // The search could not prove M* in time: take it from the graph's path at the limits.
    const CostToGo& g = build_graph();
    const std::vector<Eigen::Vector3d> path = g.shortcut(g.path_from(scene.start.position));
    if (path.empty()) {
      r.trajectory = start_only(scene);
      r.reason = (full.reason.empty() ? std::string() : full.reason + "; ") +
                 "the cost-to-go graph has no path from the start to the goal";
      return r;
    }
    // The time at the limits of the straightened path: per-axis limits cover a segment d in
    // |d|_inf / v_max, the 2-norm ones in |d|_2 / v_max.
    double length = 0.0;
    for (std::size_t i = 1; i < path.size(); ++i) {
      const Eigen::Vector3d d = path[i] - path[i - 1];
      length += scene.vehicle.limit_norm == LimitNorm::kInf ? d.lpNorm<Eigen::Infinity>() : d.norm();
    }
    m_star = std::max(r.m_min, steps_at_limits(length, scene.vehicle, scene.planner.dt));
    n0 = std::max(n0, m_star);
    r.m_star_source = "graph";
    r.reason = "M* = " + std::to_string(m_star) + " from the cost-to-go graph (" +
               (full.plan ? std::string("the search found a plan but could not prove it")
                          : full.reason) +
               ")";
  }
  r.n0 = n0;
  r.m_star = m_star;

  switch (options.strategy) {
    case StrategyKind::kFull:
      r.horizon = full.horizon;
      r.trajectory = execute_plan(scene, *full.plan, m_star);
      r.reached = true;
      r.arrival_step = m_star;
      break;
    case StrategyKind::kFuel:
    case StrategyKind::kRealtime: {
      const int divisor = options.strategy == StrategyKind::kFuel ? 2 : 3;
      const int n = std::max(1, (m_star + divisor - 1) / divisor);
      r.horizon = n;
      take_run(r, run_receding_horizon(scene, obstacles, n, fixed(n), context));
      break;
    }
    case StrategyKind::kAdaptive: {
      const double w_ini = scene.planner.adaptive.w_ini;
      const int cap = scene.planner.adaptive.n_max;
      const int top = cap > 0 ? std::min(cap, std::max(1, n0)) : std::max(1, n0);
      const int n = std::clamp(static_cast<int>(std::ceil(w_ini * m_star - 1e-9)),
                               std::clamp(scene.planner.adaptive.n_min, 1, top), top);
      auto update = [&](int, int, const HorizonPlan& plan) {
        return adaptive_update(scene, obstacles, plan, m_star, n0).next_horizon;
      };
      take_run(r, run_receding_horizon(scene, obstacles, n, update, context));
      break;
    }
    case StrategyKind::kFixed:
      break;
  }
  r.cost = trajectory_cost(r.trajectory, scene.goal, scene.planner.weights);
  return r;
}

}  // namespace uavrhc
