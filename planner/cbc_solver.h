#pragma once

#include <string>
#include <utility>
#include <vector>

#include "planner/milp_model.h"
#include "planner/planner_types.h"

namespace uavrhc {

/// How CBC is driven for one solve.
struct CbcOptions {
  double time_limit_s = 30.0;  ///< <= 0: no solve at all, status no_solution_time_limit
  int threads = 1;
  double relative_gap = 1e-6;
  bool verbose = false;  ///< CBC's log on stdout (otherwise `-log 0`)
  /// Tuned settings of the optimised formulation (`-preprocess off`, measured faster on these
  /// MILPs); false: CBC's defaults, as the baseline formulation uses.
  bool tuned = true;
  /// More CBC command-line arguments, inserted before `-solve` (for tuning experiments).
  std::vector<std::string> extra_arguments;
  /// Values by column name (set through CbcModel::setMIPStart; CBC ignores an infeasible one).
  std::vector<std::pair<std::string, double>> mip_start;
};

/// The outcome of one MILP solve.
struct MilpSolution {
  SolveStatus status = SolveStatus::kError;
  double objective = 0.0;      ///< meaningful for optimal / feasible_time_limit
  std::vector<double> values;  ///< one per column (empty without a solution)
  long nodes = 0;              ///< branch-and-bound nodes
  double solve_s = 0.0;        ///< wall-clock seconds in CBC (model hand-over included)
  double cpu_s = 0.0;          ///< process CPU seconds of the same span (load-independent)
  bool has_solution() const { return !values.empty(); }
};

/// Solves `model` with CBC (CbcMain0/CbcMain1, the CBC solver's standard driver). The only
/// place in the project that includes CBC headers. Never throws for solver outcomes: they are
/// statuses.
MilpSolution solve_with_cbc(const MilpModel& model, const CbcOptions& options);

}  // namespace uavrhc
