// City scale at street level (issue 10): the whole real tiles (scenes/cities/*_street.json, the
// ceiling below most roofs, cost_to_go) and seeded street-grid cities, flown with fixed N = 8 and
// adaptive; every flight must reach and be collision free against the real triangles.
#include <catch2/catch.hpp>
#include <filesystem>
#include <iostream>
#include <string>

#include "planner/city_generator.h"
#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "skip.h"
#include "world/collision_check.h"
#include "world/obstacle_boxes.h"

using namespace uavrhc;
namespace fs = std::filesystem;

namespace {

const fs::path kScenesDir = UAVRHC_SCENES_DIR;
const fs::path kCitiesData = fs::path(UAVRHC_SHARED_DATA_DIR) / "cities";

// Per-solve limits well above the solves' measured times (bench: in-flight max <= 1 s), so the
// flights do not depend on the machine's load.
constexpr double kTestTimeLimit = 5.0;

void fly_and_verify(const std::string& name, Scene scene) {
  scene.planner.time_limit_s = kTestTimeLimit;
  scene.planner.preflight_time_limit_s = kTestTimeLimit;
  const ObstacleSet obstacles = extract_obstacles(scene);
  const CollisionChecker checker(scene.world.buildings);
  VerificationOptions vo;
  vo.radius = scene.mission.vehicle.radius;
  int flights = 0;
  for (const bool adaptive : {false, true}) {
    const RunResult r = run_strategy({adaptive ? "adaptive" : "fixed", 8}, scene, obstacles);
    const VerificationReport v = checker.verify(r.trajectory, vo);
    const std::string label = name + (adaptive ? ", adaptive" : ", fixed N = 8");
    std::cout << "  [" << label << "] reached " << r.reached
              << ", M = " << (r.arrival_step ? std::to_string(*r.arrival_step) : "-") << ", "
              << r.solves_count() << " solves, in-flight max " << r.inflight_max_s()
              << " s, m_star_source '" << r.m_star_source << "', " << r.reason << "\n"
              << std::flush;
    INFO(label << ": " << r.reason);
    CHECK(r.reached);
    CHECK(v.collision_free);
    for (const SolveRecord& s : r.solves) {
      if (!s.preflight) CHECK(s.status != SolveStatus::kInfeasible);
    }
    CHECK(r.trajectory.samples.size() > 10);
    ++flights;
  }
  CHECK(flights == 2);
}

void tile(const std::string& file) {
  if (!fs::is_directory(kCitiesData)) {
    uavrhc::test::skip(file + ": city data not found at " + kCitiesData.string());
    return;
  }
  const Scene scene = load_scene(kScenesDir / "cities" / file);
  REQUIRE(scene.planner.terminal_cost == TerminalCost::kCostToGo);
  fly_and_verify(file, scene);
}

}  // namespace

TEST_CASE("street level: the whole Delft tile", "[regression][street][city]") {
  tile("delft_street.json");
}
TEST_CASE("street level: the whole Fuerth tile", "[regression][street][city]") {
  tile("fuerth_street.json");
}
TEST_CASE("street level: the whole Den Haag tile", "[regression][street][city]") {
  tile("denhaag_street.json");
}
TEST_CASE("street level: generated street-grid cities", "[regression][street]") {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    StreetCityOptions o;
    o.seed = seed;
    fly_and_verify(generate_street_city(o).world.name, generate_street_city(o));
  }
}
