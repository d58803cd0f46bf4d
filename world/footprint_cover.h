#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "world/mesh.h"
#include "world/solidity.h"

namespace uavrhc {

/// The result of footprint_cover().
struct FootprintCover {
  std::vector<Eigen::AlignedBox3d> boxes;
  MeshDefects defects;
  SolidRule rule = SolidRule::kWinding;
  double cell_m = 0.0;  ///< the raster's column width used
};

/// Axis-aligned boxes whose union contains the building's solid (SolidRule) and every one of
/// its triangles, with every box point within `max_error_m` of the solid (when the raster's
/// cell, max_error_m / 3 unless the building is huge, is at most max_error_m / sqrt(2)).
///
/// Method: the building's bounds are cut into vertical columns of width max_error_m / 3; per
/// column the exact set of heights the solid takes there (each triangle clipped to the column,
/// plus the solid intervals of a vertical ray through its centre) is a list of intervals. A
/// column may carry a box over [z0, z1] when every point of it is within max_error_m of a
/// column's solid heights (a conservative bound from the columns' distance). Boxes are grown
/// greedily (highest uncovered interval first, then a maximal rectangle of columns that may
/// carry it); each then shrinks to the columns where it alone holds required heights (or is
/// dropped when there are none), and is finally shrunk to the exact bounds of the solid inside
/// it.
/// @pre max_error_m > 0.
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
