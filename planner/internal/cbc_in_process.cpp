// The one file that includes CBC headers.
#include "planner/internal/cbc_in_process.h"

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <coin/CbcEventHandler.hpp>
#include <coin/CbcModel.hpp>
#include <coin/CbcSolver.hpp>
#include <coin/ClpEventHandler.hpp>
#include <coin/ClpSimplex.hpp>
#include <coin/CoinPackedMatrix.hpp>
#include <coin/OsiClpSolverInterface.hpp>
#include <cstdio>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace uavrhc::internal {

namespace {

using Clock = std::chrono::steady_clock;

// CPU seconds of this thread (one CBC thread) or of the process (CBC's own threads too).
double cpu_seconds(int threads) {
  timespec t{};
  ::clock_gettime(threads > 1 ? CLOCK_PROCESS_CPUTIME_ID : CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// How far a point CBC calls a solution may violate the model (after its integers are rounded:
// a big-M row then moves by M times CBC's integrality tolerance), in the rows' units (metres,
// m/s). Beyond it the point is not a solution: measured, a time-limited CBC 2.10.8 solve on a
// Delft street tile once returned an incumbent whose plan sat metres deep inside a box.
constexpr double kMaxViolation = 1e-3;

// Shared by the handlers and all their clones (CBC clones both many times).
struct Deadline {
  Clock::time_point at;
  std::atomic<bool> fired{false};
  bool passed() {
    if (Clock::now() < at) return false;
    fired.store(true, std::memory_order_relaxed);
    return true;
  }
};

// Where CBC reports its search: stop at the deadline (node and tree-status events); hand each
// new incumbent to the sink.
class CbcDeadlineHandler : public CbcEventHandler {
 public:
  CbcDeadlineHandler(Deadline* deadline, const IncumbentSink* sink, const MilpModel* model,
                     std::vector<char> integer)
      : deadline_(deadline),
        sink_(sink),
        model_(model),
        columns_(model->num_columns()),
        integer_(std::move(integer)) {}

  CbcAction event(CbcEvent which) override {
    if (sink_ != nullptr && *sink_) report_incumbent();
    if ((which == node || which == treeStatus) && deadline_->passed()) return stop;
    return noAction;
  }

  CbcEventHandler* clone() const override { return new CbcDeadlineHandler(*this); }

 private:
  void report_incumbent() {
    const CbcModel* m = getModel();
    if (m == nullptr) return;
    const double* best = m->bestSolution();
    // Preprocessed models have other columns: only incumbents of the original ones stream.
    if (best == nullptr || m->getNumCols() != columns_) return;
    const double objective = m->getObjValue();
    if (!(objective < last_objective_)) return;
    last_objective_ = objective;
    std::vector<double> values(best, best + columns_);
    for (int j = 0; j < columns_; ++j) {
      if (integer_[static_cast<std::size_t>(j)]) values[j] = std::round(values[j]);
    }
    if (model_->max_violation(values) > kMaxViolation) return;  // not a solution of the model
    (*sink_)(values, objective, m->getNodeCount());
  }

  Deadline* deadline_;
  const IncumbentSink* sink_;
  const MilpModel* model_;
  int columns_;
  std::vector<char> integer_;
  double last_objective_ = std::numeric_limits<double>::infinity();
};

// Where Clp reports its simplex iterations (root LP, node LPs, strong branching).
class ClpDeadlineHandler : public ClpEventHandler {
 public:
  explicit ClpDeadlineHandler(Deadline* deadline) : deadline_(deadline) {}
  int event(Event which) override {
    if (which == endOfIteration && deadline_->passed()) return 0;  // >= 0: stop this solve
    return -1;
  }
  ClpEventHandler* clone() const override { return new ClpDeadlineHandler(*this); }

 private:
  Deadline* deadline_;
};

double finite_or(double value, double infinity) {
  if (std::isinf(value)) return value > 0 ? infinity : -infinity;
  return value;
}

void load(OsiClpSolverInterface& solver, const MilpModel& model) {
  const double inf = solver.getInfinity();
  const int n = model.num_columns();
  const int m = model.num_rows();
  std::vector<double> col_lo(n), col_hi(n), obj(n), row_lo(m), row_hi(m);
  for (int j = 0; j < n; ++j) {
    const auto& c = model.columns()[static_cast<std::size_t>(j)];
    col_lo[j] = finite_or(c.lower, inf);
    col_hi[j] = finite_or(c.upper, inf);
    obj[j] = c.objective;
  }
  std::vector<int> row_index, col_index;
  std::vector<double> elements;
  row_index.reserve(static_cast<std::size_t>(model.num_nonzeros()));
  col_index.reserve(row_index.capacity());
  elements.reserve(row_index.capacity());
  for (int i = 0; i < m; ++i) {
    const auto& r = model.rows()[static_cast<std::size_t>(i)];
    for (std::size_t q = 0; q < r.columns.size(); ++q) {
      row_index.push_back(i);
      col_index.push_back(r.columns[q]);
      elements.push_back(r.coefficients[q]);
    }
    row_lo[i] = r.sense == MilpModel::Sense::kLe ? -inf : r.rhs;
    row_hi[i] = r.sense == MilpModel::Sense::kGe ? inf : r.rhs;
  }
  // Triplets, not row-by-row appends (those reallocate every time: quadratic).
  CoinPackedMatrix matrix(false, row_index.data(), col_index.data(), elements.data(),
                          static_cast<CoinBigIndex>(elements.size()));
  matrix.setDimensions(m, n);
  solver.loadProblem(matrix, col_lo.data(), col_hi.data(), obj.data(), row_lo.data(),
                     row_hi.data());
  for (int j = 0; j < n; ++j) {
    const auto& c = model.columns()[static_cast<std::size_t>(j)];
    if (c.integer) solver.setInteger(j);
    solver.setColName(j, c.name);
  }
  // Column names without row names crash Clp's presolve inside CbcMain1 (CBC 2.10.8).
  for (int i = 0; i < m; ++i) solver.setRowName(i, model.rows()[static_cast<std::size_t>(i)].name);
}

// CBC's command line for `options`.
void run_cbc(CbcModel& cbc, const SolveOptions& options) {
  char sec[32], gap[32], threads[16];
  std::snprintf(sec, sizeof sec, "%.6g", options.time_limit_s);
  std::snprintf(gap, sizeof gap, "%.6g", options.relative_gap);
  std::snprintf(threads, sizeof threads, "%d", options.threads);
  std::vector<const char*> argv = {"uavrhc",    "-log",    options.verbose ? "1" : "0",
                                   "-timeMode", "elapsed", "-sec",
                                   sec,         "-ratio",  gap};
  if (options.threads > 1) {
    argv.push_back("-threads");
    argv.push_back(threads);
  }
  for (const std::string& a : options.solver_arguments) argv.push_back(a.c_str());
  argv.push_back("-solve");
  argv.push_back("-quit");
  CbcMain1(static_cast<int>(argv.size()), argv.data(), cbc);
}

// A pure LP: CbcMain1 hands it to Clp and leaves CbcModel's own status untouched.
void read_lp_result(const CbcModel& cbc, const MilpModel& model, MilpSolution& result) {
  const OsiSolverInterface* lp = cbc.solver();
  const int n = model.num_columns();
  if (lp->isProvenOptimal() && lp->getNumCols() == n) {
    const double* x = lp->getColSolution();
    result.values.assign(x, x + n);
    result.objective = model.objective_value(result.values);
    result.status = SolveStatus::kOptimal;
  } else if (lp->isProvenPrimalInfeasible() || lp->isProvenDualInfeasible()) {
    result.status = SolveStatus::kInfeasible;
  } else {
    result.status = SolveStatus::kNoSolutionTimeLimit;
  }
}

void read_mip_result(const CbcModel& cbc, const MilpModel& model, MilpSolution& result) {
  const int n = model.num_columns();
  const double* best = cbc.bestSolution();
  const bool has = best != nullptr && cbc.getNumCols() == n;
  if (has) {
    result.values.assign(best, best + n);
    // Integers come back within CBC's integrality tolerance: round them exactly.
    for (int j = 0; j < n; ++j) {
      if (model.columns()[static_cast<std::size_t>(j)].integer) {
        result.values[j] = std::round(result.values[j]);
      }
    }
    result.objective = model.objective_value(result.values);
  }
  if (cbc.isProvenInfeasible() || cbc.isInitialSolveProvenPrimalInfeasible()) {
    result.status = SolveStatus::kInfeasible;
    result.values.clear();
  } else if (cbc.status() == 0 && has) {
    result.status = SolveStatus::kOptimal;
  } else if (cbc.status() == 1) {
    result.status = has ? SolveStatus::kFeasibleTimeLimit : SolveStatus::kNoSolutionTimeLimit;
  } else if (cbc.status() == 0 && !has) {
    result.status = SolveStatus::kInfeasible;
  } else {
    result.status = SolveStatus::kError;
    result.message = "CBC ended with status " + std::to_string(cbc.status()) + "/" +
                     std::to_string(cbc.secondaryStatus());
  }
}

// A start that sets every column and is feasible is the first incumbent, before CBC even
// reaches its root (where it may stay past the deadline).
void report_complete_start(const MilpModel& model, const SolveOptions& options,
                           const IncumbentSink& sink) {
  const std::size_t n = static_cast<std::size_t>(model.num_columns());
  if (!sink || options.mip_start.size() != n || n == 0) return;
  std::unordered_map<std::string, std::size_t> index;
  index.reserve(n);
  for (std::size_t j = 0; j < n; ++j) index.emplace(model.columns()[j].name, j);
  std::vector<double> x(n, 0.0);
  std::vector<char> set(n, 0);
  for (const auto& [name, value] : options.mip_start) {
    const auto it = index.find(name);
    if (it == index.end() || set[it->second]) return;
    set[it->second] = 1;
    x[it->second] = model.columns()[it->second].integer ? std::round(value) : value;
    if (x[it->second] != value && std::abs(x[it->second] - value) > 1e-9) return;
  }
  if (model.max_violation(x) > 1e-9) return;
  sink(x, model.objective_value(x), 0);
}

// A point that violates the model is no solution, whatever CBC's status says: out of time
// (`stopped`), that is no solution in time; otherwise an error of the solver, reported.
void refuse_violating_point(const MilpModel& model, bool stopped, int cbc_status,
                            MilpSolution& result) {
  if (!result.has_solution()) return;
  const double violation = model.max_violation(result.values);
  if (!(violation > kMaxViolation)) return;
  const bool timed_out = stopped || result.status == SolveStatus::kFeasibleTimeLimit;
  result.values.clear();
  result.objective = 0.0;
  result.status = timed_out ? SolveStatus::kNoSolutionTimeLimit : SolveStatus::kError;
  if (!timed_out) {
    result.message = "CBC returned a point that violates its model by " +
                     std::to_string(violation) + " (status " + std::to_string(cbc_status) + ")";
  }
}

// A solve the handlers stopped can read as "infeasible" (Clp's stopped LP) or as "optimal"
// (measured: a 4,000-item knapsack stopped at its 2 s limit came back as CBC status 0 with the
// MIP start, one run in four): it ran out of time, with the best incumbent reported on the way
// (`best_values`) if CBC's result has none. Nothing stopped is a proof.
void read_stopped_result(const MilpModel& model, const std::vector<double>& best_values,
                         MilpSolution& result) {
  if (!result.has_solution() && !best_values.empty()) {
    result.values = best_values;
    result.objective = model.objective_value(best_values);
  }
  result.status =
      result.has_solution() ? SolveStatus::kFeasibleTimeLimit : SolveStatus::kNoSolutionTimeLimit;
  result.message.clear();
}

}  // namespace

MilpSolution solve_cbc_in_process(const MilpModel& model, const SolveOptions& options,
                                  const IncumbentSink& on_incumbent) {
  MilpSolution result;
  // A zero (or negative) time limit is a status, not "no limit" (CBC reads -sec 0 as none).
  if (!(options.time_limit_s > 0.0)) {
    result.status = SolveStatus::kNoSolutionTimeLimit;
    return result;
  }
  const auto start = Clock::now();
  const double cpu_start = cpu_seconds(options.threads);
  Deadline deadline;
  // At most a billion seconds: a larger limit would overflow the clock's nanoseconds.
  deadline.at = start + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(std::min(options.time_limit_s, 1e9)));

  // Every incumbent reported (the complete start's, the event handler's) is kept here too: a
  // solve the deadline stops can end with no solution in CBC's own result (a stopped LP) after
  // CBC accepted the MIP start or found incumbents; the best of them is then the answer.
  std::vector<double> best_values;
  double best_objective = std::numeric_limits<double>::infinity();
  const IncumbentSink keep = [&](const std::vector<double>& values, double objective, long nodes) {
    if (objective < best_objective) {
      best_values = values;
      best_objective = objective;
    }
    if (on_incumbent) on_incumbent(values, objective, nodes);
  };
  report_complete_start(model, options, keep);
  OsiClpSolverInterface solver;
  load(solver, model);
  if (!options.verbose) solver.messageHandler()->setLogLevel(0);
  ClpDeadlineHandler clp_handler(&deadline);
  solver.getModelPtr()->passInEventHandler(&clp_handler);  // cloned into every copy

  CbcModel cbc(solver);
  CbcMain0(cbc);
  if (!options.verbose) cbc.messageHandler()->setLogLevel(0);
  if (!options.mip_start.empty()) cbc.setMIPStart(options.mip_start);
  std::vector<char> integer(static_cast<std::size_t>(model.num_columns()));
  for (int j = 0; j < model.num_columns(); ++j) {
    integer[static_cast<std::size_t>(j)] = model.columns()[static_cast<std::size_t>(j)].integer;
  }
  CbcDeadlineHandler cbc_handler(&deadline, &keep, &model, std::move(integer));
  cbc.passInEventHandler(&cbc_handler);  // cloned as well

  run_cbc(cbc, options);

  result.nodes = cbc.getNodeCount();
  if (model.num_integer() == 0) {
    read_lp_result(cbc, model, result);
  } else {
    read_mip_result(cbc, model, result);
  }
  refuse_violating_point(model, deadline.fired.load(), cbc.status(), result);
  if (deadline.fired.load()) read_stopped_result(model, best_values, result);
  result.solve_s = std::chrono::duration<double>(Clock::now() - start).count();
  result.cpu_s = cpu_seconds(options.threads) - cpu_start;
  return result;
}

}  // namespace uavrhc::internal
