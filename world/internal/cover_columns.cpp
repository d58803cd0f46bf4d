#include "world/internal/cover_columns.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "world/error.h"
#include "world/footprint_cover.h"
#include "world/internal/polygon_clip.h"

namespace uavrhc::internal {
namespace {

using Vec3 = Eigen::Vector3d;
using Polygon = std::vector<Vec3>;

// Column width = max_error / this. Measured on the three tiles: 3 gives the same boxes and
// blocked air as 4 or 6 (within 5 %) in a third (a tenth) of the time.
constexpr double kColumnsPerError = 3.0;

// A height interval a column must hold.
struct Record {
  std::size_t col;
  double lo, hi;
};

// Where the vertical ray through a column's centre crosses a triangle of solid `solid`.
struct ColumnCrossing {
  std::size_t col;
  std::size_t solid;
  Crossing c;
};

// The least and greatest coordinate `axis` of a polygon's points (not empty).
std::pair<double, double> extent(const Polygon& poly, int axis) {
  double lo = poly[0][axis];
  double hi = lo;
  for (const Vec3& p : poly) {
    lo = std::min(lo, p[axis]);
    hi = std::max(hi, p[axis]);
  }
  return {lo, hi};
}

// The triangle clipped to row j's band, then to each column of the band's x-range: one record
// per column it meets (its heights there), and the crossing of the column's central ray.
// Scratch polygons of the clipping.
struct ClipScratch {
  Polygon poly, tmp, band;
};

void clip_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const CoverSolid& solid,
                   std::size_t solid_index, const XyGrid& g, ClipScratch* scratch,
                   std::vector<Record>* records, std::vector<ColumnCrossing>* crossings) {
  Polygon& poly = scratch->poly;
  Polygon& tmp = scratch->tmp;
  Polygon& band = scratch->band;
  Projected pt;
  const bool flat = !make_projected(a, b, c, &pt);
  const int i0 = g.column(std::min({a.x(), b.x(), c.x()}));
  const int i1 = g.column(std::max({a.x(), b.x(), c.x()}));
  const int j0 = g.row(std::min({a.y(), b.y(), c.y()}));
  const int j1 = g.row(std::max({a.y(), b.y(), c.y()}));
  for (int j = j0; j <= j1; ++j) {
    band.assign({a, b, c});
    clip_axis(band, 1, g.y_at(j), false, &tmp);
    if (tmp.empty()) continue;
    clip_axis(tmp, 1, g.y_at(j + 1), true, &band);
    if (band.empty()) continue;
    const auto [bx0, bx1] = extent(band, 0);
    for (int i = std::max(i0, g.column(bx0)); i <= std::min(i1, g.column(bx1)); ++i) {
      clip_axis(band, 0, g.x_at(i), false, &tmp);
      if (tmp.empty()) continue;
      clip_axis(tmp, 0, g.x_at(i + 1), true, &poly);
      if (poly.empty()) continue;
      const auto [lo, hi] = extent(poly, 2);
      const std::size_t col = g.index(i, j);
      // Under an open surface everything down to the base is solid, also in the columns its
      // edge only clips (where the ray through the centre misses it).
      const bool open = solid.rule == SolidRule::kUnderSurface;
      records->push_back({col, open ? std::min(solid.base, lo) : lo, hi});
      double z = 0;
      if (!flat && vertical_hit(pt, g.x_at(i) + 0.5 * g.cell, g.y_at(j) + 0.5 * g.cell, &z)) {
        crossings->push_back({col, solid_index, {z, pt.sign}});
      }
    }
  }
}

// The solid intervals of each column's central ray, per solid, as records.
void add_ray_intervals(std::vector<ColumnCrossing>* crossings,
                       const std::vector<CoverSolid>& solids, std::vector<Record>* records) {
  std::sort(crossings->begin(), crossings->end(),
            [](const ColumnCrossing& x, const ColumnCrossing& y) {
              return x.col != y.col ? x.col < y.col : x.solid < y.solid;
            });
  std::vector<Crossing> line;
  std::vector<Interval> solid;
  for (std::size_t k = 0; k < crossings->size();) {
    const std::size_t col = (*crossings)[k].col;
    const std::size_t m = (*crossings)[k].solid;
    line.clear();
    for (; k < crossings->size() && (*crossings)[k].col == col && (*crossings)[k].solid == m; ++k) {
      line.push_back((*crossings)[k].c);
    }
    solid_intervals(&line, solids[m].rule, solids[m].base, &solid);
    for (const auto& [lo, hi] : solid) records->push_back({col, lo, hi});
  }
}

// The records as merged interval lists per column.
ColumnLists column_lists(std::vector<Record>* records, std::size_t columns) {
  std::sort(records->begin(), records->end(), [](const Record& x, const Record& y) {
    return x.col != y.col ? x.col < y.col : x.lo < y.lo;
  });
  ColumnLists out;
  out.start.assign(columns + 1, 0);
  std::vector<Interval> list;
  std::size_t k = 0;
  for (std::size_t col = 0; col < columns; ++col) {
    out.start[col] = out.items.size();
    list.clear();
    for (; k < records->size() && (*records)[k].col == col; ++k) {
      list.emplace_back((*records)[k].lo, (*records)[k].hi);
    }
    merge_intervals(&list);
    out.items.insert(out.items.end(), list.begin(), list.end());
  }
  out.start[columns] = out.items.size();
  return out;
}

}  // namespace

