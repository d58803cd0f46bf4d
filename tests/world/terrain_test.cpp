// Terrain height-field columns and malformed meshes (issue 11).
#include "world/terrain.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "world/collision_check.h"
#include "world/footprint_cover.h"
#include "world/obstacle_boxes.h"

namespace fs = std::filesystem;
using Eigen::AlignedBox3d;
using Eigen::Vector3d;
using namespace uavrhc;

namespace {

double hill_z(double x, double y) {
  return 8.0 * std::exp(-((x - 50) * (x - 50) + (y - 50) * (y - 50)) / 300.0);
}

// A hill sampled on a 3.7 m grid (not aligned with the 5 m columns) over [0, 100]^2.
TriangleMesh hill_mesh() {
  TriangleMesh m;
  constexpr int kN = 28;
  const double step = 100.0 / (kN - 1) * 1.0;  // 3.70 m
  for (int j = 0; j < kN; ++j) {
    for (int i = 0; i < kN; ++i) {
      const double x = i * step;
      const double y = j * step;
      m.vertices.emplace_back(x, y, hill_z(x, y));
    }
  }
  for (int j = 0; j + 1 < kN; ++j) {
    for (int i = 0; i + 1 < kN; ++i) {
      const int a = j * kN + i;
      m.triangles.push_back({a, a + 1, a + kN + 1});
      m.triangles.push_back({a, a + kN + 1, a + kN});
    }
  }
  return m;
}

// Height of the triangulated surface under (x, y), by search over its triangles.
std::optional<double> surface_z(const TriangleMesh& m, double x, double y) {
  for (const auto& t : m.triangles) {
    const Vector3d& a = m.vertices[static_cast<std::size_t>(t[0])];
    const Vector3d& b = m.vertices[static_cast<std::size_t>(t[1])];
    const Vector3d& c = m.vertices[static_cast<std::size_t>(t[2])];
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    const double u = ((x - a.x()) * (c.y() - a.y()) - (y - a.y()) * (c.x() - a.x())) / det;
    const double v = ((y - a.y()) * (b.x() - a.x()) - (x - a.x()) * (b.y() - a.y())) / det;
    if (u >= -1e-12 && v >= -1e-12 && u + v <= 1 + 1e-12) {
      return a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z());
    }
  }
  return std::nullopt;
}

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("uavrhc_terrain_test_" + name);
  fs::create_directories(dir);
  return dir;
}

void write_obj(const TriangleMesh& m, const fs::path& path) {
  std::ofstream out(path);
  out.precision(17);
  for (const auto& v : m.vertices) out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : m.triangles) {
    out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  }
}

}  // namespace

TEST_CASE("terrain columns: none lies below the surface anywhere", "[world][terrain]") {
  const TriangleMesh hill = hill_mesh();
  TerrainColumnSettings ts;
  ts.cell_m = 5.0;
  ts.bottom_z = -1.0;
  ts.min_top_z = 0.0;
  ts.merge_tolerance_m = GENERATE(0.0, 1.0);
  const AlignedBox3d region(Vector3d(0, 0, 0), Vector3d(100, 100, 30));
  const std::vector<AlignedBox3d> columns = terrain_columns({&hill}, region, ts);
  INFO("merge tolerance " << ts.merge_tolerance_m << ": " << columns.size() << " columns");
  REQUIRE(columns.size() > 10);
  CHECK(columns.size() <= 400);
  for (const auto& c : columns) CHECK(c.min().z() == -1.0);
  // Dense points on every triangle (its corners, edges and inside): each under a column top.
  long points = 0;
  for (const auto& t : hill.triangles) {
    const Vector3d& a = hill.vertices[static_cast<std::size_t>(t[0])];
    const Vector3d& b = hill.vertices[static_cast<std::size_t>(t[1])];
    const Vector3d& c = hill.vertices[static_cast<std::size_t>(t[2])];
    constexpr int kSub = 10;
    for (int i = 0; i <= kSub; ++i) {
      for (int j = 0; i + j <= kSub; ++j) {
        const Vector3d p = a + (b - a) * i / kSub + (c - a) * j / kSub;
        if (p.z() <= ts.min_top_z) continue;
        bool under = false;
        for (const auto& col : columns) {
          if (p.x() >= col.min().x() && p.x() <= col.max().x() && p.y() >= col.min().y() &&
              p.y() <= col.max().y() && p.z() <= col.max().z() + 1e-12) {
            under = true;
            break;
          }
        }
        ++points;
        INFO("terrain point " << p.transpose());
        REQUIRE(under);
      }
    }
  }
  CHECK(points > 50000);
  // Merged tops exceed the cells' own maximum by at most the tolerance: the peak column is at
  // most 8 m + tolerance high, and at least the summit's height.
  double highest = 0;
  for (const auto& c : columns) highest = std::max(highest, c.max().z());
  CHECK(highest >= hill_z(50, 50) - 0.2);
  CHECK(highest <= 8.0 + 1e-9);
}

