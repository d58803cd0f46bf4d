#pragma once

#include <optional>
#include <string>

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
  std::optional<int> n_ref;  ///< overrides Table 1's N_ref
  int n0_retries = 3;        ///< times N_0 is grown (doubled) when its run does not reach
  /// Floor of the adaptive N (the paper clamps N to [1, N_0]): N is clamped to
  /// [min(n_min, N_0), N_0].
  int n_min = 1;
  /// Ceiling of the adaptive N (0: N_0, the paper's clamp). With cost_to_go the horizon need
  /// not reach the goal: a cap keeps every in-flight solve small on a whole tile.
  int n_max = 0;
};

/// Planner settings: the scene file's `planner` object.
struct PlannerSettings {
  double dt = 1.0;  ///< sample time, s
  CostWeights weights;
  Avoidance avoidance = Avoidance::kSegments;
  Formulation formulation = Formulation::kOptimised;
  double time_limit_s = 30.0;  ///< per in-flight MILP solve
  /// The whole pre-flight M* search (each solve gets what is left); past it the adaptive
  /// strategy takes M* from the cost-to-go graph (summary.json m_star_source "graph").
  double preflight_time_limit_s = 10.0;
  TerminalCost terminal_cost = TerminalCost::kGoal;
  /// Every plan ends at rest (v[k+N|k] = 0) and the horizon shrinks by at most one step per
  /// step, so P(k+1, N') is feasible whenever P(k, N) was (the shifted plan, held at rest).
  /// Applies when the goal is at rest.
  bool terminal_rest = true;
  CostToGoSettings cost_to_go;
  double goal_tol_position = 0.01;  ///< m, infinity norm
  double goal_tol_velocity = 0.01;  ///< m/s, infinity norm
  int max_steps = 200;              ///< a run that has not arrived by then is "not reached"
  double margin = 0.0;              ///< extra inflation of every box, m
  /// Constraint generation's first round holds the (box, step) pairs whose step, grown by this
  /// much on every side, meets the box (later rounds add the pairs a plan crosses). Unset:
  /// v_max * dt, a step's length at full speed. Smaller leaves out more of the boxes beside a
  /// street that the plan does not touch (`scenes/cities/*_street.json`: 1 m).
  std::optional<double> generation_margin_m;
  double relative_gap = 1e-6;  ///< CBC's relative optimality gap
  int threads = 1;             ///< CBC threads
  int stall_steps = 20;  ///< "no progress": no new best distance to the goal for this many steps
  AdaptiveSettings adaptive;
};

}  // namespace uavrhc