void merge_intervals(std::vector<Interval>* v) {
  if (v->empty()) return;
  std::sort(v->begin(), v->end());
  std::size_t k = 0;
  for (std::size_t i = 1; i < v->size(); ++i) {
    if ((*v)[i].first <= (*v)[k].second) {
      (*v)[k].second = std::max((*v)[k].second, (*v)[i].second);
    } else {
      (*v)[++k] = (*v)[i];
    }
  }
  v->resize(k + 1);
}

bool uncovered_span(double a, double b, const std::vector<Interval>& cover, double* first,
                    double* last) {
  double cur = a;     // [a, cur] is settled: covered or reported
  bool held = false;  // whether the point cur itself is covered
  bool any = false;
  for (const Interval& v : cover) {
    if (v.second < cur) continue;
    if (v.first > cur) {  // [cur, v.first) is open (cur itself too unless held)
      *first = any ? std::min(*first, cur) : cur;
      *last = std::min(v.first, b);
      any = true;
      if (v.first > b) return true;
    }
    cur = std::max(cur, v.second);
    held = true;
    if (cur >= b) return any;
  }
  if (cur < b || !held) {
    *first = any ? std::min(*first, cur) : cur;
    *last = b;
    return true;
  }
  return any;
}

void CoverBudget::exhausted() const {
  throw Error(fmt::format(
      "{}: more than {:.3g} column tests and triangle looks (the cover's time cap): expected a "
      "larger max_error_m, or \"cover\": \"bbox\"",
      context_, static_cast<double>(kMaxCoverWork)));
}

XyGrid column_grid(const Eigen::AlignedBox3d& bounds, double max_error_m,
                   const std::string& context) {
  XyGrid g;
  g.x0 = bounds.min().x();
  g.y0 = bounds.min().y();
  const double sx = std::max(bounds.sizes().x(), 1e-9);
  const double sy = std::max(bounds.sizes().y(), 1e-9);
  // Wider columns for huge buildings, never past the width where the guarantee degenerates.
  const double widest = std::sqrt(sx * sy / kMaxCoverColumns);
  if (!(widest <= kMaxCoverCellPerError * max_error_m)) {
    throw Error(fmt::format(
        "{}: needs {:.3g} columns of {:g} m (max_error_m * {:g}) at least, more than the cap of "
        "{:.3g} columns (memory): expected a max_error_m of at least {:g} m, or \"cover\": "
        "\"bbox\"",
        context, sx * sy / std::pow(kMaxCoverCellPerError * max_error_m, 2),
        kMaxCoverCellPerError * max_error_m, kMaxCoverCellPerError, kMaxCoverColumns,
        std::ceil(widest / kMaxCoverCellPerError * 1e3) / 1e3));
  }
  g.cell = std::max(max_error_m / kColumnsPerError, widest);
  g.nx = std::max(1, static_cast<int>(std::ceil(sx / g.cell)));
  g.ny = std::max(1, static_cast<int>(std::ceil(sy / g.cell)));
  return g;
}

