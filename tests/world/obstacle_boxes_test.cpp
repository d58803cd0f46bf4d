#include "world/obstacle_boxes.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "planner/scene.h"
#include "skip.h"
#include "world/error.h"
#include "world/mesh.h"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Eigen::AlignedBox3d;
using Eigen::Vector3d;
using uavrhc::Building;
using uavrhc::ObstacleSettings;
using uavrhc::Scene;
using uavrhc::TriangleMesh;

namespace {

// A union of boxes as one mesh: the boxes' closed surfaces, so the signed volume is the sum of
// the box volumes (the pieces must not overlap).
TriangleMesh union_mesh(const std::vector<AlignedBox3d>& boxes) {
  TriangleMesh m;
  for (const auto& b : boxes) m.append(uavrhc::box_mesh(b));
  return m;
}

double total_volume(const std::vector<AlignedBox3d>& boxes) {
  double v = 0.0;
  for (const auto& b : boxes) v += b.volume();
  return v;
}

bool in_union(const std::vector<AlignedBox3d>& boxes, const Vector3d& p, double tol = 1e-9) {
  for (const auto& b : boxes) {
    if ((p.array() >= b.min().array() - tol).all() && (p.array() <= b.max().array() + tol).all()) {
      return true;
    }
  }
  return false;
}

void require_covers(const TriangleMesh& mesh, const std::vector<AlignedBox3d>& boxes) {
  for (const auto& t : mesh.triangles) {
    for (int i : t) {
      INFO("vertex " << mesh.vertices[static_cast<std::size_t>(i)].transpose());
      REQUIRE(in_union(boxes, mesh.vertices[static_cast<std::size_t>(i)]));
    }
  }
}

const AlignedBox3d box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return AlignedBox3d(Vector3d(x0, y0, z0), Vector3d(x1, y1, z1));
}

Building building(const std::string& name, const AlignedBox3d& b) {
  Building x;
  x.name = name;
  x.mesh = uavrhc::box_mesh(b);
  return x;
}

}  // namespace

TEST_CASE("one box per building by default", "[world][boxes]") {
  const TriangleMesh l = union_mesh({box(0, 0, 0, 10, 4, 6), box(0, 4, 0, 4, 10, 6)});
  const auto boxes = uavrhc::decompose_building(l, ObstacleSettings{});
  REQUIRE(boxes.size() == 1);
  CHECK(boxes[0].isApprox(box(0, 0, 0, 10, 10, 6)));
}

TEST_CASE("an L-shape with two boxes frees its empty corner", "[world][boxes]") {
  const TriangleMesh l = union_mesh({box(0, 0, 0, 10, 4, 6), box(0, 4, 0, 4, 10, 6)});
  ObstacleSettings s;
  s.boxes_per_building = 2;
  const auto boxes = uavrhc::decompose_building(l, s);
  REQUIRE(boxes.size() == 2);
  require_covers(l, boxes);
  // The L's area is 10 * 10 - 6 * 6 = 64 m^2: no excess at all.
  CHECK(total_volume(boxes) == Approx(64.0 * 6.0));
  CHECK_FALSE(in_union(boxes, Vector3d(7, 7, 3)));
}

TEST_CASE("U shapes and courtyards need look-ahead splits", "[world][boxes]") {
  ObstacleSettings s;
  s.excess_tolerance = 0.01;
  SECTION("U: 12 x 10 with a 4 x 6 notch") {
    const TriangleMesh u =
        union_mesh({box(0, 0, 0, 12, 4, 5), box(0, 4, 0, 4, 10, 5), box(8, 4, 0, 12, 10, 5)});
    s.boxes_per_building = 3;
    const auto boxes = uavrhc::decompose_building(u, s);
    require_covers(u, boxes);
    CHECK(boxes.size() == 3);
    CHECK(total_volume(boxes) == Approx((120.0 - 24.0) * 5.0));
    CHECK_FALSE(in_union(boxes, Vector3d(6, 7, 2)));
    SECTION("a loose tolerance stops early") {
      s.excess_tolerance = 0.25;  // the notch is 20 % of the box
      CHECK(uavrhc::decompose_building(u, s).size() == 1);
    }
  }
  SECTION("courtyard: 12 x 12 ring around a 4 x 4 yard") {
    const TriangleMesh ring = union_mesh({box(0, 0, 0, 12, 4, 5), box(0, 8, 0, 12, 12, 5),
                                          box(0, 4, 0, 4, 8, 5), box(8, 4, 0, 12, 8, 5)});
    s.boxes_per_building = 4;
    const auto boxes = uavrhc::decompose_building(ring, s);
    require_covers(ring, boxes);
    CHECK(boxes.size() == 4);
    CHECK(total_volume(boxes) == Approx((144.0 - 16.0) * 5.0));
    CHECK_FALSE(in_union(boxes, Vector3d(6, 6, 2)));
  }
}

