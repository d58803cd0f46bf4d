#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <utility>
#include <vector>

#include "planner/milp_model.h"
#include "planner/planner_types.h"
#include "world/obstacle_boxes.h"
#include "world/scene.h"

namespace uavrhc {

/// A plan read back from a solution: states[0] is x[k|k], states[i] = x[k+i|k] (i = 0..N),
/// inputs[i] = u[k+i|k] (i = 0..N-1).
struct HorizonPlan {
  std::vector<State> states;
  std::vector<Eigen::Vector3d> inputs;
  int horizon() const { return static_cast<int>(inputs.size()); }
};

/// Per-axis box of positions reachable exactly `i` steps after `current` (i = 0..horizon),
/// under |v_j| <= v_max and |a_j| <= a_max per axis, intersected with the map. A superset of
/// the true reachable set for both limit norms (`poly` is inside the per-axis box).
std::vector<Eigen::AlignedBox3d> reachable_boxes(const State& current, int horizon,
                                                 const Vehicle& vehicle, double dt,
                                                 const Eigen::AlignedBox3d& map);

/// The horizon problem P(k, N) of PAPER.md section 2 as a neutral MILP.
///
/// Columns: p and v for steps 1..N (x[k|k] is a constant), inputs for steps 0..N-1, 1-norm
/// slacks of the cost (6), and binaries `b_<box>_<step>_<face>` (faces -x,+x,-y,+y,-z,+z).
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
  HorizonProblem(const Scene& scene, const ObstacleSet& obstacles, const State& current,
                 int horizon, const PlannerLevers& levers = {});
  HorizonProblem(const HorizonProblem&) = delete;
  HorizonProblem& operator=(const HorizonProblem&) = delete;
  HorizonProblem(HorizonProblem&&) = default;
  HorizonProblem& operator=(HorizonProblem&&) = default;

  const MilpModel& model() const { return model_; }
  int horizon() const { return horizon_; }
  int binaries() const { return model_.num_integer(); }
  /// Boxes that constrain at least one step of this problem.
  int obstacles() const { return obstacles_used_; }
  /// A box that no reachable sample can avoid: the problem is infeasible without solving.
  bool trivially_infeasible() const { return trivially_infeasible_; }

  /// Reads a solution (one value per column) back into a plan.
  HorizonPlan plan(const std::vector<double>& values) const;

  /// A MIP start for the binaries from guessed positions p[k+i|k], i = 0..N (e.g. the shifted
  /// previous plan): for every kept box and step, the first usable face the guess satisfies.
  std::vector<std::pair<std::string, double>> mip_start(
      const std::vector<Eigen::Vector3d>& guess) const;

 private:
  struct BoxStep {
    int box = 0;
    int step = 0;
    std::vector<int> faces;     // usable faces (0..5)
    std::vector<int> binaries;  // column per usable face (empty when one face is forced)
  };

  MilpModel model_;
  int horizon_ = 0;
  int obstacles_used_ = 0;
  bool trivially_infeasible_ = false;
  bool segments_ = true;
  State current_;
  std::vector<Eigen::AlignedBox3d> boxes_;
  std::vector<int> p_col_;  // 3 per step 1..N: p_col_[3*(i-1)+j]
  std::vector<int> v_col_;
  std::vector<int> u_col_;  // 3 per step 0..N-1
  std::vector<BoxStep> box_steps_;
};

}  // namespace uavrhc
