// The `auto` preset's choices (issue 30): what the planner sets for itself where a scene leaves
// a setting out, reported with its reason, never overriding what the scene sets; and the
// `paper` preset, which keeps the paper's values one word away.
#include "planner/internal/defaults.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <variant>

#include "planner/internal/adaptive.h"
#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "test_support.h"

using namespace uavrhc;
namespace fs = std::filesystem;

namespace {

const ChosenValue* find_chosen(const std::vector<ChosenValue>& chosen, const std::string& field) {
  for (const ChosenValue& c : chosen) {
    if (c.field == field) return &c;
  }
  return nullptr;
}

double number(const ChosenValue& c) {
  if (const auto* i = std::get_if<int>(&c.value)) return *i;
  return std::get<double>(c.value);
}

// Whether the segment a-b meets the open box (slab test, written here apart from the planner's
// sight rule, which is stricter: it asks for both ends outside one face).
bool segment_meets(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::AlignedBox3d& box) {
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double d = b[i] - a[i];
    if (std::abs(d) < 1e-15) {
      if (a[i] <= box.min()[i] || a[i] >= box.max()[i]) return false;
      continue;
    }
    double u = (box.min()[i] - a[i]) / d, v = (box.max()[i] - a[i]) / d;
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u);
    t1 = std::min(t1, v);
    if (t0 >= t1) return false;
  }
  return true;
}

// An 80 m street walled by two blocks, with a third block across it: a scene as a new user
// writes it (no planner settings), as JSON, so that the reader's choices apply too.
std::string street_scene(const std::string& extra_planner = "") {
  return R"({
    "map": {"min": [0, 0, 0], "max": [100, 40, 10]},
    "buildings": [
      {"name": "south", "box": {"min": [10, 0, 0], "max": [90, 12, 30]}},
      {"name": "north", "box": {"min": [10, 28, 0], "max": [90, 40, 30]}},
      {"name": "across", "box": {"min": [45, 12, 0], "max": [55, 24, 30]}}
    ],
    "start": {"position": [3, 20, 5]},
    "goal": {"position": [97, 20, 5]})" +
         (extra_planner.empty() ? std::string() : ",\n    \"planner\": {" + extra_planner + "}") +
         "\n  }";
}

}  // namespace

TEST_CASE("the auto horizon floor lets a plan that ends at rest reach full speed",
          "[planner][defaults]") {
  Scene s = test::open_scene({0, 0, 0}, {100, 100, 10}, {1, 1, 1}, {90, 90, 1});
  // 2 ceil(v_max / (a_max dt)) + 1: accelerate, one step at v_max, brake.
  for (const auto& [v, a, dt, expected] :
       {std::tuple{10.0, 5.0, 1.0, 5}, std::tuple{10.0, 5.0, 0.5, 9}, std::tuple{3.0, 5.0, 1.0, 3},
        std::tuple{10.0, 2.0, 1.0, 11}}) {
    s.mission.vehicle.v_max = v;
    s.mission.vehicle.a_max = a;
    s.planner.dt = dt;
    CAPTURE(v, a, dt);
    CHECK(auto_horizon_floor(s) == expected);
  }
}

TEST_CASE("the budget rule grows the horizon inside its budget and shrinks it near it",
          "[planner][defaults]") {
  Scene s = test::open_scene({0, 0, 0}, {100, 100, 10}, {1, 1, 1}, {90, 90, 1});
  s.planner.time_limit_s = 0.4;
  const BudgetRule rule = budget_rule(s, {5, 12});
  // The budget in binaries: kBinariesPerSecond per second of the time limit.
  CHECK(rule.shrink_above == static_cast<int>(kBinariesPerSecond * 0.4));
  CHECK(rule.grow_below == rule.shrink_above / 2);
  SolveRecord r;
  r.status = SolveStatus::kOptimal;
  r.binaries = rule.grow_below;
  CHECK(rule.next(8, r) == 9);  // well inside: one step further
  r.binaries = rule.grow_below + 1;
  CHECK(rule.next(8, r) == 8);  // in between: kept
  r.binaries = rule.shrink_above + 1;
  CHECK(rule.next(8, r) == 7);  // past it: one step shorter
  r.binaries = 0;
  r.status = SolveStatus::kFeasibleTimeLimit;
  CHECK(rule.next(8, r) == 7);  // stopped by its limit, however small
  r.status = SolveStatus::kNoSolutionTimeLimit;
  CHECK(rule.next(5, r) == 5);  // never below the floor
  r.status = SolveStatus::kOptimal;
  CHECK(rule.next(12, r) == 12);  // nor above the ceiling
}

