// Two planners in two threads of one process give byte-identical trajectories to two
// sequential runs (run under ThreadSanitizer by `make sanitize`). Each thread's solves go to
// its own solver worker process (each run makes its own solver; no fork of the planner).
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "planner/internal/cbc_worker_solver.h"
#include "planner/milp_solver.h"
#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "world/obstacle_boxes.h"

namespace {

// The trajectory's bytes: k, t and the nine doubles of every sample, exactly.
std::string bytes_of(const uavrhc::Trajectory& t) {
  std::string out;
  const auto put = [&out](const void* p, std::size_t n) {
    out.append(static_cast<const char*>(p), n);
  };
  put(&t.dt, sizeof t.dt);
  for (const auto& s : t.samples) {
    put(&s.k, sizeof s.k);
    put(&s.t, sizeof s.t);
    put(s.position.data(), 3 * sizeof(double));
    put(s.velocity.data(), 3 * sizeof(double));
    put(s.acceleration.data(), 3 * sizeof(double));
  }
  return out;
}

// A small 0-1 knapsack (items x rows), different for every seed; CBC proves its optimum.
uavrhc::MilpModel knapsack(std::uint32_t seed, int items = 40, int rows = 4) {
  uavrhc::MilpModel m;
  const auto next = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return static_cast<double>(1 + (seed >> 8) % 100);
  };
  for (int j = 0; j < items; ++j) m.add_binary("x" + std::to_string(j), -next());
  for (int i = 0; i < rows; ++i) {
    std::vector<int> cols;
    std::vector<double> w;
    double total = 0;
    for (int j = 0; j < items; ++j) {
      cols.push_back(j);
      w.push_back(next());
      total += w.back();
    }
    m.add_row("w" + std::to_string(i), cols, w, uavrhc::MilpModel::Sense::kLe, total / 3);
  }
  return m;
}

constexpr int kItems = 24;  // small enough to stay quick under TSan, hard enough to branch

// The solutions' bytes (status, objective, values) of `count` models from `first`. No wall-clock
// limit that matters (an hour): a solve stopped by the clock under a sanitizer and a loaded
// machine would differ for a reason that is not shared state (ctest's timeout bounds a hang).
std::string solve_all(uavrhc::MilpSolver& solver, std::uint32_t first, int count) {
  std::string out;
  uavrhc::SolveOptions options;
  options.time_limit_s = 3600.0;
  for (int i = 0; i < count; ++i) {
    const uavrhc::MilpSolution s = solver.solve(knapsack(first + i, kItems, 3), options);
    const int status = static_cast<int>(s.status);
    out.append(reinterpret_cast<const char*>(&status), sizeof status);
    out.append(reinterpret_cast<const char*>(&s.objective), sizeof s.objective);
    out.append(reinterpret_cast<const char*>(s.values.data()), s.values.size() * sizeof(double));
  }
  return out;
}

struct Job {
  std::string scene;
  int horizon;
};

std::string plan(const Job& job) {
  const uavrhc::Scene scene = uavrhc::load_scene(std::string(UAVRHC_SCENES_DIR) + "/" + job.scene);
  const uavrhc::ObstacleSet boxes = uavrhc::extract_obstacles(scene);
  const uavrhc::RunResult r = uavrhc::run_strategy({"fixed", job.horizon}, scene, boxes);
  REQUIRE(r.reached);  // not vacuous: a real flight of many solves
  REQUIRE(r.trajectory.samples.size() > 10);
  return bytes_of(r.trajectory);
}

}  // namespace

TEST_CASE("two planners in two threads fly byte-identical trajectories to sequential runs",
          "[hardening][threads]") {
  const std::vector<Job> jobs = {{"paper_scene_one.json", 8}, {"paper_scene_one.json", 14}};
  std::vector<std::string> sequential;
  for (const Job& j : jobs) sequential.push_back(plan(j));
  REQUIRE(sequential[0] != sequential[1]);  // two different flights

  std::vector<std::string> threaded(jobs.size());
  std::vector<std::string> errors(jobs.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    threads.emplace_back([&, i] {
      // Catch2's assertions are not thread-safe: catch here, check in the main thread.
      try {
        const uavrhc::Scene scene =
            uavrhc::load_scene(std::string(UAVRHC_SCENES_DIR) + "/" + jobs[i].scene);
        const uavrhc::ObstacleSet boxes = uavrhc::extract_obstacles(scene);
        threaded[i] =
            bytes_of(uavrhc::run_strategy({"fixed", jobs[i].horizon}, scene, boxes).trajectory);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    INFO("job " << i);
    CHECK(errors[i].empty());
    CHECK(threaded[i] == sequential[i]);
  }
}

TEST_CASE("two solver objects in two threads share nothing and give sequential answers",
          "[hardening][threads][solver]") {
  constexpr int kModels = 6;
  std::string sequential[2];
  {
    const auto solver = uavrhc::make_cbc_solver();
    sequential[0] = solve_all(*solver, 100, kModels);
    sequential[1] = solve_all(*solver, 200, kModels);
  }
  REQUIRE(sequential[0] != sequential[1]);
  REQUIRE(sequential[0].size() > kModels * kItems * sizeof(double));  // every model had a solution

  std::unique_ptr<uavrhc::MilpSolver> solvers[2] = {uavrhc::make_cbc_solver(),
                                                    uavrhc::make_cbc_solver()};
  std::string threaded[2];
  std::thread a([&] { threaded[0] = solve_all(*solvers[0], 100, kModels); });
  std::thread b([&] { threaded[1] = solve_all(*solvers[1], 200, kModels); });
  a.join();
  b.join();
  CHECK(threaded[0] == sequential[0]);
  CHECK(threaded[1] == sequential[1]);
  // Two workers, one each, still running for the next solve.
  const auto* w0 = dynamic_cast<const uavrhc::internal::CbcWorkerSolver*>(solvers[0].get());
  const auto* w1 = dynamic_cast<const uavrhc::internal::CbcWorkerSolver*>(solvers[1].get());
  REQUIRE(w0 != nullptr);
  REQUIRE(w1 != nullptr);
  CHECK(w0->worker_pid() > 0);
  CHECK(w1->worker_pid() > 0);
  CHECK(w0->worker_pid() != w1->worker_pid());
}
