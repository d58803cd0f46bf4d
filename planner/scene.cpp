#include "planner/scene.h"

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <utility>

#include "world/error.h"
#include "world/kinematics.h"
#include "world/trajectory.h"

namespace uavrhc {

namespace {

std::string point_text(const Eigen::Vector3d& p) {
  return fmt::format("({}, {}, {})", p.x(), p.y(), p.z());
}

}  // namespace

double planner_inflation(const Scene& scene) {
  const Vehicle& vehicle = scene.mission.vehicle;
  double r = vehicle.radius + scene.planner.margin;
  if (scene.planner.avoidance == Avoidance::kSegments) {
    r += vehicle.a_max * scene.planner.dt * scene.planner.dt / 8.0;
  }
  return r;
}

ObstacleSet extract_obstacles(const Scene& scene) {
  return extract_obstacles(scene.world, planner_inflation(scene));
}

void validate_query(const Scene& scene, const ObstacleSet& obstacles) {
  const std::string file =
      scene.world.file.empty() ? std::string("scene") : scene.world.file.string();
  const auto positive = [&](double value, const char* pointer) {
    if (!(value > 0.0)) {
      throw Error(fmt::format("{}: {}: expected a positive number, got {}", file, pointer, value));
    }
  };
  positive(scene.mission.vehicle.v_max, "/vehicle/v_max");
  positive(scene.mission.vehicle.a_max, "/vehicle/a_max");
  positive(scene.planner.dt, "/planner/dt");
  if (!(scene.mission.vehicle.radius >= 0.0)) {
    throw Error(fmt::format("{}: /vehicle/radius: expected a non-negative number, got {}", file,
                            scene.mission.vehicle.radius));
  }
  // Cheap checks before any planning (a start velocity over v_max took 80 s of M_min scans).
  for (const auto& [state, pointer] : {std::pair{&scene.mission.start, "/start/velocity"},
                                       std::pair{&scene.mission.goal, "/goal/velocity"}}) {
    const bool two_norm = scene.mission.vehicle.limit_norm == LimitNorm::kPoly;
    const double speed =
        two_norm ? state->velocity.norm() : state->velocity.lpNorm<Eigen::Infinity>();
    if (!(speed <= scene.mission.vehicle.v_max)) {
      throw Error(fmt::format("{}: {}: {} has speed {} m/s ({}), above /vehicle/v_max = {}", file,
                              pointer, point_text(state->velocity), speed,
                              two_norm ? "2-norm" : "largest component",
                              scene.mission.vehicle.v_max));
    }
  }
  const int max_steps = scene.planner.max_steps;
  const int bound = steps_lower_bound(scene.mission.start, scene.mission.goal,
                                      scene.mission.vehicle, scene.planner.dt, max_steps);
  if (bound > max_steps) {
    throw Error(
        fmt::format("{}: /goal: the goal state needs more than /planner/max_steps = {} "
                    "steps from the start under /vehicle/v_max = {}, /vehicle/a_max = {} "
                    "and /planner/dt = {}",
                    file, max_steps, scene.mission.vehicle.v_max, scene.mission.vehicle.a_max,
                    scene.planner.dt));
  }
  // A disturbed flight keeps its path at the fine step: at most as many samples as a trajectory
  // file may hold, so that the flown path is bounded in memory and `verify` reads flown.csv back.
  if (scene.disturbance.active()) {
    const double per_step = std::ceil(scene.planner.dt / scene.disturbance.step_s - 1e-9);
    const double samples = per_step * max_steps + 1;
    if (!(samples <= kMaxTrajectoryRows)) {
      throw Error(fmt::format(
          "{}: /disturbance/step_s: {} s gives {} fine steps over /planner/max_steps = {} steps "
          "of /planner/dt = {} s; at most {} (the flown path's rows): a longer step or fewer steps",
          file, scene.disturbance.step_s, samples, max_steps, scene.planner.dt,
          kMaxTrajectoryRows));
    }
  }
  const Eigen::AlignedBox3d& map = scene.world.map;
  const std::pair<const State*, const char*> queries[] = {{&scene.mission.start, "/start/position"},
                                                          {&scene.mission.goal, "/goal/position"}};
  for (const auto& [state, pointer] : queries) {
    const Eigen::Vector3d& p = state->position;
    if (!map.contains(p)) {
      throw Error(fmt::format("{}: {}: {} lies outside the map {} .. {}", file, pointer,
                              point_text(p), point_text(map.min()), point_text(map.max())));
    }
    for (const ObstacleBox& box : obstacles.boxes) {
      // The boundary of an inflated box is allowed: the MILP's constraints are closed.
      const bool inside = box.inflated.interior_contains(p);
      if (inside) {
        throw Error(fmt::format(
            "{}: {}: {} lies inside building '{}' (inflated by {} m); move it or shrink the "
            "radius",
            file, pointer, point_text(p), box.building, obstacles.inflation));
      }
    }
  }
}

}  // namespace uavrhc
