#pragma once

#include <string>

#include "world/enum_names.h"

namespace uavrhc {

/// The outcome of one MILP solve, as a value (never an exception).
enum class SolveStatus {
  kOptimal,              ///< proven optimal within the relative gap
  kFeasibleTimeLimit,    ///< time limit hit with an incumbent
  kInfeasible,           ///< proven infeasible
  kNoSolutionTimeLimit,  ///< time limit hit (or zero) before any solution
  kError,                ///< the solver failed otherwise
};

/// Switches for the optimised formulation's speed levers, each on by default (the bench's
/// levers table turns them off one at a time). Every lever leaves the optimum unchanged; the
/// baseline formulation ignores them all.
struct PlannerLevers {
  bool reach_pruning = true;   ///< a box only at the steps where it meets the reachable set
  bool face_removal = true;    ///< drop faces no reachable point can use; one face: plain bound
  bool tight_big_m = true;     ///< per-row big-M from the reachable set (off: 1e4)
  bool mip_start = true;       ///< the shifted previous plan as a MIP start
  bool preprocess_off = true;  ///< CBC `-preprocess off`
  bool light_cuts =
      true;  ///< one root cut pass, probing cuts only (`-cuts off -probing on -passC 1 -passT 1`)
  bool no_heuristics_with_start = true;  ///< `-heuristics off -feas off` when a MIP start is given
  /// Avoidance rows only for the (box, step) pairs the plan needs, added round by round
  /// (constraint generation); off: every pair in one solve.
  bool constraint_generation = true;
  bool merge_boxes = true;  ///< two boxes whose union is a box are avoided as that one box
  /// The 1-norm cost by split variables x = target + x+ - x- (no rows); off: epigraph slacks
  /// with two rows each.
  bool split_variables = true;
};

inline constexpr EnumName<SolveStatus> kSolveStatusNames[] = {
    {SolveStatus::kOptimal, "optimal"},
    {SolveStatus::kFeasibleTimeLimit, "feasible_time_limit"},
    {SolveStatus::kInfeasible, "infeasible"},
    {SolveStatus::kNoSolutionTimeLimit, "no_solution_time_limit"},
    {SolveStatus::kError, "error"}};

/// "optimal", "feasible_time_limit", "infeasible", "no_solution_time_limit", "error".
inline std::string to_string(SolveStatus status) { return name_of(kSolveStatusNames, status); }

}  // namespace uavrhc
