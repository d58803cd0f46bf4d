#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "planner/internal/cost_to_go.h"
#include "planner/internal/horizon_problem.h"
#include "planner/milp_solver.h"
#include "planner/planner.h"
#include "planner/termination.h"

namespace uavrhc {

/// What every solve of a run shares.
struct SolveContext {
  /// The run's solver (RunOptions::solver, or the CBC solver the run made); null: a CBC solver
  /// made for the solve (direct callers of solve_horizon() in tests and benches).
  MilpSolver* solver = nullptr;
  bool verbose = false;
  std::optional<std::filesystem::path> export_model_dir;
  PlannerLevers levers;
  /// When one solve (all its rounds) must end: its caller's deadline. Without one, the solve
  /// has planner.time_limit_s from its start.
  Termination termination;
  /// The scene's cost-to-go (built once per run) when planner.terminal_cost is cost_to_go.
  const CostToGo* cost_to_go = nullptr;
  /// The obstacles' avoidance_boxes(), made once per run; null: made per problem. Measured:
  /// 74 ms for Den Haag's 22,035 `footprint` boxes, made twice or more per solve before.
  const std::vector<TurnedBox>* boxes = nullptr;
  /// MIP starts completed by an LP before CBC (complete_start); false: the binaries are handed
  /// to CBC, which completes them itself. The receding-horizon loop completes them under time
  /// pressure and for the graph's guess only.
  bool complete_starts = true;
};

/// A MIP start completed: the columns of `start` (the integer columns, by name, as
/// HorizonProblem::mip_start gives them) fixed and the rest solved as an LP by `solver` with
/// `options`.
/// Every column's value, or empty when no point of the model has those integers (the guess
/// cannot be flown), some integer column is not fixed, or the LP runs out of time. A complete
/// start is CBC's first incumbent before its root, so a solve the deadline stops still has
/// it. The LP's wall and CPU seconds are added to `spent`.
std::vector<double> complete_start(const MilpModel& model,
                                   const std::vector<std::pair<std::string, double>>& start,
                                   MilpSolver& solver, const SolveOptions& options,
                                   MilpSolution& spent);

/// Constraint generation's first sight pairs: (box, `step`) for every box that some link from
/// `from` (the guess's end) to a node of `nodes` passes within `margin` of by the sight rule:
/// the link's two ends outside no one face of the box grown by `margin`. A link parallel to a
/// box's axes is so taken exactly when it passes within `margin` of the box (in the box's
/// frame, per axis).
void add_sight_pairs_near(PairSet& set, const std::vector<TurnedBox>& boxes,
                          const Eigen::Vector3d& from, const std::vector<Eigen::Vector3d>& nodes,
                          double margin, int step);

/// One solved P(k, N): its record and, when the solver found one, the plan.
struct HorizonSolve {
  SolveRecord record;
  std::optional<HorizonPlan> plan;
};

/// Builds and solves P(k, N) from `current`. In the optimised formulation the first of
/// `guesses` (positions for steps 0..N each) whose MIP start completes to a point of the model
/// (its binaries fixed, the rest an LP) is CBC's first incumbent; none: CBC starts cold. With
/// `target`, the terminal tie of the cost-to-go formulation. Exports the model when asked.
HorizonSolve solve_horizon(const Scene& scene, const ObstacleSet& obstacles, const State& current,
                           int k, int horizon,
                           const std::vector<std::vector<Eigen::Vector3d>>& guesses,
                           const SolveContext& context, const TerminalTarget* target = nullptr);

/// True when |p - p_f|_inf <= tol_p and |v - v_f|_inf <= tol_v.
bool at_goal(const State& state, const Scene& scene);

/// When the plan's last state is at the goal: the first step i from which every planned state
/// is at the goal (the plan's arrival); otherwise nullopt.
std::optional<int> plan_arrival(const HorizonPlan& plan, const Scene& scene);

/// Positions for a MIP start of a horizon-N problem: the plan shifted by `shift` steps, the
/// last position held where the plan runs out.
std::vector<Eigen::Vector3d> shifted_guess(const HorizonPlan& plan, int shift, int horizon);

/// After a solve at step k with horizon N that did not end the flight (its plan, if it has
/// one, does not reach the goal): the N of the next solve.
using HorizonUpdate = std::function<int(int k, int horizon, const HorizonSolve& solved)>;

/// The notes of a run: each kind of event once, with its count and first and last step.
class RunEvents {
 public:
  void add(const std::string& kind, int k);
  /// "kind (k = 3)" or "kind (23 times, k = 3..40)", joined by "; ", in order of first event.
  std::string text() const;

 private:
  struct Event {
    std::string kind;
    int count = 0;
    int first = 0;
    int last = 0;
  };
  std::vector<Event> events_;
};

/// Flies Algorithm 1: solve P(k, N); when the plan reaches, execute it and stop; otherwise
/// apply its first input. Stops as not reached after `max_steps`, after `stall_steps` without
/// a new closest approach, or on an infeasible problem; a solve without a solution falls back
/// to the previous plan's next input while one is left. Sets the result's trajectory, reached
/// and arrival_step; appends its solves and its events (to `reason`).
void run_receding_horizon(const Scene& scene, const ObstacleSet& obstacles, int initial_horizon,
                          const HorizonUpdate& update, const SolveContext& context,
                          RunResult& result);

/// Applies x[k+1] = A x[k] + B u[k] exactly.
State step_dynamics(const State& x, const Eigen::Vector3d& u, double dt);

}  // namespace uavrhc
