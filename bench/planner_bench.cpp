// planner_bench [--out DIR] [--quick] [--only SECTION] [--pairs N]: the planner's timings
// (issues 3, 6 and 10). Not a test.
//
// Prints Markdown tables on stdout and writes DIR/bench.json (and DIR/scaling.png):
//   (a) Table 2 of the paper for both paper scenes, both avoidance modes;
//   (b) per scene and strategy, the optimised formulation against the paper-faithful baseline
//       in the same run (the baseline gets a per-solve time limit; capped entries say ">=");
//   (c) scaling of one P(0, N) solve with N and with the obstacle count;
//   (d) each speed lever of the optimised formulation turned off alone;
//   (e) city scale at street level: whole tiles and street-grid cities, N seeded pairs each
//       (bench/city_section.cpp);
//   (f) the solver's per-solve overhead: fork per solve, worker, in process
//       (bench/solver_section.cpp; `--only solver`);
//   (g) defaults that fly any tile: scenes with only map, buildings, start and goal
//       (bench/defaults_section.cpp; `--only defaults`);
//   (h) flights under wind, gusts and model error, with and without robust tightening
//       (bench/disturbance_section.cpp; `--only disturbance [--pairs N] [--seeds N] [--grid
//       full]`).
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/report.h"
#include "bench/city_section.h"
#include "bench/defaults_section.h"
#include "bench/disturbance_section.h"
#include "bench/solver_section.h"
#include "planner/city_generator.h"
#include "planner/internal/receding_horizon.h"
#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "render/chart.h"
#include "render/image.h"
#include "world/collision_check.h"
#include "world/file_io.h"
#include "world/obstacle_boxes.h"

namespace {

using namespace uavrhc;
using nlohmann::json;

struct Args {
  std::filesystem::path out = "output/bench";
  bool quick = false;
  std::string only;  ///< one section: table2, versus, scaling, levers, city, solver (empty: all)
  int pairs = 2;     ///< start/goal pairs per city in the city section
  bool pairs_given = false;
  std::string city;      ///< one city of the city section (empty: all)
  std::string configs;   ///< the city section's configurations, e.g. "8:cost_to_go,adaptive"
  std::string city_set;  ///< planner settings for every city, e.g. "candidates=6,metric=limits"
  bench::DefaultsOptions defaults;  ///< the defaults section's (--strategies, --covers, --scene)
  bench::DisturbanceOptions disturbance;  ///< the disturbance section's (--seeds, --grid full)
  bool want(const std::string& section) const { return only.empty() || only == section; }
};

std::string machine() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  }
  return fmt::format("{} logical CPUs ({}), CBC 1 thread", std::thread::hardware_concurrency(),
                     model);
}

struct NamedScene {
  std::string name;
  Scene scene;
  ObstacleSet obstacles;
};

struct BenchStrategy {
  std::string label;
  StrategySpec spec;
};

// One CBC worker for the bench's runs, as `uavrhc compare` has one for its strategies (a run
// without a solver starts a worker of its own: a few milliseconds a run that the program does
// not pay).
MilpSolver& bench_solver() {
  static const std::unique_ptr<MilpSolver> solver = make_cbc_solver();
  return *solver;
}

RunResult run(const NamedScene& s, const BenchStrategy& st, const PlannerLevers& levers = {}) {
  RunOptions o;
  o.levers = levers;
  o.solver = &bench_solver();
  return run_strategy(st.spec, s.scene, s.obstacles, o);
}

std::string secs(double s, bool at_least = false) {
  return (at_least ? ">= " : "") + fmt::format("{:.3f}", s);
}

// A run's record in bench.json: summary.json's fields of the run (app/report.h).
json record(const RunResult& r) { return json(app::run_json(r)); }

std::string arrival(const RunResult& r) {
  return r.arrival_step ? std::to_string(*r.arrival_step) : "-";
}

