#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "planner/internal/avoidance_boxes.h"
#include "planner/internal/reachable_sets.h"
#include "planner/internal/robust_margins.h"
#include "planner/milp_model.h"
#include "planner/planner_types.h"
#include "planner/scene.h"
#include "world/obstacle_boxes.h"

namespace uavrhc {

/// A plan read back from a solution: states[0] is x[k|k], states[i] = x[k+i|k] (i = 0..N),
/// inputs[i] = u[k+i|k] (i = 0..N-1).
struct HorizonPlan {
  std::vector<State> states;
  std::vector<Eigen::Vector3d> inputs;
  /// With a TerminalTarget: the index of the node the terminal state is tied to (else -1).
  int terminal_node = -1;
  int horizon() const { return static_cast<int>(inputs.size()); }
};

/// The terminal tie of the `cost_to_go` formulation (Bellingham, Richards & How 2002): the
/// terminal state is tied to one of `nodes` (binaries l_n, one chosen) that it sees, and every
/// planned position p_i is charged the estimate of its distance to the goal through that node,
/// metric(p_i - q) + cost(q), with weight a (stages) or c (terminal), in place of the paper's
/// ||p_i - p_f||_1 at the terminal state and beside a share of it at the stages (0.6 sigma,
/// 0.5 for inf_l1: horizon_problem.cpp, stage_goal_share). "Sees" is the segments rule: p_N and the
/// node outside the same face of every box, so the segment between them is clear and no point
/// behind a wall is rewarded.
struct TerminalTarget {
  std::vector<Eigen::Vector3d> nodes;
  std::vector<double> costs;             ///< cost-to-go of each node, m
  std::vector<Eigen::Vector3d> normals;  ///< metric(d) = max_f normals[f] . d
  int start_node = -1;                   ///< node of the MIP start (-1: none)
  /// A floor for p_z at every step (terminal_target's ground floor: the top of the low boxes
  /// standing on the map's floor near the vehicle, below it, its guess and the goal); those
  /// boxes need no binaries above it. -inf: none.
  double floor_z = -std::numeric_limits<double>::infinity();
};

/// Whether plans must end at rest: planner.terminal_rest, for a goal at rest.
bool terminal_rest(const Scene& scene);

/// A set of (box, step) pairs of a horizon problem: box o at step i (1..N).
class PairSet {
 public:
  PairSet() = default;
  PairSet(int boxes, int horizon)
      : steps_(horizon + 1), on_(static_cast<std::size_t>(boxes) * (horizon + 1), 0) {}
  bool contains(int box, int step) const {
    return on_[static_cast<std::size_t>(box) * steps_ + step] != 0;
  }
  /// True when the pair was not in the set before.
  bool insert(int box, int step) {
    char& c = on_[static_cast<std::size_t>(box) * steps_ + step];
    const bool fresh = c == 0;
    c = 1;
    return fresh;
  }

