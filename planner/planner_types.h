#pragma once

#include <string>

namespace uavrhc {

/// The outcome of one MILP solve, as a value (never an exception).
enum class SolveStatus {
  kOptimal,              ///< proven optimal within the relative gap
  kFeasibleTimeLimit,    ///< time limit hit with an incumbent
  kInfeasible,           ///< proven infeasible
  kNoSolutionTimeLimit,  ///< time limit hit (or zero) before any solution
  kError,                ///< the solver failed otherwise
};

/// "optimal", "feasible_time_limit", "infeasible", "no_solution_time_limit", "error".
std::string to_string(SolveStatus status);

}  // namespace uavrhc
