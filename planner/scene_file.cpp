#include <fmt/format.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "planner/internal/defaults.h"
#include "planner/internal/json_field.h"
#include "planner/scene.h"
#include "planner/scene_limits.h"
#include "world/error.h"
#include "world/file_io.h"
#include "world/internal/json_limits.h"
#include "world/mesh_import.h"

namespace uavrhc {
namespace {

using internal::JsonField;
using nlohmann::json;

// Limits of the scene table (README): coordinates, names, regular expressions.
constexpr double kMaxCoordinate = 1e6;        // m, map, boxes, start and goal
constexpr double kMaxMeshOffset = 1e7;        // m, a mesh entry's origin and translate
constexpr double kMaxSpeedComponent = 1e3;    // m/s, start and goal velocity components
constexpr std::size_t kMaxNameLength = 1024;  // characters
constexpr std::size_t kMaxRegexLength = 256;  // characters

// What the scene's reader says of a required field that is absent.
constexpr std::string_view kMissing = "missing (this field is required)";

Eigen::AlignedBox3d read_box(JsonField node) {
  node.object();
  const Eigen::Vector3d lo = node.at("min").vec3(kMaxCoordinate);
  const Eigen::Vector3d hi = node.at("max").vec3(kMaxCoordinate);
  node.finish();
  for (int i = 0; i < 3; ++i) {
    if (!(hi[i] > lo[i])) {
      node.fail(
          fmt::format("expected max > min on every axis, got min [{}, {}, {}] and max "
                      "[{}, {}, {}]",
                      lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()));
    }
  }
  return Eigen::AlignedBox3d(lo, hi);
}

State read_state(JsonField node) {
  node.object();
  State state;
  state.position = node.at("position").vec3(kMaxCoordinate);
  if (node.has("velocity")) state.velocity = node.at("velocity").vec3(kMaxSpeedComponent);
  node.finish();
  return state;
}

// The optional field `range` names, read into *value when present (absent: *value is kept).
// `node` is the field's object: the table's pointer must name a field of it.
template <typename T, typename Value>
void read_in_range(JsonField& node, const FieldRange<T>& range, Value* value) {
  const std::string key(range.key());
  if (node.pointer() + "/" + key != range.pointer) {
    throw std::logic_error(
        fmt::format("scene_limits: {} read at {}", range.pointer, node.pointer()));
  }
  if (!node.has(key)) return;
  if constexpr (std::is_integral_v<T>) {
    *value = static_cast<T>(node.at(key).integer(range.lo, range.hi));
  } else {
    *value = node.at(key).number(range.lo, range.hi);
  }
}

void read_vehicle(JsonField node, Vehicle* vehicle) {
  node.object();
  read_in_range(node, scene_limits::kRadius, &vehicle->radius);
  read_in_range(node, scene_limits::kVMax, &vehicle->v_max);
  read_in_range(node, scene_limits::kAMax, &vehicle->a_max);
  if (node.has("limit_norm")) {
    vehicle->limit_norm = node.at("limit_norm").choice(kLimitNormNames);
  }
  read_in_range(node, scene_limits::kPolyFacets, &vehicle->poly_facets);
  node.finish();
}

void read_planner(JsonField node, PlannerSettings* p) {
  node.object();
  if (node.has("preset")) p->preset = node.at("preset").choice(kPresetNames);
  read_in_range(node, scene_limits::kDt, &p->dt);
  if (node.has("weights")) {
    JsonField w = node.at("weights").object();
    read_in_range(w, scene_limits::kWeightA, &p->weights.a);
    read_in_range(w, scene_limits::kWeightB, &p->weights.b);
    read_in_range(w, scene_limits::kWeightC, &p->weights.c);
    w.finish();
  }
  if (node.has("avoidance")) {
    p->avoidance = node.at("avoidance").choice(kAvoidanceNames);
  }
  if (node.has("formulation")) {
    p->formulation = node.at("formulation").choice(kFormulationNames);
  }
  read_in_range(node, scene_limits::kTimeLimit, &p->time_limit_s);
  read_in_range(node, scene_limits::kPreflightTimeLimit, &p->preflight_time_limit_s);
  if (node.has("terminal_cost")) {
    p->terminal_cost = node.at("terminal_cost").choice(kTerminalCostNames);
  }
  if (node.has("terminal_rest")) p->terminal_rest = node.at("terminal_rest").boolean();
  if (node.has("robust")) p->robust = node.at("robust").boolean();
  if (node.has("horizon_rule")) {
    p->horizon_rule = node.at("horizon_rule").choice(kHorizonRuleNames);
  }
  read_in_range(node, scene_limits::kGenerationMargin, &p->generation_margin_m);
  if (node.has("cost_to_go")) {
    JsonField c = node.at("cost_to_go").object();
    if (c.has("metric")) {
      p->cost_to_go.metric = c.at("metric").choice(CostToGoSettings::kMetricNames);
    }
    read_in_range(c, scene_limits::kCostToGoCell, &p->cost_to_go.cell_m);
    if (c.has("cell_m") && p->cost_to_go.cell_m != 0.0 && p->cost_to_go.cell_m < 0.1) {
      c.at("cell_m").expected("0 (automatic) or a cell of at least 0.1 m");
    }
    read_in_range(c, scene_limits::kCostToGoCandidates, &p->cost_to_go.candidates);
    c.finish();
  }
  if (node.has("goal_tolerance")) {
    JsonField g = node.at("goal_tolerance").object();
    read_in_range(g, scene_limits::kGoalTolPosition, &p->goal_tol_position);
    read_in_range(g, scene_limits::kGoalTolVelocity, &p->goal_tol_velocity);
    g.finish();
  }
  read_in_range(node, scene_limits::kMaxSteps, &p->max_steps);
  read_in_range(node, scene_limits::kMargin, &p->margin);
  read_in_range(node, scene_limits::kRelativeGap, &p->relative_gap);
  read_in_range(node, scene_limits::kThreads, &p->threads);
  read_in_range(node, scene_limits::kStallSteps, &p->stall_steps);
  if (node.has("adaptive")) {
    JsonField a = node.at("adaptive").object();
    AdaptiveSettings& s = p->adaptive;
    if (a.has("w_ini")) {
      s.w_ini = a.at("w_ini").positive();
      if (s.w_ini > 0.5) a.at("w_ini").expected("a number in (0, 0.5]");
    }
    read_in_range(a, scene_limits::kWDis, &s.w_dis);
    read_in_range(a, scene_limits::kWObs, &s.w_obs);
    if (a.has("w_n")) {
      s.w_n = a.at("w_n").positive();
      if (s.w_n <= 0.5 || s.w_n > 1) a.at("w_n").expected("a number in (0.5, 1]");
    }
    read_in_range(a, scene_limits::kNRef, &s.n_ref);
    read_in_range(a, scene_limits::kN0Retries, &s.n0_retries);
    read_in_range(a, scene_limits::kNMin, &s.n_min);
    read_in_range(a, scene_limits::kNMax, &s.n_max);
    a.finish();
    if (std::abs(s.w_dis + s.w_obs - 1.0) > 1e-9) {
      a.fail(fmt::format("expected w_dis + w_obs = 1, got {} + {} = {}", s.w_dis, s.w_obs,
                         s.w_dis + s.w_obs));
    }
  }
  node.finish();
}

// A vector of three numbers, each in [lo, hi].
Eigen::Vector3d vec3_in(JsonField node, double lo, double hi) {
  const Eigen::Vector3d v = node.vec3(std::max(std::abs(lo), std::abs(hi)));
  if ((v.array() < lo).any() || (v.array() > hi).any()) {
    node.expected(fmt::format("three numbers, each in [{:g}, {:g}]", lo, hi));
  }
  return v;
}

void read_disturbance(JsonField node, const PlannerSettings& planner, Disturbance* d) {
  node.object();
  if (node.has("wind_m_s")) d->wind = vec3_in(node.at("wind_m_s"), -100, 100);
  if (node.has("gust")) {
    JsonField g = node.at("gust").object();
    if (g.has("sigma_m_s")) d->gust_sigma = vec3_in(g.at("sigma_m_s"), 0, 50);
    if (g.has("length_m")) d->gust_length = vec3_in(g.at("length_m"), 1, 1e4);
    read_in_range(g, scene_limits::kGustSpeed, &d->gust_speed_m_s);
    g.finish();
  }
  if (node.has("accel_bias_m_s2")) d->accel_bias = vec3_in(node.at("accel_bias_m_s2"), -100, 100);
  if (node.has("accel_scale")) d->accel_scale = vec3_in(node.at("accel_scale"), -0.9, 10);
  read_in_range(node, scene_limits::kDragPerS, &d->drag_per_s);
  if (node.has("drag_compensated")) d->drag_compensated = node.at("drag_compensated").boolean();
  if (node.has("noise")) {
    JsonField n = node.at("noise").object();
    read_in_range(n, scene_limits::kNoisePosition, &d->noise_position_m);
    read_in_range(n, scene_limits::kNoiseVelocity, &d->noise_velocity_m_s);
    n.finish();
  }
  int seed = static_cast<int>(d->seed);
  read_in_range(node, scene_limits::kDisturbanceSeed, &seed);
  d->seed = static_cast<std::uint64_t>(seed);
  read_in_range(node, scene_limits::kFineStep, &d->step_s);
  if (node.has("step_s") && d->step_s > planner.dt) {
    node.at("step_s").expected(fmt::format("a step of at most planner.dt = {:g} s", planner.dt));
  }
  read_in_range(node, scene_limits::kBoundSigmas, &d->bound_sigmas);
  node.finish();
}

void read_obstacles(JsonField node, ObstacleSettings* o) {
  node.object();
  if (node.has("cover")) {
    o->cover = node.at("cover").choice(kCoverModeNames);
  }
  if (node.has("orientation")) {
    o->orientation = node.at("orientation").choice(kBoxOrientationNames);
  }
  // Bounded below: the cover's raster and the height field grow with the inverse square.
  if (node.has("max_error_m")) {
    o->max_error_m = node.at("max_error_m").positive();
    if (o->max_error_m < 0.1 || o->max_error_m > 100) {
      node.at("max_error_m").expected("a number in [0.1, 100] (metres)");
    }
  }
  if (node.has("terrain_cell_m")) {
    o->terrain_cell_m = node.at("terrain_cell_m").positive();
    if (o->terrain_cell_m < 0.5) node.at("terrain_cell_m").expected("a number >= 0.5 (metres)");
  }
  read_in_range(node, scene_limits::kBoxesPerBuilding, &o->boxes_per_building);
  read_in_range(node, scene_limits::kExcessTolerance, &o->excess_tolerance);
  read_in_range(node, scene_limits::kGroundExtension, &o->ground_extension);
  read_in_range(node, scene_limits::kGroundTolerance, &o->ground_tolerance);
  node.finish();
}

std::string checked_regex(JsonField node) {
  const std::string pattern = node.string(kMaxRegexLength);
  try {
    std::regex re(pattern, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    node.fail(fmt::format("expected a regular expression (ECMAScript), got \"{}\": {}", pattern,
                          e.what()));
  }
  return pattern;
}

MeshSource read_mesh_source(JsonField node, const std::filesystem::path& scene_dir) {
  MeshSource src;
  const std::string rel = node.at("mesh").string(kMaxNameLength);
  src.path = (scene_dir / rel).lexically_normal();
  if (node.has("name")) src.name = node.at("name").string(kMaxNameLength);
  const bool has_scale = node.has("scale");
  const bool has_units = node.has("units");
  if (has_scale && has_units) node.fail("give either \"scale\" or \"units\", not both");
  if (has_scale) src.scale = node.at("scale").number(1e-6, 1e6);
  if (has_units) {
    const std::string u = node.at("units").string(kMaxNameLength);
    static const std::map<std::string, double> kUnits = {
        {"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"inch", 0.0254}};
    if (u == "file") {
      src.units_from_file = true;
    } else if (kUnits.count(u) != 0) {
      src.scale = kUnits.at(u);
    } else {
      node.at("units").expected("one of \"m\", \"cm\", \"mm\", \"inch\", \"file\"");
    }
  }
  if (node.has("up_axis")) {
    static constexpr EnumName<char> kUpAxes[] = {{'z', "z"}, {'y', "y"}};
    src.up_axis = node.at("up_axis").choice(kUpAxes);
  }
  if (node.has("origin")) src.origin = node.at("origin").vec3(kMaxMeshOffset);
  if (node.has("translate")) src.translate = node.at("translate").vec3(kMaxMeshOffset);
  if (node.has("rotate_z_deg")) src.rotate_z_deg = node.at("rotate_z_deg").number(-3600, 3600);
  if (node.has("include")) src.include = checked_regex(node.at("include"));
  if (node.has("exclude")) src.exclude = checked_regex(node.at("exclude"));
  if (node.has("group")) src.group = checked_regex(node.at("group"));
  if (node.has("materials")) {
    JsonField m = node.at("materials");
    if (!m.value().is_array()) m.expected("an array of material indices");
    for (std::size_t i = 0; i < m.value().size(); ++i)
      src.materials.push_back(m.element(i).integer(0, 1000000));
  }
  if (node.has("terrain")) src.terrain = node.at("terrain").boolean();
  if (node.has("split")) {
    src.split = node.at("split").choice(kSplitModeNames);
  }
  node.finish();
  return src;
}

// The `buildings` list: boxes, and mesh entries imported (terrain entries flagged).
void read_buildings(JsonField list, const std::filesystem::path& file, World* world) {
  if (!list.value().is_array()) list.expected("an array of buildings");
  const std::filesystem::path scene_dir = file.has_parent_path() ? file.parent_path() : ".";
  for (std::size_t i = 0; i < list.value().size(); ++i) {
    JsonField entry = list.element(i).object();
    const bool is_mesh = entry.value().contains("mesh");
    const bool is_box = entry.value().contains("box");
    if (is_mesh == is_box) {
      entry.fail("expected exactly one of \"mesh\" (a mesh file) or \"box\" ({\"min\", \"max\"})");
    }
    if (is_box) {
      Building b;
      b.name =
          entry.has("name") ? entry.at("name").string(kMaxNameLength) : fmt::format("box{}", i);
      b.mesh = box_mesh(read_box(entry.at("box")));
      b.source_index = static_cast<int>(i);
      entry.finish();
      world->buildings.push_back(std::move(b));
      continue;
    }
    const MeshSource src = read_mesh_source(entry, scene_dir);
    std::vector<Building> imported;
    try {
      imported = import_mesh(src, &world->import_stats);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {}/mesh: {}", file.string(), entry.pointer(), e.what()));
    }
    for (Building& b : imported) {
      b.source_index = static_cast<int>(i);
      b.terrain = src.terrain;
      world->buildings.push_back(std::move(b));
    }
  }
}

}  // namespace

Scene parse_scene(const std::string& json_text, const std::filesystem::path& file) {
  const std::string file_name = file.string();
  internal::check_json_depth(json_text, file_name);
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e400
    throw Error(fmt::format("{}: not valid JSON: {}", file_name, e.what()));
  }
  Scene scene;
  World& world = scene.world;
  Mission& mission = scene.mission;
  world.file = file;
  JsonField top(root, &file_name, "", kMissing);
  top.object();
  world.name = top.has("name") ? top.at("name").string(kMaxNameLength) : file.stem().string();
  world.map = read_box(top.at("map"));
  if (top.has("vehicle")) read_vehicle(top.at("vehicle"), &mission.vehicle);
  mission.start = read_state(top.at("start"));
  mission.goal = read_state(top.at("goal"));
  if (top.has("planner")) read_planner(top.at("planner"), &scene.planner);
  if (top.has("obstacles")) read_obstacles(top.at("obstacles"), &world.obstacles);
  if (top.has("disturbance")) {
    read_disturbance(top.at("disturbance"), scene.planner, &scene.disturbance);
  }
  if (top.has("buildings")) read_buildings(top.at("buildings"), file, &world);
  top.finish();
  // What the scene left out of its obstacles: the buildings' cover (the boxes are made from it,
  // before any planning). A mesh entry that is not terrain is a mesh building.
  bool mesh_buildings = false;
  if (root.contains("buildings")) {
    for (const json& entry : root.at("buildings")) {
      mesh_buildings |= entry.contains("mesh") && !entry.value("terrain", false);
    }
  }
  const json* obstacles = root.contains("obstacles") ? &root.at("obstacles") : nullptr;
  choose_world_defaults(scene, mesh_buildings, obstacles && obstacles->contains("cover"),
                        obstacles && obstacles->contains("orientation"));
  return scene;
}

Scene load_scene(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) {
    throw Error(fmt::format("{}: scene file not found", file.string()));
  }
  return parse_scene(read_file(file), file);
}

// ---- JSON merge patch (uavrhc run --patch, sweeps) ----

std::string apply_merge_patch(const std::string& document_json, const std::string& patch_json,
                              const std::string& patch_name) {
  // Depth first: nlohmann's parser and merge_patch() recurse per level.
  internal::check_json_depth(patch_json, patch_name);
  json patch;
  try {
    patch = json::parse(patch_json);
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: not valid JSON: {}", patch_name, e.what()));
  }
  if (!patch.is_object()) {
    throw Error(
        fmt::format("{}: /: expected an object (a JSON merge patch of the scene, RFC "
                    "7386), got {}",
                    patch_name, internal::show(patch)));
  }
  internal::check_json_depth(document_json, patch_name + " (the document to patch)");
  json document;
  try {
    document = json::parse(document_json);
  } catch (const json::exception& e) {
    throw Error(
        fmt::format("{}: the document to patch is not valid JSON: {}", patch_name, e.what()));
  }
  document.merge_patch(patch);
  return document.dump();
}

Scene load_scene(const std::filesystem::path& file, const std::filesystem::path& patch_file) {
  if (!std::filesystem::exists(file)) {
    throw Error(fmt::format("{}: scene file not found", file.string()));
  }
  if (!std::filesystem::exists(patch_file)) {
    throw Error(fmt::format("{}: patch file not found", patch_file.string()));
  }
  const std::string text = read_file(file);
  internal::check_json_depth(text, file.string());
  const std::string patched = apply_merge_patch(text, read_file(patch_file), patch_file.string());
  try {
    return parse_scene(patched, file);
  } catch (const Error& e) {
    throw Error(fmt::format("{} (after the merge patch {})", e.what(), patch_file.string()));
  }
}

}  // namespace uavrhc
