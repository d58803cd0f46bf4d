#pragma once

#include <functional>
#include <vector>

#include "planner/milp_model.h"
#include "planner/milp_solver.h"

namespace uavrhc::internal {

/// Called with each new incumbent (values in model columns, integers rounded; its objective;
/// the nodes so far) as CBC finds it.
using IncumbentSink = std::function<void(const std::vector<double>&, double, long)>;

/// One CBC solve in this process (the only code that includes CBC headers). The deadline
/// (options.time_limit_s from the call) is CBC's own `-sec` limit plus a CbcEventHandler
/// (node events) and a ClpEventHandler (LP iterations) that stop at it; root cut generation
/// does not consult them. Never throws for solver outcomes.
MilpSolution solve_cbc_in_process(const MilpModel& model, const SolveOptions& options,
                                  const IncumbentSink& on_incumbent = nullptr);

}  // namespace uavrhc::internal
