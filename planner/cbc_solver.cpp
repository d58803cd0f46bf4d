// The one file that includes CBC headers.
#include "planner/cbc_solver.h"

#include <coin/CbcModel.hpp>
#include <coin/CbcSolver.hpp>
#include <coin/CoinPackedMatrix.hpp>
#include <coin/OsiClpSolverInterface.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <optional>
#include <string>
#include <vector>

#include "planner/deadline.h"
#include "world/error.h"

namespace uavrhc {

namespace {

double finite_or(double value, double infinity) {
  if (std::isinf(value)) return value > 0 ? infinity : -infinity;
  return value;
}

// The solve itself, in this process.
MilpSolution solve_in_process(const MilpModel& model, const CbcOptions& options) {
  MilpSolution result;
  // A zero (or negative) time limit is a status, not "no limit" (CBC reads -sec 0 as none).
  if (!(options.time_limit_s > 0.0)) {
    result.status = SolveStatus::kNoSolutionTimeLimit;
    return result;
  }
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();

  OsiClpSolverInterface solver;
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
  if (!options.verbose) solver.messageHandler()->setLogLevel(0);

  CbcModel cbc(solver);
  CbcMain0(cbc);
  if (!options.verbose) cbc.messageHandler()->setLogLevel(0);
  if (!options.mip_start.empty()) cbc.setMIPStart(options.mip_start);

  char sec[32], gap[32], threads[16];
  std::snprintf(sec, sizeof sec, "%.6g", options.time_limit_s);
  std::snprintf(gap, sizeof gap, "%.6g", options.relative_gap);
  std::snprintf(threads, sizeof threads, "%d", options.threads);
  std::vector<const char*> argv = {"uavrhc", "-log", options.verbose ? "1" : "0", "-timeMode", "elapsed", "-sec", sec,
                                   "-ratio", gap};
  if (options.threads > 1) {
    argv.push_back("-threads");
    argv.push_back(threads);
  }
  if (options.tuned) {
    argv.push_back("-preprocess");
    argv.push_back("off");
  }
  for (const std::string& a : options.extra_arguments) argv.push_back(a.c_str());
  argv.push_back("-solve");
  argv.push_back("-quit");
  CbcMain1(static_cast<int>(argv.size()), argv.data(), cbc);

  result.nodes = cbc.getNodeCount();
  if (model.num_integer() == 0) {
    // A pure LP: CbcMain1 hands it to Clp and leaves CbcModel's own status untouched.
    const OsiSolverInterface* lp = cbc.solver();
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
    result.solve_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    return result;
  }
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
  }
  result.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return result;
}

// A solution crosses the process boundary as raw bytes: status, objective, nodes, times,
// values.
std::string encode(const MilpSolution& s) {
  std::string out;
  auto put = [&out](const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); };
  const int status = static_cast<int>(s.status);
  const std::uint64_t count = s.values.size();
  put(&status, sizeof status);
  put(&s.objective, sizeof s.objective);
  put(&s.nodes, sizeof s.nodes);
  put(&s.solve_s, sizeof s.solve_s);
  put(&s.cpu_s, sizeof s.cpu_s);
  put(&count, sizeof count);
  put(s.values.data(), count * sizeof(double));
  return out;
}

MilpSolution decode(const std::string& bytes) {
  MilpSolution s;
  std::size_t at = 0;
  auto get = [&](void* p, std::size_t n) {
    if (at + n > bytes.size()) {
      throw SolverFailure("solver: truncated result from the solver process");
    }
    if (n > 0) std::memcpy(p, bytes.data() + at, n);  // values.data() is null when empty (UB)
    at += n;
  };
  int status = 0;
  std::uint64_t count = 0;
  get(&status, sizeof status);
  get(&s.objective, sizeof s.objective);
  get(&s.nodes, sizeof s.nodes);
  get(&s.solve_s, sizeof s.solve_s);
  get(&s.cpu_s, sizeof s.cpu_s);
  get(&count, sizeof count);
  s.status = static_cast<SolveStatus>(status);
  s.values.resize(count);
  get(s.values.data(), count * sizeof(double));
  return s;
}

}  // namespace

MilpSolution solve_with_cbc(const MilpModel& model, const CbcOptions& options) {
  if (!(options.time_limit_s > 0.0)) return solve_in_process(model, options);
  // CBC does not check its limit while it solves the root LP or generates root cuts, so the
  // solve runs in a child process that is stopped at a hard deadline: the limit plus 20% and
  // half a second, after which CBC's own (wall-clock) limit should long have returned.
  const auto start = std::chrono::steady_clock::now();
  const double hard_limit = options.time_limit_s * 1.2 + 0.5;
  const std::optional<std::string> bytes =
      run_with_deadline([&] { return encode(solve_in_process(model, options)); }, hard_limit);
  if (!bytes) {
    MilpSolution stopped;
    stopped.status = SolveStatus::kNoSolutionTimeLimit;
    stopped.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stopped.cpu_s = stopped.solve_s;
    return stopped;
  }
  return decode(*bytes);
}

}  // namespace uavrhc
