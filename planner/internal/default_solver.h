#pragma once

#include <memory>

#include "planner/milp_solver.h"

namespace uavrhc::internal {

/// The solver solve_with_cbc() uses on this thread (make_cbc_solver() on first use).
MilpSolver& thread_default_solver();

/// Bench and test hook: makes `solver` this thread's default solver; returns the previous one
/// (null when none was made yet). Until the callers take a MilpSolver themselves, this is how
/// a planner run is pointed at another solver.
std::unique_ptr<MilpSolver> replace_thread_default_solver(std::unique_ptr<MilpSolver> solver);

}  // namespace uavrhc::internal
