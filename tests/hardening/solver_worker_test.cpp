// Issue 12 item 3: the solver behind MilpSolver, deadlines without a fork per solve, a crashed
// solver as a status. Real CBC in the real worker process.
#include <signal.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "planner/internal/cbc_solver.h"
#include "planner/internal/cbc_worker_solver.h"
#include "planner/internal/milp_wire.h"
#include "planner/milp_solver.h"
#include "small_ip.h"

using Catch::Matchers::Contains;
using namespace uavrhc;
using uavrhc::test::small_ip;

namespace {

// A dense multi-dimensional 0-1 knapsack (4000 items, 200 rows, each row's capacity a quarter
// of its weights): max v'x s.t. W x <= c. Measured: CBC with `-sec 1` stayed in its root for
// 3.5 s (the cbc program, `-preprocess off`, loaded machine). x = 0 is feasible: a complete MIP
// start.
MilpModel hard_knapsack(int items = 4000, int rows = 200) {
  MilpModel m;
  std::uint32_t s = 12345;
  const auto next = [&s] {
    s = s * 1664525u + 1013904223u;
    return static_cast<double>(1 + (s >> 8) % 1000);
  };
  for (int j = 0; j < items; ++j) m.add_binary("x" + std::to_string(j), -next());
  for (int i = 0; i < rows; ++i) {
    std::vector<int> cols(static_cast<std::size_t>(items));
    std::vector<double> w(static_cast<std::size_t>(items));
    double total = 0;
    for (int j = 0; j < items; ++j) {
      cols[static_cast<std::size_t>(j)] = j;
      w[static_cast<std::size_t>(j)] = next();
      total += w[static_cast<std::size_t>(j)];
    }
    m.add_row("w" + std::to_string(i), cols, w, MilpModel::Sense::kLe, std::floor(total / 4));
  }
  return m;
}

std::vector<std::pair<std::string, double>> zero_start(const MilpModel& m) {
  std::vector<std::pair<std::string, double>> start;
  for (const auto& c : m.columns()) start.emplace_back(c.name, 0.0);
  return start;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

internal::CbcWorkerSolver& as_worker(MilpSolver& s) {
  auto* w = dynamic_cast<internal::CbcWorkerSolver*>(&s);
  REQUIRE(w != nullptr);
  return *w;
}

}  // namespace

TEST_CASE("the worker is found and solves to the enumerated optimum", "[solver][worker]") {
  REQUIRE_FALSE(solver_worker_path().empty());
  const auto solver = make_cbc_solver();
  CHECK_THAT(solver->describe(), Contains("uavrhc-solver-worker"));
  const MilpModel m = small_ip();
  for (int repeat = 0; repeat < 3; ++repeat) {  // one worker, several models
    const MilpSolution s = solver->solve(m, SolveOptions{});
    REQUIRE(s.status == SolveStatus::kOptimal);
    CHECK(s.objective == -13.0);
    CHECK(s.values == std::vector<double>{2, 0, 1});
  }
  CHECK(as_worker(*solver).workers_started() == 1);
  // The same answers in process.
  CbcSolverConfig in_process;
  in_process.isolation = CbcIsolation::kInProcess;
  const MilpSolution local = make_cbc_solver(in_process)->solve(m, SolveOptions{});
  CHECK(local.status == SolveStatus::kOptimal);
  CHECK(local.values == std::vector<double>{2, 0, 1});
  // An explicit path that does not exist: an error status naming it, not an exception.
  CbcSolverConfig missing;
  missing.worker_path = "/nonexistent/uavrhc-solver-worker";
  const MilpSolution none = make_cbc_solver(missing)->solve(m, SolveOptions{});
  CHECK(none.status == SolveStatus::kError);
  CHECK_THAT(none.message, Contains("/nonexistent/uavrhc-solver-worker"));
}

TEST_CASE("a hard root returns within the limit + 10 % + 50 ms, with the start's incumbent",
          "[solver][worker][deadline]") {
  const MilpModel m = hard_knapsack();
  const auto solver = make_cbc_solver();
  // A started worker (the start-up is not the subject here), and limits long enough for a
  // loaded machine to hand over the 10 MB model before the deadline.
  REQUIRE(solver->solve(small_ip(), SolveOptions{}).status == SolveStatus::kOptimal);
  for (const double limit : {2.0, 4.0}) {
    SolveOptions options;
    options.time_limit_s = limit;
    options.solver_arguments = {"-preprocess", "off"};
    options.mip_start = zero_start(m);
    const auto start = std::chrono::steady_clock::now();
    const MilpSolution s = solver->solve(m, options);
    const double wall = seconds_since(start);
    INFO("limit " << limit << " s: returned after " << wall << " s, status " << to_string(s.status)
                  << ", workers started " << as_worker(*solver).workers_started());
    CHECK(wall <= limit * 1.1 + 0.05);
    REQUIRE(s.status == SolveStatus::kFeasibleTimeLimit);
    REQUIRE(s.values.size() == static_cast<std::size_t>(m.num_columns()));
    CHECK(m.max_violation(s.values) <= 1e-6);  // checked here, not by CBC
    CHECK(s.objective <= 0.0);                 // at least as good as the start
    CHECK(s.objective == Approx(m.objective_value(s.values)));
  }
  // Without a start: a time-limit status, no solution claimed unless it is a real one.
  SolveOptions cold;
  cold.time_limit_s = 1.0;
  const auto start = std::chrono::steady_clock::now();
  const MilpSolution s = solver->solve(m, cold);
  CHECK(seconds_since(start) <= 1.0 * 1.1 + 0.05);
  CHECK((s.status == SolveStatus::kNoSolutionTimeLimit ||
         s.status == SolveStatus::kFeasibleTimeLimit));
  if (s.has_solution()) CHECK(m.max_violation(s.values) <= 1e-6);
  // After a deadline (a killed worker or not) the same object solves the next model.
  const MilpSolution next = solver->solve(small_ip(), SolveOptions{});
  CHECK(next.status == SolveStatus::kOptimal);
  CHECK(next.objective == -13.0);
}

TEST_CASE("in process, out of time in the root after a complete start: the start, not no solution",
          "[solver][deadline]") {
  // The deadline stops Clp in CBC's root; CBC reads the stopped LP as infeasible and drops its
  // solution. The incumbents reported on the way (the complete start, the event handler's) are
  // kept and the best is the answer (found on Den Haag's street flights: 8 solves in a row
  // with no plan ran the previous plan out and ended the flight).
  const MilpModel m = hard_knapsack();
  CbcSolverConfig in_process;
  in_process.isolation = CbcIsolation::kInProcess;
  const auto solver = make_cbc_solver(in_process);
  SolveOptions options;
  options.time_limit_s = 1.0;
  options.solver_arguments = {"-preprocess", "off"};
  options.mip_start = zero_start(m);
  const MilpSolution s = solver->solve(m, options);
  INFO("status " << to_string(s.status));
  REQUIRE(s.status == SolveStatus::kFeasibleTimeLimit);
  REQUIRE(s.values.size() == static_cast<std::size_t>(m.num_columns()));
  CHECK(m.max_violation(s.values) <= 1e-6);
  CHECK(s.objective <= 0.0);
}

TEST_CASE("a worker killed with SIGKILL during a solve is the error status, then a new one",
          "[solver][worker][crash]") {
  const MilpModel m = hard_knapsack();
  const auto solver = make_cbc_solver();
  auto& worker = as_worker(*solver);
  REQUIRE(worker.worker_pid() == 0);  // started lazily
  MilpSolution s;
  SolveOptions options;
  options.time_limit_s = 120.0;
  std::thread solving([&] { s = solver->solve(m, options); });
  int pid = 0;
  for (int i = 0; i < 20000 && pid == 0; ++i) {
    pid = worker.worker_pid();
    if (pid == 0) ::usleep(500);
  }
  const bool found = pid > 0;
  if (found) {
    ::usleep(300000);  // well inside the solve
    ::kill(pid, SIGKILL);
  }
  solving.join();
  REQUIRE(found);
  CHECK(s.status == SolveStatus::kError);
  CHECK_THAT(s.message, Contains("killed by signal 9"));
  CHECK(s.values.empty());
  CHECK(s.solve_s < 60.0);  // it did not wait for the 120 s limit
  // The next solve starts a new worker.
  const MilpSolution next = solver->solve(small_ip(), SolveOptions{});
  CHECK(next.status == SolveStatus::kOptimal);
  CHECK(next.objective == -13.0);
  CHECK(worker.workers_started() == 2);
}

TEST_CASE("the hints become CBC's arguments, before the solver's own, and the limit what is left",
          "[solver][worker]") {
  // The one place that writes CBC's command line (cbc_solver.cpp), for the worker and in
  // process alike. The flags are CBC's (README "levers"); each hint is one group.
  SolveOptions o;
  o.solver_arguments = {"-cuts", "off"};
  CHECK(internal::cbc_request(o).solver_arguments == std::vector<std::string>{"-cuts", "off"});
  o.hints.presolve = false;
  CHECK(internal::cbc_request(o).solver_arguments ==
        std::vector<std::string>{"-preprocess", "off", "-cuts", "off"});
  o.hints.light_root = true;
  o.hints.heuristics = false;
  CHECK(internal::cbc_request(o).solver_arguments ==
        std::vector<std::string>{"-preprocess", "off",    "-cuts",  "off",    "-probing",
                                 "on",          "-passC", "1",      "-passT", "1",
                                 "-strong",     "2",      "-trust", "1",      "-heuristics",
                                 "off",         "-feas",  "off",    "-cuts",  "off"});
  // The request is what the call has left: the earlier of its own limit and its caller's.
  o.time_limit_s = 30.0;
  o.termination = Termination::after(2.0);
  const SolveOptions request = internal::cbc_request(o);
  CHECK(request.time_limit_s <= 2.0);
  CHECK(request.time_limit_s > 1.0);
  CHECK_FALSE(request.termination.has_deadline());
  // A passed deadline is no solve at all, whatever the call's own limit.
  SolveOptions passed;
  passed.termination = Termination::after(0.0);
  CHECK(make_cbc_solver()->solve(small_ip(), passed).status == SolveStatus::kNoSolutionTimeLimit);
  const MilpSolution s = make_cbc_solver()->solve(small_ip(), SolveOptions{});
  CHECK(s.status == SolveStatus::kOptimal);
  CHECK(s.objective == -13.0);
}

TEST_CASE("the worker's wire format round-trips and refuses truncated frames", "[solver][wire]") {
  const MilpModel m = small_ip();
  SolveOptions o;
  o.time_limit_s = 3.5;
  o.threads = 2;
  o.mip_start = {{"x", 2.0}};
  o.solver_arguments = {"-cuts", "off"};
  const std::string bytes = internal::encode_request(m, o);
  MilpModel back;
  SolveOptions back_options;
  internal::decode_request(bytes, back, back_options);
  CHECK(back.write_lp() == m.write_lp());
  CHECK(back_options.time_limit_s == 3.5);
  CHECK(back_options.threads == 2);
  CHECK(back_options.mip_start == o.mip_start);
  CHECK(back_options.solver_arguments == o.solver_arguments);
  int refused = 0;
  for (std::size_t cut = 0; cut < bytes.size(); cut += 7) {
    try {
      internal::decode_request(bytes.substr(0, cut), back, back_options);
    } catch (const internal::WireError&) {
      ++refused;
    }
  }
  CHECK(refused == static_cast<int>((bytes.size() + 6) / 7));
  // A count of 2^60 values in a solution frame: refused before any allocation.
  MilpSolution s;
  s.values = {1.0};
  std::string frame = internal::encode_solution(s);
  const std::uint64_t huge = std::uint64_t{1} << 60;
  std::memcpy(frame.data() + frame.size() - 8 - sizeof(double), &huge, 8);
  CHECK_THROWS_AS(internal::decode_solution(frame), internal::WireError);
}
