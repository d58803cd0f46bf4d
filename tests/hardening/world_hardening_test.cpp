// Issue 34, the world's items, through the library: every size checked before it is allocated,
// and errors that name the field and the cap. Each case failed (hung, ran out of memory or gave
// a wrong answer) on the code before the fix.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "hardening_support.h"
#include "planner/scene.h"
#include "world/collision_check.h"
#include "world/cover_measure.h"
#include "world/error.h"
#include "world/footprint_cover.h"
#include "world/mesh.h"
#include "world/mesh_import.h"
#include "world/obstacle_boxes.h"
#include "world/trajectory.h"

namespace {

// A scene of one box building; `patch` is merged into it (JSON merge patch).
json box_scene(const json& box_min, const json& box_max, const json& patch = json::object()) {
  json s = {{"map", {{"min", {-10, -10, 0}}, {"max", {170, 170, 30}}}},
            {"buildings",
             json::array({{{"name", "big"}, {"box", {{"min", box_min}, {"max", box_max}}}}})},
            {"start", {{"position", {-5, -5, 5}}}},
            {"goal", {{"position", {165, 165, 5}}}}};
  s.merge_patch(patch);
  return s;
}

uavrhc::Scene parse(const json& scene, const std::string& name) {
  return uavrhc::parse_scene(scene.dump(), scratch() / name);
}

// A box building of 12 triangles (box_mesh: outwards).
uavrhc::Building box_building(const std::string& name, const Eigen::Vector3d& lo,
                              const Eigen::Vector3d& hi) {
  uavrhc::Building b;
  b.name = name;
  b.mesh = uavrhc::box_mesh(Eigen::AlignedBox3d(lo, hi));
  return b;
}

}  // namespace

// ---- item 3: footprint covers that never end ------------------------------------------------

TEST_CASE("a footprint cover that would need columns wider than max_error_m / 2 is bad input",
          "[hardening][cover]") {
  // 150 x 150 x 10 m at 0.1 m: 2 * 10^6 columns of 0.106 m, wider than 0.1 / sqrt(2), where
  // no column may carry anything: it ran past 400 s and 1 GB.
  const json fine = {{"obstacles", {{"cover", "footprint"}, {"max_error_m", 0.1}}}};
  const uavrhc::Scene scene = parse(box_scene({0, 0, 0}, {150, 150, 10}, fine), "fine.json");
  // sqrt(150^2 / 2e6) = 0.10607 m columns at least, so max_error_m >= 0.2122 m.
  CHECK_THROWS_WITH(uavrhc::extract_obstacles(scene),
                    Contains("fine.json: /obstacles/max_error_m: building 'big'") &&
                        Contains("cap of 2e+06 columns") &&
                        Contains("expected a max_error_m of at least 0.213 m"));
  // The same building where the cap allows it is covered by one box, its own.
  const json coarse = {{"obstacles", {{"cover", "footprint"}, {"max_error_m", 0.3}}}};
  const uavrhc::ObstacleSet set =
      uavrhc::extract_obstacles(parse(box_scene({0, 0, 0}, {150, 150, 10}, coarse), "c.json"));
  REQUIRE(set.boxes.size() == 1);
  const Eigen::AlignedBox3d raw = set.boxes[0].raw.local();
  CHECK(raw.min().x() == Approx(0.0).margin(1e-9));
  CHECK(raw.max().x() == Approx(150.0).margin(1e-9));
  CHECK(raw.max().y() == Approx(150.0).margin(1e-9));
  CHECK(raw.max().z() == Approx(10.0).margin(1e-9));
}

TEST_CASE("a building wider than the default cover allows names the max_error_m that fits",
          "[hardening][cover]") {
  // 1,010 m at the default 1 m: past 60 s before (990 m took 4 s at columns of 0.7 m).
  json s = box_scene({0, 0, 0}, {1010, 1010, 10}, {{"obstacles", {{"cover", "footprint"}}}});
  s["map"] = {{"min", {-10, -10, 0}}, {"max", {1030, 1030, 30}}};
  s["goal"] = {{"position", {1025, 1025, 5}}};
  // sqrt(1010^2 / 2e6) / 0.5 = 1.4284 m.
  CHECK_THROWS_WITH(uavrhc::extract_obstacles(parse(s, "wide.json")),
                    Contains("/obstacles/max_error_m") && Contains("1010.0 x 1010.0 m") &&
                        Contains("at least 1.429 m"));
}

// ---- item 4: split "component" in linear memory ---------------------------------------------

