#pragma once

#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "planner/milp_model.h"
#include "planner/planner_types.h"
#include "planner/termination.h"

namespace uavrhc {

/// Solver-neutral hints on how to search, for solvers that have such settings (each a
/// measured speed-up on the horizon MILPs, README "levers"; the solver maps them to its own
/// settings: CBC's in cbc_solver.cpp).
struct SolverHints {
  /// The solver's presolve (CBC `-preprocess`).
  bool presolve = true;
  /// A light root: one round of probing cuts only, strong branching on 2 candidates and
  /// pseudo-costs trusted after one branch (CBC `-cuts off -probing on -passC 1 -passT 1
  /// -strong 2 -trust 1`).
  bool light_root = false;
  /// Root heuristics (CBC `-heuristics off -feas off` when false): with the MIP start as the
  /// incumbent they only cost time.
  bool heuristics = true;
};

/// What one solve may use: a wall-clock limit, threads, a gap, a start. Solver-neutral; a
/// solver's own knobs go in `solver_arguments`.
struct SolveOptions {
  /// Wall-clock seconds from the call to its return. The solve stops at the earlier of this and
  /// `termination`'s deadline; none left (<= 0): no solve at all, status
  /// no_solution_time_limit.
  double time_limit_s = 30.0;
  /// The caller's deadline (the flight's, the pre-flight search's): carried down from there.
  Termination termination;
  int threads = 1;
  double relative_gap = 1e-6;
  bool verbose = false;  ///< the solver's log on stdout
  /// Values by column name (a partial start is completed by the solver; an infeasible one is
  /// ignored).
  std::vector<std::pair<std::string, double>> mip_start;
  SolverHints hints;
  /// Solver-specific arguments, passed as they are (CBC: command-line arguments, inserted
  /// after the hints' and before `-solve`).
  std::vector<std::string> solver_arguments;

  /// The seconds this solve has: min(time_limit_s, what termination leaves).
  double limit_s() const { return std::min(time_limit_s, termination.seconds_left()); }
};

/// The outcome of one MILP solve. Statuses are values: a solver that crashed or failed
/// internally is SolveStatus::kError with `message` saying what happened (never "bad input").
struct MilpSolution {
  SolveStatus status = SolveStatus::kError;
  double objective = 0.0;      ///< meaningful for optimal / feasible_time_limit
  std::vector<double> values;  ///< one per column (empty without a solution)
  long nodes = 0;              ///< branch-and-bound nodes
  double solve_s = 0.0;        ///< wall-clock seconds of the whole call (model hand-over included)
  double cpu_s = 0.0;          ///< CPU seconds the solver spent (load-independent)
  std::string message;         ///< why, for kError (empty otherwise)
  bool has_solution() const { return !values.empty(); }
};

/// A MILP solver session (models: Drake's SolverInterface, OMPL's termination conditions).
/// Non-copyable; one object per thread (an object is not safe to use from two threads at
/// once; two objects in two threads share nothing).
///
/// @code
///   std::unique_ptr<MilpSolver> solver = make_cbc_solver();
///   SolveOptions options;
///   options.time_limit_s = 2.0;
///   const MilpSolution s = solver->solve(model, options);
///   if (s.status == SolveStatus::kError) std::cerr << s.message << "\n";
/// @endcode
class MilpSolver {
 public:
  virtual ~MilpSolver() = default;
  MilpSolver(const MilpSolver&) = delete;
  MilpSolver& operator=(const MilpSolver&) = delete;

  /// Solves `model` within `options.time_limit_s` of wall-clock time. Never throws for solver
  /// outcomes (including a crash of the solver): they are statuses. When the deadline stops
  /// the solver, the best incumbent found before it is returned (feasible_time_limit).
  virtual MilpSolution solve(const MilpModel& model, const SolveOptions& options) = 0;

  /// Starts now what the first solve would start (CBC's worker process, its libraries loaded),
  /// so that it overlaps the caller's own set-up (a scene's loading). Never throws; a failure
  /// is the first solve's status. Optional: the first solve starts it anyway.
  virtual void prepare() {}

  /// A short description ("cbc (worker /path/uavrhc-solver-worker)", "cbc (in process)").
  virtual std::string describe() const = 0;

 protected:
  MilpSolver() = default;
};

/// Where the CBC solver runs.
enum class CbcIsolation {
  /// A persistent worker process (started once with posix_spawn, models over a pipe): the
  /// deadline holds wherever CBC is (root LP and root cuts included), a crash of CBC is a
  /// status. The default.
  kWorker,
  /// In the calling process: the deadline holds where CBC and Clp consult their event
  /// handlers (nodes, LP iterations), not inside root cut generation; a crash of CBC ends the
  /// program.
  kInProcess,
};

/// How make_cbc_solver() sets CBC up.
struct CbcSolverConfig {
  CbcIsolation isolation = CbcIsolation::kWorker;
  /// The worker executable; empty: the environment variable UAVRHC_SOLVER_WORKER, else
  /// `<program dir>/../libexec/uavrhc/uavrhc-solver-worker`, else the installed path, else the
  /// build tree's (see solver_worker_path()).
  std::string worker_path;
};

/// CBC (CbcMain0/CbcMain1, the CBC solver's standard driver) behind MilpSolver. Never throws:
/// without a worker executable, every solve is SolveStatus::kError with a message saying so.
std::unique_ptr<MilpSolver> make_cbc_solver(const CbcSolverConfig& config = {});

/// The worker executable make_cbc_solver() uses for `configured` (the lookup order of
/// CbcSolverConfig::worker_path), or empty when none exists.
std::string solver_worker_path(const std::string& configured = {});

}  // namespace uavrhc
