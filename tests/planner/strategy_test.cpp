#include "planner/strategy.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>

#include "planner/milp_solver.h"
#include "planner/planner.h"
#include "test_support.h"

using namespace uavrhc;

namespace {

using test::run;

std::pair<Scene, ObstacleSet> blocked_scene() {
  Scene s = test::open_scene({0, 0, 0}, {60, 60, 20}, {2, 2, 0}, {55, 52, 5});
  const ObstacleSet o =
      test::boxes({Eigen::AlignedBox3d(Eigen::Vector3d(15, 15, -1), Eigen::Vector3d(30, 35, 21)),
                   Eigen::AlignedBox3d(Eigen::Vector3d(35, 30, -1), Eigen::Vector3d(50, 45, 12))});
  return {s, o};
}

// CBC itself, except that the MILP solves numbered in `fail` (1, 2, ... over the calls with
// integers) come back "infeasible": a wrong verdict, as CBC 2.10.8 has been measured to give
// with a MIP start, or an in-flight problem the recursive-feasibility argument misses.
class WrongVerdict : public MilpSolver {
 public:
  WrongVerdict(std::unique_ptr<MilpSolver> real, std::vector<int> fail)
      : real_(std::move(real)), fail_(std::move(fail)) {}
  MilpSolution solve(const MilpModel& model, const SolveOptions& options) override {
    if (model.num_integer() > 0 && std::count(fail_.begin(), fail_.end(), ++milp_calls_) > 0) {
      MilpSolution s;
      s.status = SolveStatus::kInfeasible;
      return s;
    }
    return real_->solve(model, options);
  }
  std::string describe() const override { return "wrong verdicts over " + real_->describe(); }

 private:
  std::unique_ptr<MilpSolver> real_;
  std::vector<int> fail_;
  int milp_calls_ = 0;
};

// Runs `fixed` N with CBC wrapped in WrongVerdict as the run's solver.
RunResult run_with_wrong_verdicts(const Scene& s, const ObstacleSet& o, int n,
                                  std::vector<int> fail) {
  WrongVerdict wrapped(make_cbc_solver(), std::move(fail));
  RunOptions options;
  options.solver = &wrapped;
  return run_strategy({"fixed", n}, s, o, options);
}

}  // namespace

TEST_CASE("executed trajectories satisfy dynamics, limits, bounds and avoidance, full is best",
          "[planner][strategy]") {
  for (Avoidance mode : {Avoidance::kSegments, Avoidance::kSamples}) {
    auto [s, o] = blocked_scene();
    s.planner.avoidance = mode;
    const RunResult full = run(s, o, "full");
    REQUIRE(full.reached);
    REQUIRE(full.m_star);
    CHECK(*full.arrival_step == *full.m_star);
    CHECK(*full.m_star >= full.m_min);
    test::check_invariants(s, o, full);
    for (int n : {3, 5, 8}) {
      INFO(to_string(mode) << " N = " << n);
      const RunResult fixed = run(s, o, "fixed", n);
      test::check_invariants(s, o, fixed);
      if (fixed.reached) {
        CHECK(full.cost <= fixed.cost + 1e-6 * full.cost);
        CHECK(*full.arrival_step <= *fixed.arrival_step + 0);
      }
    }
    // A fixed horizon at least the one that reached in one solve reproduces full.
    const RunResult longer = run(s, o, "fixed", *full.horizon + 2);
    REQUIRE(longer.reached);
    CHECK(longer.solves_count() == 1);
    CHECK(longer.cost == Approx(full.cost).epsilon(1e-6));
    const RunResult adaptive = run(s, o, "adaptive");
    test::check_invariants(s, o, adaptive);
    CHECK(adaptive.reached);
  }
}

TEST_CASE("the adaptive horizon never drops below n_min", "[planner][strategy][adaptive]") {
  auto [s, o] = blocked_scene();
  const RunResult paper = run(s, o, "adaptive");
  REQUIRE(paper.reached);
  int smallest = 1 << 20;
  for (const SolveRecord& r : paper.solves) {
    if (!r.preflight) smallest = std::min(smallest, r.horizon);
  }
  // A floor above the paper run's smallest N changes the horizons it plans with.
  s.planner.adaptive.n_min = smallest + 2;
  const RunResult floored = run(s, o, "adaptive");
  test::check_invariants(s, o, floored);
  CHECK(floored.reached);
  for (const SolveRecord& r : floored.solves) {
    if (!r.preflight) CHECK(r.horizon >= smallest + 2);
  }
}