TEST_CASE("decomposition is conservative on arbitrary triangles", "[world][boxes]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  TriangleMesh soup;
  for (int i = 0; i < 60; ++i) {
    const Vector3d c(u(rng), u(rng), u(rng) * 0.5);
    for (int k = 0; k < 3; ++k) {
      soup.vertices.push_back(c + Vector3d(u(rng), u(rng), u(rng)) * 0.15);
    }
    soup.triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  }
  ObstacleSettings s;
  s.boxes_per_building = 6;
  s.excess_tolerance = 0.0;
  const auto boxes = uavrhc::decompose_building(soup, s);
  CHECK(boxes.size() > 1);
  CHECK(boxes.size() <= 6);
  CHECK(total_volume(boxes) < soup.bounds().volume());
  require_covers(soup, boxes);
  // Every point of every triangle, not just the vertices.
  std::uniform_real_distribution<double> w(0.0, 1.0);
  for (const auto& t : soup.triangles) {
    for (int k = 0; k < 50; ++k) {
      double a = w(rng);
      double b = w(rng);
      if (a + b > 1.0) {
        a = 1.0 - a;
        b = 1.0 - b;
      }
      const Vector3d p = soup.vertices[static_cast<std::size_t>(t[0])] * (1.0 - a - b) +
                         soup.vertices[static_cast<std::size_t>(t[1])] * a +
                         soup.vertices[static_cast<std::size_t>(t[2])] * b;
      INFO("point " << p.transpose());
      REQUIRE(in_union(boxes, p, 1e-9));
    }
  }
}

TEST_CASE("extract_obstacles clips, drops, extends, removes and inflates", "[world][boxes]") {
  Scene scene;
  scene.world.file = "x.json";
  scene.world.map = box(0, 0, 0, 100, 100, 50);
  scene.mission.vehicle.radius = 0.5;
  scene.mission.vehicle.a_max = 5.0;
  scene.planner.dt = 1.0;
  scene.planner.margin = 0.25;
  scene.planner.avoidance = uavrhc::Avoidance::kSegments;
  scene.world.buildings = {
      building("a", box(10, 10, 0, 20, 20, 30)), building("b", box(150, 10, 0, 160, 20, 30)),
      building("c", box(90, 40, 5, 110, 60, 70)), building("d", box(12, 12, 0.3, 18, 18, 10)),
      building("e", box(40, 40, -5, 50, 50, 20))};
  // 0.5 + 0.25 + 5 * 1^2 / 8
  REQUIRE(uavrhc::planner_inflation(scene) == Approx(1.375));
  const uavrhc::ObstacleSet set = uavrhc::extract_obstacles(scene);
  CHECK(set.inflation == Approx(1.375));
  CHECK(set.dropped_outside_map == 1);
  CHECK(set.removed_contained == 1);
  REQUIRE(set.boxes.size() == 3);
  CHECK(set.boxes[0].building == "a");
  CHECK(set.boxes[0].building_index == 0);
  CHECK(set.boxes[0].raw.local().isApprox(box(10, 10, -1, 20, 20, 30)));
  CHECK(set.boxes[0].inflated.local().isApprox(box(8.625, 8.625, -2.375, 21.375, 21.375, 31.375)));
  CHECK(set.boxes[1].building == "c");
  CHECK(set.boxes[1].raw.local().isApprox(box(90, 40, 5, 100, 60, 50)));  // clipped, not extended
  CHECK(set.boxes[2].building == "e");
  CHECK(set.boxes[2].building_index == 4);
  CHECK(set.boxes[2].raw.local().isApprox(box(40, 40, -1, 50, 50, 20)));
  REQUIRE(set.buildings.size() == 5);
  CHECK(set.buildings[0].triangles == 12);
  CHECK(set.buildings[0].boxes == 1);
  CHECK(set.buildings[1].boxes == 0);
  CHECK(set.buildings[3].boxes == 0);
  CHECK(set.buildings[0].excess_volume == Approx(0.0).margin(1e-9));

  SECTION("samples avoidance does not add the chord term") {
    scene.planner.avoidance = uavrhc::Avoidance::kSamples;
    CHECK(uavrhc::planner_inflation(scene) == Approx(0.75));
  }
  SECTION("validate_query") {
    scene.mission.start.position = Vector3d(5, 5, 5);
    scene.mission.goal.position = Vector3d(70, 70, 10);
    REQUIRE_NOTHROW(uavrhc::validate_query(scene, set));
    scene.mission.start.position = Vector3d(8.625, 15, 5);  // on the inflated face: allowed
    REQUIRE_NOTHROW(uavrhc::validate_query(scene, set));
    scene.planner.time_limit_s = 0.0;  // a solver status, not an input error
    REQUIRE_NOTHROW(uavrhc::validate_query(scene, set));
    scene.mission.start.position = Vector3d(9, 15, 0);
    REQUIRE_THROWS_WITH(uavrhc::validate_query(scene, set),
                        "x.json: /start/position: (9, 15, 0) lies inside building 'a' (inflated "
                        "by 1.375 m); move it or shrink the radius");
    scene.mission.start.position = Vector3d(5, 5, 5);
    scene.mission.goal.position = Vector3d(70, 120, 10);
    REQUIRE_THROWS_WITH(uavrhc::validate_query(scene, set),
                        Contains("x.json: /goal/position: (70, 120, 10) lies outside the map"));
    scene.mission.goal.position = Vector3d(70, 70, 10);
    scene.mission.vehicle.v_max = 0.0;
    REQUIRE_THROWS_WITH(uavrhc::validate_query(scene, set),
                        "x.json: /vehicle/v_max: expected a positive number, got 0");
    scene.mission.vehicle.v_max = 10.0;
    scene.mission.vehicle.a_max = -1.0;
    REQUIRE_THROWS_WITH(uavrhc::validate_query(scene, set), Contains("/vehicle/a_max"));
    scene.mission.vehicle.a_max = 5.0;
    scene.planner.dt = 0.0;
    REQUIRE_THROWS_WITH(uavrhc::validate_query(scene, set), Contains("/planner/dt"));
    scene.planner.dt = 1.0;
    scene.mission.vehicle.radius = -0.1;
    REQUIRE_THROWS_WITH(uavrhc::validate_query(scene, set), Contains("/vehicle/radius"));
  }
}

