#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "planner/disturbance.h"
#include "planner/planner_settings.h"
#include "world/mission.h"
#include "world/obstacle_boxes.h"
#include "world/world.h"

namespace uavrhc {

/// A scene file's three values: the world (map, buildings, how they become boxes), the
/// mission (vehicle, start, goal) and the planner's settings. Each part of the program takes
/// the part it needs: world/ the world (and the vehicle's radius), render/ the world and the
/// mission, planner/ all three.
struct Scene {
  World world;
  Mission mission;
  PlannerSettings planner;
  /// What the flown vehicle meets that the planner does not know (issue 32); none by default.
  Disturbance disturbance;
  /// What the scene file left out and its reader chose (the cover and orientation of mesh
  /// buildings under the `auto` preset); the planner adds its own choices to RunResult::chosen.
  std::vector<ChosenValue> chosen;
};

/// Reads a scene file (DESIGN.md's format): parses and checks every field, imports the meshes.
/// The one place that reads scene JSON (planner/scene_file.cpp).
/// @throws Error naming the file and the JSON pointer of a bad field (unknown fields too),
///         or the mesh path tried when a mesh is missing.
Scene load_scene(const std::filesystem::path& file);

/// Parses a scene from JSON text; `file` is used for messages and to resolve mesh paths.
/// @throws Error as load_scene().
Scene parse_scene(const std::string& json_text, const std::filesystem::path& file);

/// Applies an RFC 7386 JSON merge patch to a JSON document (both as text) and returns the
/// patched document as text. `patch_name` labels the messages.
/// @throws Error naming `patch_name` when the patch is not valid JSON, nests deeper than the
///         scene format allows, or is not an object.
std::string apply_merge_patch(const std::string& document_json, const std::string& patch_json,
                              const std::string& patch_name);

/// Reads a scene file with a JSON merge patch (RFC 7386) applied to its document before it is
/// parsed: `uavrhc run --patch`. Relative mesh paths still resolve against `file`.
/// @throws Error as load_scene(); errors of the patched document say so and name the patch.
Scene load_scene(const std::filesystem::path& file, const std::filesystem::path& patch_file);

/// How much every box is grown on every side for the planner: `vehicle.radius + planner.margin`,
/// plus `a_max * dt^2 / 8` with `segments` avoidance (the parabola's largest deviation from
/// its chord, so the true motion is clear when the chords are).
double planner_inflation(const Scene& scene);

/// The boxes the planner avoids: extract_obstacles(scene.world, planner_inflation(scene)).
ObstacleSet extract_obstacles(const Scene& scene);

/// Checks what must hold before any planning: positive limits and dt, start and goal inside
/// the map and outside every inflated box.
/// @throws Error naming the scene file, the field and, for a blocked start or goal, the
///         building.
void validate_query(const Scene& scene, const ObstacleSet& obstacles);

}  // namespace uavrhc
