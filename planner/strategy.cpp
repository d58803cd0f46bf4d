#include "planner/strategy.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "planner/disturbed_plant.h"
#include "planner/internal/defaults.h"
#include "planner/internal/flight.h"
#include "planner/internal/terminal_target.h"
#include "planner/min_steps.h"
#include "world/error.h"

namespace uavrhc {

namespace {

Trajectory execute_plan(const Scene& scene, const HorizonPlan& plan, int steps) {
  Trajectory t;
  t.dt = scene.planner.dt;
  State x = scene.mission.start;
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
  s.position = scene.mission.start.position;
  s.velocity = scene.mission.start.velocity;
  t.samples.push_back(s);
  return t;
}

HorizonUpdate constant(int n) {
  return [n](int, int, const HorizonSolve&) { return n; };
}

HorizonUpdate budget(const BudgetRule& rule) {
  return [rule](int, int horizon, const HorizonSolve& solved) {
    return rule.next(horizon, solved.record);
  };
}

void add_reason(RunResult& r, const std::string& text) {
  if (text.empty()) return;
  if (!r.reason.empty()) r.reason += "; ";
  r.reason += text;
}

// The time at the limits of a straightened graph path: per-axis limits cover a segment d in
// |d|_inf / v_max, the 2-norm ones in |d|_2 / v_max.
int graph_steps(const std::vector<Eigen::Vector3d>& path, const Scene& scene) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d d = path[i] - path[i - 1];
    length += scene.mission.vehicle.limit_norm == LimitNorm::kInf ? d.lpNorm<Eigen::Infinity>()
                                                                  : d.norm();
  }
  return steps_at_limits(length, scene.mission.vehicle, scene.planner.dt);
}

// Algorithm 1 with N = options.horizon.
class FixedHorizon final : public Strategy {
 public:
  explicit FixedHorizon(int n) : n_(n) {}
  std::optional<int> fixed_horizon() const override { return n_; }

 private:
  void fly(Flight& f) const override {
    f.result.horizon = n_;
    f.fly(n_, constant(n_));
  }
  int n_;
};

// One solve whose horizon reaches the goal: the paper's N = M*, the optimum.
class FullHorizon final : public Strategy {
 private:
  void fly(Flight& f) const override {
    RunResult& r = f.result;
    // Without a plan of its own the full strategy has nothing to fly (a graph M* is no plan).
    const std::optional<FullPlan> full = f.optimum(/*graph_fallback=*/false);
    if (!full) return;
    // The full strategy flies the search's last plan: that solve is its in-flight one.
    r.solves.back().preflight = false;
    r.horizon = full->horizon;
    r.trajectory = execute_plan(f.scene, *full->plan, *r.m_star);
    r.reached = true;
    r.arrival_step = r.m_star;
  }
};

// Algorithm 1 with N = ceil(M* / divisor): `fuel` (2) and `realtime` (3). With the budget rule
// that N is the rule's ceiling, and the flight starts at the floor: a city's M* of 60 would
// make every solve outlast its step.
class FractionOfOptimum final : public Strategy {
 public:
  explicit FractionOfOptimum(int divisor) : divisor_(divisor) {}

 private:
  void fly(Flight& f) const override {
    const HorizonRule rule = f.horizon_rule();
    if (f.scene.planner.preset == Preset::kAuto) f.cost_to_go();  // the M* fallback, built first
    if (!f.optimum(/*graph_fallback=*/true)) return;
    const int n = std::max(1, (*f.result.m_star + divisor_ - 1) / divisor_);
    f.result.horizon = n;
    if (rule == HorizonRule::kPaper) {
      f.fly(n, constant(n));
      return;
    }
    const BudgetRule budgeted = budget_rule(f.scene, f.horizon_bounds(n));
    f.fly(budgeted.floor, budget(budgeted));
  }
  int divisor_;
};

// Algorithm 2: N_0 from M*, then N from the environment after every step.
class AdaptiveHorizon final : public Strategy {
 private:
  void fly(Flight& f) const override {
    if (f.horizon_rule() == HorizonRule::kBudget) {
      // The budget rule needs no M*: N_0 bounds it, and it starts at the floor.
      const int n0 =
          f.result.m_min + reference_horizon(f.scene, static_cast<int>(f.obstacles.boxes.size()));
      f.result.n0 = n0;
      const BudgetRule rule = budget_rule(f.scene, f.horizon_bounds(n0));
      f.fly(rule.floor, budget(rule));
      return;
    }
    if (!f.optimum(/*graph_fallback=*/true)) return;
    const AdaptiveSettings& a = f.scene.planner.adaptive;
    const int m_star = *f.result.m_star, n0 = *f.result.n0;
    const HorizonClamp clamp = f.horizon_bounds(n0);
    const int n = std::clamp(static_cast<int>(std::ceil(a.w_ini * m_star - 1e-9)), clamp.floor,
                             clamp.ceiling);
    f.fly(n, [&](int, int horizon, const HorizonSolve& solved) {
      if (!solved.plan) return horizon;
      return adaptive_update(f.scene, f.obstacles, *solved.plan, m_star, n0).next_horizon;
    });
  }
};

}  // namespace

