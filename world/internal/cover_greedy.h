// The footprint cover's boxes on its raster (world/footprint_cover.cpp): grown greedily from the
// highest uncovered heights, merged with their neighbours, then trimmed to what each alone
// covers.
#pragma once

#include <vector>

#include "world/internal/cover_columns.h"
#include "world/xy_grid.h"

namespace uavrhc::internal {

/// A box on the raster: columns i0..i1, rows j0..j1, heights [lo, hi].
struct ColumnBox {
  int i0, i1, j0, j1;
  double lo, hi;
  CellRange cells() const { return {i0, i1, j0, j1}; }
};

/// Greedy cover: the highest uncovered interval seeds a box over its heights, grown into a
/// maximal rectangle of columns that may carry it (the best of three growth orders), reaching
/// down to the lowest uncovered height that joins it; its heights are then covered there.
/// Every required height of `must` ends in some box.
std::vector<ColumnBox> grow_boxes(const ColumnLists& must, const XyGrid& grid,
                                  AllowedHeights* allowed, CoverBudget* budget);

/// Greedy merging, first fit: a box absorbs a neighbour (heights within 2 max_error_m) when
/// their common bounding box may be carried by every column of it (a few passes; skipped for
/// more than 400 boxes).
void merge_neighbours(std::vector<ColumnBox>* boxes, AllowedHeights* allowed, double max_error_m);

/// Each box keeps only what it alone covers: shrunk in x and y to the columns where it holds a
/// required height that no other box covers, and dropped when there are none. Smallest first,
/// each against the others as they are at that moment, so the union keeps covering every
/// required height; a shrunk box lies inside the one it was, so it stays within the error.
/// Skipped (the cover stays valid, only less tight) when the boxes' columns add up to more than
/// 5 * 10^7. The growth and the trim spend `budget` by the columns they visit.
void trim_to_residual(std::vector<ColumnBox>* boxes, const ColumnLists& must, const XyGrid& grid,
                      CoverBudget* budget);

}  // namespace uavrhc::internal