TEST_CASE("ten thousand disjoint triangles split by component take linear memory",
          "[hardening][mesh]") {
  // A remap table per component made this 1.2 GB (20,000: 4.7 GB). Imported in a child
  // process, whose peak resident memory the parent reads.
  std::string obj;
  constexpr int kTriangles = 10000;
  for (int i = 0; i < kTriangles; ++i) {
    const std::string x = std::to_string(2 * (i % 100)), y = std::to_string(2 * (i / 100));
    obj += "v " + x + " " + y + " 0\nv " + x + ".5 " + y + " 0\nv " + x + " " + y + ".5 1\n";
  }
  for (int i = 0; i < kTriangles; ++i) {
    obj += "f " + std::to_string(3 * i + 1) + " " + std::to_string(3 * i + 2) + " " +
           std::to_string(3 * i + 3) + "\n";
  }
  const fs::path path = write("disjoint.obj", obj);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    uavrhc::MeshSource src;
    src.path = path;
    src.split = uavrhc::SplitMode::kComponent;
    int status = 3;
    try {
      const auto buildings = uavrhc::import_mesh(src, nullptr);
      status = buildings.size() == kTriangles && buildings.back().mesh.vertices.size() == 3 &&
                       buildings.back().mesh.triangles.size() == 1
                   ? 0
                   : 4;
    } catch (...) {
      status = 5;
    }
    ::_exit(status);
  }
  int raw = 0;
  REQUIRE(::waitpid(child, &raw, 0) == child);
  REQUIRE(WIFEXITED(raw));
  CHECK(WEXITSTATUS(raw) == 0);  // 10,000 buildings of one triangle and three vertices
  struct rusage usage {};
  REQUIRE(::getrusage(RUSAGE_CHILDREN, &usage) == 0);
  const double peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  INFO("peak resident memory of the import: " << peak_mb << " MB");
  CHECK(peak_mb < 300.0);
}

// ---- item 5: terrain on a large valid map ---------------------------------------------------

namespace {

// A +-1e6 m map with one terrain triangle (OBJ) of the given corners.
uavrhc::Scene terrain_scene(const std::string& name, double lo, double hi, double cell = 5.0) {
  const std::string obj = "v " + std::to_string(lo) + " " + std::to_string(lo) + " 2\nv " +
                          std::to_string(hi) + " " + std::to_string(lo) + " 2\nv " +
                          std::to_string(lo) + " " + std::to_string(hi) + " 2\nf 1 2 3\n";
  write(name + ".obj", obj);
  json s = {{"map", {{"min", {-1e6, -1e6, 0}}, {"max", {1e6, 1e6, 50}}}},
            {"buildings", json::array({{{"mesh", name + ".obj"}, {"terrain", true}}})},
            {"start", {{"position", {0, 0, 20}}}},
            {"goal", {{"position", {100, 100, 20}}}},
            {"obstacles", {{"terrain_cell_m", cell}}}};
  return parse(s, name + ".json");
}

}  // namespace

TEST_CASE("terrain over a +-1e6 m map: the height field's size is checked before it is made",
          "[hardening][terrain]") {
  // One triangle across the whole map at 5 m: 1.6e11 cells ("internal error: std::bad_alloc").
  CHECK_THROWS_WITH(uavrhc::extract_obstacles(terrain_scene("huge", -1e6, 1e6)),
                    Contains("huge.json: /obstacles/terrain_cell_m") &&
                        Contains("is 1.6e+11 cells (at most 2.5e+07)"));
  // A small triangle in the same map: the field spans the terrain only; its columns are the
  // triangle's 5 m cells (x and y from 10 to 30), 2 m high, from the floor's extension (1 m
  // below it) up.
  const uavrhc::ObstacleSet set = uavrhc::extract_obstacles(terrain_scene("small", 11, 29));
  REQUIRE(set.terrain_boxes >= 1);
  Eigen::AlignedBox3d all;
  for (const auto& b : set.boxes) all.extend(b.raw.local());
  CHECK(all.min().x() == Approx(10.0));  // map min -1e6, 5 m cells: an edge at 10
  CHECK(all.max().x() == Approx(30.0));
  CHECK(all.max().z() == Approx(2.0));
  CHECK(all.min().z() == Approx(-1.0));
}

// ---- item 13: a NUL in a mesh path, trajectory rows ------------------------------------------