// (a) Table 2.
json table2(const std::vector<NamedScene>& paper) {
  json out = json::array();
  const std::vector<BenchStrategy> strategies = {
      {"5", StrategySpec{"fixed", 5}},   {"8", StrategySpec{"fixed", 8}},
      {"10", StrategySpec{"fixed", 10}}, {"14", StrategySpec{"fixed", 14}},
      {"19", StrategySpec{"fixed", 19}}, {"adaptive", StrategySpec{"adaptive"}},
      {"full", StrategySpec{"full"}}};
  for (const NamedScene& base : paper) {
    for (Avoidance mode : {Avoidance::kSamples, Avoidance::kSegments}) {
      NamedScene s = base;
      s.scene.planner.avoidance = mode;
      std::printf("\n### Table 2: %s, avoidance %s\n\n", s.name.c_str(), to_string(mode).c_str());
      std::printf(
          "| N | total time (s) | mean time (s) | max time (s) | pre-flight (s) | M | cost |"
          " nodes | reached | total CPU (s) |\n|---|---|---|---|---|---|---|---|---|---|\n");
      for (const BenchStrategy& st : strategies) {
        const RunResult r = run(s, st);
        const std::string n = st.spec.name == "fixed" ? st.label
                              : st.spec.name == "full"
                                  ? fmt::format("full (M* = {})", r.m_star.value_or(-1))
                                  : "adaptive";
        std::printf("| %s | %.3f | %.3f | %.3f | %.3f | %s | %.2f | %ld | %s | %.3f |\n", n.c_str(),
                    r.total_solve_s(), r.mean_solve_s(), r.max_solve_s(), r.preflight_solve_s,
                    arrival(r).c_str(), r.cost, r.total_nodes(), r.reached ? "yes" : "no",
                    r.total_cpu_s());
        std::fflush(stdout);
        json j = record(r);
        j["scene"] = s.name;
        j["avoidance"] = to_string(mode);
        out.push_back(j);
      }
    }
  }
  return out;
}

