// One CBC solver for the cases of a test binary that solve models directly (the planner's runs
// make their own, RunOptions::solver), and the options the planner gives its LPs and MILPs.
#pragma once

#include <memory>

#include "planner/milp_model.h"
#include "planner/milp_solver.h"

namespace uavrhc::test {

/// Started on first use, kept for the binary's cases (one thread).
inline MilpSolver& test_solver() {
  static const std::unique_ptr<MilpSolver> solver = make_cbc_solver();
  return *solver;
}

/// CBC's presolve off, as the planner's own solves: measured faster on these models.
inline SolveOptions planner_options(double time_limit_s = 30.0) {
  SolveOptions options;
  options.time_limit_s = time_limit_s;
  options.hints.presolve = false;
  return options;
}

inline MilpSolution solve(const MilpModel& model, const SolveOptions& options = planner_options()) {
  return test_solver().solve(model, options);
}

}  // namespace uavrhc::test
