// The CBC implementation of MilpSolver: in a worker process (the default) or in this one.
#include "planner/internal/cbc_solver.h"

#include <memory>

#include "planner/internal/cbc_in_process.h"
#include "planner/internal/cbc_worker_solver.h"
#include "planner/internal/default_solver.h"
#include "world/internal/helper_process.h"

namespace uavrhc {

namespace {

class CbcInProcessSolver : public MilpSolver {
 public:
  MilpSolution solve(const MilpModel& model, const SolveOptions& options) override {
    return internal::solve_cbc_in_process(model, options);
  }
  std::string describe() const override { return "cbc (in process)"; }
};

// One per thread: two planners in two threads share nothing.
thread_local std::unique_ptr<MilpSolver> thread_solver;

}  // namespace

std::string solver_worker_path(const std::string& configured) {
  if (!configured.empty()) return configured;
  return internal::find_helper("uavrhc-solver-worker", "UAVRHC_SOLVER_WORKER",
                               UAVRHC_INSTALLED_SOLVER_WORKER, UAVRHC_BUILD_SOLVER_WORKER);
}

std::unique_ptr<MilpSolver> make_cbc_solver(const CbcSolverConfig& config) {
  if (config.isolation == CbcIsolation::kInProcess) return std::make_unique<CbcInProcessSolver>();
  return std::make_unique<internal::CbcWorkerSolver>(solver_worker_path(config.worker_path));
}

SolveOptions to_solve_options(const CbcOptions& options) {
  SolveOptions s;
  s.time_limit_s = options.time_limit_s;
  s.threads = options.threads;
  s.relative_gap = options.relative_gap;
  s.verbose = options.verbose;
  s.mip_start = options.mip_start;
  if (options.tuned) s.solver_arguments = {"-preprocess", "off"};
  s.solver_arguments.insert(s.solver_arguments.end(), options.extra_arguments.begin(),
                            options.extra_arguments.end());
  return s;
}

namespace internal {

MilpSolver& thread_default_solver() {
  if (!thread_solver) thread_solver = make_cbc_solver();
  return *thread_solver;
}

std::unique_ptr<MilpSolver> replace_thread_default_solver(std::unique_ptr<MilpSolver> solver) {
  std::swap(thread_solver, solver);
  return solver;
}

}  // namespace internal

MilpSolution solve_with_cbc(const MilpModel& model, const CbcOptions& options) {
  return internal::thread_default_solver().solve(model, to_solve_options(options));
}

}  // namespace uavrhc