 private:
  std::size_t steps_ = 0;
  std::vector<char> on_;
};

/// The horizon problem P(k, N) of PAPER.md section 2 as a neutral MILP.
///
/// Columns: p and v for steps 1..N (x[k|k] is a constant), inputs for steps 0..N-1, and
/// binaries `b_<box>_<step>_<face>` (faces -x,+x,-y,+y,-z,+z). The 1-norm cost (6) uses split
/// variables in the optimised formulation (x = target + x_pos - x_neg, no rows) and epigraph
/// slacks with two rows each in the baseline.
/// `kOptimised` keeps a box at step i only if it meets the reachable box of that step (for
/// `segments`: the bounding box of steps i-1 and i; two disjoint axis-aligned boxes always have
/// a separating face, so pruning changes no optimum), drops faces no reachable point can use,
/// writes a box with one usable face as plain rows, and takes big-M per row as the largest
/// distance a reachable point can be past the face plus 1 m. `kBaseline` keeps every box and
/// face at every step with M = 1e4. `levers` turns the optimised formulation's pruning, face
/// removal and tight big-M off one at a time (for measuring them).
///
/// Non-copyable data holder (the model can be large); movable.
class HorizonProblem {
 public:
  /// @pre horizon >= 1. The boxes are used as given (already inflated).
  ///
  /// With `only`, a (box, step) pair that needs binaries gets its avoidance rows only when it
  /// is in `only`; the others are deferred: the model is then a relaxation of P(k, N), and
  /// `violated` names the deferred pairs a plan breaks.
  ///
  /// With `target`, the terminal tie of TerminalTarget replaces the position terms of the cost;
  /// its visibility rows for box o are the pair (o, N + 1), deferred like the others.
  HorizonProblem(const Scene& scene, const ObstacleSet& obstacles, const State& current,
                 int horizon, const PlannerLevers& levers = {}, const PairSet* only = nullptr,
                 const TerminalTarget* target = nullptr,
                 const Eigen::Vector3d& known_accel = Eigen::Vector3d::Zero());
  /// The same with `boxes` = avoidance_boxes(scene, obstacles, levers), made once by the
  /// caller for many problems.
  HorizonProblem(const Scene& scene, std::vector<TurnedBox> boxes, const State& current,
                 int horizon, const PlannerLevers& levers = {}, const PairSet* only = nullptr,
                 const TerminalTarget* target = nullptr,
                 const Eigen::Vector3d& known_accel = Eigen::Vector3d::Zero());
  HorizonProblem(const HorizonProblem&) = delete;
  HorizonProblem& operator=(const HorizonProblem&) = delete;
  HorizonProblem(HorizonProblem&&) = default;
  HorizonProblem& operator=(HorizonProblem&&) = default;

  const MilpModel& model() const { return model_; }
  int horizon() const { return horizon_; }
  int binaries() const { return model_.num_integer(); }
  /// The boxes avoided (`avoidance_boxes`); pairs and `violated` index them.
  const std::vector<TurnedBox>& boxes() const { return boxes_; }
  /// Boxes that constrain at least one step of this problem.
  int obstacles() const { return obstacles_used_; }
  /// A box that no reachable sample can avoid: the problem is infeasible without solving.
  bool trivially_infeasible() const { return trivially_infeasible_; }

  /// Deferred pairs (box, step) that `plan` violates: no usable face holds for the step's
  /// sample (for `segments`: for both ends of the step's segment); (box, N + 1) when the
  /// terminal state and its node are not outside one face of the box.
  std::vector<std::pair<int, int>> violated(const HorizonPlan& plan) const;
  int deferred() const { return static_cast<int>(deferred_.size()); }

  /// The first (box, step) of every box and step, constrained, deferred or pruned alike,
  /// whose sample (for `segments`: whose segment's two ends) no face of the box holds for;
  /// nullopt when the plan is clear. The planner's last check before a plan is flown: it does
  /// not trust the solver's point (nor the pruning) with the vehicle.
  std::optional<std::pair<int, int>> first_crossing(const HorizonPlan& plan) const;

  /// Reads a solution (one value per column) back into a plan.
  HorizonPlan plan(const std::vector<double>& values) const;

  /// A MIP start for the binaries from guessed positions p[k+i|k], i = 0..N (e.g. the shifted
  /// previous plan): for every kept box and step, the usable face the guess holds with the most
  /// room; with a terminal tie, the target's start node if the guess's end sees it, else the
  /// first node it sees. Empty when the guess crosses a kept box or sees no node.
  std::vector<std::pair<std::string, double>> mip_start(
      const std::vector<Eigen::Vector3d>& guess) const;

 private:
  struct BoxStep {
    int box = 0;
    int step = 0;
    std::vector<int> faces;     // usable faces (0..5)
    std::vector<int> binaries;  // column per usable face (empty when one face is forced)
  };

