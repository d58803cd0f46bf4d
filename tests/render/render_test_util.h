#pragma once

// Scenes and trajectories built in code for the render tests.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>

#include "planner/scene.h"
#include "render/image.h"
#include "world/mesh.h"
#include "world/trajectory.h"

namespace uavrhc::test {

/// A 100 x 80 x 40 m map with two box buildings well away from the straight line from the
/// start (5, 5, 10) to the goal (95, 75, 10).
inline Scene two_building_scene() {
  Scene scene;
  scene.world.name = "render-test";
  scene.world.map = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(100, 80, 40));
  Building a;
  a.name = "a";
  a.mesh = box_mesh(Eigen::AlignedBox3d(Eigen::Vector3d(55, 5, 0), Eigen::Vector3d(70, 25, 25)));
  Building b;
  b.name = "b";
  b.mesh = box_mesh(Eigen::AlignedBox3d(Eigen::Vector3d(20, 50, 0), Eigen::Vector3d(35, 70, 30)));
  scene.world.buildings = {a, b};
  scene.mission.start.position = {5, 5, 10};
  scene.mission.goal.position = {95, 75, 10};
  return scene;
}

/// A double-integrator trajectory along the straight line from `from` to `to`, at rest at both
/// ends: k steps of constant acceleration, m steps of coasting, k steps of braking, with the
/// acceleration chosen so that it arrives exactly. Consecutive samples obey
/// p' = p + v dt + a dt^2 / 2 and v' = v + a dt.
inline Trajectory fly(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double dt = 1.0) {
  const double distance = (to - from).norm();
  const Eigen::Vector3d dir =
      distance > 0.0 ? Eigen::Vector3d((to - from) / distance) : Eigen::Vector3d::UnitX();
  const int k = 4;
  const double a_nominal = 2.0;
  const int m = std::max(
      0,
      static_cast<int>(std::lround((distance / (dt * dt) - a_nominal * k * k) / (a_nominal * k))));
  // Distance covered: a dt^2 (k^2 + m k).
  const double a = distance / (dt * dt * (k * k + m * k));
  Trajectory t;
  t.dt = dt;
  Eigen::Vector3d p = from, v = Eigen::Vector3d::Zero();
  const int steps = 2 * k + m;
  for (int i = 0; i <= steps; ++i) {
    double ai = 0.0;
    if (i < k)
      ai = a;
    else if (i >= k + m && i < steps)
      ai = -a;
    const Eigen::Vector3d acc = ai * dir;
    t.samples.push_back({i, i * dt, p, v, acc});
    p += v * dt + 0.5 * acc * dt * dt;
    v += acc * dt;
  }
  t.samples.back().position = to;  // rounding
  t.samples.back().velocity.setZero();
  return t;
}

/// Channel-wise distance between a pixel and a colour in [0, 1].
inline int colour_distance(const Image& image, const Eigen::Vector2d& at,
                           const std::array<float, 3>& c) {
  const int x = static_cast<int>(std::floor(at.x())), y = static_cast<int>(std::floor(at.y()));
  REQUIRE(x >= 0);
  REQUIRE(y >= 0);
  REQUIRE(x < image.width);
  REQUIRE(y < image.height);
  const std::uint8_t* p = image.pixel(x, y);
  int d = 0;
  for (int i = 0; i < 3; ++i) {
    d = std::max(d, std::abs(static_cast<int>(p[i]) - static_cast<int>(std::lround(c[i] * 255))));
  }
  return d;
}

}  // namespace uavrhc::test
