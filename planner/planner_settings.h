#pragma once

#include <optional>
#include <string>
#include <variant>

#include "world/enum_names.h"

namespace uavrhc {

/// What the MILP keeps outside the inflated boxes.
enum class Avoidance {
  kSamples,   ///< every sample outside every box (the paper, Richards & How 2002)
  kSegments,  ///< consecutive samples outside the same face: the chords are clear too
};
inline constexpr EnumName<Avoidance> kAvoidanceNames[] = {{Avoidance::kSegments, "segments"},
                                                          {Avoidance::kSamples, "samples"}};
inline std::string to_string(Avoidance avoidance) { return name_of(kAvoidanceNames, avoidance); }

/// Which MILP formulation the planner builds.
enum class Formulation {
  kOptimised,  ///< reachability pruning, tight big-M, MIP starts, tuned CBC
  kBaseline,   ///< paper-faithful: every box every step, M = 1e4, no start, CBC defaults
};
inline constexpr EnumName<Formulation> kFormulationNames[] = {
    {Formulation::kOptimised, "optimised"}, {Formulation::kBaseline, "baseline"}};
inline std::string to_string(Formulation formulation) {
  return name_of(kFormulationNames, formulation);
}

/// What the horizon problem's terminal term measures (issue 10).
enum class TerminalCost {
  kGoal,      ///< the paper's c * ||x_N - x_f||_1: rewards the point nearest the goal in a line
  kCostToGo,  ///< distance to a graph node the terminal state sees plus the node's cost-to-go
};
inline constexpr EnumName<TerminalCost> kTerminalCostNames[] = {
    {TerminalCost::kGoal, "goal"}, {TerminalCost::kCostToGo, "cost_to_go"}};
inline std::string to_string(TerminalCost cost) { return name_of(kTerminalCostNames, cost); }

/// Where the settings a scene leaves out come from (`planner.preset`, issue 30).
enum class Preset {
  /// Derived from the scene and from what the planner measures: an in-flight time limit from
  /// dt, a horizon whose size follows the solver's budget, the cost-to-go where the goal is
  /// out of sight, footprint covers for mesh buildings. Each value it sets is reported
  /// (RunResult::chosen) with its reason.
  kAuto,
  /// The paper's values (Table 2 as published): the paper's terminal cost, its horizon rules
  /// and clamp, generous time limits, one bounding box per building.
  kPaper,
};
inline constexpr EnumName<Preset> kPresetNames[] = {{Preset::kAuto, "auto"},
                                                    {Preset::kPaper, "paper"}};
inline std::string to_string(Preset preset) { return name_of(kPresetNames, preset); }

/// How the strategies that choose their horizon (adaptive, fuel, realtime) choose it.
enum class HorizonRule {
  /// PAPER.md section 4: adaptive N = ceil(w_n w_env M*) after every step; fuel and realtime
  /// fly a fixed ceil(M* / 2) and ceil(M* / 3).
  kPaper,
  /// The horizon follows what its solves cost (adaptive.h's BudgetRule): from the floor it grows
  /// by a step after a solve well inside its time limit and shrinks by one near it, up to N_0
  /// (adaptive) or ceil(M* / 2), ceil(M* / 3) (fuel, realtime).
  kBudget,
};
inline constexpr EnumName<HorizonRule> kHorizonRuleNames[] = {{HorizonRule::kPaper, "paper"},
                                                              {HorizonRule::kBudget, "budget"}};
inline std::string to_string(HorizonRule rule) { return name_of(kHorizonRuleNames, rule); }

/// The cost-to-go graph's options: the scene file's `planner.cost_to_go` object.
struct CostToGoSettings {
  /// Distances of the graph and of the terminal tie: the inf-norm plus half the 1-norm
  /// ("inf_l1", the default: with `inf` limits diagonals are as fast as axes, so they stay
  /// cheap, and every axis keeps a gradient, which the pure inf-norm lacks on its minor axes),
  /// the 1-norm of the paper's cost (6) ("l1": every monotone route the same length, so the
  /// vehicle may fly the axes one after another), or the metric the vehicle's limits make
  /// cheapest ("limits": the inf-norm for `inf` limits, the 2-norm for `poly`).
  enum class Metric { kL1, kLimits, kInfL1 } metric = Metric::kInfL1;
  static constexpr EnumName<Metric> kMetricNames[] = {
      {Metric::kL1, "l1"}, {Metric::kLimits, "limits"}, {Metric::kInfL1, "inf_l1"}};
  double cell_m = 0.0;  ///< lattice cell, m (0: 1 m, coarser past 4 million points)
  int candidates = 12;  ///< waypoints offered to each horizon's terminal tie
};

/// Weights of the 1-norm cost (6).
struct CostWeights {
  double a = 1.0;   ///< stage state error
  double b = 0.01;  ///< input
  double c = 1.0;   ///< terminal state error
};

/// Section 4 (Algorithm 2) parameters.
struct AdaptiveSettings {
  double w_ini = 0.5;        ///< initial N = ceil(w_ini * M*), in (0, 0.5]
  double w_dis = 0.6;        ///< weight of rho_dis
  double w_obs = 0.4;        ///< weight of rho_obs; w_dis + w_obs = 1
  double w_n = 0.88;         ///< N = ceil(w_n * w_env * M*), in (0.5, 1]
  std::optional<int> n_ref;  ///< overrides Table 1's N_ref (unset: Table 1, in every preset)
  int n0_retries = 3;        ///< times N_0 is grown (doubled) when its run does not reach
  /// Floor of the adaptive N: N is clamped to [min(n_min, N_0), N_0]. Unset: the preset's
  /// (`paper`: 1, the paper's clamp; `auto`: the shortest horizon in which a plan that ends at
  /// rest can reach full speed and stop, 2 ceil(v_max / (a_max dt)) + 1).
  std::optional<int> n_min;
  /// Ceiling of the adaptive N (0: N_0, the paper's clamp). Unset: the preset's (`paper`: N_0;
  /// `auto`: N_0, with the horizon held within the solver's budget step by step).
  std::optional<int> n_max;
};

/// Planner settings: the scene file's `planner` object.
/// A setting the planner chose for itself because the scene left it out (summary.json
/// "chosen"): the field's JSON pointer in the scene file, the value, and why.
struct ChosenValue {
  using Value = std::variant<int, double, std::string>;
  std::string field;  ///< e.g. "/planner/time_limit_s"
  Value value;
  std::string reason;
};

/// Every field that is a std::optional is left to the preset when unset: Strategy::run()
/// resolves it (planner/internal/defaults.h) and reports the value it chose, with the reason,
/// in RunResult::chosen. A value that is set is never overridden.
struct PlannerSettings {
  Preset preset = Preset::kAuto;
  double dt = 1.0;  ///< sample time, s
  CostWeights weights;
  Avoidance avoidance = Avoidance::kSegments;
  Formulation formulation = Formulation::kOptimised;
  /// Per in-flight MILP solve (all its constraint-generation rounds), s. Unset: `auto` 0.4 dt
  /// (real time: every solve returns within half a step), `paper` 30 s.
  std::optional<double> time_limit_s;
  /// The whole pre-flight M* search (each solve gets what is left); past it the strategies
  /// that need M* take it from the cost-to-go graph (summary.json m_star_source "graph"); 0:
  /// no search. Unset: `paper` 10 s; `auto` 0 where the goal is out of sight (the full-horizon
  /// problem spans the route), else 1.5 dt less the graph's build time.
  std::optional<double> preflight_time_limit_s;
  /// Unset: `auto` the paper's `goal` when the goal is in sight of the start (the straight
  /// segment clear of every box), else `cost_to_go`; `paper` `goal`.
  std::optional<TerminalCost> terminal_cost;
  /// Unset: `paper` the paper's rule, `auto` the budget rule.
  std::optional<HorizonRule> horizon_rule;
  /// Every plan ends at rest (v[k+N|k] = 0) and the horizon shrinks by at most one step per
  /// step, so P(k+1, N') is feasible whenever P(k, N) was (the shifted plan, held at rest).
  /// Applies when the goal is at rest.
  bool terminal_rest = true;
  CostToGoSettings cost_to_go;
  double goal_tol_position = 0.01;  ///< m, infinity norm
  double goal_tol_velocity = 0.01;  ///< m/s, infinity norm
  int max_steps = 200;              ///< a run that has not arrived by then is "not reached"
  double margin = 0.0;              ///< extra inflation of every box, m
  /// Robust tightening along the horizon against the scene's disturbance within its bound
  /// (issue 32; planner/internal/robust_margins.h). Off: the plans know no disturbance.
  bool robust = false;
  /// Constraint generation's first round holds the (box, step) pairs whose step, grown by this
  /// much on every side, meets the box (later rounds add the pairs a plan crosses; the optimum
  /// is the same, only the work differs). Unset: `paper` v_max * dt, a step's length at full
  /// speed; `auto` a_max dt^2 / 8.
  std::optional<double> generation_margin_m;
  double relative_gap = 1e-6;  ///< CBC's relative optimality gap
  int threads = 1;             ///< CBC threads
  int stall_steps = 20;  ///< "no progress": no new best distance to the goal for this many steps
  AdaptiveSettings adaptive;
};

}  // namespace uavrhc