  // A state or input component: offset + plus - minus (split) or the column plus (minus < 0),
  // within [lower, upper].
  struct Quantity {
    int plus = -1;
    int minus = -1;
    double offset = 0.0;
    double lower = 0.0;
    double upper = 0.0;
  };
  // What the constructor's stages share.
  struct Shape {
    bool optimised = true;
    bool prune = true;
    bool remove_faces = true;
    bool tight_m = true;
    double floor_z = 0.0;
    std::vector<Eigen::AlignedBox3d> reach;  // steps 0..N
  };
  int add_quantity(const std::string& name, double lo, double hi, double target, double weight);
  void add_quantities(const Scene& scene, const Shape& shape);
  void add_dynamics(double dt);
  void add_poly_limits(const Vehicle& veh);
  void add_avoidance(const Shape& shape, const PairSet* only);
  // Box `o` at step i: its usable faces, a bound or a choice of faces; false when the pair is
  // left out (pruned, below the floor, infeasible or deferred).
  bool add_box_step(const Shape& shape, const PairSet* only, int o, int i);
  // A binary per usable face, the big-M rows and "at least one face holds".
  void add_face_choice(const Shape& shape, const std::string& tag, BoxStep& bs);
  // The position at `step` (1..N) outside face f: a bound when the face is on a world axis,
  // else a row without a binary.
  void add_face_bound(const std::string& name, const TurnedBox& box, int f, int step);
  void set_column_bounds();
  // The avoidance row of face f of `box` at `step` (0: the current position, a constant):
  // normal . p - big_m * binary <= bound (no binary when `binary` < 0).
  void add_face_row(const std::string& name, const TurnedBox& box, int f, int step, int binary,
                    double big_m);
  // Adds sum coef * quantity + sum coef * column (sense) rhs.
  void add_row(const std::string& name, const std::vector<std::pair<int, double>>& quantities,
               const std::vector<std::pair<int, double>>& columns, MilpModel::Sense sense,
               double rhs);
  double value(int quantity, const std::vector<double>& values) const;

  MilpModel model_;
  int horizon_ = 0;
  int obstacles_used_ = 0;
  bool trivially_infeasible_ = false;
  bool segments_ = true;
  State current_;
  std::vector<TurnedBox> boxes_;
  // Robust tightening (issue 32): the boxes grown for step 1 and for steps 2.. (box_at()).
  RobustMargins robust_;
  Eigen::Vector3d known_accel_ = Eigen::Vector3d::Zero();  // SolveContext::known_accel
  std::array<std::vector<TurnedBox>, 2> grown_;
  // Box o as the rows of `step` avoid it: as given at step 0 (the measured state), grown by the
  // robust margin of the step otherwise.
  const TurnedBox& box_at(std::size_t o, int step) const {
    return robust_.on && step > 0 ? grown_[step == 1 ? 0 : 1][o] : boxes_[o];
  }
  bool split_ = false;
  std::vector<Quantity> quantities_;
  std::vector<int> p_q_;  // quantity index, 3 per step 1..N: p_q_[3*(i-1)+j]
  std::vector<int> v_q_;
  std::vector<int> u_q_;  // 3 per step 0..N-1
  std::vector<BoxStep> box_steps_;
  std::vector<BoxStep> deferred_;
  // The terminal tie (terminal_tie.cpp), in stages: the node binaries, the estimate rows, and
  // per box the visibility of the chosen node from p_N (one face forced, or a choice).
  void add_terminal_tie(const Scene& scene, const std::vector<Eigen::AlignedBox3d>& reach,
                        const PairSet* only, bool remove_faces, bool tight_m);
  void add_node_columns(const CostWeights& w);
  void add_estimate_rows(const CostWeights& w);
  void add_visibility(int box, const Eigen::AlignedBox3d& here, const PairSet* only,
                      bool remove_faces, bool tight_m);
  void add_forced_visibility(int box, int face);
  void add_visibility_choice(int box, const Eigen::AlignedBox3d& here, bool tight_m, BoxStep& step);
  // The terminal tie: node binaries and the visibility boxes (step = N + 1).
  const TerminalTarget* target_ = nullptr;
  std::vector<int> node_columns_;
  std::vector<BoxStep> visibility_;
  std::vector<BoxStep> deferred_visibility_;
};

}  // namespace uavrhc