// (b) optimised against baseline.
json versus(const std::vector<NamedScene>& scenes, double baseline_limit_s) {
  json out = json::array();
  const std::vector<BenchStrategy> strategies = {
      {"full", StrategySpec{"full"}},    {"adaptive", StrategySpec{"adaptive"}},
      {"5", StrategySpec{"fixed", 5}},   {"8", StrategySpec{"fixed", 8}},
      {"10", StrategySpec{"fixed", 10}}, {"14", StrategySpec{"fixed", 14}}};
  for (const NamedScene& s : scenes) {
    const CollisionChecker checker(s.scene.world.buildings);
    std::printf(
        "\n### %s: %zu boxes, optimised vs baseline (baseline capped at %.0f s a solve)"
        "\n\n",
        s.name.c_str(), s.obstacles.boxes.size(), baseline_limit_s);
    std::printf(
        "| strategy | solves | in-flight max (s) | median in-flight (s) | total (s) | pre-flight "
        "(s) |"
        " nodes | binaries/solve | cost | cost / full | M | collision free |"
        " baseline total (s) | baseline in-flight max (s) | speed-up | CPU (s) | baseline CPU (s) |"
        " CPU speed-up |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    double full_cost = 0.0;
    for (const BenchStrategy& st : strategies) {
      const RunResult r = run(s, st);
      if (st.spec.name == "full") full_cost = r.cost;
      NamedScene b = s;
      b.scene.planner.formulation = Formulation::kBaseline;
      b.scene.planner.time_limit_s = baseline_limit_s;
      const RunResult rb = run(b, st);
      VerificationOptions vo;
      vo.radius = s.scene.mission.vehicle.radius;
      vo.compute_clearance = false;
      const bool free = r.reached && checker.verify(r.trajectory, vo).collision_free;
      const app::SolveFigures f = app::figures(r);
      const bool cap = app::figures(rb).at_limit > 0;
      const double speedup = rb.total_solve_s() / std::max(1e-9, r.total_solve_s());
      const double cpu_speedup = rb.total_cpu_s() / std::max(1e-9, r.total_cpu_s());
      const std::string ratio =
          r.reached && full_cost > 0.0 ? fmt::format("{:.4f}", r.cost / full_cost) : "-";
      std::printf(
          "| %s | %d | %.3f | %.3f | %.3f | %.3f | %ld | %.0f | %.2f | %s | %s | %s | %s |"
          " %s | %s | %.3f | %s | %s |\n",
          st.label.c_str(), r.solves_count(), r.inflight_max_s(), f.median_s, r.total_solve_s(),
          r.preflight_solve_s, r.total_nodes(), f.mean_binaries, r.cost, ratio.c_str(),
          arrival(r).c_str(), free ? "yes" : "no", secs(rb.total_solve_s(), cap).c_str(),
          secs(rb.inflight_max_s(), cap).c_str(),
          fmt::format("{}{:.1f}x", cap ? ">= " : "", speedup).c_str(), r.total_cpu_s(),
          secs(rb.total_cpu_s(), cap).c_str(),
          fmt::format("{}{:.1f}x", cap ? ">= " : "", cpu_speedup).c_str());
      std::fflush(stdout);
      json j = record(r);
      j["scene"] = s.name;
      j["collision_free"] = free;
      j["cost_ratio_to_full"] = full_cost > 0.0 ? json(r.cost / full_cost) : json();
      j["baseline"] = record(rb);
      j["speedup"] = speedup;
      j["cpu_speedup"] = cpu_speedup;
      out.push_back(j);
    }
  }
  return out;
}

// One cold P(0, N) solve from the start, as the planner does it (no MIP start).
SolveRecord solve_once(const NamedScene& s, int n) {
  return solve_horizon(s.scene, s.obstacles, s.scene.mission.start, 0, n, {}, SolveContext{})
      .record;
}

// (c) scaling.
json scaling(const NamedScene& one, bool quick, double limit_s,
             const std::filesystem::path& out_dir) {
  json out;
  std::printf("\n### Scaling: one cold P(0, N) solve (optimised, time limit %.0f s)\n\n", limit_s);
  std::printf(
      "| scene | boxes | N | binaries | solve (s) | CPU (s) | nodes | status |\n"
      "|---|---|---|---|---|---|---|---|\n");
  LineSeries by_n{one.name + " (6 boxes)", {}, {}};
  NamedScene s = one;
  s.scene.planner.time_limit_s = limit_s;
  const std::vector<int> ns =
      quick ? std::vector<int>{5, 10, 20} : std::vector<int>{5, 10, 15, 20, 30, 40, 50, 60};
  json jn = json::array();
  for (int n : ns) {
    const SolveRecord r = solve_once(s, n);
    std::printf("| %s | %zu | %d | %d | %.3f | %.3f | %ld | %s |\n", s.name.c_str(),
                s.obstacles.boxes.size(), n, r.binaries, r.solve_s, r.cpu_s, r.nodes,
                to_string(r.status).c_str());
    std::fflush(stdout);
    by_n.x.push_back(n);
    by_n.y.push_back(std::max(1e-3, r.solve_s));
    jn.push_back(json(app::solve_json(r)));
  }
  out["by_horizon"] = jn;
  const std::vector<int> counts =
      quick ? std::vector<int>{6, 50} : std::vector<int>{6, 25, 50, 100, 200, 300};
  const int n_city = 10;
  LineSeries by_count{fmt::format("generated city, N = {}", n_city), {}, {}};
  json jc = json::array();
  for (int count : counts) {
    CityOptions co;
    co.seed = 1;
    co.buildings = count;
    NamedScene c{fmt::format("city{}", count), generate_city(co), {}};
    c.obstacles = extract_obstacles(c.scene);
    c.scene.planner.time_limit_s = limit_s;
    const SolveRecord r = solve_once(c, n_city);
    std::printf("| %s | %zu | %d | %d | %.3f | %.3f | %ld | %s |\n", c.name.c_str(),
                c.obstacles.boxes.size(), n_city, r.binaries, r.solve_s, r.cpu_s, r.nodes,
                to_string(r.status).c_str());
    std::fflush(stdout);
    by_count.x.push_back(static_cast<double>(c.obstacles.boxes.size()));
    by_count.y.push_back(std::max(1e-3, r.solve_s));
    json j = app::solve_json(r);
    j["buildings"] = count;
    j["boxes"] = c.obstacles.boxes.size();
    jc.push_back(j);
  }
  out["by_obstacles"] = jc;
  try {
    LineChartData a{"P(0, N) solve time against N", "N", "solve time (s)", {by_n}, true};
    write_png(out_dir / "scaling.png", render_line_chart(a, 1200, 800));
    LineChartData b{
        "P(0, 10) solve time against the box count", "boxes", "solve time (s)", {by_count}, true};
    write_png(out_dir / "scaling_obstacles.png", render_line_chart(b, 1200, 800));
    std::printf("\nplots: %s, %s\n", (out_dir / "scaling.png").c_str(),
                (out_dir / "scaling_obstacles.png").c_str());
  } catch (const std::exception& e) {
    std::printf("\n(no scaling plot: %s)\n", e.what());
  }
  return out;
}

// (d) levers.
json levers(const std::vector<std::pair<NamedScene, BenchStrategy>>& cases) {
  json out = json::array();
  using Set = std::function<void(PlannerLevers&)>;
  const std::vector<std::pair<std::string, Set>> rows = {
      {"all levers on", [](PlannerLevers&) {}},
      {"reachability pruning off", [](PlannerLevers& l) { l.reach_pruning = false; }},
      {"face removal off", [](PlannerLevers& l) { l.face_removal = false; }},
      {"tight big-M off (1e4)", [](PlannerLevers& l) { l.tight_big_m = false; }},
      {"MIP start off", [](PlannerLevers& l) { l.mip_start = false; }},
      {"CBC preprocessing on", [](PlannerLevers& l) { l.preprocess_off = false; }},
      {"CBC default cuts", [](PlannerLevers& l) { l.light_cuts = false; }},
      {"heuristics with a start", [](PlannerLevers& l) { l.no_heuristics_with_start = false; }},
      {"constraint generation off", [](PlannerLevers& l) { l.constraint_generation = false; }},
      {"split variables off (epigraph rows)", [](PlannerLevers& l) { l.split_variables = false; }},
      {"box merging off", [](PlannerLevers& l) { l.merge_boxes = false; }},
  };
  std::printf("\n### Levers: each one off alone (time = all solves of the run)\n\n");
  std::printf(
      "| scene | strategy | lever | total (s) | total CPU (s) | in-flight max (s) | pre-flight (s) "
      "|"
      " nodes | cost |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [s, st] : cases) {
    for (const auto& [label, set] : rows) {
      PlannerLevers l;
      set(l);
      const RunResult r = run(s, st, l);
      std::printf("| %s | %s | %s | %.3f | %.3f | %.3f | %.3f | %ld | %.2f |\n", s.name.c_str(),
                  st.label.c_str(), label.c_str(), r.total_solve_s(), r.total_cpu_s(),
                  r.inflight_max_s(), r.preflight_solve_s, r.total_nodes(), r.cost);
      std::fflush(stdout);
      json j = record(r);
      j["scene"] = s.name;
      j["lever"] = label;
      out.push_back(j);
    }
  }
  return out;
}

NamedScene load(const std::string& name, const std::filesystem::path& file) {
  NamedScene s{name, load_scene(file), {}};
  s.obstacles = extract_obstacles(s.scene);
  return s;
}

// The command line; nothing (after the usage line) when it is not one.
std::optional<Args> parse_args(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      args.out = argv[++i];
    } else if (a == "--quick") {
      args.quick = true;
    } else if (a == "--only" && i + 1 < argc) {
      args.only = argv[++i];
    } else if (a == "--city" && i + 1 < argc) {
      args.city = argv[++i];
    } else if (a == "--pairs" && i + 1 < argc) {
      args.pairs = std::max(1, std::atoi(argv[++i]));
      args.pairs_given = true;
    } else if (a == "--configs" && i + 1 < argc) {
      args.configs = argv[++i];
    } else if (a == "--strategies" && i + 1 < argc) {
      args.defaults.strategies = argv[++i];
    } else if (a == "--covers" && i + 1 < argc) {
      args.defaults.covers = argv[++i];
    } else if (a == "--scene" && i + 1 < argc) {
      args.defaults.scenes.emplace_back(argv[++i]);
    } else if (a == "--seeds" && i + 1 < argc) {
      args.disturbance.seeds = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--grid" && i + 1 < argc && std::string(argv[i + 1]) == "full") {
      args.disturbance.grid = true;
      ++i;
    } else if (a == "--city-set" && i + 1 < argc) {
      // Given more than once, the settings add up (a later key wins), as one comma list.
      args.city_set += (args.city_set.empty() ? "" : ",") + std::string(argv[++i]);
    } else {
      std::fprintf(
          stderr,
          "usage: planner_bench [--out DIR] [--quick] "
          "[--only table2|versus|scaling|levers|city|solver|defaults|disturbance] [--pairs N] "
          "[--city NAME] [--seeds N] [--grid full] "
          "[--configs 5|8|12|adaptive[:goal|:cost_to_go],...] [--city-set KEY=VALUE,...] "
          "[--strategies fixed8,adaptive,fuel,realtime] [--covers bbox,footprint] "
          "[--scene FILE ...]\n");
      return std::nullopt;
    }
  }
  return args;
}

