#include "planner/scene.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "world/error.h"
#include "world/file_io.h"

namespace fs = std::filesystem;
using uavrhc::Error;
using uavrhc::parse_scene;

namespace {

const char* kValid = R"({
  "name": "t",
  "map": {"min": [0, 0, 0], "max": [100, 100, 50]},
  "buildings": [{"name": "tower", "box": {"min": [40, 40, 0], "max": [60, 60, 30]}}],
  "vehicle": {"radius": 0.5, "v_max": 10, "a_max": 5, "limit_norm": "inf"},
  "start": {"position": [5, 5, 0], "velocity": [0, 0, 0]},
  "goal": {"position": [95, 95, 10]},
  "planner": {"dt": 1, "weights": {"a": 1, "b": 0.01, "c": 1}}
})";

// kValid with one substitution, to provoke one error at a time.
std::string with(const std::string& from, const std::string& to) {
  std::string text = kValid;
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("a valid scene parses with its defaults", "[world][scene]") {
  const uavrhc::Scene scene = parse_scene(kValid, "scenes/x.json");
  CHECK(scene.world.name == "t");
  CHECK(scene.world.map.min() == Eigen::Vector3d(0, 0, 0));
  CHECK(scene.world.map.max() == Eigen::Vector3d(100, 100, 50));
  REQUIRE(scene.world.buildings.size() == 1);
  CHECK(scene.world.buildings[0].name == "tower");
  CHECK(scene.world.buildings[0].mesh.triangles.size() == 12);
  CHECK(scene.world.buildings[0].mesh.bounds().max() == Eigen::Vector3d(60, 60, 30));
  CHECK(scene.mission.goal.velocity == Eigen::Vector3d::Zero());
  CHECK(scene.mission.vehicle.limit_norm == uavrhc::LimitNorm::kInf);
  // Defaults documented in the README.
  CHECK(scene.planner.avoidance == uavrhc::Avoidance::kSegments);
  CHECK(scene.planner.formulation == uavrhc::Formulation::kOptimised);
  CHECK(scene.planner.max_steps == 200);
  CHECK(scene.planner.goal_tol_position == 0.01);
  CHECK(scene.planner.adaptive.w_dis == 0.6);
  CHECK(!scene.planner.adaptive.n_ref.has_value());
  CHECK(scene.planner.preset == uavrhc::Preset::kAuto);
  CHECK_FALSE(scene.planner.adaptive.n_min.has_value());  // the preset chooses (defaults.h)
  CHECK(scene.world.obstacles.boxes_per_building == 1);
}

TEST_CASE("the shipped paper scenes load", "[world][scene]") {
  for (const char* name : {"paper_scene_one.json", "paper_scene_two.json"}) {
    const uavrhc::Scene scene = uavrhc::load_scene(fs::path(UAVRHC_SCENES_DIR) / name);
    INFO(name);
    CHECK(scene.world.buildings.size() == (std::string(name) == "paper_scene_one.json" ? 6u : 11u));
  }
}

TEST_CASE("scene errors name the file, the JSON pointer and what was expected",
          "[world][scene][errors]") {
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("v_max": 10)", R"("v_max": "ten")"), "scenes/x.json"),
      R"(scenes/x.json: /vehicle/v_max: expected a number in [0.01, 1000], got "ten")");
  REQUIRE_THROWS_WITH(parse_scene(with(R"("v_max": 10)", R"("v_max": -1)"), "scenes/x.json"),
                      "scenes/x.json: /vehicle/v_max: expected a number in [0.01, 1000], got -1");
  REQUIRE_THROWS_WITH(parse_scene(with(R"("radius")", R"("radius_m")"), "s.json"),
                      Catch::StartsWith("s.json: /vehicle/radius_m: unknown field"));
  REQUIRE_THROWS_WITH(parse_scene(with(R"("name": "t",)", R"("nmae": "t",)"), "s.json"),
                      Catch::StartsWith("s.json: /nmae: unknown field"));
  REQUIRE_THROWS_WITH(parse_scene(with(R"("dt": 1)", R"("dt": 0)"), "s.json"),
                      "s.json: /planner/dt: expected a number in [0.001, 100], got 0");
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("limit_norm": "inf")", R"("limit_norm": "two")"), "s.json"),
      R"(s.json: /vehicle/limit_norm: expected one of "inf", "poly", got "two")");
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("position": [5, 5, 0])", R"("position": [5, 5])"), "s.json"),
      "s.json: /start/position: expected an array of 3 numbers [x, y, z], got [5,5]");
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("start": {"position": [5, 5, 0], "velocity": [0, 0, 0]},)", ""),
                  "s.json"),
      "s.json: /start: missing (this field is required)");
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("max": [100, 100, 50])", R"("max": [100, 100, -5])"), "s.json"),
      Catch::StartsWith("s.json: /map: expected max > min on every axis"));
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("box": {"min": [40, 40, 0], "max": [60, 60, 30]})",
                       R"("box": {"min": [40, 40, 0], "max": [60, 60, 30]}, "mesh": "a.obj")"),
                  "s.json"),
      Catch::StartsWith("s.json: /buildings/0: expected exactly one of"));
  REQUIRE_THROWS_WITH(parse_scene(with(R"("a": 1,)", R"("a": "1",)"), "s.json"),
                      R"(s.json: /planner/weights/a: expected a number in [0, 1e+06], got "1")");
  REQUIRE_THROWS_WITH(parse_scene("{\"map\": ", "s.json"),
                      Catch::StartsWith("s.json: not valid JSON"));
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("dt": 1)", R"("dt": 1, "adaptive": {"w_dis": 0.5})"), "s.json"),
      "s.json: /planner/adaptive: expected w_dis + w_obs = 1, got 0.5 + 0.4 = 0.9");
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("dt": 1)", R"("dt": 1, "adaptive": {"n_min": 0})"), "s.json"),
      Catch::StartsWith("s.json: /planner/adaptive/n_min: expected an integer in [1, 1000]"));
  CHECK(parse_scene(with(R"("dt": 1)", R"("dt": 1, "adaptive": {"n_min": 5})"), "s.json")
            .planner.adaptive.n_min == 5);
  REQUIRE_THROWS_WITH(uavrhc::load_scene("no/such/scene.json"),
                      "no/such/scene.json: scene file not found");
}

