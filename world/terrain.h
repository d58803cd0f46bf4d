#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "world/mesh.h"

namespace uavrhc {

/// Ground as the planner sees it: a height field of vertical columns.
struct TerrainColumnSettings {
  double cell_m = 5.0;             ///< column width (square cells aligned to the region's min)
  double bottom_z = -1.0;          ///< every column starts here (below the map floor)
  double min_top_z = 0.0;          ///< cells whose terrain stays below this get no column
  double merge_tolerance_m = 1.0;  ///< neighbours merge when their tops differ by at most this
};

/// Columns over the cells of `region` (x, y only) that terrain triangles cross, each from
/// `bottom_z` to the highest terrain point over its cell: every triangle is clipped to the
/// cell and its highest clipped point counts (not only vertex samples), so no terrain point
/// lies above its column. Adjacent cells whose tops agree within the merge tolerance merge
/// into one box (greedy rectangles in row order) whose top is the highest of them.
std::vector<Eigen::AlignedBox3d> terrain_columns(const std::vector<const TriangleMesh*>& meshes,
                                                 const Eigen::AlignedBox3d& region,
                                                 const TerrainColumnSettings& settings);

}  // namespace uavrhc
