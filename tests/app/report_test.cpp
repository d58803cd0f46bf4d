// The app's serializer (app/report.h): the figures of a run and the records that summary.json,
// steps.csv and the benchmarks' bench.json are written from.
#include "app/report.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

using uavrhc::RunResult;
using uavrhc::SolveRecord;
using uavrhc::SolveStatus;

SolveRecord solve(int k, double solve_s, int binaries, SolveStatus status, bool preflight) {
  SolveRecord s;
  s.k = k;
  s.horizon = 8;
  s.binaries = binaries;
  s.solve_s = solve_s;
  s.cpu_s = solve_s / 2;
  s.status = status;
  s.preflight = preflight;
  return s;
}

// One pre-flight solve (5 s), three in flight (1, 3 and 2 s), two of them stopped by the limit.
RunResult four_solves() {
  RunResult r;
  r.strategy = "adaptive";
  r.solves = {solve(0, 5.0, 10, SolveStatus::kOptimal, true),
              solve(0, 1.0, 20, SolveStatus::kOptimal, false),
              solve(1, 3.0, 30, SolveStatus::kFeasibleTimeLimit, false),
              solve(2, 2.0, 40, SolveStatus::kNoSolutionTimeLimit, false)};
  r.solves[3].fallback = true;
  r.preflight_solve_s = 5.0;
  return r;
}

}  // namespace

TEST_CASE("a run's figures: in-flight mean, median and max, totals over every solve",
          "[app][report]") {
  const uavrhc::app::SolveFigures f = uavrhc::app::figures(four_solves());
  CHECK(f.solves == 4);
  CHECK(f.total_s == Approx(11.0));
  CHECK(f.mean_s == Approx(2.0));
  CHECK(f.median_s == Approx(2.0));
  CHECK(f.max_s == Approx(3.0));
  CHECK(f.preflight_s == Approx(5.0));
  CHECK(f.cpu_s == Approx(5.5));
  CHECK(f.max_binaries == 40);
  CHECK(f.mean_binaries == Approx(25.0));
  CHECK(f.fallbacks == 1);
  CHECK(f.at_limit == 2);
}

TEST_CASE("a run without in-flight solves reports its solves as the per-solve figures",
          "[app][report]") {
  RunResult r;
  r.strategy = "full";
  r.solves = {solve(0, 4.0, 10, SolveStatus::kOptimal, true),
              solve(0, 1.0, 10, SolveStatus::kOptimal, true)};
  const uavrhc::app::SolveFigures f = uavrhc::app::figures(r);
  CHECK(f.median_s == Approx(2.5));
  CHECK(f.max_s == Approx(4.0));
  CHECK(f.at_limit == 0);
}

TEST_CASE("the median of an odd, an even and an empty list", "[app][report]") {
  CHECK(uavrhc::app::median({3.0, 1.0, 2.0}) == 2.0);
  CHECK(uavrhc::app::median({4.0, 1.0, 3.0, 2.0}) == 2.5);
  CHECK(uavrhc::app::median({}) == 0.0);
}

TEST_CASE("a solve's JSON record has steps.csv's columns, in its order", "[app][report]") {
  const RunResult r = four_solves();
  CHECK(uavrhc::app::steps_csv_header() ==
        "k,horizon,obstacles,binaries,constraints,status,objective,solve_s,nodes,preflight,"
        "fallback,rounds,cpu_s");
  const std::string csv = uavrhc::app::steps_csv(r);
  CHECK(csv.rfind(uavrhc::app::steps_csv_header() + "\n", 0) == 0);
  CHECK(csv.find("\n2,8,0,40,0,no_solution_time_limit,0,2.000000,0,0,1,0,1.000000\n") !=
        std::string::npos);
  const nlohmann::ordered_json j = uavrhc::app::solve_json(r.solves[3]);
  std::string keys;
  for (const auto& item : j.items()) keys += (keys.empty() ? "" : ",") + item.key();
  CHECK(keys == uavrhc::app::steps_csv_header());
  CHECK(j["status"] == "no_solution_time_limit");
  CHECK(j["preflight"] == false);
  CHECK(j["fallback"] == true);
  CHECK(j["solve_s"].get<double>() == 2.0);
}

TEST_CASE("summary.json holds the run's record between the scene and its settings",
          "[app][report]") {
  uavrhc::Scene scene;
  scene.world.name = "a scene";
  uavrhc::app::StrategyOutcome outcome;
  outcome.result = four_solves();
  const nlohmann::ordered_json run = uavrhc::app::run_json(outcome.result);
  CHECK(run["median_solve_s"].get<double>() == Approx(2.0));
  CHECK(run["solves_at_limit"] == 2);
  CHECK(run["total_cpu_s"].get<double>() == Approx(5.5));
  const auto summary = nlohmann::ordered_json::parse(uavrhc::app::summary_json(scene, outcome));
  std::vector<std::string> keys;
  for (const auto& item : summary.items()) keys.push_back(item.key());
  std::vector<std::string> expected = {"scene", "scene_file"};
  for (const auto& item : run.items()) expected.push_back(item.key());
  for (const char* key : {"dt", "avoidance", "formulation", "limit_norm", "verification"}) {
    expected.emplace_back(key);
  }
  CHECK(keys == expected);
  for (const auto& item : run.items()) CHECK(summary[item.key()] == item.value());
}
