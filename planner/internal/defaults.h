#pragma once

#include <vector>

#include "planner/scene.h"
#include "world/turned_box.h"

namespace uavrhc {

/// The `auto` preset's rules (issue 30): what the planner sets for itself where a scene leaves
/// a setting out, each from the scene and what the planner measures, never from a constant
/// tuned on one tile. The `paper` preset sets the paper's values instead. A value the scene
/// sets is never overridden, and every value set here is appended to `chosen` with its reason.
///
/// In order of use: choose_world_defaults() when the scene file is read (the boxes depend on
/// it), choose_planner_defaults() before planning, choose_preflight_budget() once the
/// cost-to-go graph (if any) is built.

/// `auto`: the in-flight time limit is this fraction of dt. The solve (all its rounds) stops
/// there; CBC returns within 16 ms of its limit (measured on the street tiles) and the model is
/// built in a few ms, so every solve returns within half a step.
inline constexpr double kTimeLimitPerStep = 0.4;
/// `auto`: all pre-flight work (the cost-to-go graph, then the M* search) within this many
/// steps (CBC may overshoot its limit a little: within two steps in all).
inline constexpr double kPreflightSteps = 1.5;

/// `auto`, mesh buildings (terrain aside) whose `obstacles.cover` / `obstacles.orientation`
/// the scene leaves out: `footprint` covers turned to the `walls`. A building's bounding box
/// closes the streets beside an L-shaped or turned block (Delft's streets at an angle to the
/// axes were closed by axis-aligned boxes), and the footprint cover follows the real solid
/// within max_error_m. Box buildings are their own cover: nothing is chosen for them.
void choose_world_defaults(Scene& scene, bool mesh_buildings, bool cover_given,
                           bool orientation_given);

/// Resolves the planner settings every strategy uses that the scene left out: the in-flight
/// time limit, the terminal cost (the paper's where the goal is in sight of the start, else
/// the cost-to-go) and constraint generation's first margin. `boxes` are the planner's
/// avoidance boxes.
void choose_planner_defaults(Scene& scene, const std::vector<TurnedBox>& boxes,
                             std::vector<ChosenValue>& chosen);

/// Resolves how the strategies that choose their horizon choose it: planner.horizon_rule and
/// the horizon's floor and ceiling (planner.adaptive.n_min, n_max). Needs the time limit
/// resolved (choose_planner_defaults()).
void choose_horizon_bounds(Scene& scene, std::vector<ChosenValue>& chosen);

/// Resolves planner.preflight_time_limit_s: `paper` 10 s; `auto` 0 (no search: M* from the
/// cost-to-go graph) where M* may come from the graph (`graph_fallback`: not for `full`, which
/// flies the search's plan) and the terminal cost is the cost-to-go (the goal out of sight),
/// else kPreflightSteps dt less `graph_build_s` (the graph is built first, so that an M* the
/// search cannot prove comes from it at no extra time), at least 0.
void choose_preflight_budget(Scene& scene, double graph_build_s, bool graph_fallback,
                             std::vector<ChosenValue>& chosen);

/// planner.time_limit_s, or the preset's value for it when unset (what
/// choose_planner_defaults() sets): for the solves of a scene that was not resolved.
double time_limit_or_default(const PlannerSettings& settings);

/// `auto`: the adaptive horizon's floor, 2 ceil(v_max / (a_max dt)) + 1: a plan that ends at
/// rest (planner.terminal_rest) accelerates to full speed, flies one step and stops. With a
/// shorter horizon the vehicle never reaches v_max and each plan brakes early.
int auto_horizon_floor(const Scene& scene);

/// True when the segment from the start to the goal clears every box by the planner's own
/// sight rule (both ends outside one face).
bool goal_in_sight(const Scene& scene, const std::vector<TurnedBox>& boxes);

}  // namespace uavrhc