ColumnLists required_heights(const std::vector<CoverSolid>& solids, const XyGrid& grid,
                             CoverBudget* budget) {
  std::vector<Record> records;
  std::vector<ColumnCrossing> crossings;
  ClipScratch scratch;
  const auto check_records = [&]() {
    if (static_cast<double>(records.size()) > kMaxCoverRecords) {
      throw Error(fmt::format(
          "{}: its triangles leave more than {:.3g} height intervals in the {:.3g} columns of "
          "{:g} m (memory): expected a larger max_error_m, or \"cover\": \"bbox\"",
          budget->context(), kMaxCoverRecords, static_cast<double>(grid.size()), grid.cell));
    }
  };
  for (std::size_t m = 0; m < solids.size(); ++m) {
    const TriangleMesh& mesh = *solids[m].mesh;
    for (const auto& t : mesh.triangles) {
      const Vec3& a = mesh.vertices[static_cast<std::size_t>(t[0])];
      const Vec3& b = mesh.vertices[static_cast<std::size_t>(t[1])];
      const Vec3& c = mesh.vertices[static_cast<std::size_t>(t[2])];
      if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;  // cannot be rastered
      const std::size_t before = records.size();
      clip_triangle(a, b, c, solids[m], m, grid, &scratch, &records, &crossings);
      budget->spend(static_cast<long long>(records.size() - before));
      check_records();
    }
  }
  const std::size_t clipped = records.size();
  add_ray_intervals(&crossings, solids, &records);
  budget->spend(static_cast<long long>(records.size() - clipped));
  check_records();
  return column_lists(&records, grid.size());
}

AllowedHeights::AllowedHeights(const ColumnLists& must, const XyGrid& grid, double max_error_m,
                               CoverBudget* budget)
    : must_(must), grid_(grid), budget_(budget), allowed_(grid.size()), done_(grid.size(), false) {
  const double e = max_error_m;
  const int reach = static_cast<int>(std::ceil(e / grid.cell));
  for (int dj = -reach; dj <= reach; ++dj) {
    for (int di = -reach; di <= reach; ++di) {
      const double dx = (std::abs(di) + 1) * grid.cell;
      const double dy = (std::abs(dj) + 1) * grid.cell;
      const double r2 = e * e - dx * dx - dy * dy;
      if (r2 > 0) stencil_.push_back({di, dj, std::sqrt(r2)});
    }
  }
}

const std::vector<Interval>& AllowedHeights::at(std::size_t col) {
  if (done_[col]) return allowed_[col];
  done_[col] = true;
  budget_->spend(static_cast<long long>(stencil_.size()));
  const int i = grid_.column_of(col);
  const int j = grid_.row_of(col);
  scratch_.clear();
  for (const Offset& o : stencil_) {
    const int ii = i + o.di;
    const int jj = j + o.dj;
    if (ii < 0 || jj < 0 || ii >= grid_.nx || jj >= grid_.ny) continue;
    auto [p, q] = must_.at(grid_.index(ii, jj));
    for (; p != q; ++p) scratch_.emplace_back(p->first - o.r, p->second + o.r);
  }
  merge_intervals(&scratch_);
  allowed_[col] = scratch_;
  return allowed_[col];
}

bool AllowedHeights::carries(std::size_t col, double lo, double hi) {
  budget_->spend(1);
  for (const Interval& v : at(col)) {
    if (v.first <= lo && hi <= v.second) return true;
  }
  return false;
}

bool AllowedHeights::carries_all(const CellRange& cells, double lo, double hi) {
  for (int j = cells.j0; j <= cells.j1; ++j) {
    for (int i = cells.i0; i <= cells.i1; ++i) {
      if (!carries(grid_.index(i, j), lo, hi)) return false;
    }
  }
  return true;
}

}  // namespace uavrhc::internal
