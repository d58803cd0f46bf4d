#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "planner/closed_loop.h"
#include "planner/cost.h"
#include "planner/milp_solver.h"
#include "planner/min_steps.h"
#include "planner/planner_types.h"
#include "planner/scene.h"
#include "world/obstacle_boxes.h"
#include "world/trajectory.h"

namespace uavrhc {

/// One MILP solved during a run (a row of steps.csv).
struct SolveRecord {
  int k = 0;            ///< step at which P(k, N) was solved
  int horizon = 0;      ///< N
  int obstacles = 0;    ///< boxes that constrain P(k, N) (after reachability pruning)
  int binaries = 0;     ///< in the (last round's) model
  int constraints = 0;  ///< rows
  int columns = 0;
  SolveStatus status = SolveStatus::kError;
  double objective = 0.0;  ///< MILP objective (0 without a solution)
  double solve_s = 0.0;    ///< wall clock
  double cpu_s = 0.0;  ///< CPU seconds of the solve (what a shared machine's load cannot inflate)
  long nodes = 0;      ///< over all rounds
  int rounds = 0;      ///< CBC solves of constraint generation (1 without it)
  bool preflight = false;  ///< before take-off: the M* search (adaptive, fuel, realtime, full)
  bool fallback = false;   ///< no solution: the rest of the previous plan was applied
};

/// How a run is carried out (the strategy itself is planner/strategy.h's).
struct RunOptions {
  /// The solver of every MILP and LP of the run (not owned; one run at a time per solver, see
  /// MilpSolver). Null: the run makes a CBC solver of its own (make_cbc_solver()), whose worker
  /// process starts with the run: pass one to reuse it across runs.
  MilpSolver* solver = nullptr;
  /// The vehicle the flight flies (not owned); null: the exact double integrator, so that the
  /// flown trajectory is the plan.
  Plant* plant = nullptr;
  /// What the controller observes (not owned); null: the true state.
  Sensing* sensing = nullptr;
  bool verbose = false;  ///< CBC's log on stdout
  /// Writes every P(k, N) as k<k>_N<N>.lp and k<k>_N<N>.mps into this folder.
  std::optional<std::filesystem::path> export_model_dir;
  /// The optimised formulation's levers (all on by default; the bench turns them off).
  PlannerLevers levers;
};

/// What every strategy returns (Strategy::run()).
struct RunResult {
  std::string strategy;  ///< the strategy's registry name
  /// fixed N; the N used by fuel and realtime; for full the N of the solve whose plan is flown.
  std::optional<int> horizon;
  /// The flown closed loop, k = 0..arrival (or the last step reached): the plant's true states
  /// and the inputs applied.
  Trajectory trajectory;
  /// planned[k]: the state the controller's plan predicted for step k + 1 (with the exact
  /// plant, trajectory's sample k + 1).
  std::vector<State> planned;
  /// The flown path at the plant's fine step, t from 0 (a disturbed flight, issue 32; empty
  /// when the flight is the plan, or the run's own plant keeps none).
  std::vector<TimedState> flown_dense;
  bool reached = false;
  std::optional<int> arrival_step;  ///< M
  double cost = 0.0;                ///< trajectory_cost() of `trajectory`
  std::string reason;               ///< why not reached, or notes (fallbacks, time limits)
  std::vector<SolveRecord> solves;  ///< every MILP, pre-flight ones flagged
  int m_min = 0;
  std::optional<int> m_star;       ///< arrival step of the optimal (full) plan, when computed
  std::optional<int> n0;           ///< N_0 = M_min + N_ref (adaptive, fuel, realtime, full)
  double preflight_solve_s = 0.0;  ///< seconds in pre-flight solves
  /// Where M* comes from: "search" (the pre-flight solves proved it) or "graph" (the
  /// cost-to-go path's time at the limits, when the search could not prove it in time).
  std::string m_star_source;
  /// The planner settings the run flew with: the scene's, every value it left out chosen.
  PlannerSettings settings;
  /// What the scene left out and the run chose for itself (issue 30), in the order chosen:
  /// the scene reader's choices (Scene::chosen) first. A value the scene sets is not here.
  std::vector<ChosenValue> chosen;
  /// The cost-to-go graph, when the run built one (cost_to_go, or the M* fallback).
  bool graph_built = false;
  double graph_build_s = 0.0;
  int graph_nodes = 0;  ///< lattice points with a path to the goal
  int graph_waypoints = 0;
  double graph_cell_m = 0.0;

  /// All solves, pre-flight included (counted in the totals, issue 6).
  int solves_count() const;
  double total_solve_s() const;
  double mean_solve_s() const;
  double max_solve_s() const;
  /// In-flight solves only (preflight == false): the real-time figures. Mean and max are 0
  /// when there is none.
  int inflight_count() const;
  double inflight_total_s() const;
  double inflight_mean_s() const;
  double inflight_max_s() const;
  long total_nodes() const;
  /// The largest distance (2-norm) between a flown state and the one its plan predicted
  /// (trajectory sample k + 1 against planned[k]), m; 0 when the flight is the plan.
  double max_deviation_m() const;
  double total_cpu_s() const;  ///< CPU seconds of all solves
};

}  // namespace uavrhc
