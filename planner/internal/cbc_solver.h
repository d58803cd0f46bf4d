#pragma once

#include <string>
#include <vector>

#include "planner/milp_solver.h"

namespace uavrhc::internal {

/// CBC's command-line arguments for the solver-neutral hints (one place; README "levers"):
/// presolve off `-preprocess off`; a light root `-cuts off -probing on -passC 1 -passT 1
/// -strong 2 -trust 1`; no heuristics `-heuristics off -feas off`.
std::vector<std::string> cbc_arguments(const SolverHints& hints);

/// What CBC is given for `options` (both the in-process solver and the worker's request): the
/// time limit the call has (SolveOptions::limit_s(), no termination left to consult), the
/// hints as arguments before `options.solver_arguments`, the hints themselves cleared.
SolveOptions cbc_request(const SolveOptions& options);

}  // namespace uavrhc::internal
