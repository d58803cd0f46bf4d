// The footprint cover's raster (world/footprint_cover.cpp): the columns, the heights the solid
// takes in each (what every cover must hold) and the heights each may carry (what keeps a box
// within max_error_m of the solid).
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "world/internal/vertical_ray.h"
#include "world/mesh.h"
#include "world/solidity.h"
#include "world/xy_grid.h"

namespace uavrhc::internal {

/// One building of a cover: its triangles, the rule they are read by and its base (lowest
/// point: the bottom of a kUnderSurface solid).
struct CoverSolid {
  const TriangleMesh* mesh = nullptr;
  SolidRule rule = SolidRule::kWinding;
  double base = 0.0;
};

/// The work a cover may still do (kMaxCoverWork): the phases spend() it, and the first spend
/// past it throws Error naming `context` (the cover) and the cap, so a cover's time is bounded
/// whatever its triangles.
class CoverBudget {
 public:
  CoverBudget(long long work, std::string context) : left_(work), context_(std::move(context)) {}
  void spend(long long n) {
    left_ -= n;
    if (left_ < 0) exhausted();
  }
  const std::string& context() const { return context_; }

 private:
  [[noreturn]] void exhausted() const;
  long long left_;
  std::string context_;
};

/// Sorts and merges overlapping (or touching) intervals in place.
void merge_intervals(std::vector<Interval>* v);

/// The lowest and highest point of [a, b] (a <= b) that no interval of `cover` (sorted,
/// disjoint, closed) contains; false when they cover it all.
bool uncovered_span(double a, double b, const std::vector<Interval>& cover, double* first,
                    double* last);

/// Sorted, disjoint intervals per column of a grid, stored flat.
struct ColumnLists {
  std::vector<std::size_t> start;  ///< size columns + 1
  std::vector<Interval> items;
  std::pair<const Interval*, const Interval*> at(std::size_t col) const {
    return {items.data() + start[col], items.data() + start[col + 1]};
  }
};

/// The columns over `bounds` for an error of `max_error_m`: max_error_m / 3 wide, wider for a
/// building of more than kMaxCoverColumns such columns.
/// @throws Error (naming `context`) when that would take columns wider than
///         kMaxCoverCellPerError * max_error_m.
XyGrid column_grid(const Eigen::AlignedBox3d& bounds, double max_error_m,
                   const std::string& context);

/// The exact heights the solids take in each column: every triangle clipped to the column
/// (down to the base under an open surface), and the solid intervals of the vertical ray
/// through the column's centre. Each interval spends one unit of `budget`.
/// @throws Error past kMaxCoverRecords intervals, before they are sorted.
ColumnLists required_heights(const std::vector<CoverSolid>& solids, const XyGrid& grid,
                             CoverBudget* budget);

/// The heights each column may carry: within max_error_m of a solid height of a nearby column.
/// A point in column (i, j) and one in column (i + di, j + dj) are at most (|di| + 1) cells
/// apart along x (and so for y), so an interval of that column dilated by sqrt(e^2 - dxy^2) is
/// allowed. Computed per column on first use: columns the greedy never reaches (the empty parts
/// of a rotated building's bounds) cost nothing. Non-copyable (a cache).
class AllowedHeights {
 public:
  AllowedHeights(const ColumnLists& must, const XyGrid& grid, double max_error_m,
                 CoverBudget* budget);
  AllowedHeights(const AllowedHeights&) = delete;
  AllowedHeights& operator=(const AllowedHeights&) = delete;

  /// Whether column `col` may carry all of [lo, hi].
  bool carries(std::size_t col, double lo, double hi);
  /// Whether every column of `cells` may carry all of [lo, hi].
  bool carries_all(const CellRange& cells, double lo, double hi);

 private:
  struct Offset {
    int di, dj;
    double r;
  };
  const std::vector<Interval>& at(std::size_t col);

  const ColumnLists& must_;
  XyGrid grid_;
  CoverBudget* budget_;
  std::vector<Offset> stencil_;
  std::vector<std::vector<Interval>> allowed_;
  std::vector<bool> done_;
  std::vector<Interval> scratch_;
};

}  // namespace uavrhc::internal
