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

/// Cells a height field may hold: those of the rectangle of cells the terrain meets in the
/// region (8 bytes each: 2.5e7 is 200 MB, a 25 km square at the default 5 m).
inline constexpr double kMaxTerrainCells = 2.5e7;
/// Cells the terrain's triangles may cross, summed over the triangles' bounds (each is clipped
/// to each: about 0.1 us a cell).
inline constexpr double kMaxTerrainVisits = 1e8;
/// Cells of the region's grid a side (its indices are ints).
inline constexpr double kMaxTerrainSide = 1e9;

/// Columns over the cells of `region` (x, y only) that terrain triangles cross, each from
/// `bottom_z` to the highest terrain point over its cell: every triangle is clipped to the
/// cell and its highest clipped point counts (not only vertex samples), so no terrain point
/// lies above its column. Adjacent cells whose tops agree within the merge tolerance merge
/// into one box (greedy rectangles in row order) whose top is the highest of them. Memory and
/// time are bounded by the terrain's extent in the region, not the region's: the field is
/// allocated over the cells the terrain meets.
/// @throws Error naming `/obstacles/terrain_cell_m` and the cap past kMaxTerrainCells,
///         kMaxTerrainVisits or kMaxTerrainSide, before anything is allocated.
std::vector<Eigen::AlignedBox3d> terrain_columns(const std::vector<const TriangleMesh*>& meshes,
                                                 const Eigen::AlignedBox3d& region,
                                                 const TerrainColumnSettings& settings);

}  // namespace uavrhc
