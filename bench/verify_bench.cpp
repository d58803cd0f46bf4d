// Collision verification benchmark: a 200-step trajectory against the Den Haag LoD2 tile
// (41k triangles) and a synthetic 40k-triangle city of box meshes; the target is under 100 ms a
// verification. Prints one table row per case (build = BVHs and broadphase, once per scene).
//
//   verify_bench [--repeat N]

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "planner/scene.h"
#include "world/collision_check.h"
#include "world/error.h"
#include "world/mesh.h"
#include "world/mesh_import.h"
#include "world/trajectory.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// 3,400 boxes (40,800 triangles) on a jittered 12 m grid, 5-30 m tall; deterministic.
std::vector<uavrhc::Building> synthetic_city() {
  std::vector<uavrhc::Building> city;
  unsigned state = 12345u;
  auto next = [&state]() {  // LCG: identical on every platform
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / 16777216.0;
  };
  for (int i = 0; i < 68; ++i) {
    for (int j = 0; j < 50; ++j) {
      // x in [12 i + 1, 12 i + 10]: a street of at least 3 m at x = 12 i + 11.5.
      const Eigen::Vector3d lo(12.0 * i + 1.0 + next(), 12.0 * j + 1.0 + next(), 0.0);
      const Eigen::Vector3d size(4.0 + 4.0 * next(), 4.0 + 4.0 * next(), 5.0 + 25.0 * next());
      uavrhc::Building b;
      b.name = fmt::format("box_{}_{}", i, j);
      b.mesh = uavrhc::box_mesh(Eigen::AlignedBox3d(lo, lo + size));
      city.push_back(std::move(b));
    }
  }
  return city;
}

/// 200 steps of 1 s from start to goal under a(k) = (ax sin(0.5 k), ay cos(0.3 k), 0).
uavrhc::Trajectory weave(const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double ax,
                         double ay) {
  const int steps = 200;
  std::vector<Eigen::Vector3d> accel(steps);
  for (int k = 0; k < steps; ++k) {
    accel[k] = Eigen::Vector3d(ax * std::sin(0.5 * k), ay * std::cos(0.3 * k), 0.0);
  }
  // Pick v0 so that the motion ends at the goal.
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();
  for (int k = 0; k < steps; ++k) drift += accel[k] * (steps - k - 0.5);
  const Eigen::Vector3d v0 = (goal - start - drift) / steps;
  uavrhc::Trajectory t;
  t.dt = 1.0;
  Eigen::Vector3d p = start, v = v0;
  for (int k = 0; k <= steps; ++k) {
    uavrhc::TrajectorySample s;
    s.k = k;
    s.t = k;
    s.position = p;
    s.velocity = v;
    s.acceleration = k < steps ? accel[k] : Eigen::Vector3d::Zero();
    t.samples.push_back(s);
    p += v + 0.5 * s.acceleration;
    v += s.acceleration;
  }
  return t;
}

struct Case {
  std::string name;
  uavrhc::Trajectory trajectory;
  bool clearance = true;
};

