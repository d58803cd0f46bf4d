#include "planner/receding_horizon.h"

#include <algorithm>
#include <string>
#include <vector>

#include "planner/cbc_solver.h"
#include "world/file_io.h"

namespace uavrhc {

State step_dynamics(const State& x, const Eigen::Vector3d& u, double dt) {
  State next;
  next.position = x.position + dt * x.velocity + 0.5 * dt * dt * u;
  next.velocity = x.velocity + dt * u;
  return next;
}

bool at_goal(const State& state, const Scene& scene) {
  return (state.position - scene.goal.position).lpNorm<Eigen::Infinity>() <=
             scene.planner.goal_tol_position &&
         (state.velocity - scene.goal.velocity).lpNorm<Eigen::Infinity>() <=
             scene.planner.goal_tol_velocity;
}

std::optional<int> plan_arrival(const HorizonPlan& plan, const Scene& scene) {
  const int n = plan.horizon();
  if (!at_goal(plan.states[static_cast<std::size_t>(n)], scene)) return std::nullopt;
  int first = n;
  while (first > 0 && at_goal(plan.states[static_cast<std::size_t>(first) - 1], scene)) --first;
  return first;
}

std::vector<Eigen::Vector3d> shifted_guess(const HorizonPlan& plan, int shift, int horizon) {
  std::vector<Eigen::Vector3d> guess;
  const int last = plan.horizon();
  for (int i = 0; i <= horizon; ++i) {
    guess.push_back(plan.states[static_cast<std::size_t>(std::min(shift + i, last))].position);
  }
  return guess;
}

HorizonSolve solve_horizon(const Scene& scene, const ObstacleSet& obstacles, const State& current,
                           int k, int horizon, const std::vector<Eigen::Vector3d>& guess,
                           const SolveContext& context) {
  const HorizonProblem problem(scene, obstacles, current, horizon, context.levers);
  HorizonSolve out;
  SolveRecord& r = out.record;
  r.k = k;
  r.horizon = horizon;
  r.obstacles = problem.obstacles();
  r.binaries = problem.binaries();
  r.constraints = problem.model().num_rows();
  r.columns = problem.model().num_columns();
  if (context.export_model_dir) {
    const std::string stem = "k" + std::to_string(k) + "_N" + std::to_string(horizon);
    write_file_atomically(*context.export_model_dir / (stem + ".lp"), problem.model().write_lp());
    write_file_atomically(*context.export_model_dir / (stem + ".mps"), problem.model().write_mps());
  }
  if (problem.trivially_infeasible()) {
    r.status = SolveStatus::kInfeasible;
    return out;
  }
  const PlannerSettings& ps = scene.planner;
  const bool optimised = ps.formulation == Formulation::kOptimised;
  CbcOptions options;
  options.time_limit_s = ps.time_limit_s;
  options.threads = ps.threads;
  options.relative_gap = ps.relative_gap;
  options.verbose = context.verbose;
  const PlannerLevers& lv = context.levers;
  options.tuned = optimised && lv.preprocess_off;
  if (optimised && lv.mip_start && !guess.empty()) options.mip_start = problem.mip_start(guess);
  auto cbc_arguments = [&](bool with_start) {
    std::vector<std::string> args;
    if (!optimised) return args;
    if (lv.light_cuts) {
      // Measured: CBC's 20-100 root cut passes cost more than the nodes they save here;
      // probing is the one generator that pays (without it 10-100x the nodes).
      args = {"-cuts", "off", "-probing", "on", "-passC", "1", "-passT", "1"};
    }
    if (with_start && lv.no_heuristics_with_start) {
      // With the shifted plan as incumbent the root heuristics only cost time.
      for (const char* a : {"-heuristics", "off", "-feas", "off"}) args.emplace_back(a);
    }
    return args;
  };
  options.extra_arguments = cbc_arguments(!options.mip_start.empty());
  MilpSolution solution = solve_with_cbc(problem.model(), options);
  if (!options.mip_start.empty() &&
      (solution.status == SolveStatus::kInfeasible || solution.status == SolveStatus::kError)) {
    // Measured: CBC 2.10.8 can report "infeasible" for a feasible model when handed a MIP
    // start it cannot complete. Only a cold solve is trusted with that verdict.
    const double first_s = solution.solve_s, first_cpu_s = solution.cpu_s;
    options.mip_start.clear();
    options.extra_arguments = cbc_arguments(false);
    solution = solve_with_cbc(problem.model(), options);
    solution.solve_s += first_s;
    solution.cpu_s += first_cpu_s;
  }
  r.status = solution.status;
  r.objective = solution.has_solution() ? solution.objective : 0.0;
  r.solve_s = solution.solve_s;
  r.cpu_s = solution.cpu_s;
  r.nodes = solution.nodes;
  if (solution.has_solution()) out.plan = problem.plan(solution.values);
  return out;
}

namespace {

void add_note(std::string& reason, const std::string& note) {
  if (!reason.empty()) reason += "; ";
  reason += note;
}

Trajectory make_trajectory(double dt, const std::vector<State>& xs,
                           const std::vector<Eigen::Vector3d>& us) {
  Trajectory t;
  t.dt = dt;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    TrajectorySample s;
    s.k = static_cast<int>(k);
    s.t = static_cast<double>(k) * dt;
    s.position = xs[k].position;
    s.velocity = xs[k].velocity;
    s.acceleration = k < us.size() ? us[k] : Eigen::Vector3d::Zero();
    t.samples.push_back(s);
  }
  return t;
}

}  // namespace

