#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "world/mesh.h"
#include "world/solidity.h"

namespace uavrhc {

/// The footprint cover's caps: each cover (a building, or a group of touching ones) is bounded
/// in memory and time by them, whatever its triangles; past one, footprint_cover() throws
/// Error (the program: exit 2, naming /obstacles/max_error_m). Measured at the caps on a
/// 12-triangle 150 x 150 m box: 2 million columns take about 0.45 GB and 11 s.
/// Columns a cover's raster may have (memory: about 220 bytes a column).
inline constexpr double kMaxCoverColumns = 2.0e6;
/// The widest column, in max_error_m: the cover's guarantee needs columns narrower than
/// max_error_m / sqrt(2) (a column's own heights are dilated by sqrt(e^2 - 2 cell^2)), and it
/// degenerates towards that (at 0.1 m on a 150 m building: past 400 s and 1 GB). At half of
/// max_error_m a column's heights are still dilated by 0.7 max_error_m.
inline constexpr double kMaxCoverCellPerError = 0.5;
/// Height intervals the triangles may leave in the columns (memory: 56 bytes each).
inline constexpr double kMaxCoverRecords = 1.0e7;
/// Work a cover may do: height intervals made, column tests of the greedy growth, merge and
/// trim, and triangle looks of the final shrink (measured 1-11 ns each: 3-33 s a cover). The
/// real tiles' largest cover at the default max_error_m 1 m does 2 * 10^6, at 0.3 m 3 * 10^8.
inline constexpr long long kMaxCoverWork = 3'000'000'000;

/// The result of footprint_cover().
struct FootprintCover {
  std::vector<Eigen::AlignedBox3d> boxes;
  MeshDefects defects;
  SolidRule rule = SolidRule::kWinding;
  double cell_m = 0.0;  ///< the raster's column width used
};

/// Axis-aligned boxes whose union contains the building's solid (SolidRule) and every one of
/// its triangles, with every box point within `max_error_m` of the solid.
///
/// Method: the building's bounds are cut into vertical columns of width max_error_m / 3 (wider
/// for a building of more than kMaxCoverColumns such columns, up to max_error_m / 2); per
/// column the exact set of heights the solid takes there (each triangle clipped to the column,
/// plus the solid intervals of a vertical ray through its centre) is a list of intervals. A
/// column may carry a box over [z0, z1] when every point of it is within max_error_m of a
/// column's solid heights (a conservative bound from the columns' distance). Boxes are grown
/// greedily (highest uncovered interval first, then a maximal rectangle of columns that may
/// carry it); each then shrinks to the columns where it alone holds required heights (or is
/// dropped when there are none), and is finally shrunk to the exact bounds of the solid inside
/// it.
/// @pre max_error_m > 0.
/// @throws Error naming the cap, the cover's extent and the smallest max_error_m that fits,
///         past kMaxCoverColumns (at columns of max_error_m * kMaxCoverCellPerError),
///         kMaxCoverRecords or kMaxCoverWork.
FootprintCover footprint_cover(const TriangleMesh& mesh, double max_error_m);

/// The cover of several buildings at once (each read by its own SolidRule): boxes that contain
/// the union of their solids, every box point within `max_error_m` of that union. Touching
/// buildings (row houses) then need no staircase along their shared walls. `rule` of the result
/// is the least strict of theirs (open, then parity, then winding); `defects` their sum.
FootprintCover footprint_cover(const std::vector<const TriangleMesh*>& meshes, double max_error_m);

/// The groups footprint covers are computed for: buildings (not terrain, not empty, their bounds
/// meeting `map`) whose bounds touch within 5 cm, joined while a group has at most 16 members
/// and 80 x 80 m^2 of bounds. Each group lists building indices, ascending; groups are ordered
/// by their first member. Terrain, empty and outside buildings are in no group.
std::vector<std::vector<std::size_t>> cover_clusters(const std::vector<Building>& buildings,
                                                     const Eigen::AlignedBox3d& map);

}  // namespace uavrhc
