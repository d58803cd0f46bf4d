// City scale at street level (issues 10 and 30): the whole real tiles (scenes/cities/*_street.json:
// map, buildings, start and goal, the ceiling below most roofs, nothing else) and seeded
// street-grid cities, flown with every planner setting at its default (the `auto` preset) by
// fixed N = 8, adaptive, fuel and realtime; every flight must reach and be collision free
// against the real triangles. The per-solve limit is the default 0.4 dt: a flight under a
// loaded machine may stop more solves at their limit, and must reach all the same.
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

void fly_and_verify(const std::string& name, const Scene& scene) {
  const ObstacleSet obstacles = extract_obstacles(scene);
  const CollisionChecker checker(scene.world.buildings);
  VerificationOptions vo;
  vo.radius = scene.mission.vehicle.radius;
  int flights = 0;
  for (const StrategySpec& spec : {StrategySpec{"fixed", 8}, StrategySpec{"adaptive"},
                                   StrategySpec{"fuel"}, StrategySpec{"realtime"}}) {
    const RunResult r = run_strategy(spec, scene, obstacles);
    const VerificationReport v = checker.verify(r.trajectory, vo);
    const std::string label = name + ", " + spec.name;
    std::cout << "  [" << label << "] reached " << r.reached
              << ", M = " << (r.arrival_step ? std::to_string(*r.arrival_step) : "-") << ", "
              << r.solves_count() << " solves, in-flight max " << r.inflight_max_s()
              << " s, m_star_source '" << r.m_star_source << "', " << r.reason << "\n"
              << std::flush;
    INFO(label << ": " << r.reason);
    CHECK(r.reached);
    CHECK(v.collision_free);
    // The goal is out of sight across a city: the planner chose the cost-to-go itself.
    CHECK(r.settings.terminal_cost == TerminalCost::kCostToGo);
    for (const SolveRecord& s : r.solves) {
      if (!s.preflight) CHECK(s.status != SolveStatus::kInfeasible);
    }
    CHECK(r.trajectory.samples.size() > 10);
    ++flights;
  }
  CHECK(flights == 4);
}

void tile(const std::string& file) {
  if (!fs::is_directory(kCitiesData)) {
    uavrhc::test::skip(file + ": city data not found at " + kCitiesData.string());
    return;
  }
  const Scene scene = load_scene(kScenesDir / "cities" / file);
  // A minimal scene: every planner setting left to the defaults.
  REQUIRE(scene.planner.preset == Preset::kAuto);
  REQUIRE_FALSE(scene.planner.time_limit_s.has_value());
  REQUIRE_FALSE(scene.planner.terminal_cost.has_value());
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
