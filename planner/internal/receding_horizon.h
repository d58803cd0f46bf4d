#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "planner/closed_loop.h"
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
  /// An acceleration the vehicle meets beside its command (the controller's estimate of a
  /// disturbance, issue 32): the problem plans the vehicle's total acceleration, its input
  /// bounds and cost on the command (total - this).
  Eigen::Vector3d known_accel = Eigen::Vector3d::Zero();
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

/// Whether the flown state has arrived: within the goal's tolerances grown by one step's
/// error (a disturbed vehicle is only ever within that of its plan, which ends at the goal).
bool flown_at_goal(const State& state, const Scene& scene);

/// When the plan's last state is at the goal: the first step i from which every planned state
/// is at the goal (the plan's arrival); otherwise nullopt.
std::optional<int> plan_arrival(const HorizonPlan& plan, const Scene& scene);

/// Positions for a MIP start of a horizon-N problem: the plan shifted by `shift` steps, the
/// last position held where the plan runs out.
std::vector<Eigen::Vector3d> shifted_guess(const HorizonPlan& plan, int shift, int horizon);

/// After a solve at step k with horizon N that did not end the flight (its plan, if it has
/// one, does not reach the goal): the N of the next solve.
using HorizonUpdate = std::function<int(int k, int horizon, const HorizonSolve& solved)>;

/// Algorithm 1 as the closed loop's controller (planner/closed_loop.h): at every step solve
/// P(k, N) from the observed state and command the plan's first input; a plan that reaches the
/// goal is flown out without more solves (committed()); a solve without a solution falls back
/// to the previous plan's next input while one is left, or, at rest, holds the position. Each
/// solve is appended to `solves`, its events to the flight's.
class RecedingHorizonController final : public Controller {
 public:
  /// `context` must hold the run's solver (and its cost-to-go with terminal_cost cost_to_go).
  /// @throws Error for a cost_to_go scene without the graph.
  RecedingHorizonController(const Scene& scene, const ObstacleSet& obstacles,
                            const SolveContext& context, int initial_horizon, HorizonUpdate update,
                            std::vector<SolveRecord>& solves);

  /// Replans at every step, also along a plan that reaches the goal: for a vehicle whose
  /// flight is not its plan (a disturbance, a plant the planner does not know), feedback from
  /// the measured state all the way in.
  void replan_every_step() { replan_always_ = true; }

  Command step(const Observation& observation, FlightEvents& events) override;
  bool committed() const override;
  double distance_to_goal(const Observation& observation) const override;

 private:
  struct Reaching {
    HorizonPlan plan;
    int arrival = 0;  ///< plan_arrival(): its inputs 0..arrival-1 are flown
  };

  Command planned_step(const HorizonPlan& plan, int i) const;
  // The decision of step(): a solve from the observation (or a fallback).
  Command decide(const Observation& observation, FlightEvents& events);
  void update_estimate(const Observation& observation);
  // The MIP starts of the solve at step k: the shifted previous plan, and at rest the graph's
  // path first (`graph_guess`).
  std::vector<std::vector<Eigen::Vector3d>> guesses(const State& x, int k, bool* graph_guess) const;
  // No plan from the solve: the previous plan's next input, or, at rest, a hold; false when
  // neither is possible (the flight ends).
  bool fallback(const State& x, int k, HorizonSolve& solved, FlightEvents& events,
                Command& command);

  const Scene& scene_;
  const ObstacleSet& obstacles_;
  SolveContext context_;
  const CostToGo* graph_;
  bool rest_;
  HorizonUpdate update_;
  std::vector<SolveRecord>& solves_;
  int horizon_;
  std::optional<HorizonPlan> previous_;
  int previous_k_ = 0;
  std::optional<CostToGo::Node> previous_node_;
  bool pressed_ = false;  ///< the last solve was not proven optimal
  std::optional<Reaching> reaching_;
  int arrival_index_ = 0;
  bool replan_always_ = false;
  // Offset-free feedback (replan_every_step): the disturbance's estimate, from the measured
  // velocity against the one the last command predicted, and that prediction.
  Eigen::Vector3d estimate_ = Eigen::Vector3d::Zero();
  std::optional<State> expected_;
};

}  // namespace uavrhc