void run(const std::string& scene, const std::vector<uavrhc::Building>& buildings,
         const std::vector<Case>& cases, int repeat) {
  std::size_t triangles = 0;
  for (const auto& b : buildings) triangles += b.mesh.triangles.size();
  const auto t_build = Clock::now();
  const uavrhc::CollisionChecker checker(buildings);
  const double build_ms = ms_since(t_build);
  for (const Case& c : cases) {
    const uavrhc::Trajectory& t = c.trajectory;
    uavrhc::VerificationOptions options;
    options.compute_clearance = c.clearance;
    uavrhc::VerificationReport report;
    double best = 1e300;
    for (int i = 0; i < repeat; ++i) {
      const auto t0 = Clock::now();
      report = checker.verify(t, options);
      best = std::min(best, ms_since(t0));
    }
    std::printf("| %-22s | %6zu | %5zu | %8.1f | %-30s | %3d | %8.2f | %6d | %5s | %8.3f |\n",
                scene.c_str(), triangles, buildings.size(), build_ms, c.name.c_str(), t.steps(),
                best, report.chords_checked, report.collision_free ? "yes" : "no",
                report.min_clearance_m);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--repeat") repeat = std::max(1, std::atoi(argv[i + 1]));
  }
  std::printf(
      "| scene | triangles | buildings | build ms | trajectory | steps |"
      " verify ms (best of %d) | chords | free | clearance m |\n",
      repeat);
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  {
    const std::vector<uavrhc::Building> city = synthetic_city();
    const Eigen::Vector3d street_start(12.0 * 33 + 11.5, 5.0, 8.0);
    const Eigen::Vector3d street_goal(12.0 * 33 + 11.5, 595.0, 8.0);
    const Eigen::Vector3d sw(20, 20, 8), ne(790, 580, 8), up(0, 0, 24);  // roofs <= 30 m
    run("synthetic box city", city,
        {{"street, 1-2.5 m clear, +clearance", weave(street_start, street_goal, 0.05, 0.2)},
         {"street, verdict only", weave(street_start, street_goal, 0.05, 0.2), false},
         {"over roofs (32 m), +clearance", weave(sw + up, ne + up, 1.0, 1.0)},
         {"through buildings (8 m)", weave(sw, ne, 1.0, 1.0)}},
        repeat);
  }

  const fs::path tile =
      fs::path(UAVRHC_SHARED_DATA_DIR) / "cities/denhaag-01-lod2/DenHaag_01_m.gltf";
  if (!fs::exists(tile)) {
    std::printf("(Den Haag tile not found at %s: skipped)\n", tile.string().c_str());
    return 0;
  }
  try {
    uavrhc::MeshSource source;
    source.path = tile;
    source.exclude = "tin";  // the terrain TIN spans the whole tile: not a building
    uavrhc::ImportStats stats;
    const auto t_import = Clock::now();
    std::vector<uavrhc::Building> buildings = uavrhc::import_mesh(source, &stats);
    std::printf("(Den Haag import: %.0f ms, %zu buildings)\n", ms_since(t_import),
                buildings.size());
    Eigen::AlignedBox3d bounds;
    for (const auto& b : buildings) bounds.extend(b.mesh.bounds());
    const Eigen::Vector3d sw = bounds.min() + Eigen::Vector3d(20, 20, 0);
    const Eigen::Vector3d ne(bounds.max().x() - 20, bounds.max().y() - 20, bounds.min().z());
    const Eigen::Vector3d top(0, 0, bounds.sizes().z() + 2.0);
    const Eigen::Vector3d low(0, 0, 12.0);
    // The lowest clear altitude (0.25 m steps) gives a trajectory that skims the roofs.
    double skim = bounds.sizes().z() + 2.0;
    {
      const uavrhc::CollisionChecker probe(buildings);
      for (double z = 12.0; z < bounds.sizes().z() + 2.0; z += 0.25) {
        const Eigen::Vector3d up(0, 0, z);
        if (probe.verify(weave(sw + up, ne + up, 1.0, 1.0), {0.5, 1e-3, false, 1}).collision_free) {
          skim = z;
          break;
        }
      }
    }
    const Eigen::Vector3d skim_up(0, 0, skim);
    const std::string skim_name = fmt::format("lowest clear ({:.2f} m), +clear.", skim);
    run("Den Haag tile 01 LoD2", buildings,
        {{"2 m over the top roof, +clear.", weave(sw + top, ne + top, 1.0, 1.0)},
         {skim_name, weave(sw + skim_up, ne + skim_up, 1.0, 1.0)},
         {"same, verdict only", weave(sw + skim_up, ne + skim_up, 1.0, 1.0), false},
         {"through buildings (12 m)", weave(sw + low, ne + low, 1.0, 1.0)}},
        repeat);
    // All 41k triangles: the terrain TIN as one more (open) mesh under everything.
    source.exclude.reset();
    const std::vector<uavrhc::Building> with_terrain = uavrhc::import_mesh(source, &stats);
    run("Den Haag + terrain TIN", with_terrain,
        {{skim_name, weave(sw + skim_up, ne + skim_up, 1.0, 1.0)},
         {"through buildings (12 m)", weave(sw + low, ne + low, 1.0, 1.0)}},
        repeat);
  } catch (const uavrhc::Error& e) {
    std::printf("(Den Haag tile: import failed: %s)\n", e.what());
    return 1;
  }
  return 0;
}