TEST_CASE("auto: each value the scene leaves out is chosen and reported, a value it sets kept",
          "[planner][defaults]") {
  const Scene scene = parse_scene(street_scene(), "street.json");
  CHECK(scene.planner.preset == Preset::kAuto);
  CHECK(scene.chosen.empty());  // box buildings: their own cover, nothing chosen
  const ObstacleSet obstacles = extract_obstacles(scene);
  const RunResult r = run_strategy({"adaptive"}, scene, obstacles);
  CHECK(r.reached);
  // The straight line from start to goal crosses the block across the street (checked here by
  // a slab test of its own), so the terminal cost is the cost-to-go.
  bool blocked = false;
  for (const ObstacleBox& b : obstacles.boxes) {
    blocked |= segment_meets(scene.mission.start.position, scene.mission.goal.position,
                             b.inflated.local());
  }
  REQUIRE(blocked);
  const ChosenValue* terminal = find_chosen(r.chosen, "/planner/terminal_cost");
  REQUIRE(terminal != nullptr);
  CHECK(std::get<std::string>(terminal->value) == "cost_to_go");
  CHECK(r.settings.terminal_cost == TerminalCost::kCostToGo);
  const ChosenValue* limit = find_chosen(r.chosen, "/planner/time_limit_s");
  REQUIRE(limit != nullptr);
  CHECK(number(*limit) == Approx(kTimeLimitPerStep * scene.planner.dt));
  CHECK(!limit->reason.empty());
  const ChosenValue* floor = find_chosen(r.chosen, "/planner/adaptive/n_min");
  REQUIRE(floor != nullptr);
  CHECK(number(*floor) == 5);  // 2 ceil(10 / (5 * 1)) + 1
  // The horizons flown lie within the floor and N_0, and start at the floor.
  REQUIRE(!r.solves.empty());
  CHECK(r.solves.front().horizon == 5);
  for (const SolveRecord& rec : r.solves) {
    CHECK(rec.horizon >= 5);
    CHECK(rec.horizon <= *r.n0);
  }
  // No pre-flight search with the goal out of sight: M* is not needed by the budget rule.
  CHECK(!r.m_star.has_value());

  // The same scene with the time limit and the terminal cost set: kept, not chosen.
  const Scene set =
      parse_scene(street_scene(R"("time_limit_s": 0.7, "terminal_cost": "goal")"), "street.json");
  const RunResult k = run_strategy({"fixed", 6}, set, obstacles);
  CHECK(find_chosen(k.chosen, "/planner/time_limit_s") == nullptr);
  CHECK(find_chosen(k.chosen, "/planner/terminal_cost") == nullptr);
  CHECK(k.settings.time_limit_s == 0.7);
  CHECK(k.settings.terminal_cost == TerminalCost::kGoal);
  // A fixed N chooses no horizon bounds.
  CHECK(find_chosen(k.chosen, "/planner/adaptive/n_min") == nullptr);
}

TEST_CASE("auto: the goal in sight keeps the paper's terminal cost", "[planner][defaults]") {
  // The block across the street moved out of the way: the straight line is clear.
  std::string text = street_scene();
  const std::string across = R"("min": [45, 12, 0], "max": [55, 24, 30])";
  text.replace(text.find(across), across.size(), R"("min": [45, 28, 0], "max": [55, 30, 30])");
  const Scene scene = parse_scene(text, "street.json");
  const ObstacleSet obstacles = extract_obstacles(scene);
  for (const ObstacleBox& b : obstacles.boxes) {
    REQUIRE_FALSE(segment_meets(scene.mission.start.position, scene.mission.goal.position,
                                b.inflated.local()));
  }
  const RunResult r = run_strategy({"realtime"}, scene, obstacles);
  CHECK(r.reached);
  const ChosenValue* terminal = find_chosen(r.chosen, "/planner/terminal_cost");
  REQUIRE(terminal != nullptr);
  CHECK(std::get<std::string>(terminal->value) == "goal");
  // In sight, the M* search runs (within 1.5 dt less the graph's build) and proves M*.
  const ChosenValue* preflight = find_chosen(r.chosen, "/planner/preflight_time_limit_s");
  REQUIRE(preflight != nullptr);
  CHECK(number(*preflight) > 0.0);
  CHECK(number(*preflight) <= kPreflightSteps * scene.planner.dt);
  CHECK(r.m_star_source == "search");
}

