#include "world/trajectory.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "world/error.h"
#include "world/file_io.h"

namespace fs = std::filesystem;

namespace {

// A double-integrator trajectory built from accelerations by exact integration.
uavrhc::Trajectory integrate(const std::vector<Eigen::Vector3d>& accelerations, double dt) {
  uavrhc::Trajectory traj;
  traj.dt = dt;
  uavrhc::TrajectorySample s;
  s.position = {1, 2, 3};
  for (std::size_t k = 0; k <= accelerations.size(); ++k) {
    s.k = static_cast<int>(k);
    s.t = static_cast<double>(k) * dt;
    s.acceleration = k < accelerations.size() ? accelerations[k] : Eigen::Vector3d::Zero();
    traj.samples.push_back(s);
    s.position += s.velocity * dt + 0.5 * s.acceleration * dt * dt;
    s.velocity += s.acceleration * dt;
  }
  return traj;
}

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "uavrhc_trajectory_test";
  fs::create_directories(dir);
  return dir / name;
}

}  // namespace

TEST_CASE("trajectory CSV round-trips exactly", "[world][trajectory]") {
  const auto traj = integrate({{1, 0.3, -2}, {-0.7, 0.1, 1.0 / 3.0}, {0, 0, 0.5}}, 0.5);
  const fs::path file = temp_file("roundtrip.csv");
  uavrhc::write_trajectory_csv(file, traj);
  const auto back = uavrhc::read_trajectory_csv(file);
  REQUIRE(back.samples.size() == traj.samples.size());
  CHECK(back.dt == 0.5);
  for (std::size_t i = 0; i < traj.samples.size(); ++i) {
    CHECK(back.samples[i].position == traj.samples[i].position);
    CHECK(back.samples[i].velocity == traj.samples[i].velocity);
    CHECK(back.samples[i].acceleration == traj.samples[i].acceleration);
  }
  CHECK(uavrhc::read_file(file).rfind("k,t,x,y,z,vx,vy,vz,ax,ay,az\n0,0,1,2,3,", 0) == 0);
}

TEST_CASE("position_at follows the exact parabola", "[world][trajectory]") {
  const auto traj = integrate({{2, -4, 1}}, 1.0);
  // p(t) = p0 + a t^2 / 2 from rest at (1, 2, 3).
  const Eigen::Vector3d mid = traj.position_at(0, 0.5);
  CHECK(mid.isApprox(Eigen::Vector3d(1 + 0.25, 2 - 0.5, 3 + 0.125)));
  CHECK(traj.position_at(0, 1.0).isApprox(traj.samples[1].position));
}

TEST_CASE("bad trajectory files name the row and what was expected",
          "[world][trajectory][errors]") {
  const fs::path file = temp_file("bad.csv");
  const std::string header = "k,t,x,y,z,vx,vy,vz,ax,ay,az\n";
  uavrhc::write_file_atomically(file, "k,t,x,y\n0,0,0,0\n");
  REQUIRE_THROWS_WITH(uavrhc::read_trajectory_csv(file),
                      Catch::Contains("line 1: expected the header"));
  uavrhc::write_file_atomically(file, header + "0,0,0,0,0,0,0,0,1,0,0\n1,1,0.5,0,0,1,0,0\n");
  REQUIRE_THROWS_WITH(uavrhc::read_trajectory_csv(file),
                      Catch::Contains("line 3: expected 11 comma-separated columns"));
  uavrhc::write_file_atomically(file,
                                header + "0,0,0,0,0,0,0,0,1,0,0\n1,1,0.5,zero,0,1,0,0,0,0,0\n");
  REQUIRE_THROWS_WITH(uavrhc::read_trajectory_csv(file),
                      Catch::Contains("line 3: column 'y': expected a finite number, got 'zero'"));
  // Row 2 should be at x = 0.5 (a = 1 for 1 s from rest).
  uavrhc::write_file_atomically(file, header + "0,0,0,0,0,0,0,0,1,0,0\n1,1,0.7,0,0,1,0,0,0,0,0\n");
  REQUIRE_THROWS_WITH(uavrhc::read_trajectory_csv(file),
                      Catch::Contains("line 3 (k = 1): the state does not follow"));
  uavrhc::write_file_atomically(file, header + "0,0,0,0,0,0,0,0,0,0,0\n2,1,0,0,0,0,0,0,0,0,0\n");
  REQUIRE_THROWS_WITH(uavrhc::read_trajectory_csv(file), Catch::Contains("column 'k': expected 1"));
  uavrhc::write_file_atomically(file, header);
  REQUIRE_THROWS_WITH(uavrhc::read_trajectory_csv(file),
                      Catch::Contains("no rows after the header"));
  // A valid file passes.
  uavrhc::write_file_atomically(file, header + "0,0,0,0,0,0,0,0,1,0,0\n1,1,0.5,0,0,1,0,0,0,0,0\n");
  CHECK(uavrhc::read_trajectory_csv(file).samples.size() == 2);
}

TEST_CASE("write_file_atomically leaves no temporary file behind", "[world][io]") {
  const fs::path file = temp_file("atomic.txt");
  uavrhc::write_file_atomically(file, "one");
  uavrhc::write_file_atomically(file, "two");
  CHECK(uavrhc::read_file(file) == "two");
  int others = 0;
  for (const auto& entry : fs::directory_iterator(file.parent_path())) {
    if (entry.path().filename().string().rfind("atomic.txt.tmp", 0) == 0) ++others;
  }
  CHECK(others == 0);
  REQUIRE_THROWS_AS(uavrhc::write_file_atomically("/proc/no/such/dir/x.txt", "x"), uavrhc::Error);
}