TEST_CASE("segments cost at least as much as samples", "[planner][strategy]") {
  auto [s, o] = blocked_scene();
  s.planner.avoidance = Avoidance::kSamples;
  const double samples = run(s, o, "full").cost;
  s.planner.avoidance = Avoidance::kSegments;
  const double segments = run(s, o, "full").cost;
  CHECK(segments >= samples - 1e-6);
}

TEST_CASE("the strategy registry makes every listed strategy and rejects unknown names",
          "[planner][strategy][registry]") {
  const std::vector<std::string> expected{"full", "fixed", "adaptive", "fuel", "realtime"};
  REQUIRE(strategy_names() == expected);
  for (const std::string& name : strategy_names()) {
    CAPTURE(name);
    const auto strategy = make_strategy({name, 4});
    CHECK(strategy->name() == name);
    CHECK(strategy->fixed_horizon() == (name == "fixed" ? std::optional<int>(4) : std::nullopt));
  }
  REQUIRE_THROWS_WITH(make_strategy({"adaptiv"}),
                      "unknown strategy 'adaptiv': expected one of full, fixed, adaptive, fuel, "
                      "realtime");
  REQUIRE_THROWS_WITH(make_strategy({"fixed", 0}), Catch::Contains("horizon N >= 1"));
  // The result names the strategy that flew it.
  auto [s, o] = blocked_scene();
  CHECK(run(s, o, "fixed", 6).strategy == "fixed");
}

TEST_CASE("every row of the strategy table has a label, a row without one is refused",
          "[planner][strategy][registry]") {
  for (const StrategyInfo& info : strategy_registry()) {
    CAPTURE(info.name);
    CHECK_FALSE(info.label.empty());
    CHECK(static_cast<bool>(info.make));
    // Its label for a run says the horizon flown where it has one.
    if (info.label.find("{N}") != std::string::npos) {
      CHECK(strategy_label(info, 9).find('9') != std::string::npos);
    }
  }
  CHECK(strategy_label(strategy_info("fixed"), 5) == "N = 5");
  CHECK(strategy_label(strategy_info("fuel"), 10) == "Fuel (N = 10)");
  CHECK(strategy_label(strategy_info("adaptive"), std::nullopt) == "Adaptive");
  StrategyInfo unlabelled;
  unlabelled.name = "unlabelled";
  unlabelled.make = [](int) { return make_strategy({"adaptive"}); };
  REQUIRE_THROWS_WITH(register_strategy(unlabelled), Catch::Contains("a label"));
  StrategyInfo taken = unlabelled;
  taken.name = "fixed";
  taken.label = "Fixed again";
  REQUIRE_THROWS_WITH(register_strategy(taken), Catch::Contains("'fixed' is taken"));
  CHECK(strategy_names().size() == 5);  // neither was added
}

