#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "world/enum_names.h"
#include "world/mesh.h"

namespace uavrhc {

/// What one building is, when a mesh file is split into buildings.
enum class SplitMode {
  kMesh,       ///< one building per mesh instance (per node that references it)
  kNode,       ///< one building per node that holds meshes: all of its own meshes
  kComponent,  ///< one building per connected component of triangles (shared vertices)
};
inline constexpr EnumName<SplitMode> kSplitModeNames[] = {
    {SplitMode::kMesh, "mesh"}, {SplitMode::kNode, "node"}, {SplitMode::kComponent, "component"}};
inline std::string to_string(SplitMode split) { return name_of(kSplitModeNames, split); }

/// One `{"mesh": ...}` entry of `buildings`: where the triangles come from and how to read
/// them into ENU metres. The transform applied to a file point q is
/// `p = R_z(rotate_z_deg) * (U * (scale * T_node * q) - origin) + translate`, where U maps the
/// file's up axis to +z.
struct MeshSource {
  std::filesystem::path path;    ///< absolute (resolved against the scene file)
  std::string name;              ///< prefix for building names (default: none)
  double scale = 1.0;            ///< unit scale (from `scale` or `units`)
  bool units_from_file = false;  ///< `units: "file"`: the file's declared unit (COLLADA)
  char up_axis = 'z';            ///< the file's up axis: 'y' or 'z'
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();     ///< subtracted after scaling
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();  ///< added last (to place a model)
  double rotate_z_deg = 0.0;                            ///< about +z, before `translate`
  std::optional<std::string> include;  ///< regex (ECMAScript, search) on mesh or node name
  std::optional<std::string> exclude;  ///< regex on mesh or node name
  std::vector<int> materials;          ///< material indices to keep (empty: all)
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
inline constexpr EnumName<CoverMode> kCoverModeNames[] = {{CoverMode::kBbox, "bbox"},
                                                          {CoverMode::kFootprint, "footprint"}};
inline std::string to_string(CoverMode cover) { return name_of(kCoverModeNames, cover); }

/// Which frame a building's boxes are in.
enum class BoxOrientation {
  kAxes,   ///< the world's axes: every box axis-aligned
  kWalls,  ///< turned about the vertical to the walls' dominant direction (wall_yaw()), per
           ///< building (`bbox`) or per group of touching buildings (`footprint`)
};
inline constexpr EnumName<BoxOrientation> kBoxOrientationNames[] = {
    {BoxOrientation::kAxes, "axes"}, {BoxOrientation::kWalls, "walls"}};
inline std::string to_string(BoxOrientation o) { return name_of(kBoxOrientationNames, o); }

/// Obstacle-box extraction options: the scene file's `obstacles` object.
struct ObstacleSettings {
  CoverMode cover = CoverMode::kBbox;
  BoxOrientation orientation = BoxOrientation::kAxes;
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

/// The world a vehicle flies in: the map it must stay inside, the buildings (and ground) it
/// must avoid, and how they become the planner's obstacle boxes (OMPL's SpaceInformation
/// without the vehicle).
struct World {
  std::string name;
  std::filesystem::path file;  ///< the scene file it was read from (empty if built in code)
  Eigen::AlignedBox3d map;     ///< map bounds: the vehicle stays inside
  std::vector<Building> buildings;
  ObstacleSettings obstacles;
  ImportStats import_stats;
};

}  // namespace uavrhc