const CostToGo& Strategy::Flight::cost_to_go() {
  if (!graph) {
    graph.emplace(scene, boxes);
    result.graph_built = true;
    result.graph_build_s = graph->stats().build_s;
    result.graph_nodes = graph->stats().reached_points;
    result.graph_waypoints = graph->stats().waypoints;
    result.graph_cell_m = graph->stats().cell_m;
  }
  return *graph;
}

HorizonRule Strategy::Flight::horizon_rule() {
  choose_horizon_bounds(scene, result.chosen);
  return *scene.planner.horizon_rule;
}

HorizonClamp Strategy::Flight::horizon_bounds(int n0) {
  choose_horizon_bounds(scene, result.chosen);
  return horizon_clamp(scene.planner.adaptive, n0);
}

void Strategy::Flight::fly(int initial_horizon, const HorizonUpdate& update) {
  RecedingHorizonController controller(scene, obstacles, context, initial_horizon, update,
                                       result.solves);
  // The vehicle and what is seen of it: the run's own, else the scene's disturbance, else the
  // planner's model exactly (the flown path is then the plan).
  ExactDoubleIntegrator exact;
  PerfectSensing perfect;
  std::optional<DisturbedPlant> disturbed;
  std::optional<NoisySensing> noisy;
  if (options.plant == nullptr && scene.disturbance.moves_vehicle()) {
    disturbed.emplace(scene.disturbance);
  }
  if (options.sensing == nullptr && scene.disturbance.measures_with_noise()) {
    noisy.emplace(scene.disturbance);
  }
  Plant* plant_of_scene = disturbed ? static_cast<Plant*>(&*disturbed) : &exact;
  Sensing* sensing_of_scene = noisy ? static_cast<Sensing*>(&*noisy) : &perfect;
  Plant& plant = options.plant != nullptr ? *options.plant : *plant_of_scene;
  Sensing& sensing = options.sensing != nullptr ? *options.sensing : *sensing_of_scene;
  if (&plant != &exact || &sensing != &perfect) controller.replan_every_step();
  const Termination steps =
      Termination{}.with_steps(scene.planner.max_steps, scene.planner.stall_steps);
  const FlightRecord flight = uavrhc::fly(plant, sensing, controller, steps, scene);
  if (disturbed) result.flown_dense = disturbed->dense();
  result.reached = flight.reached;
  result.arrival_step = flight.arrival_step;
  if (!flight.notes.empty()) add_reason(result, flight.notes);
  result.trajectory = flown_trajectory(flight, scene.planner.dt);
  result.planned = flight.planned;
}

std::optional<FullPlan> Strategy::Flight::optimum(bool graph_fallback) {
  RunResult& r = result;
  choose_preflight_budget(scene, r.graph_build_s, graph_fallback, r.chosen);
  int n0 = r.m_min + reference_horizon(scene, static_cast<int>(obstacles.boxes.size()));
  // No pre-flight time (the `auto` preset's choice where the goal is out of sight): no search.
  const bool search = !graph_fallback || *scene.planner.preflight_time_limit_s > 0.0;
  FullPlan full;
  if (search) {
    full =
        find_full_plan(scene, obstacles, r.m_min, n0, context, graph ? &*graph : nullptr, r.solves);
  } else {
    full.reason = "no pre-flight search (preflight_time_limit_s = 0)";
  }
  if (full.plan && (full.proven || !graph_fallback)) {
    r.m_star = full.m_star;
    r.m_star_source = "search";
  } else if (!graph_fallback) {
    add_reason(r, full.reason);
    grounded = true;
    return std::nullopt;
  } else {
    // The search could not prove M* in time: take it from the graph's path at the limits.
    const CostToGo& g = cost_to_go();
    const std::vector<Eigen::Vector3d> path = g.shortcut(g.path_from(scene.mission.start.position));
    if (path.empty()) {
      add_reason(r, full.reason);
      add_reason(r, "the cost-to-go graph has no path from the start to the goal");
      grounded = true;
      return std::nullopt;
    } else {
      r.m_star = std::max(r.m_min, graph_steps(path, scene));
      n0 = std::max(n0, *r.m_star);
      r.m_star_source = "graph";
      if (search) {
        add_reason(r, "M* = " + std::to_string(*r.m_star) + " from the cost-to-go graph (" +
                          (full.plan ? std::string("the search found a plan but could not prove it")
                                     : full.reason) +
                          ")");
      }
    }
  }
  r.n0 = n0;
  return full;
}

