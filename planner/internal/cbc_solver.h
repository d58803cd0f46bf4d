#pragma once

#include <string>
#include <utility>
#include <vector>

#include "planner/milp_model.h"
#include "planner/milp_solver.h"
#include "planner/planner_types.h"

namespace uavrhc {

/// How CBC is driven for one solve (the options of solve_with_cbc()).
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

/// The solver-neutral options of `options` (`tuned` becomes `-preprocess off`).
SolveOptions to_solve_options(const CbcOptions& options);

/// Solves `model` with this thread's CBC solver (make_cbc_solver() with the default
/// configuration, created on the thread's first call and kept: one worker process per thread).
/// Never throws for solver outcomes: they are statuses (a crashed worker is kError).
MilpSolution solve_with_cbc(const MilpModel& model, const CbcOptions& options);

}  // namespace uavrhc