TEST_CASE("a mesh path with an embedded NUL is bad input naming the field", "[hardening][mesh]") {
  write("cube.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  // The OS would have read cube.obj (the path up to the NUL) for "cube.obj\0.png".
  json s = box_scene({0, 0, 0}, {1, 1, 1});
  s["buildings"] = json::array({{{"mesh", std::string("cube.obj\0.png", 13)}}});
  CHECK_THROWS_WITH(parse(s, "nul.json"), Contains("nul.json: /buildings/0/mesh") &&
                                              Contains("has a NUL character") &&
                                              Contains("cube.obj\" would be read") &&
                                              Contains("expected a path without NUL"));
}

TEST_CASE("a trajectory file has a row cap and a size cap checked before it is read",
          "[hardening][trajectory]") {
  const std::string header = "k,t,x,y,z,vx,vy,vz,ax,ay,az\n";
  std::string rows = header;
  for (int k = 0; k <= uavrhc::kMaxTrajectoryRows; ++k) {
    rows += std::to_string(k) + "," + std::to_string(k) + ",0,0,0,0,0,0,0,0,0\n";
  }
  // kMaxTrajectoryRows + 1 rows: the last one is refused, naming its line and the cap.
  CHECK_THROWS_WITH(uavrhc::parse_trajectory_csv(rows, "long.csv"),
                    Contains("long.csv: line 100002: expected at most 100000 rows"));
  // kMaxTrajectoryRows rows are read.
  const std::string fits =
      rows.substr(0, rows.rfind("\n" + std::to_string(uavrhc::kMaxTrajectoryRows) + ",") + 1);
  CHECK(uavrhc::parse_trajectory_csv(fits, "fits.csv").samples.size() ==
        static_cast<std::size_t>(uavrhc::kMaxTrajectoryRows));
  // A file past the byte cap (sparse: nothing is written) is refused by its size.
  const fs::path big = write("big.csv", header);
  fs::resize_file(big, uavrhc::kMaxTrajectoryBytes + 1);
  CHECK_THROWS_WITH(uavrhc::read_trajectory_csv(big),
                    Contains("big.csv: 67108865 bytes: expected a trajectory file of at most "
                             "67108864 bytes"));
}

namespace {

// Constant velocity from `from`, one sample a second.
uavrhc::Trajectory straight(const Eigen::Vector3d& from, const Eigen::Vector3d& v, int steps) {
  uavrhc::Trajectory t;
  for (int k = 0; k <= steps; ++k) {
    uavrhc::TrajectorySample s;
    s.k = k;
    s.t = k;
    s.position = from + k * v;
    s.velocity = v;
    t.samples.push_back(s);
  }
  return t;
}

}  // namespace

// ---- item 2: no "collision free" through a hole ---------------------------------------------

namespace {

// The 20 m cube [40, 60]^2 x [0, 20] as 12 triangles (box_mesh's order: floor, roof, walls),
// without the listed ones.
uavrhc::Building cube_without(std::vector<int> drop) {
  uavrhc::Building b = box_building("cube", {40, 40, 0}, {60, 60, 20});
  std::sort(drop.rbegin(), drop.rend());
  for (int k : drop) b.mesh.triangles.erase(b.mesh.triangles.begin() + k);
  return b;
}

}  // namespace

TEST_CASE("a flight into a cube through a missing wall triangle or a missing floor collides",
          "[hardening][verify]") {
  uavrhc::VerificationOptions vo;
  vo.radius = 0.5;
  // West wall (x = 40): triangles 10 and 11; 11 spans its upper north half. Flying east at
  // y = 55, z = 15 from x = 30 to x = 50 enters through that hole and ends 10 m inside.
  const uavrhc::Trajectory into = straight({30, 55, 15}, {10, 0, 0}, 2);
  const uavrhc::VerificationReport hole =
      uavrhc::CollisionChecker({cube_without({11})}).verify(into, vo);
  CHECK_FALSE(hole.collision_free);  // "collision free; min clearance 2.5 m" before
  REQUIRE(hole.contacts.size() == 1);
  CHECK(hole.contacts[0].inside);
  CHECK(hole.contacts[0].rule == uavrhc::SolidRule::kUnderSurface);
  // The sphere reaches the wall's plane at x = 39.5: t = 0.95 s (never later).
  CHECK(hole.contacts[0].t <= 0.95 + 1e-9);
  CHECK(hole.contacts[0].t >= 0.95 - 1e-3);
  CHECK(hole.solids_open == 1);
  CHECK_THAT(uavrhc::solids_note(hole),
             Contains("1 open surface (the volume under its triangles)"));
  // Wholly inside a cube without a floor (Delft's LoD1 blocks): in from the start.
  const uavrhc::Trajectory inside = straight({45, 50, 10}, {5, 0, 0}, 2);
  const uavrhc::VerificationReport floorless =
      uavrhc::CollisionChecker({cube_without({0, 1})}).verify(inside, vo);
  CHECK_FALSE(floorless.collision_free);
  REQUIRE(floorless.contacts.size() == 1);
  CHECK(floorless.contacts[0].t == 0.0);
  CHECK(floorless.contacts[0].inside);
  CHECK(floorless.touches_only_at_start);  // it starts inside
  // The same flights beside the holed cube (y = 65, 4.5 m clear of the north wall) are clear.
  const uavrhc::VerificationReport beside = uavrhc::CollisionChecker({cube_without({11})})
                                                .verify(straight({30, 65, 15}, {10, 0, 0}, 2), vo);
  CHECK(beside.collision_free);
  CHECK(beside.min_clearance_m == Approx(4.5).margin(1e-3));
  CHECK(beside.min_clearance_obstacle == "cube");
}

// ---- item 11: a tangent trajectory ----------------------------------------------------------

TEST_CASE("a trajectory exactly one radius from a wall has clearance 0 near the wall",
          "[hardening][verify]") {
  const uavrhc::Building wall = box_building("wall", {49, 0, 0}, {51, 100, 100});
  uavrhc::VerificationOptions vo;
  vo.radius = 0.5;
  // The centre at x = 48.5 flies north: true clearance 0 ("min clearance -0.500 m near ''").
  const uavrhc::VerificationReport tangent =
      uavrhc::CollisionChecker({wall}).verify(straight({48.5, 10, 10}, {0, 5, 0}, 2), vo);
  if (tangent.collision_free) {
    CHECK(tangent.min_clearance_m >= 0.0);
    CHECK(tangent.min_clearance_m <= vo.tolerance);
    CHECK(tangent.min_clearance_obstacle == "wall");
    CHECK(tangent.min_clearance_point.x() == Approx(49.0).margin(1e-6));
  } else {
    // A contact is allowed within the tolerance band: then its depth is at most eps.
    REQUIRE_FALSE(tangent.contacts.empty());
    CHECK(tangent.contacts[0].depth <= vo.tolerance);
  }
  // 1 cm farther: clear by 1 cm, reported within [0.009, 0.010] m.
  const uavrhc::VerificationReport near =
      uavrhc::CollisionChecker({wall}).verify(straight({48.49, 10, 10}, {0, 5, 0}, 2), vo);
  CHECK(near.collision_free);
  CHECK(near.min_clearance_m <= 0.01 + 1e-6);
  CHECK(near.min_clearance_m >= 0.01 - vo.tolerance - 1e-6);
  CHECK(near.min_clearance_obstacle == "wall");
}

// ---- item 13: a hollow building's cavity is not solid ---------------------------------------

TEST_CASE("boxes --at-z: a hollow building's cavity is enclosed air and not uncovered solid",
          "[hardening][cover]") {
  // A 10 m cube with a 4 m cavity: the outer shell wound outwards, the inner one inwards (the
  // winding rule's cavity, as the footprint cover reads it).
  uavrhc::Building hollow = box_building("hollow", {0, 0, 0}, {10, 10, 10});
  uavrhc::TriangleMesh cavity =
      uavrhc::box_mesh(Eigen::AlignedBox3d(Eigen::Vector3d(3, 3, 3), Eigen::Vector3d(7, 7, 7)));
  for (auto& t : cavity.triangles) std::swap(t[1], t[2]);
  hollow.mesh.append(cavity);
  const Eigen::AlignedBox3d region(Eigen::Vector3d(-5, -5, 0), Eigen::Vector3d(15, 15, 10));
  // No boxes: the real solid on z = 5 is the ring, 100 - 16 = 84 m^2; the cavity's 16 m^2 are
  // enclosed air (before: 100 m^2 of solid, the cavity counted).
  const uavrhc::AltitudeCoverage none =
      uavrhc::measure_at_z({hollow}, std::vector<Eigen::AlignedBox3d>{}, region, 5.0, 0.1);
  CHECK(none.solid_m2 == Approx(84.0).margin(1e-6));
  CHECK(none.enclosed_m2 == Approx(16.0).margin(1e-6));
  CHECK(none.uncovered_m2 == Approx(84.0).margin(1e-6));
  // The footprint cover leaves the cavity open (but for max_error_m around it): no real solid
  // in no box.
  const uavrhc::FootprintCover cover = uavrhc::footprint_cover(hollow.mesh, 1.0);
  const uavrhc::AltitudeCoverage covered =
      uavrhc::measure_at_z({hollow}, cover.boxes, region, 5.0, 0.1);
  CHECK(covered.uncovered_m2 == Approx(0.0).margin(1e-6));
  CHECK(covered.solid_m2 == Approx(84.0).margin(1e-6));
}
