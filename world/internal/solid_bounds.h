// The exact bounds of a solid inside a box: the footprint cover's last shrink
// (world/footprint_cover.cpp).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "world/internal/cover_columns.h"
#include "world/xy_grid.h"

namespace uavrhc::internal {

/// A mesh's triangles by blocks of 16 x 16 columns of a raster, each triangle in every block
/// its x-y bounds meet (a triangle with a non-finite vertex in none: it meets no box and no ray,
/// its comparisons fail). Non-copyable (stamps per query).
class TriangleBuckets {
 public:
  TriangleBuckets(const TriangleMesh& mesh, const XyGrid& columns);
  TriangleBuckets(TriangleBuckets&&) = default;
  TriangleBuckets(const TriangleBuckets&) = delete;
  TriangleBuckets& operator=(const TriangleBuckets&) = delete;

  /// The triangles whose blocks meet [x0, x1] x [y0, y1], each once, in index order within a
  /// block.
  void near(double x0, double x1, double y0, double y1, std::vector<std::uint32_t>* out);

 private:
  static constexpr int kColumns = 16;
  CellRange blocks_over(double x0, double x1, double y0, double y1) const;

  XyGrid columns_;
  XyBuckets<std::uint32_t> buckets_;
  std::vector<std::uint32_t> stamp_of_;  // per triangle: the query that last took it
  std::uint32_t stamp_ = 0;
};

/// Each box shrunk to the bounds of the union of the solids inside it (the union still contains
/// the solids: each box keeps all of its own part of them); boxes that hold no solid are
/// dropped. Under an open surface the solid inside a box is its triangles over the box's
/// footprint down to the base; for closed ones, a face of the box that no triangle reaches lies
/// wholly inside or wholly outside the solid, tested at its centre.
/// Every triangle looked at spends one unit of `budget`.
std::vector<Eigen::AlignedBox3d> shrink_to_solid(const std::vector<Eigen::AlignedBox3d>& boxes,
                                                 const std::vector<CoverSolid>& solids,
                                                 const XyGrid& columns, CoverBudget* budget);

}  // namespace uavrhc::internal
