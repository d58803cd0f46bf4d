#include "planner/internal/defaults.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "planner/internal/adaptive.h"

namespace uavrhc {

namespace {

void note(std::vector<ChosenValue>& chosen, std::string field, ChosenValue::Value value,
          std::string reason) {
  chosen.push_back({std::move(field), std::move(value), std::move(reason)});
}

}  // namespace

void choose_world_defaults(Scene& scene, bool mesh_buildings, bool cover_given,
                           bool orientation_given) {
  if (scene.planner.preset != Preset::kAuto || !mesh_buildings) return;
  ObstacleSettings& o = scene.world.obstacles;
  if (!cover_given) {
    o.cover = CoverMode::kFootprint;
    note(scene.chosen, "/obstacles/cover", to_string(o.cover),
         fmt::format("mesh buildings: boxes that hold the real solid within max_error_m = {:g} "
                     "m (a bounding box closes the streets beside L-shaped and turned blocks)",
                     o.max_error_m));
  }
  if (!orientation_given) {
    o.orientation = BoxOrientation::kWalls;
    note(scene.chosen, "/obstacles/orientation", to_string(o.orientation),
         "mesh buildings: each block's boxes turned to its walls (an axis-aligned cover follows a "
         "turned wall as a staircase)");
  }
}

double time_limit_or_default(const PlannerSettings& ps) {
  if (ps.time_limit_s) return *ps.time_limit_s;
  return ps.preset == Preset::kPaper ? 30.0 : kTimeLimitPerStep * ps.dt;
}

int auto_horizon_floor(const Scene& scene) {
  const Vehicle& v = scene.mission.vehicle;
  const double steps = v.v_max / (v.a_max * scene.planner.dt);
  // The ratio is at most 1e5 (the scene's ranges): the cast cannot overflow.
  return 2 * static_cast<int>(std::ceil(steps - 1e-9)) + 1;
}

bool goal_in_sight(const Scene& scene, const std::vector<TurnedBox>& boxes) {
  const Eigen::Vector3d& a = scene.mission.start.position;
  const Eigen::Vector3d& b = scene.mission.goal.position;
  return std::all_of(boxes.begin(), boxes.end(),
                     [&](const TurnedBox& box) { return box.clears(a, b); });
}

void choose_planner_defaults(Scene& scene, const std::vector<TurnedBox>& boxes,
                             std::vector<ChosenValue>& chosen) {
  PlannerSettings& ps = scene.planner;
  const bool paper = ps.preset == Preset::kPaper;
  const std::string preset = fmt::format("preset \"{}\"", to_string(ps.preset));
  if (!ps.time_limit_s) {
    ps.time_limit_s = time_limit_or_default(ps);
    note(chosen, "/planner/time_limit_s", *ps.time_limit_s,
         paper ? preset + ": a generous cap (the paper's solves are not real time)"
               : fmt::format("{:g} dt: every in-flight solve returns within half a step "
                             "(real time)",
                             kTimeLimitPerStep));
  }
  if (!ps.terminal_cost) {
    const bool sight = paper || goal_in_sight(scene, boxes);
    ps.terminal_cost = sight ? TerminalCost::kGoal : TerminalCost::kCostToGo;
    note(chosen, "/planner/terminal_cost", to_string(*ps.terminal_cost),
         paper   ? preset + ": the paper's c ||x_N - x_f||_1"
         : sight ? "the goal is in sight of the start: the paper's terminal cost"
                 : "the goal is out of sight of the start (a box blocks the straight line): "
                   "the distance to the goal around the boxes, so that no plan stops at a "
                   "facade");
  }
  if (!ps.generation_margin_m) {
    const Vehicle& v = scene.mission.vehicle;
    ps.generation_margin_m = paper ? v.v_max * ps.dt : v.a_max * ps.dt * ps.dt / 8.0;
    note(chosen, "/planner/generation_margin_m", *ps.generation_margin_m,
         paper ? preset + ": v_max dt, a step's length at full speed"
               : "a_max dt^2 / 8, the flown parabola's largest distance from its chord: the "
                 "first round holds the boxes the guess passes that close to (the rounds add "
                 "what the optimum crosses; v_max dt held hundreds of a street's boxes)");
  }
}

void choose_horizon_bounds(Scene& scene, std::vector<ChosenValue>& chosen) {
  PlannerSettings& ps = scene.planner;
  const bool paper = ps.preset == Preset::kPaper;
  const std::string preset = fmt::format("preset \"{}\"", to_string(ps.preset));
  AdaptiveSettings& a = ps.adaptive;
  if (!ps.horizon_rule) {
    ps.horizon_rule = paper ? HorizonRule::kPaper : HorizonRule::kBudget;
    note(chosen, "/planner/horizon_rule", to_string(*ps.horizon_rule),
         paper
             ? preset + ": Algorithm 2's w_env rule; fuel and realtime fixed at M* / 2, M* / 3"
             : fmt::format("the horizon follows its solves' cost: from the floor it grows by "
                           "a step after a solve with at most {:.0f} binaries and shrinks by "
                           "one past {:.0f} or at the time limit (kBinariesPerSecond = {:g} "
                           "per second of the limit); the paper's rho_obs = On(k) / On is "
                           "near 0 on a tile of hundreds of boxes",
                           0.5 * kBinariesPerSecond * ps.time_limit_s.value_or(0.0),
                           kBinariesPerSecond * ps.time_limit_s.value_or(0.0), kBinariesPerSecond));
  }
  if (!a.n_min) {
    a.n_min = paper ? 1 : auto_horizon_floor(scene);
    note(chosen, "/planner/adaptive/n_min", *a.n_min,
         paper ? preset + ": the paper's clamp [1, N_0]"
               : fmt::format("2 ceil(v_max / (a_max dt)) + 1: a plan that ends at rest reaches "
                             "full speed and stops"));
  }
  if (!a.n_max) {
    a.n_max = 0;
    note(chosen, "/planner/adaptive/n_max", 0,
         paper ? preset + ": N_0, the paper's clamp"
               : "N_0 (M_min + N_ref): with the budget rule the solves' cost bounds the horizon");
  }
}

void choose_preflight_budget(Scene& scene, double graph_build_s, bool graph_fallback,
                             std::vector<ChosenValue>& chosen) {
  PlannerSettings& ps = scene.planner;
  if (ps.preflight_time_limit_s) return;
  const bool paper = ps.preset == Preset::kPaper;
  if (paper) {
    ps.preflight_time_limit_s = 10.0;
    note(chosen, "/planner/preflight_time_limit_s", 10.0, "preset \"paper\": a generous cap");
  } else if (graph_fallback && ps.terminal_cost == TerminalCost::kCostToGo) {
    ps.preflight_time_limit_s = 0.0;
    note(chosen, "/planner/preflight_time_limit_s", 0.0,
         "the goal is out of sight: the full-horizon MILP spans every box along the route and "
         "is not proven in seconds, so M* is the cost-to-go graph's path at the limits (no "
         "search)");
  } else {
    ps.preflight_time_limit_s = std::max(0.0, kPreflightSteps * ps.dt - graph_build_s);
    note(chosen, "/planner/preflight_time_limit_s", *ps.preflight_time_limit_s,
         fmt::format("{:g} dt less the cost-to-go graph's build ({:.3f} s, built first for an M* "
                     "the search cannot prove): the vehicle waits at most {:g} steps on the "
                     "ground",
                     kPreflightSteps, graph_build_s, kPreflightSteps));
  }
}

}  // namespace uavrhc