TEST_CASE("a missing mesh names the path it tried", "[world][scene][errors]") {
  const fs::path dir = fs::temp_directory_path() / "uavrhc_scene_test";
  fs::create_directories(dir);
  const std::string text =
      with(R"({"name": "tower", "box": {"min": [40, 40, 0], "max": [60, 60, 30]}})",
           R"({"mesh": "meshes/missing.obj"})");
  const fs::path file = dir / "x.json";
  uavrhc::write_file_atomically(file, text);
  REQUIRE_THROWS_WITH(uavrhc::load_scene(file),
                      Catch::Contains("/buildings/0/mesh") &&
                          Catch::Contains((dir / "meshes/missing.obj").string()));
  fs::remove_all(dir);
}

TEST_CASE("a malformed regular expression is a scene error", "[world][scene][errors]") {
  const std::string text =
      with(R"({"name": "tower", "box": {"min": [40, 40, 0], "max": [60, 60, 30]}})",
           R"({"mesh": "m.obj", "include": "(unclosed"})");
  REQUIRE_THROWS_WITH(
      parse_scene(text, "s.json"),
      Catch::StartsWith("s.json: /buildings/0/include: expected a regular expression"));
}

TEST_CASE("issue 10 fields: terminal cost, rest, pre-flight limit, cost-to-go, n_max",
          "[world][scene]") {
  const uavrhc::Scene d = parse_scene(kValid, "scenes/x.json");
  CHECK_FALSE(d.planner.terminal_cost.has_value());  // the preset chooses
  CHECK(d.planner.terminal_rest);
  CHECK_FALSE(d.planner.preflight_time_limit_s.has_value());
  CHECK(d.planner.cost_to_go.metric == uavrhc::CostToGoSettings::Metric::kInfL1);  // README
  CHECK(d.planner.cost_to_go.cell_m == 0.0);
  CHECK(d.planner.cost_to_go.candidates == 12);
  CHECK_FALSE(d.planner.adaptive.n_max.has_value());
  const uavrhc::Scene s = parse_scene(
      with(R"("dt": 1)", R"("dt": 1, "terminal_cost": "cost_to_go", "terminal_rest": false,
           "preflight_time_limit_s": 2.5, "adaptive": {"n_min": 5, "n_max": 12},
           "cost_to_go": {"metric": "limits", "cell_m": 2, "candidates": 20})"),
      "s.json");
  CHECK(s.planner.terminal_cost == uavrhc::TerminalCost::kCostToGo);
  CHECK_FALSE(s.planner.terminal_rest);
  CHECK(s.planner.preflight_time_limit_s == 2.5);
  CHECK(s.planner.adaptive.n_max == 12);
  CHECK(s.planner.cost_to_go.metric == uavrhc::CostToGoSettings::Metric::kLimits);
  CHECK(s.planner.cost_to_go.cell_m == 2.0);
  CHECK(s.planner.cost_to_go.candidates == 20);
  CHECK(parse_scene(with(R"("dt": 1)", R"("dt": 1, "cost_to_go": {"metric": "l1"})"), "s.json")
            .planner.cost_to_go.metric == uavrhc::CostToGoSettings::Metric::kL1);
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("dt": 1)", R"("dt": 1, "terminal_cost": "ctg")"), "s.json"),
      R"(s.json: /planner/terminal_cost: expected one of "goal", "cost_to_go", got "ctg")");
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("dt": 1)", R"("dt": 1, "cost_to_go": {"cell_m": 0.01})"), "s.json"),
      Catch::StartsWith("s.json: /planner/cost_to_go/cell_m: expected 0 (automatic) or a cell"));
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("dt": 1)", R"("dt": 1, "cost_to_go": {"metric": "l2"})"), "s.json"),
      R"(s.json: /planner/cost_to_go/metric: expected one of "l1", "limits", "inf_l1", got "l2")");
  CHECK(parse_scene(with(R"("dt": 1)", R"("dt": 1, "cost_to_go": {"metric": "inf_l1"})"), "s.json")
            .planner.cost_to_go.metric == uavrhc::CostToGoSettings::Metric::kInfL1);
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("dt": 1)", R"("dt": 1, "cost_to_go": {"nodes": 3})"), "s.json"),
      Catch::StartsWith("s.json: /planner/cost_to_go/nodes: unknown field"));
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("dt": 1)", R"("dt": 1, "terminal_rest": "yes")"), "s.json"),
      R"(s.json: /planner/terminal_rest: expected true or false, got "yes")");
}