// The sections asked for, each printing its tables; their records.
json run_sections(Args& args, const std::filesystem::path& root) {
  const NamedScene one = load("paper_scene_one", root / "scenes/paper_scene_one.json");
  const NamedScene two = load("paper_scene_two", root / "scenes/paper_scene_two.json");
  std::vector<NamedScene> scenes = {one, two};
  const std::filesystem::path fuerth = root / "scenes/cities/fuerth.json";
  try {
    scenes.push_back(load("fuerth", fuerth));
  } catch (const std::exception& e) {
    std::printf("\n(Fuerth tile skipped: %s)\n", e.what());
  }
  CityOptions co;
  co.seed = 1;
  co.buildings = 50;
  NamedScene city{"city50", generate_city(co), {}};
  city.obstacles = extract_obstacles(city.scene);
  scenes.push_back(city);

  json j;
  j["machine"] = machine();
  j["quick"] = args.quick;
  if (args.want("table2")) j["table2"] = table2({one, two});
  const double baseline_limit = args.quick ? 1.0 : 3.0;
  if (args.want("versus"))
    j["versus_baseline"] =
        versus(args.quick ? std::vector<NamedScene>{one} : scenes, baseline_limit);
  if (args.want("scaling"))
    j["scaling"] = scaling(one, args.quick, args.quick ? 5.0 : 10.0, args.out);
  // The adaptive run of scene one, and a larger instance that stays affordable with every
  // lever off: fixed N = 10 on the generated city.
  std::vector<std::pair<NamedScene, BenchStrategy>> cases = {
      {one, {"adaptive", StrategySpec{"adaptive"}}}};
  if (!args.quick) cases.push_back({city, {"fixed 10", StrategySpec{"fixed", 10}}});
  if (args.want("levers")) j["levers"] = levers(cases);
  if (args.want("city"))
    j["city"] = bench::city_section(root, args.pairs, args.city, args.configs, args.city_set);
  if (args.want("solver")) j["solver"] = bench::solver_section(root, args.quick);
  if (args.want("defaults")) {
    args.defaults.pairs = args.pairs;
    args.defaults.only = args.city;
    args.defaults.out = args.out;
    j["defaults"] = bench::defaults_section(root, args.defaults);
  }
  if (args.want("disturbance")) {
    // Street pairs only when asked for this section alone: `make bench` flies the paper scenes.
    if (args.only == "disturbance") args.disturbance.pairs = args.pairs_given ? args.pairs : 0;
    j["disturbance"] = bench::disturbance_section(root, args.disturbance);
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  std::optional<Args> args = parse_args(argc, argv);
  if (!args) return 2;
  try {
    Scene probe;  // a bad --city-set is an error before any work
    bench::apply_settings(args->city_set, probe);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "planner_bench: %s\n", e.what());
    return 2;
  }
  try {
    std::filesystem::create_directories(args->out);
    const auto t0 = std::chrono::steady_clock::now();
    const std::filesystem::path root(UAVRHC_SOURCE_DIR);
    std::printf("## Planner benchmark\n\nMachine: %s\n", machine().c_str());
    json j = run_sections(*args, root);
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    j["bench_s"] = total;
    write_file_atomically(args->out / "bench.json", j.dump(2) + "\n");
    std::printf("\nbench: %.0f s; %s\n", total, (args->out / "bench.json").c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "planner_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