TEST_CASE("auto: mesh buildings get footprint covers turned to their walls",
          "[planner][defaults]") {
  const fs::path scenes = UAVRHC_SCENES_DIR;
  const std::string mesh = (scenes / "meshes/paper_scene_one.obj").string();
  const std::string text = R"({"map": {"min": [30, -60, 0], "max": [105, 60, 40]},
    "buildings": [{"mesh": ")" +
                           mesh + R"("}],
    "start": {"position": [65, -60, 0]}, "goal": {"position": [98, 50, 10]}})";
  const Scene scene = parse_scene(text, scenes / "x.json");
  CHECK(scene.world.obstacles.cover == CoverMode::kFootprint);
  CHECK(scene.world.obstacles.orientation == BoxOrientation::kWalls);
  REQUIRE(scene.chosen.size() == 2);
  CHECK(scene.chosen[0].field == "/obstacles/cover");
  CHECK(scene.chosen[1].field == "/obstacles/orientation");
  // The scene with `field` added at its top level.
  const auto with = [&](const std::string& field) {
    std::string more = text;
    more.insert(more.rfind('}'), ", " + field);
    return parse_scene(more, scenes / "x.json");
  };
  // Set in the file: kept, not chosen; the paper preset chooses no cover either.
  const Scene given = with(R"("obstacles": {"cover": "bbox"})");
  CHECK(given.world.obstacles.cover == CoverMode::kBbox);
  CHECK(given.world.obstacles.orientation == BoxOrientation::kWalls);
  REQUIRE(given.chosen.size() == 1);
  CHECK(given.chosen[0].field == "/obstacles/orientation");
  const Scene p = with(R"("planner": {"preset": "paper"})");
  CHECK(p.world.obstacles.cover == CoverMode::kBbox);
  CHECK(p.world.obstacles.orientation == BoxOrientation::kAxes);
  CHECK(p.chosen.empty());
}

TEST_CASE("the paper preset is the paper's values: Table 2 as with them written out",
          "[planner][defaults]") {
  // PAPER.md: the terminal cost c ||x_N - x_f||_1, Algorithm 2's rule with N clamped to
  // [1, N_0]; this project's caps of 30 s per solve and 10 s for the M* search, and constraint
  // generation's v_max dt.
  const Scene paper = load_scene(fs::path(UAVRHC_SCENES_DIR) / "paper_scene_one.json");
  REQUIRE(paper.planner.preset == Preset::kPaper);
  const ObstacleSet o = extract_obstacles(paper);
  Scene written = paper;
  written.planner.preset = Preset::kAuto;
  written.planner.terminal_cost = TerminalCost::kGoal;
  written.planner.horizon_rule = HorizonRule::kPaper;
  written.planner.time_limit_s = 30.0;
  written.planner.preflight_time_limit_s = 10.0;
  written.planner.generation_margin_m = paper.mission.vehicle.v_max * paper.planner.dt;
  written.planner.adaptive.n_min = 1;
  written.planner.adaptive.n_max = 0;
  int rows = 0;
  for (const StrategySpec& spec : {StrategySpec{"fixed", 5}, StrategySpec{"fixed", 10},
                                   StrategySpec{"adaptive"}, StrategySpec{"full"}}) {
    const RunResult a = run_strategy(spec, paper, o);
    const RunResult b = run_strategy(spec, written, o);
    CAPTURE(spec.name, spec.horizon);
    for (const ChosenValue& c : a.chosen) CHECK(c.reason.rfind("preset \"paper\"", 0) == 0);
    CHECK(b.chosen.empty());
    REQUIRE(a.arrival_step == b.arrival_step);
    CHECK(a.cost == Approx(b.cost).epsilon(1e-9));
    CHECK(a.solves_count() == b.solves_count());
    REQUIRE(a.trajectory.samples.size() == b.trajectory.samples.size());
    for (std::size_t k = 0; k < a.trajectory.samples.size(); ++k) {
      CHECK((a.trajectory.samples[k].position - b.trajectory.samples[k].position).norm() < 1e-9);
    }
    ++rows;
  }
  CHECK(rows == 4);
}