TEST_CASE("issue 30 fields: the preset and the horizon rule", "[world][scene]") {
  const uavrhc::Scene p = parse_scene(
      with(R"("dt": 1)", R"("dt": 1, "preset": "paper", "horizon_rule": "budget")"), "s.json");
  CHECK(p.planner.preset == uavrhc::Preset::kPaper);
  CHECK(p.planner.horizon_rule == uavrhc::HorizonRule::kBudget);
  REQUIRE_THROWS_WITH(parse_scene(with(R"("dt": 1)", R"("dt": 1, "preset": "city")"), "s.json"),
                      R"(s.json: /planner/preset: expected one of "auto", "paper", got "city")");
  REQUIRE_THROWS_WITH(parse_scene(with(R"("dt": 1)", R"("dt": 1, "horizon_rule": 3)"), "s.json"),
                      R"(s.json: /planner/horizon_rule: expected one of "paper", "budget", got 3)");
}

TEST_CASE("turned boxes and the generation margin: defaults, values, errors", "[world][scene]") {
  const uavrhc::Scene d = parse_scene(kValid, "scenes/x.json");
  CHECK(d.world.obstacles.orientation == uavrhc::BoxOrientation::kAxes);  // README
  CHECK_FALSE(d.planner.generation_margin_m.has_value());                 // v_max dt
  const uavrhc::Scene s =
      parse_scene(with(R"("dt": 1)", R"("dt": 1, "generation_margin_m": 1.5)")
                      .insert(1, R"("obstacles": {"cover": "footprint", "orientation": "walls"},)"),
                  "s.json");
  CHECK(s.world.obstacles.orientation == uavrhc::BoxOrientation::kWalls);
  CHECK(s.planner.generation_margin_m == 1.5);
  REQUIRE_THROWS_WITH(
      parse_scene(std::string(kValid).insert(1, R"("obstacles": {"orientation": "rotated"},)"),
                  "s.json"),
      R"(s.json: /obstacles/orientation: expected one of "axes", "walls", got "rotated")");
  REQUIRE_THROWS_WITH(
      parse_scene(with(R"("dt": 1)", R"("dt": 1, "generation_margin_m": -1)"), "s.json"),
      Catch::StartsWith("s.json: /planner/generation_margin_m: expected a number in [0, 1000]"));
}
