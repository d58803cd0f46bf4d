#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "world/mesh.h"

namespace uavrhc {

/// Full state of the double integrator: position and velocity (ENU metres, m/s).
struct State {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

/// How the velocity and acceleration limits are measured.
enum class LimitNorm {
  kInf,   ///< per axis: |v_i| <= v_max, |a_i| <= a_max (the paper's numbers)
  kPoly,  ///< inscribed polyhedral approximation of the 2-norm ball
};

struct Vehicle {
  double radius = 0.5;  ///< safety radius r, m: obstacles are inflated by it
  double v_max = 10.0;  ///< m/s
  double a_max = 5.0;   ///< m/s^2
  LimitNorm limit_norm = LimitNorm::kInf;
  int poly_facets = 8;  ///< facets per great circle of the `poly` approximation (>= 4)
};

/// What the MILP keeps outside the inflated boxes.
enum class Avoidance {
  kSamples,   ///< every sample outside every box (the paper, Richards & How 2002)
  kSegments,  ///< consecutive samples outside the same face: the chords are clear too
};

/// Which MILP formulation the planner builds.
enum class Formulation {
  kOptimised,  ///< reachability pruning, tight big-M, MIP starts, tuned CBC
  kBaseline,   ///< paper-faithful: every box every step, M = 1e4, no start, CBC defaults
};

/// What the horizon problem's terminal term measures (issue 10).
enum class TerminalCost {
  kGoal,      ///< the paper's c * ||x_N - x_f||_1: rewards the point nearest the goal in a line
  kCostToGo,  ///< distance to a graph node the terminal state sees plus the node's cost-to-go
};

/// The cost-to-go graph's options: the scene file's `planner.cost_to_go` object.
struct CostToGoSettings {
  /// Distances of the graph and of the terminal tie: the 1-norm of the paper's cost (6)
  /// ("l1", the default), or the metric the vehicle's limits make cheapest ("limits": the
  /// inf-norm for `inf` limits, where diagonals are as fast as axes; the 2-norm for `poly`).
  enum class Metric { kL1, kLimits } metric = Metric::kL1;
  double cell_m = 0.0;  ///< lattice cell, m (0: 1 m, coarser past 4 million points)
  int candidates = 12;  ///< waypoints offered to each horizon's terminal tie
};

/// Weights of the 1-norm cost (6).
struct CostWeights {
  double a = 1.0;   ///< stage state error
  double b = 0.01;  ///< input
  double c = 1.0;   ///< terminal state error
};

/// Section 4 (Algorithm 2) parameters.
struct AdaptiveSettings {
  double w_ini = 0.5;         ///< initial N = ceil(w_ini * M*), in (0, 0.5]
  double w_dis = 0.6;         ///< weight of rho_dis
  double w_obs = 0.4;         ///< weight of rho_obs; w_dis + w_obs = 1
  double w_n = 0.88;          ///< N = ceil(w_n * w_env * M*), in (0.5, 1]
  std::optional<int> n_ref;   ///< overrides Table 1's N_ref
  int n0_retries = 3;         ///< times N_0 is grown (doubled) when its run does not reach
  /// Floor of the adaptive N (the paper clamps N to [1, N_0]): N is clamped to
  /// [min(n_min, N_0), N_0].
  int n_min = 1;
  /// Ceiling of the adaptive N (0: N_0, the paper's clamp). With cost_to_go the horizon need
  /// not reach the goal: a cap keeps every in-flight solve small on a whole tile.
  int n_max = 0;
};

/// Planner settings: the scene file's `planner` object.
struct PlannerSettings {
  double dt = 1.0;  ///< sample time, s
  CostWeights weights;
  Avoidance avoidance = Avoidance::kSegments;
  Formulation formulation = Formulation::kOptimised;
  double time_limit_s = 30.0;       ///< per in-flight MILP solve
  /// The whole pre-flight M* search (each solve gets what is left); past it the adaptive
  /// strategy takes M* from the cost-to-go graph (summary.json m_star_source "graph").
  double preflight_time_limit_s = 10.0;
  TerminalCost terminal_cost = TerminalCost::kGoal;
  /// Every plan ends at rest (v[k+N|k] = 0) and the horizon shrinks by at most one step per
  /// step, so P(k+1, N') is feasible whenever P(k, N) was (the shifted plan, held at rest).
  /// Applies when the goal is at rest.
  bool terminal_rest = true;
  CostToGoSettings cost_to_go;
  double goal_tol_position = 0.01;  ///< m, infinity norm
  double goal_tol_velocity = 0.01;  ///< m/s, infinity norm
  int max_steps = 200;              ///< a run that has not arrived by then is "not reached"
  double margin = 0.0;              ///< extra inflation of every box, m
  double relative_gap = 1e-6;       ///< CBC's relative optimality gap
  int threads = 1;                  ///< CBC threads
  int stall_steps = 20;  ///< "no progress": no new best distance to the goal for this many steps
  AdaptiveSettings adaptive;
};

/// What one building is, when a mesh file is split into buildings.
enum class SplitMode {
  kMesh,       ///< one building per mesh instance (per node that references it)
  kNode,       ///< one building per node that holds meshes: all of its own meshes
  kComponent,  ///< one building per connected component of triangles (shared vertices)
};

/// One `{"mesh": ...}` entry of `buildings`: where the triangles come from and how to read
/// them into ENU metres. The transform applied to a file point q is
/// `p = R_z(rotate_z_deg) * (U * (scale * T_node * q) - origin) + translate`, where U maps the
/// file's up axis to +z.
struct MeshSource {
  std::filesystem::path path;      ///< absolute (resolved against the scene file)
  std::string name;                ///< prefix for building names (default: none)
  double scale = 1.0;              ///< unit scale (from `scale` or `units`)
  bool units_from_file = false;    ///< `units: "file"`: the file's declared unit (COLLADA)
  char up_axis = 'z';              ///< the file's up axis: 'y' or 'z'
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();     ///< subtracted after scaling
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();  ///< added last (to place a model)
  double rotate_z_deg = 0.0;       ///< about +z, before `translate`
  std::optional<std::string> include;  ///< regex (ECMAScript, search) on mesh or node name
  std::optional<std::string> exclude;  ///< regex on mesh or node name
  std::vector<int> materials;      ///< material indices to keep (empty: all)
  SplitMode split = SplitMode::kMesh;
  /// Optional regex with one capture group: meshes whose names give the same capture form one
  /// building (Den Haag's "GUID_<building>_<n>" parts). Applied after `split`.
  std::optional<std::string> group;
  /// The entry is ground, not buildings: its triangles become height-field columns.
  bool terrain = false;
};

/// How each building becomes boxes.
enum class CoverMode {
  kBbox,       ///< its bounding box, or up to `boxes_per_building` boxes around its triangles
  kFootprint,  ///< boxes that follow its solid within `max_error_m` (footprint_cover())
};

/// Obstacle-box extraction options: the scene file's `obstacles` object.
struct ObstacleSettings {
  CoverMode cover = CoverMode::kBbox;
  double max_error_m = 1.0;        ///< `footprint`: every box point within this of the solid
  double terrain_cell_m = 5.0;     ///< column width of the terrain's height field, m
  int boxes_per_building = 1;      ///< up to K boxes per building (decomposition when > 1)
  double excess_tolerance = 0.25;  ///< stop splitting when empty volume <= tol * box volume
  double ground_extension = 1.0;   ///< m below the map floor for boxes that stand on it
  double ground_tolerance = 0.5;   ///< a box whose bottom is within this of the floor stands on it
};

/// What the mesh import skipped, summed over a scene's mesh entries.
struct ImportStats {
  int meshes_read = 0;
  int meshes_filtered = 0;  ///< removed by include/exclude/materials
  int point_primitives = 0;
  int line_primitives = 0;
  int degenerate_triangles = 0;  ///< zero-area triangles
  int triangles = 0;             ///< kept
};

/// A loaded scene: everything one planning query needs.
struct Scene {
  std::string name;
  std::filesystem::path file;  ///< the scene file it was read from (empty if built in code)
  Eigen::AlignedBox3d map;     ///< map bounds: the vehicle stays inside
  std::vector<Building> buildings;
  Vehicle vehicle;
  State start;
  State goal;
  PlannerSettings planner;
  ObstacleSettings obstacles;
  ImportStats import_stats;
};

/// Reads a scene file: parses and checks every field, imports the meshes.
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

std::string to_string(LimitNorm norm);
std::string to_string(Avoidance avoidance);
std::string to_string(Formulation formulation);
std::string to_string(TerminalCost cost);
std::string to_string(SplitMode split);
std::string to_string(CoverMode cover);

}  // namespace uavrhc
