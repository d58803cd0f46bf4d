// Not a test: times the strategies on a scene (timings belong outside the test suite).
// Usage: planner_bench SCENE.json [baseline] [samples] [strategies...]
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "planner/planner.h"
#include "world/obstacle_boxes.h"
#include "world/scene.h"

int main(int argc, char** argv) {
  using namespace uavrhc;
  if (argc < 2) {
    std::fprintf(stderr, "usage: planner_bench SCENE [baseline] [samples] [full|adaptive|N...]\n");
    return 2;
  }
  Scene scene = load_scene(argv[1]);
  std::vector<std::string> runs;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "baseline") == 0) {
      scene.planner.formulation = Formulation::kBaseline;
    } else if (std::strcmp(argv[i], "samples") == 0) {
      scene.planner.avoidance = Avoidance::kSamples;
    } else {
      runs.push_back(argv[i]);
    }
  }
  if (runs.empty()) runs = {"full", "adaptive", "fuel", "realtime", "5", "8", "10", "14"};
  const ObstacleSet obstacles = extract_obstacles(scene);
  std::printf("%s: %zu boxes, %s, %s\n", scene.name.c_str(), obstacles.boxes.size(),
              to_string(scene.planner.formulation).c_str(),
              to_string(scene.planner.avoidance).c_str());
  std::printf("%-9s %4s %5s %5s %8s %8s %8s %8s %8s %6s %10s %7s %s\n", "strategy", "N", "solv",
              "M", "total_s", "pre_s", "inf_max", "inf_mean", "maxbin", "nodes", "cost", "mstar",
              "reason");
  for (const std::string& what : runs) {
    RunOptions options;
    if (what == "full") {
      options.strategy = StrategyKind::kFull;
    } else if (what == "adaptive") {
      options.strategy = StrategyKind::kAdaptive;
    } else if (what == "fuel") {
      options.strategy = StrategyKind::kFuel;
    } else if (what == "realtime") {
      options.strategy = StrategyKind::kRealtime;
    } else {
      options.strategy = StrategyKind::kFixed;
      options.horizon = std::stoi(what);
    }
    const RunResult r = run_strategy(scene, obstacles, options);
    int max_bin = 0;
    for (const auto& s : r.solves) max_bin = std::max(max_bin, s.binaries);
    std::printf("%-9s %4d %5d %5d %8.3f %8.3f %8.3f %8.3f %8d %6ld %10.2f %7d %s\n",
                to_string(r.strategy).c_str(), r.horizon.value_or(0), r.solves_count(),
                r.arrival_step.value_or(-1), r.total_solve_s(), r.preflight_solve_s,
                r.inflight_max_s(), r.inflight_mean_s(), max_bin, r.total_nodes(), r.cost,
                r.m_star.value_or(-1), r.reason.c_str());
    std::fflush(stdout);
  }
  return 0;
}