TEST_CASE("a plan over a terrain hill never goes under it", "[world][terrain]") {
  const TriangleMesh hill = hill_mesh();
  const fs::path dir = temp_dir("hill");
  write_obj(hill, dir / "hill.obj");
  std::ofstream(dir / "hill.json") << R"({
    "name": "hill",
    "map": {"min": [0, 0, 0], "max": [100, 100, 20]},
    "buildings": [{"mesh": "hill.obj", "name": "ground", "terrain": true}],
    "obstacles": {"terrain_cell_m": 5},
    "start": {"position": [5, 50, 3]},
    "goal": {"position": [95, 50, 3]},
    "planner": {"time_limit_s": 60}
  })";
  const Scene scene = load_scene(dir / "hill.json");
  REQUIRE(scene.world.buildings.size() == 1);
  REQUIRE(scene.world.buildings[0].terrain);
  const ObstacleSet obstacles = extract_obstacles(scene);
  REQUIRE(obstacles.terrain_boxes > 5);
  CHECK(obstacles.terrain_boxes == static_cast<int>(obstacles.boxes.size()));
  REQUIRE_NOTHROW(validate_query(scene, obstacles));
  RunOptions options;
  const RunResult run = run_strategy({"full"}, scene, obstacles, options);
  REQUIRE(run.reached);
  const CollisionChecker checker(scene.world.buildings);
  VerificationOptions vo;
  vo.radius = scene.mission.vehicle.radius;
  CHECK(checker.verify(run.trajectory, vo).collision_free);
  // Every sample above the triangulated surface by more than the vehicle's radius; the samples
  // near the summit had to climb.
  double highest = 0;
  for (const auto& s : run.trajectory.samples) {
    const std::optional<double> ground = surface_z(hill, s.position.x(), s.position.y());
    REQUIRE(ground.has_value());
    INFO("sample " << s.position.transpose() << ", ground " << *ground);
    CHECK(s.position.z() > *ground + scene.mission.vehicle.radius);
    highest = std::max(highest, s.position.z());
  }
  CHECK(highest > 4.0);
}

TEST_CASE("malformed meshes load, with their defects counted", "[world][mesh]") {
  const fs::path dir = temp_dir("malformed");
  const fs::path mesh = fs::path(UAVRHC_SCENES_DIR) / "meshes" / "malformed.obj";
  REQUIRE(fs::exists(mesh));
  std::ofstream(dir / "malformed.json")
      << "{\"map\": {\"min\": [-10, -10, -10], \"max\": [100, 20, 20]},"
      << " \"buildings\": [{\"mesh\": \"" << mesh.generic_string() << "\"}],"
      << " \"obstacles\": {\"cover\": \"footprint\"},"
      << " \"start\": {\"position\": [-5, 15, 5]}, \"goal\": {\"position\": [95, 15, 5]}}";
  const Scene scene = load_scene(dir / "malformed.json");
  REQUIRE(scene.world.buildings.size() == 5);
  CHECK(scene.world.import_stats.degenerate_triangles == 1);
  const ObstacleSet set = extract_obstacles(scene);
  CHECK(set.defects.boundary_edges == 4);
  CHECK(set.defects.duplicate_vertices == 1);
  CHECK(set.defects.nonmanifold_edges == 1);
  CHECK(set.defects.inconsistent_edges == 3);
  CHECK(set.solids_open == 1);
  CHECK(set.solids_parity == 1);
  CHECK(set.solids_winding == 3);
  // Every building is covered: each vertex in one of its boxes.
  for (std::size_t i = 0; i < scene.world.buildings.size(); ++i) {
    const Building& b = scene.world.buildings[i];
    const FootprintCover cover = footprint_cover(b.mesh, 1.0);
    INFO("building " << b.name);
    REQUIRE_FALSE(cover.boxes.empty());
    for (const auto& v : b.mesh.vertices) {
      bool in = false;
      for (const auto& box : cover.boxes) in = in || (box.exteriorDistance(v) <= 1e-9);
      CHECK(in);
    }
  }
  // The open box (no bottom) is read as the volume under its roof down to its base.
  CHECK(inside_solid(scene.world.buildings[0].mesh, SolidRule::kUnderSurface, Vector3d(3, 2.5, 2)));
}

TEST_CASE("obstacles fields: defaults and errors", "[world][scene]") {
  const std::string base =
      R"({"map": {"min": [0, 0, 0], "max": [10, 10, 10]}, "start": {"position": [1, 1, 1]},
          "goal": {"position": [9, 9, 9]})";
  const Scene d = parse_scene(base + "}", "s.json");
  CHECK(d.world.obstacles.cover == CoverMode::kBbox);
  CHECK(d.world.obstacles.max_error_m == 1.0);
  CHECK(d.world.obstacles.terrain_cell_m == 5.0);
  const Scene f = parse_scene(
      base + R"(, "obstacles": {"cover": "footprint", "max_error_m": 0.5, "terrain_cell_m": 2}})",
      "s.json");
  CHECK(f.world.obstacles.cover == CoverMode::kFootprint);
  CHECK(f.world.obstacles.max_error_m == 0.5);
  CHECK(f.world.obstacles.terrain_cell_m == 2.0);
  REQUIRE_THROWS_WITH(parse_scene(base + R"(, "obstacles": {"cover": "hull"}})", "s.json"),
                      Catch::Matchers::Contains("s.json: /obstacles/cover: expected one of "
                                                "\"bbox\", \"footprint\""));
  REQUIRE_THROWS_WITH(parse_scene(base + R"(, "obstacles": {"max_error_m": 0.01}})", "s.json"),
                      Catch::Matchers::Contains("/obstacles/max_error_m: expected a number in "
                                                "[0.1, 100]"));
  REQUIRE_THROWS_WITH(parse_scene(base + R"(, "obstacles": {"terrain_cell_m": 0}})", "s.json"),
                      Catch::Matchers::Contains("/obstacles/terrain_cell_m"));
  REQUIRE_THROWS_WITH(
      parse_scene(base + R"(, "buildings": [{"mesh": "x.obj", "terrain": 1}]})", "s.json"),
      Catch::Matchers::Contains("/buildings/0/terrain: expected true or false"));
}
