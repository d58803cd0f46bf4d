#pragma once

// Scenes built in code for the planner tests (independent of the scene-file loader), and the
// invariants every executed trajectory must satisfy.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <random>
#include <string>
#include <vector>

#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "world/obstacle_boxes.h"

namespace uavrhc::test {

inline Scene open_scene(const Eigen::Vector3d& map_min, const Eigen::Vector3d& map_max,
                        const Eigen::Vector3d& start, const Eigen::Vector3d& goal) {
  Scene s;
  s.world.name = "test";
  s.world.map = Eigen::AlignedBox3d(map_min, map_max);
  s.mission.start.position = start;
  s.mission.goal.position = goal;
  s.mission.vehicle.v_max = 10.0;
  s.mission.vehicle.a_max = 5.0;
  s.mission.vehicle.radius = 0.5;
  s.planner.time_limit_s = 60.0;
  // The paper's settings: these tests check the paper's method and this project's formulation
  // of it (the `auto` preset's choices have tests of their own, defaults_test.cpp).
  s.planner.preset = Preset::kPaper;
  return s;
}

/// Boxes given as already inflated (the planner does not inflate again).
inline ObstacleSet boxes(const std::vector<Eigen::AlignedBox3d>& inflated) {
  ObstacleSet set;
  int i = 0;
  for (const auto& b : inflated) {
    set.boxes.push_back(ObstacleBox{"box" + std::to_string(i++), -1, TurnedBox(b), TurnedBox(b)});
  }
  return set;
}

/// A small random scene: 2-4 boxes in a 60 x 60 x 20 map, start and goal outside them.
inline std::pair<Scene, ObstacleSet> random_scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Scene s = open_scene({0, 0, 0}, {60, 60, 20}, {2, 2, 0}, {55, 52, 5});
  std::vector<Eigen::AlignedBox3d> list;
  const int n = 2 + static_cast<int>(rng() % 3);
  while (static_cast<int>(list.size()) < n) {
    const Eigen::Vector3d lo(5 + 40 * u01(rng), 5 + 40 * u01(rng), -1.0);
    const Eigen::Vector3d size(4 + 12 * u01(rng), 4 + 12 * u01(rng), 6 + 16 * u01(rng));
    const Eigen::AlignedBox3d b(lo, lo + size);
    if (b.exteriorDistance(s.mission.start.position) < 2.0 ||
        b.exteriorDistance(s.mission.goal.position) < 2.0) {
      continue;
    }
    list.push_back(b);
  }
  return {s, boxes(list)};
}

// Dynamics, limits, map bounds, and every sample and chord outside the inflated boxes.
inline void check_invariants(const Scene& s, const ObstacleSet& o, const RunResult& r) {
  const auto& t = r.trajectory.samples;
  REQUIRE(!t.empty());
  CHECK((t.front().position - s.mission.start.position).norm() < 1e-12);
  const double dt = s.planner.dt;
  for (std::size_t k = 0; k < t.size(); ++k) {
    CHECK(t[k].velocity.lpNorm<Eigen::Infinity>() <= s.mission.vehicle.v_max + 1e-6);
    CHECK(t[k].acceleration.lpNorm<Eigen::Infinity>() <= s.mission.vehicle.a_max + 1e-6);
    CHECK(s.world.map.exteriorDistance(t[k].position) <= 1e-6);
    if (k + 1 == t.size()) break;
    const Eigen::Vector3d p =
        t[k].position + dt * t[k].velocity + 0.5 * dt * dt * t[k].acceleration;
    const Eigen::Vector3d v = t[k].velocity + dt * t[k].acceleration;
    CHECK((p - t[k + 1].position).norm() < 1e-9);
    CHECK((v - t[k + 1].velocity).norm() < 1e-9);
    for (const auto& b : o.boxes) {
      // In the box's own frame (turned boxes too): the box less 1e-5 m on every side.
      const TurnedBox inner = b.inflated.grown(-1e-5);
      for (int q = 0; q <= 10; ++q) {
        const double a = q / 10.0;
        const Eigen::Vector3d c = (1 - a) * t[k].position + a * t[k + 1].position;
        if (s.planner.avoidance == Avoidance::kSegments || q == 0) CHECK_FALSE(inner.contains(c));
      }
    }
  }
  if (r.reached) {
    CHECK((t.back().position - s.mission.goal.position).lpNorm<Eigen::Infinity>() <=
          s.planner.goal_tol_position + 1e-9);
    CHECK(r.arrival_step == static_cast<int>(t.size()) - 1);
  }
  CHECK(r.cost == Approx(trajectory_cost(r.trajectory, s.mission.goal, s.planner.weights)));
}

/// Runs one strategy with default options (N for fixed).
inline RunResult run(const Scene& s, const ObstacleSet& o, const std::string& strategy, int n = 0) {
  return run_strategy({strategy, n}, s, o);
}

}  // namespace uavrhc::test