RunResult Strategy::run(const Scene& given, const ObstacleSet& obstacles,
                        const RunOptions& options) const {
  validate_query(given, obstacles);
  Flight f{given, obstacles, options, SolveContext{}, RunResult{}, std::nullopt, false, {}, {}};
  const Scene& scene = f.scene;
  if (options.solver == nullptr) f.own_solver = make_cbc_solver();
  f.context.solver = options.solver != nullptr ? options.solver : f.own_solver.get();
  f.context.verbose = options.verbose;
  f.context.export_model_dir = options.export_model_dir;
  f.context.levers = options.levers;
  f.boxes = avoidance_boxes(scene, obstacles, options.levers);
  f.context.boxes = &f.boxes;
  RunResult& r = f.result;
  r.strategy = name();
  r.chosen = scene.chosen;
  choose_planner_defaults(f.scene, f.boxes, r.chosen);
  r.m_min = minimum_steps(scene, *f.context.solver);
  if (at_goal(scene.mission.start, scene)) {
    r.trajectory = start_only(scene);
    r.reached = true;
    r.arrival_step = 0;
    r.m_star = 0;
    r.horizon = fixed_horizon();
    r.reason = "the start is already at the goal";
    r.settings = scene.planner;
    return std::move(f.result);
  }
  if (scene.planner.terminal_cost == TerminalCost::kCostToGo) {
    f.context.cost_to_go = &f.cost_to_go();
  }
  fly(f);
  r.settings = scene.planner;
  for (const SolveRecord& s : r.solves) {
    if (s.preflight) r.preflight_solve_s += s.solve_s;
  }
  if (f.grounded) {
    r.trajectory = start_only(scene);
  } else {
    r.cost = trajectory_cost(r.trajectory, scene.mission.goal, scene.planner.weights);
  }
  return std::move(f.result);
}

namespace {

std::vector<StrategyInfo> built_in_strategies() {
  auto fixed = [](int n) -> std::unique_ptr<Strategy> {
    if (n < 1) {
      throw Error("strategy fixed: needs a horizon N >= 1 (--horizon), got " + std::to_string(n));
    }
    return std::make_unique<FixedHorizon>(n);
  };
  auto fraction = [](int divisor) {
    return [divisor](int) -> std::unique_ptr<Strategy> {
      return std::make_unique<FractionOfOptimum>(divisor);
    };
  };
  return {
      {"full", "Full", "", false, 4, false,
       [](int) -> std::unique_ptr<Strategy> { return std::make_unique<FullHorizon>(); }},
      {"fixed", "N = {N}", "", true, 0, false, fixed},
      {"adaptive", "Adaptive", "", false, 3, true,
       [](int) -> std::unique_ptr<Strategy> { return std::make_unique<AdaptiveHorizon>(); }},
      {"fuel", "Fuel (N = {N})", "Fuel", false, 1, false, fraction(2)},
      {"realtime", "Real-time (N = {N})", "Real-time", false, 2, false, fraction(3)},
  };
}

// The registry: built-in rows first; register_strategy() appends. compare flies fuel,
// realtime, adaptive and full in that order (compare_order), as it always has.
std::vector<StrategyInfo>& registry() {
  static std::vector<StrategyInfo> rows = built_in_strategies();
  return rows;
}

std::string known_names() {
  std::string known;
  for (const StrategyInfo& s : registry()) known += (known.empty() ? "" : ", ") + s.name;
  return known;
}

}  // namespace

const std::vector<StrategyInfo>& strategy_registry() { return registry(); }

const StrategyInfo& strategy_info(const std::string& name) {
  for (const StrategyInfo& s : registry()) {
    if (s.name == name) return s;
  }
  throw Error("unknown strategy '" + name + "': expected one of " + known_names());
}

void register_strategy(StrategyInfo info) {
  if (info.name.empty() || info.label.empty() || !info.make) {
    throw Error("register_strategy: a strategy needs a name, a label and a factory");
  }
  for (const StrategyInfo& s : registry()) {
    if (s.name == info.name) throw Error("register_strategy: '" + info.name + "' is taken");
  }
  registry().push_back(std::move(info));
}

std::string strategy_label(const StrategyInfo& info, const std::optional<int>& horizon) {
  std::string label = info.label;
  const std::string n = horizon ? std::to_string(*horizon) : "-";
  for (std::size_t at = label.find("{N}"); at != std::string::npos; at = label.find("{N}")) {
    label.replace(at, 3, n);
  }
  return label;
}

std::vector<std::string> strategy_names() {
  std::vector<std::string> names;
  for (const StrategyInfo& s : registry()) names.push_back(s.name);
  return names;
}

std::unique_ptr<Strategy> make_strategy(const StrategySpec& spec) {
  const StrategyInfo& info = strategy_info(spec.name);
  std::unique_ptr<Strategy> strategy = info.make(info.fixed_horizon ? spec.horizon : 0);
  strategy->name_ = info.name;
  return strategy;
}

RunResult run_strategy(const StrategySpec& spec, const Scene& scene, const ObstacleSet& obstacles,
                       const RunOptions& options) {
  return make_strategy(spec)->run(scene, obstacles, options);
}

}  // namespace uavrhc