TEST_CASE("box invariants on every shipped scene", "[world][boxes][scenes]") {
  std::vector<fs::path> files;
  for (const auto& dir : {fs::path(UAVRHC_SCENES_DIR), fs::path(UAVRHC_SCENES_DIR) / "cities"}) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().extension() == ".json") files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  const bool have_cities = fs::exists(fs::path(UAVRHC_SHARED_DATA_DIR) / "cities");
  if (!have_cities) uavrhc::test::note_partial("real city data absent: city scenes not loaded");
  const std::map<std::string, std::size_t> expected_buildings = {
      {"fuerth.json", 111},        {"delft.json", 160},         {"denhaag.json", 844},
      {"gazebo_block.json", 4},    {"fuerth_street.json", 111}, {"delft_street.json", 160},
      {"denhaag_street.json", 844}};
  int checked_cities = 0;
  for (const fs::path& file : files) {
    const bool city = file.parent_path().filename() == "cities";
    if (city && !have_cities) continue;
    INFO(file.string());
    const Scene scene = uavrhc::load_scene(file);
    REQUIRE_FALSE(scene.world.buildings.empty());
    if (city) {
      ++checked_cities;
      // Terrain entries (Den Haag's ground) are not buildings.
      const auto buildings =
          std::count_if(scene.world.buildings.begin(), scene.world.buildings.end(),
                        [](const Building& b) { return !b.terrain; });
      CHECK(static_cast<std::size_t>(buildings) == expected_buildings.at(file.filename().string()));
    }
    for (const Building& b : scene.world.buildings) {
      if (b.terrain) continue;
      INFO(b.name);
      const auto boxes = uavrhc::decompose_building(b.mesh, scene.world.obstacles);
      REQUIRE(static_cast<int>(boxes.size()) <=
              std::max(1, scene.world.obstacles.boxes_per_building));
      require_covers(b.mesh, boxes);
    }
    const uavrhc::ObstacleSet set = uavrhc::extract_obstacles(scene);
    REQUIRE_NOTHROW(uavrhc::validate_query(scene, set));
  }
  if (have_cities) CHECK(checked_cities == 7);
}