RecedingRun run_receding_horizon(const Scene& scene, const ObstacleSet& obstacles,
                                 int initial_horizon, const HorizonUpdate& update,
                                 const SolveContext& context) {
  const PlannerSettings& ps = scene.planner;
  RecedingRun run;
  std::vector<State> xs{scene.start};
  std::vector<Eigen::Vector3d> us;
  std::optional<HorizonPlan> previous;
  int previous_k = 0;
  int horizon = std::max(1, initial_horizon);
  int k = 0;
  double best_distance = (scene.start.position - scene.goal.position).norm();
  int best_k = 0;
  while (true) {
    const State& x = xs.back();
    if (at_goal(x, scene)) {
      run.reached = true;
      run.arrival_step = k;
      break;
    }
    if (k >= ps.max_steps) {
      add_note(run.reason,
               "not reached after max_steps = " + std::to_string(ps.max_steps) + " steps");
      break;
    }
    if (k - best_k >= ps.stall_steps) {
      add_note(run.reason, "no progress: no closer approach to the goal for " +
                               std::to_string(ps.stall_steps) +
                               " steps (stall_steps), k = " + std::to_string(k));
      break;
    }
    const std::vector<Eigen::Vector3d> guess =
        previous ? shifted_guess(*previous, k - previous_k, horizon)
                 : std::vector<Eigen::Vector3d>{};
    HorizonSolve solved = solve_horizon(scene, obstacles, x, k, horizon, guess, context);
    Eigen::Vector3d u;
    int next_horizon = horizon;
    if (solved.plan) {
      const HorizonPlan& plan = *solved.plan;
      if (solved.record.status == SolveStatus::kFeasibleTimeLimit) {
        add_note(run.reason, "time limit at k = " + std::to_string(k) +
                                 ": flew the best plan found, not a proven optimum");
      }
      if (const auto arrival = plan_arrival(plan, scene)) {
        run.solves.push_back(solved.record);
        State y = x;
        for (int i = 0; i < *arrival; ++i) {
          us.push_back(plan.inputs[static_cast<std::size_t>(i)]);
          y = step_dynamics(y, us.back(), ps.dt);
          xs.push_back(y);
        }
        run.reached = true;
        run.arrival_step = k + *arrival;
        break;
      }
      u = plan.inputs.front();
      next_horizon = update(k, horizon, plan);
      previous = plan;
      previous_k = k;
    } else if (solved.record.status == SolveStatus::kInfeasible) {
      run.solves.push_back(solved.record);
      add_note(run.reason, "infeasible at k = " + std::to_string(k) + " (N = " +
                               std::to_string(horizon) + "): no plan avoids the obstacles");
      break;
    } else {
      const int index = k - previous_k;
      if (!previous || index >= previous->horizon()) {
        run.solves.push_back(solved.record);
        add_note(run.reason, to_string(solved.record.status) + " at k = " + std::to_string(k) +
                                 " (N = " + std::to_string(horizon) + ", time limit " +
                                 std::to_string(ps.time_limit_s) +
                                 " s) and no previous plan left to fall back on");
        break;
      }
      u = previous->inputs[static_cast<std::size_t>(index)];
      solved.record.fallback = true;
      add_note(run.reason, to_string(solved.record.status) + " at k = " + std::to_string(k) +
                               ": fell back to the previous plan");
    }
    run.solves.push_back(solved.record);
    us.push_back(u);
    xs.push_back(step_dynamics(x, u, ps.dt));
    ++k;
    const double distance = (xs.back().position - scene.goal.position).norm();
    if (distance < best_distance - 1e-6) {
      best_distance = distance;
      best_k = k;
    }
    horizon = std::max(1, next_horizon);
  }
  run.trajectory = make_trajectory(ps.dt, xs, us);
  return run;
}

}  // namespace uavrhc
