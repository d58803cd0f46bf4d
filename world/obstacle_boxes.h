#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "world/footprint_cover.h"
#include "world/turned_box.h"
#include "world/world.h"

namespace uavrhc {

/// One obstacle box exactly as the planner uses it: axis-aligned, or turned about the
/// vertical with `obstacles.orientation` "walls" (both of one frame, TurnedBox).
struct ObstacleBox {
  std::string building;     ///< name of the building it covers
  int building_index = -1;  ///< index into World::buildings (-1: not from a building)
  TurnedBox raw;            ///< covers the building's triangles (after clipping/extension)
  TurnedBox inflated;       ///< raw grown by radius + margin on every side, in its frame
};

/// Per-building extraction figures, for the `boxes` report.
struct BuildingBoxStats {
  std::string name;
  int triangles = 0;
  int boxes = 0;                 ///< boxes kept for the planner
  double mesh_box_volume = 0.0;  ///< volume of the building's single bounding box, m^3
  double boxes_volume = 0.0;     ///< volume of the union of its boxes, m^3
  double excess_volume = 0.0;    ///< boxes_volume minus the building's enclosed volume (est.)
  SolidRule rule = SolidRule::kWinding;  ///< how its solid was read (footprint cover)
  MeshDefects defects;
  bool terrain = false;  ///< the entry is ground (its boxes are height-field columns)
};

struct ObstacleSet {
  std::vector<ObstacleBox> boxes;
  std::vector<BuildingBoxStats> buildings;
  double inflation = 0.0;       ///< radius + margin applied to every side, m
  int dropped_outside_map = 0;  ///< boxes wholly outside the map
  int removed_contained = 0;    ///< boxes contained in another box
  /// Bounds of every building's triangles (terrain not included) before clipping to the map:
  /// what a map for a new mesh file should enclose.
  Eigen::AlignedBox3d building_bounds;
  Eigen::AlignedBox3d terrain_bounds;  ///< bounds of the terrain triangles (empty: none)
  int terrain_boxes = 0;               ///< height-field columns kept (after merging and clipping)
  MeshDefects defects;                 ///< summed over the buildings
  int solids_winding = 0;              ///< buildings per SolidRule
  int solids_parity = 0;
  int solids_open = 0;
};

/// Covers each building with up to `settings.boxes_per_building` axis-aligned boxes whose union
/// contains every triangle (conservative). Exposed for tests; extract_obstacles() uses it.
std::vector<Eigen::AlignedBox3d> decompose_building(const TriangleMesh& mesh,
                                                    const ObstacleSettings& settings);

/// The dominant horizontal direction of the meshes' walls, as a yaw in (-45, 45] degrees
/// (returned in radians): the peak of a histogram (0.25 degree bins, modulo 90 degrees, smoothed
/// over +-1 degree) of the horizontal directions of the edges of wall triangles (|n_z| < 0.5),
/// each weighted by its horizontal length, refined to the weighted mean of the edges within
/// 1.5 degrees of the peak. All edges count when there are no walls. 0 when the yaw is within
/// 0.5 degrees of the axes, or there is no horizontal edge. Deterministic.
double wall_yaw(const std::vector<const TriangleMesh*>& meshes);

/// The mesh in the frame of `frame` (TurnedBox::to_local of every vertex).
TriangleMesh to_frame(const TriangleMesh& mesh, const TurnedBox& frame);

/// The planner's obstacle boxes: each building's cover (`obstacles.cover`: its bounding box or
/// decomposition, or footprint_cover()), in the world's axes or, with `obstacles.orientation`
/// "walls", in the frame of wall_yaw() (the cover is computed on the meshes turned into that
/// frame: its guarantees hold there, and distances do not change), the terrain's height-field
/// columns (terrain_columns() over the map, from ground_extension below the floor; always
/// axis-aligned), clipping to the map (a turned box to the map's bounds in its frame, which
/// hold the map), dropping boxes outside it, extending boxes that stand on the floor below it,
/// removing contained boxes, and inflating every box by `inflation` on every side in its frame
/// (the planner's: planner_inflation()).
/// What `uavrhc boxes` prints and the planner uses: one mechanism.
ObstacleSet extract_obstacles(const World& world, double inflation);

}  // namespace uavrhc
