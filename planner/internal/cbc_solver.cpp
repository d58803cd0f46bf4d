// The CBC implementation of MilpSolver: in a worker process (the default) or in this one, and
// the one place that turns solver-neutral options into CBC's command line.
#include "planner/internal/cbc_solver.h"

#include <memory>

#include "planner/internal/cbc_in_process.h"
#include "planner/internal/cbc_worker_solver.h"
#include "world/internal/helper_process.h"

namespace uavrhc {

namespace {

class CbcInProcessSolver : public MilpSolver {
 public:
  MilpSolution solve(const MilpModel& model, const SolveOptions& options) override {
    return internal::solve_cbc_in_process(model, internal::cbc_request(options));
  }
  std::string describe() const override { return "cbc (in process)"; }
};

}  // namespace

namespace internal {

std::vector<std::string> cbc_arguments(const SolverHints& hints) {
  std::vector<std::string> args;
  // Measured (README "levers"): CBC's preprocessing and its 20-100 root cut passes cost more
  // than the nodes they save on the horizon MILPs; probing is the one cut generator that pays
  // (without it 10-100x the nodes). Strong branching on 2 candidates, pseudo-costs trusted
  // after one: 31 % less CBC time over 68 street models of 60-230 binaries (Delft, N = 8 and
  // 12) than CBC's 5 and 10 (none: 5x the nodes).
  if (!hints.presolve) args.insert(args.end(), {"-preprocess", "off"});
  if (hints.light_root) {
    args.insert(args.end(), {"-cuts", "off", "-probing", "on", "-passC", "1", "-passT", "1",
                             "-strong", "2", "-trust", "1"});
  }
  if (!hints.heuristics) args.insert(args.end(), {"-heuristics", "off", "-feas", "off"});
  return args;
}

SolveOptions cbc_request(const SolveOptions& options) {
  SolveOptions request = options;
  request.time_limit_s = options.limit_s();
  request.termination = Termination{};
  request.solver_arguments = cbc_arguments(options.hints);
  request.solver_arguments.insert(request.solver_arguments.end(), options.solver_arguments.begin(),
                                  options.solver_arguments.end());
  request.hints = SolverHints{};
  return request;
}

}  // namespace internal

std::string solver_worker_path(const std::string& configured) {
  if (!configured.empty()) return configured;
  return internal::find_helper("uavrhc-solver-worker", "UAVRHC_SOLVER_WORKER",
                               UAVRHC_INSTALLED_SOLVER_WORKER, UAVRHC_BUILD_SOLVER_WORKER);
}

std::unique_ptr<MilpSolver> make_cbc_solver(const CbcSolverConfig& config) {
  if (config.isolation == CbcIsolation::kInProcess) return std::make_unique<CbcInProcessSolver>();
  return std::make_unique<internal::CbcWorkerSolver>(solver_worker_path(config.worker_path));
}

}  // namespace uavrhc