TEST_CASE("bad input: horizon 0, zero time limit, inevitable collision, walled-in goal",
          "[planner][strategy][errors]") {
  auto [s, o] = blocked_scene();
  REQUIRE_THROWS_WITH(run(s, o, "fixed", 0), Catch::Contains("horizon N >= 1"));

  // No solve can give a plan: the vehicle, at rest, holds its position step after step until
  // the run ends as "no progress".
  Scene zero = s;
  zero.planner.time_limit_s = 0.0;
  zero.planner.stall_steps = 6;
  const RunResult z = run(zero, o, "fixed", 5);
  CHECK_FALSE(z.reached);
  REQUIRE(z.solves.size() == 6);
  for (const SolveRecord& r : z.solves) {
    CHECK(r.status == SolveStatus::kNoSolutionTimeLimit);
    CHECK(r.fallback);
  }
  CHECK_THAT(z.reason, Catch::Contains("no_solution_time_limit at rest: held position (6 times, "
                                       "k = 0..5)") &&
                           Catch::Contains("no progress"));
  REQUIRE(z.trajectory.samples.size() == 7);
  for (const TrajectorySample& t : z.trajectory.samples) {
    CHECK(t.position == s.mission.start.position);
  }

  // Moving, with no plan and none to fall back on, the run ends at once.
  Scene moving = zero;
  moving.mission.start.velocity = Eigen::Vector3d(1, 0, 0);
  const RunResult m = run(moving, o, "fixed", 5);
  CHECK_FALSE(m.reached);
  REQUIRE(m.solves.size() == 1);
  CHECK_THAT(m.reason, Catch::Contains("no_solution_time_limit (N = 5") &&
                           Catch::Contains("no previous plan left to fall back on"));

  // Moving at v_max straight at a wall 3 m away: no input avoids it.
  Scene crash = s;
  crash.mission.start.position = Eigen::Vector3d(11, 25, 5);
  crash.mission.start.velocity = Eigen::Vector3d(10, 0, 0);
  const RunResult c = run(crash, o, "fixed", 5);
  CHECK_FALSE(c.reached);
  CHECK_THAT(c.reason, Catch::Contains("infeasible (N = ") && Catch::Contains("(k = 0)"));

  // The goal inside a closed shell of six boxes: never reached, reported as no progress.
  Scene caged = test::open_scene({0, 0, 0}, {60, 60, 20}, {2, 2, 0}, {30, 30, 10});
  std::vector<Eigen::AlignedBox3d> shell;
  const Eigen::Vector3d lo(25, 25, 5), hi(35, 35, 15);
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d a = lo.array() - 2, b = hi.array() + 2;
    b[j] = lo[j];
    shell.emplace_back(a, b);
    a = lo.array() - 2;
    b = hi.array() + 2;
    a[j] = hi[j];
    shell.emplace_back(a, b);
  }
  caged.planner.stall_steps = 8;
  const RunResult g = run(caged, test::boxes(shell), "fixed", 6);
  CHECK_FALSE(g.reached);
  CHECK_THAT(g.reason, Catch::Contains("no progress"));
}

TEST_CASE("export writes every P(k, N) as LP and MPS", "[planner][strategy][export]") {
  auto [s, o] = blocked_scene();
  const auto dir = std::filesystem::temp_directory_path() / "uavrhc_export_test";
  std::filesystem::remove_all(dir);
  RunOptions options;
  options.export_model_dir = dir;
  const RunResult r = run_strategy({"fixed", 6}, s, o, options);
  for (const auto& rec : r.solves) {
    const std::string stem = "k" + std::to_string(rec.k) + "_N" + std::to_string(rec.horizon);
    CHECK(std::filesystem::exists(dir / (stem + ".lp")));
    CHECK(std::filesystem::exists(dir / (stem + ".mps")));
  }
}

TEST_CASE("an in-flight infeasible verdict flies the previous plan, at k = 0 it ends the run",
          "[planner][strategy][rest]") {
  auto [s, o] = blocked_scene();
  const RunResult clean = run(s, o, "fixed", 5);
  REQUIRE(clean.reached);
  // The 3rd and 4th MILP solves (a solve with a start that says infeasible is repeated cold)
  // say infeasible: the plan before is flown on, and the flight still reaches.
  const RunResult r = run_with_wrong_verdicts(s, o, 5, {3, 4, 5});
  CHECK(r.reached);
  int fell_back = 0;
  for (const SolveRecord& rec : r.solves) {
    fell_back += rec.status == SolveStatus::kInfeasible && rec.fallback;
  }
  CHECK(fell_back >= 1);
  CHECK_THAT(r.reason, Catch::Contains("infeasible: fell back to the previous plan"));
  test::check_invariants(s, o, r);
  // At k = 0 there is no plan to fly: the run ends, reported as infeasible.
  const RunResult first = run_with_wrong_verdicts(s, o, 5, {1, 2});
  CHECK_FALSE(first.reached);
  CHECK_THAT(first.reason, Catch::Contains("infeasible (N = 5)") && Catch::Contains("(k = 0)"));
}
