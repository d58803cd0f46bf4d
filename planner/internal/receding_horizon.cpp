#include "planner/internal/receding_horizon.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "planner/internal/defaults.h"
#include "planner/internal/robust_margins.h"
#include "planner/internal/terminal_target.h"
#include "world/error.h"
#include "world/file_io.h"

namespace uavrhc {

bool at_goal(const State& state, const Scene& scene) {
  return (state.position - scene.mission.goal.position).lpNorm<Eigen::Infinity>() <=
             scene.planner.goal_tol_position &&
         (state.velocity - scene.mission.goal.velocity).lpNorm<Eigen::Infinity>() <=
             scene.planner.goal_tol_velocity;
}

bool flown_at_goal(const State& state, const Scene& scene) {
  const StepError e = step_error(scene);
  const PlannerSettings& ps = scene.planner;
  const Eigen::Vector3d dp = (state.position - scene.mission.goal.position).cwiseAbs();
  const Eigen::Vector3d dv = (state.velocity - scene.mission.goal.velocity).cwiseAbs();
  return (dp.array() <= ps.goal_tol_position + e.position.array()).all() &&
         (dv.array() <= ps.goal_tol_velocity + e.velocity.array()).all();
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

std::vector<double> complete_start(const MilpModel& model,
                                   const std::vector<std::pair<std::string, double>>& start,
                                   MilpSolver& solver, const SolveOptions& options,
                                   MilpSolution& spent) {
  MilpModel fixed = model;
  std::unordered_map<std::string, int> index;
  for (int j = 0; j < fixed.num_columns(); ++j) index.emplace(fixed.columns()[j].name, j);
  for (const auto& [name, value] : start) {
    const auto it = index.find(name);
    if (it == index.end()) return {};
    MilpModel::Column& c = fixed.column(it->second);
    c.lower = c.upper = value;
    c.integer = false;
  }
  if (fixed.num_integer() != 0) return {};  // a partial start: left to CBC
  SolveOptions lp = options;
  lp.mip_start.clear();
  lp.hints.light_root = false;
  lp.hints.heuristics = true;
  const MilpSolution s = solver.solve(fixed, lp);
  spent.solve_s += s.solve_s;
  spent.cpu_s += s.cpu_s;
  if (s.status != SolveStatus::kOptimal) return {};
  std::vector<double> values = s.values;
  for (int j = 0; j < model.num_columns(); ++j) {
    if (model.columns()[j].integer) values[j] = std::round(values[j]);
  }
  return values;
}

namespace {

// Measured on both paper scenes: a pair enters the first round when the guess passes within
// one step of travel of its box, and a violated pair brings its neighbours within two steps.
constexpr int kViolationWindow = 2;
// A speed (m/s, per axis) below which the vehicle counts as at rest for the MIP start.
constexpr double kRestSpeed = 1e-3;
// Rebuilds of a problem for its MIP start's crossed pairs, at most.
constexpr int kStartRounds = 4;

// The solve's options: the scene's threads and gap, the solve's deadline and, for the optimised
// formulation, the levers' hints (the baseline gives the solver its defaults).
SolveOptions solve_options(const Scene& scene, const SolveContext& context,
                           const Termination& deadline, bool with_start) {
  const PlannerSettings& ps = scene.planner;
  const PlannerLevers& lv = context.levers;
  const bool optimised = ps.formulation == Formulation::kOptimised;
  SolveOptions options;
  options.time_limit_s = deadline.seconds_left();
  options.termination = deadline;
  options.threads = ps.threads;
  options.relative_gap = ps.relative_gap;
  options.verbose = context.verbose;
  options.hints.presolve = !(optimised && lv.preprocess_off);
  options.hints.light_root = optimised && lv.light_cuts;
  options.hints.heuristics = !(optimised && with_start && lv.no_heuristics_with_start);
  return options;
}

// One solve of `problem` by the run's solver before `deadline`, from `start` (every column's
// value, a point of the model) or, without one, from `partial` (binaries only, completed by the
// solver).
MilpSolution solve_once(const Scene& scene, const HorizonProblem& problem,
                        const std::vector<double>& start,
                        const std::vector<std::pair<std::string, double>>& partial,
                        const Termination& deadline, const SolveContext& context) {
  SolveOptions options =
      solve_options(scene, context, deadline, !start.empty() || !partial.empty());
  for (std::size_t j = 0; j < start.size(); ++j) {
    options.mip_start.emplace_back(problem.model().columns()[j].name, start[j]);
  }
  if (start.empty()) options.mip_start = partial;
  MilpSolution solution = context.solver->solve(problem.model(), options);
  if (!options.mip_start.empty() && solution.status == SolveStatus::kInfeasible) {
    // Measured: CBC 2.10.8 can report "infeasible" for a feasible model when handed a MIP
    // start. Only a cold solve is trusted with that verdict. A solver failure (kError: the
    // worker crashed) is not retried: the run reports it.
    const double first_s = solution.solve_s, first_cpu_s = solution.cpu_s;
    options = solve_options(scene, context, deadline, false);
    solution = context.solver->solve(problem.model(), options);
    solution.solve_s += first_s;
    solution.cpu_s += first_cpu_s;
  }
  return solution;
}

void describe(SolveRecord& r, const HorizonProblem& problem) {
  r.obstacles = problem.obstacles();
  r.binaries = problem.binaries();
  r.constraints = problem.model().num_rows();
  r.columns = problem.model().num_columns();
}

// Adds to `set` every (box, step) pair whose step (the segment from sample i-1 to i) passes
// within `margin` of the box.
void add_pairs_near(PairSet& set, const std::vector<TurnedBox>& boxes,
                    const std::vector<Eigen::Vector3d>& positions, double margin) {
  for (std::size_t i = 1; i < positions.size(); ++i) {
    Eigen::AlignedBox3d step(positions[i - 1].cwiseMin(positions[i]),
                             positions[i - 1].cwiseMax(positions[i]));
    step.min().array() -= margin;
    step.max().array() += margin;
    for (std::size_t o = 0; o < boxes.size(); ++o) {
      if (boxes[o].meets(step)) set.insert(static_cast<int>(o), static_cast<int>(i));
    }
  }
}

}  // namespace

void add_sight_pairs_near(PairSet& set, const std::vector<TurnedBox>& boxes,
                          const Eigen::Vector3d& from, const std::vector<Eigen::Vector3d>& nodes,
                          double margin, int step) {
  // By the sight rule itself, not by the links' world bounds: those hold whole blocks where a
  // street runs diagonally to the axes (measured on Delft's footprint boxes: 445 of a
  // problem's 487 binaries were the sight of boxes no link came near).
  Eigen::AlignedBox3d links(from, from);  // every link lies in it
  for (const Eigen::Vector3d& q : nodes) links.extend(q);
  links.min().array() -= margin;
  links.max().array() += margin;
  for (std::size_t o = 0; o < boxes.size(); ++o) {
    // Apart from `links` by a face of its own: the box grown by the margin clears every link.
    if (!boxes[o].meets(links)) continue;
    const TurnedBox grown = boxes[o].grown(margin);
    for (const Eigen::Vector3d& q : nodes) {
      if (!grown.clears(from, q)) {
        set.insert(static_cast<int>(o), step);
        break;
      }
    }
  }
}

namespace {

std::vector<Eigen::Vector3d> positions_of(const HorizonPlan& plan) {
  std::vector<Eigen::Vector3d> out;
  for (const State& s : plan.states) out.push_back(s.position);
  return out;
}

// The pairs a solve starts with: those near each guess and, with a terminal target, the
// sight pairs near the links from the first guess's end (or the current position).
PairSet first_pairs(const std::vector<TurnedBox>& boxes, const State& current, int n,
                    const std::vector<std::vector<Eigen::Vector3d>>& guesses,
                    const TerminalTarget* target, double margin) {
  // Step N + 1 is the terminal tie's visibility of a box.
  PairSet active(static_cast<int>(boxes.size()), n + 1);
  for (const std::vector<Eigen::Vector3d>& guess : guesses) {
    if (guess.size() == static_cast<std::size_t>(n) + 1)
      add_pairs_near(active, boxes, guess, margin);
  }
  if (target != nullptr) {
    const Eigen::Vector3d from =
        guesses.empty() || guesses.front().empty() ? current.position : guesses.front().back();
    add_sight_pairs_near(active, boxes, from, target->nodes, margin, n + 1);
  }
  return active;
}

// What the rounds of one solve share: the pairs in the problem so far, and how often a start
// has rebuilt it.
struct Rounds {
  const Scene& scene;
  const SolveContext& context;
  const std::vector<TurnedBox>& boxes;
  const std::vector<std::vector<Eigen::Vector3d>>& guesses;
  const Termination& deadline;
  int n;
  double margin;
  bool generate;
  PairSet active;
  int start_rounds = 0;

  // A plan's crossed pairs join the problem, with their neighbours in time and the pairs near
  // the plan.
  void add_crossed(const HorizonPlan& plan, const std::vector<std::pair<int, int>>& crossed) {
    add_pairs_near(active, boxes, positions_of(plan), margin);
    for (const auto& [o, i] : crossed) {
      if (i == n + 1) {
        active.insert(o, i);
        continue;
      }
      for (int j = std::max(1, i - kViolationWindow); j <= std::min(n, i + kViolationWindow); ++j) {
        active.insert(o, j);
      }
    }
  }

  struct Start {
    std::vector<double> values;  // complete
    std::vector<std::pair<std::string, double>> partial;
    bool rebuild = false;  // pairs were added: build the problem again
    double cpu_s = 0.0;    // of completing the starts
  };

  // The start: the first guess whose MIP start completes to a point of the problem that
  // crosses no box. The LP may move the point off its guess and across a deferred pair: those
  // pairs then join the problem, which is built again (at most kStartRounds times).
  Start choose_start(const HorizonProblem& problem) {
    Start out;
    const bool starts =
        scene.planner.formulation == Formulation::kOptimised && context.levers.mip_start;
    MilpSolution spent;
    for (const std::vector<Eigen::Vector3d>& guess : guesses) {
      if (!starts || guess.size() != static_cast<std::size_t>(n) + 1) continue;
      auto fixed = problem.mip_start(guess);
      if (fixed.empty()) continue;
      if (!context.complete_starts) {
        out.partial = std::move(fixed);
        break;
      }
      std::vector<double> x = complete_start(problem.model(), fixed, *context.solver,
                                             solve_options(scene, context, deadline, false), spent);
      if (x.empty()) continue;
      const HorizonPlan p = problem.plan(x);
      const std::vector<std::pair<int, int>> crossed = problem.violated(p);
      if (!crossed.empty() && generate && start_rounds < kStartRounds) {
        ++start_rounds;
        add_crossed(p, crossed);
        out.rebuild = true;
        break;
      }
      if (!crossed.empty() || problem.first_crossing(p)) continue;
      out.values = std::move(x);
      break;
    }
    out.cpu_s = spent.cpu_s;
    return out;
  }

  // The round's outcome in `out`: the solution's plan, the start's, or none, and false; or,
  // when the optimum crosses deferred pairs, those pairs added and true (solve again).
  bool take(const HorizonProblem& problem, const MilpSolution& solution,
            const std::vector<double>& start, HorizonSolve& out) {
    SolveRecord& r = out.record;
    // Out of time without a plan that crosses no box: the start, if there is one (it is a
    // point of P(k, N) that crosses none), else no plan for P(k, N).
    auto fly_start = [&] {
      r.status = SolveStatus::kNoSolutionTimeLimit;
      if (start.empty()) return;
      r.status = SolveStatus::kFeasibleTimeLimit;
      r.objective = problem.model().objective_value(start);
      out.plan = problem.plan(start);
    };
    if (!solution.has_solution()) {
      if (solution.status == SolveStatus::kNoSolutionTimeLimit) fly_start();
      return false;  // infeasible or out of time: so is P(k, N)
    }
    HorizonPlan plan = problem.plan(solution.values);
    const std::vector<std::pair<int, int>> crossed = problem.violated(plan);
    if (crossed.empty()) {
      if (const auto c = problem.first_crossing(plan)) {
        // The model's point crosses a box after all (a solver's bad point, or a pair the
        // pruning lost): never flown. Out of time, it is no plan in time (the previous plan is
        // flown); otherwise an error the run reports.
        r.status = solution.status == SolveStatus::kOptimal ? SolveStatus::kError
                                                            : SolveStatus::kNoSolutionTimeLimit;
        std::fprintf(stderr,
                     "uavrhc: the solve at k = %d returned a plan through box %d at step %d "
                     "(status %s); not flown\n",
                     r.k, c->first, c->second, to_string(solution.status).c_str());
        return false;
      }
      r.objective = solution.objective;
      out.plan = std::move(plan);
      return false;
    }
    if (solution.status != SolveStatus::kOptimal || deadline.expired()) {
      fly_start();  // out of time with a plan of a relaxation, which crosses a box
      return false;
    }
    add_crossed(plan, crossed);
    return true;
  }
};

// Constraint generation (Earl and D'Andrea's iterative MILP): solve with the avoidance rows
// of the pairs near the guess only; while the optimum crosses a deferred pair, add that pair,
// its neighbours in time and the pairs near the new plan, and solve again. Every round is a
// relaxation of P(k, N), so the first optimum that crosses no box is P(k, N)'s optimum.
// Without `generate` the one round has every pair and nothing deferred.
void solve_in_rounds(const Scene& scene, const ObstacleSet& obstacles, const State& current,
                     const std::vector<std::vector<Eigen::Vector3d>>& guesses,
                     const SolveContext& context, bool generate, const TerminalTarget* target,
                     HorizonSolve& out) {
  SolveRecord& r = out.record;
  const PlannerSettings& ps = scene.planner;
  const int n = r.horizon;
  const double margin = ps.generation_margin_m.value_or(scene.mission.vehicle.v_max * ps.dt);
  // The solve's deadline: its caller's, or planner.time_limit_s from now.
  const Termination deadline = context.termination.has_deadline()
                                   ? context.termination
                                   : Termination::after(time_limit_or_default(ps));
  // The run's boxes, or this problem's own (they are the same: avoidance_boxes).
  std::vector<TurnedBox> own;
  if (context.boxes == nullptr) own = avoidance_boxes(scene, obstacles, context.levers);
  const std::vector<TurnedBox>& boxes = context.boxes != nullptr ? *context.boxes : own;
  Rounds rounds{scene,   context,  boxes,
                guesses, deadline, n,
                margin,  generate, first_pairs(boxes, current, n, guesses, target, margin)};
  const auto begin = std::chrono::steady_clock::now();
  while (true) {
    const HorizonProblem problem(scene, boxes, current, n, context.levers,
                                 generate ? &rounds.active : nullptr, target, context.known_accel);
    ++r.rounds;
    describe(r, problem);
    if (problem.trivially_infeasible()) {
      r.status = SolveStatus::kInfeasible;
      break;
    }
    const Rounds::Start start = rounds.choose_start(problem);
    r.cpu_s += start.cpu_s;
    if (start.rebuild) continue;
    const MilpSolution solution =
        solve_once(scene, problem, start.values, start.partial, deadline, context);
    r.cpu_s += solution.cpu_s;
    r.nodes += solution.nodes;
    r.status = solution.status;
    if (!rounds.take(problem, solution, start.values, out)) break;
  }
  r.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

}  // namespace

HorizonSolve solve_horizon(const Scene& scene, const ObstacleSet& obstacles, const State& current,
                           int k, int horizon,
                           const std::vector<std::vector<Eigen::Vector3d>>& guesses,
                           const SolveContext& context, const TerminalTarget* target) {
  HorizonSolve out;
  SolveRecord& r = out.record;
  r.k = k;
  r.horizon = horizon;
  if (context.export_model_dir) {
    // The whole P(k, N), whichever way it is solved here.
    const HorizonProblem whole(scene, obstacles, current, horizon, context.levers, nullptr, target);
    const std::string stem = "k" + std::to_string(k) + "_N" + std::to_string(horizon);
    write_file_atomically(*context.export_model_dir / (stem + ".lp"), whole.model().write_lp());
    write_file_atomically(*context.export_model_dir / (stem + ".mps"), whole.model().write_mps());
  }
  const bool optimised = scene.planner.formulation == Formulation::kOptimised;
  // A direct call without the run's solver gets one of its own.
  std::unique_ptr<MilpSolver> own;
  SolveContext with_solver = context;
  if (with_solver.solver == nullptr) {
    own = make_cbc_solver();
    with_solver.solver = own.get();
  }
  solve_in_rounds(scene, obstacles, current, guesses, with_solver,
                  optimised && context.levers.constraint_generation, target, out);
  return out;
}

RecedingHorizonController::RecedingHorizonController(const Scene& scene,
                                                     const ObstacleSet& obstacles,
                                                     const SolveContext& context,
                                                     int initial_horizon, HorizonUpdate update,
                                                     std::vector<SolveRecord>& solves)
    : scene_(scene),
      obstacles_(obstacles),
      context_(context),
      graph_(scene.planner.terminal_cost == TerminalCost::kCostToGo ? context.cost_to_go : nullptr),
      rest_(terminal_rest(scene)),
      update_(std::move(update)),
      solves_(solves),
      horizon_(std::max(1, initial_horizon)) {
  if (scene.planner.terminal_cost == TerminalCost::kCostToGo && graph_ == nullptr) {
    throw Error("RecedingHorizonController: terminal_cost cost_to_go needs the scene's cost-to-go");
  }
}

double RecedingHorizonController::distance_to_goal(const Observation& o) const {
  // Progress: the cost-to-go where there is one (a detour may lead away from the goal).
  if (graph_ != nullptr) {
    if (const auto c = graph_->cost_from(o.state.position)) return *c;
  }
  return (o.state.position - scene_.mission.goal.position).norm();
}

bool RecedingHorizonController::committed() const {
  return reaching_ && arrival_index_ < reaching_->arrival;
}

Command RecedingHorizonController::planned_step(const HorizonPlan& plan, int i) const {
  Command c;
  c.u = plan.inputs[static_cast<std::size_t>(i)];
  c.predicted = plan.states[static_cast<std::size_t>(i) + 1];
  return c;
}

std::vector<std::vector<Eigen::Vector3d>> RecedingHorizonController::guesses(
    const State& x, int k, bool* graph_guess) const {
  std::vector<std::vector<Eigen::Vector3d>> out;
  *graph_guess = false;
  if (previous_) out.push_back(shifted_guess(*previous_, k - previous_k_, horizon_));
  if (graph_ != nullptr && x.velocity.lpNorm<Eigen::Infinity>() <= kRestSpeed &&
      (out.empty() || (out.front().back() - x.position).lpNorm<Eigen::Infinity>() <= kRestSpeed)) {
    // At rest with a guess that stays (or none): first the graph's path, flown rest to rest
    // within the horizon. Measured on the street tiles: a solve out of time flies its MIP
    // start, and the shifted plan of a vehicle at rest stays at rest, so a solve CBC could not
    // finish in time recurred step after step until "no progress".
    std::vector<Eigen::Vector3d> along =
        path_guess(*graph_, x.position, scene_.mission.vehicle, scene_.planner.dt, horizon_);
    if (along.size() == static_cast<std::size_t>(horizon_) + 1) {
      out.insert(out.begin(), std::move(along));
      *graph_guess = true;
    }
  }
  return out;
}

Command RecedingHorizonController::step(const Observation& o, FlightEvents& events) {
  if (committed()) return planned_step(reaching_->plan, arrival_index_++);
  reaching_.reset();
  if (replan_always_) {
    Command c = decide(o, events);
    if (!c.stop) {
      c.u -= estimate_;  // the command: the planned total acceleration less the estimate
      expected_ = c.predicted;
    }
    return c;
  }
  return decide(o, events);
}

void RecedingHorizonController::update_estimate(const Observation& o) {
  // A constant acceleration error e over a step changes the velocity by e dt more than the
  // plan predicted: the estimate moves half-way to what this step implies, within the
  // disturbance's bound (a gust's estimate stays a convex mix of bounded values).
  if (!expected_) return;
  const double dt = scene_.planner.dt;
  const Eigen::Vector3d bound = disturbance_bound(scene_.disturbance, scene_.mission.vehicle.v_max,
                                                  scene_.mission.vehicle.a_max);
  const Eigen::Vector3d implied = (o.state.velocity - expected_->velocity) / dt;
  estimate_ = (estimate_ + 0.5 * implied).cwiseMax(-bound).cwiseMin(bound);
}

Command RecedingHorizonController::decide(const Observation& o, FlightEvents& events) {
  if (replan_always_) update_estimate(o);
  const State& x = o.state;
  const int k = o.k;
  bool graph_guess = false;
  const std::vector<std::vector<Eigen::Vector3d>> starts = guesses(x, k, &graph_guess);
  const std::vector<Eigen::Vector3d> no_guess;
  const std::vector<Eigen::Vector3d>& guess = starts.empty() ? no_guess : starts.front();
  std::optional<TerminalTarget> target;
  if (graph_ != nullptr) {
    target = terminal_target(*graph_, scene_, x, horizon_, guess, previous_node_);
  }
  // Starts are completed here (complete_start) under time pressure (the last solve was not
  // proven optimal) and for the graph's guess; otherwise CBC completes the shifted plan itself:
  // measured, 20 % less time on the generated city's fixed N = 10 run.
  SolveContext solve_context = context_;
  solve_context.complete_starts = graph_guess || pressed_;
  solve_context.termination = Termination::after(*scene_.planner.time_limit_s);
  solve_context.known_accel = estimate_;
  HorizonSolve solved = solve_horizon(scene_, obstacles_, x, k, horizon_, starts, solve_context,
                                      target ? &*target : nullptr);
  pressed_ = solved.record.status != SolveStatus::kOptimal;
  Command command;
  if (solved.plan) {
    const HorizonPlan& plan = *solved.plan;
    if (solved.record.status == SolveStatus::kFeasibleTimeLimit) {
      events.add("time limit: flew the best plan found, not a proven optimum", k);
    }
    if (const auto arrival = replan_always_ ? std::nullopt : plan_arrival(plan, scene_)) {
      // The plan reaches the goal: flown out as it is, without more solves.
      solves_.push_back(solved.record);
      reaching_ = Reaching{plan, *arrival};
      arrival_index_ = 0;
      return planned_step(reaching_->plan, arrival_index_++);
    }
    command = planned_step(plan, 0);
    if (target && plan.terminal_node >= 0) {
      const auto q = static_cast<std::size_t>(plan.terminal_node);
      previous_node_ = CostToGo::Node{target->nodes[q], target->costs[q]};
    }
    previous_ = plan;
    previous_k_ = k;
  } else if (!fallback(x, k, solved, events, command)) {
    solves_.push_back(solved.record);
    command.stop = true;
    return command;
  }
  const int next = update_(k, horizon_, solved);
  solves_.push_back(solved.record);
  // With plans that end at rest the shifted plan solves P(k + 1, N - 1): a horizon that
  // shrinks by more than one step could lose it.
  horizon_ = std::max({1, next, rest_ ? horizon_ - 1 : 1});
  return command;
}

bool RecedingHorizonController::fallback(const State& x, int k, HorizonSolve& solved,
                                         FlightEvents& events, Command& command) {
  // No plan: out of time, or infeasible. The previous plan, verified and ending at rest where
  // it sees its node, is flown on while it lasts. With it the shifted plan is a point of this
  // problem (recursive feasibility), so "infeasible" here means a case that argument misses or
  // a wrong verdict (measured: twice in 60 Delft flights among turned boxes, until the start
  // held its face to a millimetre, kFlownTol); without it, the start is walled in.
  const int index = k - previous_k_;
  const bool infeasible = solved.record.status == SolveStatus::kInfeasible;
  const bool plan_left = previous_ && index < previous_->horizon();
  if (infeasible && !plan_left) {
    events.add("infeasible (N = " + std::to_string(horizon_) + "): no plan avoids the obstacles",
               k);
    return false;
  }
  if (!plan_left && x.velocity.lpNorm<Eigen::Infinity>() > kRestSpeed) {
    events.add(to_string(solved.record.status) + " (N = " + std::to_string(horizon_) +
                   ", time limit " + std::to_string(time_limit_or_default(scene_.planner)) +
                   " s) and no previous plan left to fall back on",
               k);
    return false;
  }
  solved.record.fallback = true;
  if (plan_left) {
    command = planned_step(*previous_, index);
    events.add(to_string(solved.record.status) + ": fell back to the previous plan", k);
    return true;
  }
  // At rest (the start, or the end of a plan, which ends at rest) with no plan in time: staying
  // put is safe, so the vehicle holds for a step and the next solve tries again (from the
  // graph's guess first). Measured: in 10 pairs x 6 street cities at N = 12, one or two
  // flights a run ended at k = 0 when the second round of constraint generation found no plan
  // in the time the first left it. A limit no solve meets ends the run as "no progress" after
  // stall_steps. The input brakes what is left of the speed (at most kRestSpeed), within
  // a_max / 2: inside the inf box and every `poly` set (whose inradius is at least
  // a_max / sqrt(3), the 4-facet cube's).
  command.u = -x.velocity / scene_.planner.dt;
  const double most = 0.5 * scene_.mission.vehicle.a_max;
  if (command.u.norm() > most) command.u *= most / command.u.norm();
  command.predicted = step_dynamics(x, command.u, scene_.planner.dt);
  events.add(to_string(solved.record.status) + " at rest: held position", k);
  return true;
}

}  // namespace uavrhc
