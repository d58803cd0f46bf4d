#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace uavrhc {

/// An inclusive rectangle of grid cells: columns i0..i1, rows j0..j1.
struct CellRange {
  int i0 = 0, i1 = -1, j0 = 0, j1 = -1;
};

/// A regular grid of square cells over the x-y plane, the one grid of the world and the
/// planner: cell (i, j) spans [x0 + i cell, x0 + (i + 1) cell) x [y0 + j cell, y0 + (j + 1)
/// cell) and has the flat index j nx + i. Used as raster (the footprint cover's columns, the
/// terrain's height field, the cover measure's cells, sampled at their centres) and as an index
/// of things by the cells their bounds meet (XyBuckets). Lookups clamp to the grid: a point
/// beyond an edge maps to the edge's cell, so a query rectangle and an item's bounds that meet
/// always share a cell.
///
/// A plain value; every caller sets the cell and the cell counts by its own rule (each a
/// documented choice of its own: see where they are built).
struct XyGrid {
  double x0 = 0.0;
  double y0 = 0.0;
  double cell = 1.0;  ///< > 0
  int nx = 1;         ///< >= 1
  int ny = 1;         ///< >= 1

  std::size_t size() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i);
  }
  /// The column and row of a flat index.
  int column_of(std::size_t index) const {
    return static_cast<int>(index % static_cast<std::size_t>(nx));
  }
  int row_of(std::size_t index) const {
    return static_cast<int>(index / static_cast<std::size_t>(nx));
  }

  /// The column holding x, clamped to [0, nx - 1] (NaN: 0).
  int column(double x) const { return clamped_floor((x - x0) / cell, nx); }
  /// The row holding y, clamped to [0, ny - 1] (NaN: 0).
  int row(double y) const { return clamped_floor((y - y0) / cell, ny); }
  /// The cells that the rectangle [xmin, xmax] x [ymin, ymax] meets, clamped to the grid.
  CellRange cells_over(double xmin, double xmax, double ymin, double ymax) const {
    return {column(xmin), column(xmax), row(ymin), row(ymax)};
  }
  /// The cells that a box's x-y bounds meet, clamped to the grid.
  CellRange cells_over(const Eigen::AlignedBox3d& box) const {
    return cells_over(box.min().x(), box.max().x(), box.min().y(), box.max().y());
  }
  /// Whether (x, y) lies in the grid's own cells (no clamping); sets *i and *j when it does.
  bool find(double x, double y, int* i, int* j) const {
    const double u = std::floor((x - x0) / cell);
    const double v = std::floor((y - y0) / cell);
    if (!(u >= 0.0 && u < nx && v >= 0.0 && v < ny)) return false;
    *i = static_cast<int>(u);
    *j = static_cast<int>(v);
    return true;
  }

  /// The low edges of column i and row j.
  double x_at(int i) const { return x0 + i * cell; }
  double y_at(int j) const { return y0 + j * cell; }
  /// The centres of column i and row j.
  double centre_x(int i) const { return x0 + (i + 0.5) * cell; }
  double centre_y(int j) const { return y0 + (j + 0.5) * cell; }
  /// The first column (row) whose centre is at or after x (y), clamped to [0, nx] ([0, ny]):
  /// the columns of centres in [a, b) are first_centre_column(a) .. first_centre_column(b) - 1.
  int first_centre_column(double x) const { return first_centre((x - x0) / cell, nx); }
  int first_centre_row(double y) const { return first_centre((y - y0) / cell, ny); }

  /// The grid of blocks of k x k cells (the last block of a row or column may be partial):
  /// cell (i, j) lies in block (i / k, j / k).
  XyGrid blocks(int k) const {
    XyGrid out = *this;
    out.cell = cell * k;
    out.nx = (nx + k - 1) / k;
    out.ny = (ny + k - 1) / k;
    return out;
  }

 private:
  static int clamped_floor(double u, int n) {
    const double f = std::floor(u);
    if (!(f > 0.0)) return 0;  // NaN too
    return f >= n - 1 ? n - 1 : static_cast<int>(f);
  }
  static int first_centre(double u, int n) {
    return static_cast<int>(std::clamp(std::ceil(u - 0.5), 0.0, static_cast<double>(n)));
  }
};

/// Ids listed per cell of an XyGrid: an id inserted over a rectangle of cells is listed in each
/// of them, in insertion order. Copyable value.
template <typename Id>
class XyBuckets {
 public:
  explicit XyBuckets(const XyGrid& grid) : grid_(grid), lists_(grid.size()) {}

  const XyGrid& grid() const { return grid_; }
  /// Lists `id` in every cell of `cells`.
  void insert(Id id, const CellRange& cells) {
    for (int j = cells.j0; j <= cells.j1; ++j) {
      for (int i = cells.i0; i <= cells.i1; ++i) lists_[grid_.index(i, j)].push_back(id);
    }
  }
  /// The ids of one cell, in insertion order.
  const std::vector<Id>& at(int i, int j) const { return lists_[grid_.index(i, j)]; }
  /// Calls f(list) for the list of every cell of `cells`, row by row.
  template <typename F>
  void visit(const CellRange& cells, F&& f) const {
    for (int j = cells.j0; j <= cells.j1; ++j) {
      for (int i = cells.i0; i <= cells.i1; ++i) f(lists_[grid_.index(i, j)]);
    }
  }
  /// The ids listed in any cell of `cells`, ascending, each once.
  std::vector<Id> ids_over(const CellRange& cells) const {
    std::vector<Id> out;
    visit(cells,
          [&](const std::vector<Id>& list) { out.insert(out.end(), list.begin(), list.end()); });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

 private:
  XyGrid grid_;
  std::vector<std::vector<Id>> lists_;
};

}  // namespace uavrhc
