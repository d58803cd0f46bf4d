#include "world/terrain.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "world/error.h"
#include "world/internal/polygon_clip.h"
#include "world/xy_grid.h"

namespace uavrhc {
namespace {

using Vec3 = Eigen::Vector3d;

using internal::clip_axis;

constexpr double kNone = -std::numeric_limits<double>::infinity();

// The height field over the cells the terrain meets: per cell of `window` (a rectangle of the
// grid `g` over the whole region) the highest terrain point over it (kNone: none). Cell edges
// stop at the region's max corner (the last cells may be narrower). Cells outside the window
// hold no terrain, so they get no column and merge with none: the columns are those of a field
// over the whole region.
struct HeightField {
  XyGrid g;
  Eigen::AlignedBox3d region;
  CellRange window;
  std::vector<double> top;
  int width() const { return window.i1 - window.i0 + 1; }
  int height() const { return window.j1 - window.j0 + 1; }
  // Local cell (i, j) of the window.
  std::size_t local(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(width()) +
           static_cast<std::size_t>(i);
  }
  double edge_x(int i) const { return std::min(g.x_at(window.i0 + i), region.max().x()); }
  double edge_y(int j) const { return std::min(g.y_at(window.j0 + j), region.max().y()); }
  double at(int i, int j) const { return top[local(i, j)]; }
};

// The global cells a triangle's bounds meet; false when it lies outside the region or is not
// finite (NaN fails every comparison).
bool triangle_cells(const Vec3& a, const Vec3& b, const Vec3& d, const XyGrid& g,
                    const Eigen::AlignedBox3d& region, CellRange* cells) {
  const double xmin = std::min({a.x(), b.x(), d.x()});
  const double xmax = std::max({a.x(), b.x(), d.x()});
  const double ymin = std::min({a.y(), b.y(), d.y()});
  const double ymax = std::max({a.y(), b.y(), d.y()});
  if (!(xmax >= g.x0 && ymax >= g.y0 && xmin <= region.max().x() && ymin <= region.max().y()) ||
      !a.allFinite() || !b.allFinite() || !d.allFinite()) {
    return false;
  }
  *cells = g.cells_over(xmin, xmax, ymin, ymax);
  return true;
}

// Calls f(a, b, d, cells) for every terrain triangle in the region, with its global cells.
template <typename F>
void for_each_triangle(const std::vector<const TriangleMesh*>& meshes, const XyGrid& g,
                       const Eigen::AlignedBox3d& region, F&& f) {
  for (const TriangleMesh* mesh : meshes) {
    for (const auto& t : mesh->triangles) {
      const Vec3& a = mesh->vertices[static_cast<std::size_t>(t[0])];
      const Vec3& b = mesh->vertices[static_cast<std::size_t>(t[1])];
      const Vec3& d = mesh->vertices[static_cast<std::size_t>(t[2])];
      CellRange cells;
      if (triangle_cells(a, b, d, g, region, &cells)) f(a, b, d, cells);
    }
  }
}

double cell_count(const CellRange& r) {
  return (static_cast<double>(r.i1) - r.i0 + 1) * (static_cast<double>(r.j1) - r.j0 + 1);
}

// The window of cells the terrain meets, checked against the caps before anything is
// allocated: its cells (memory) and the cells its triangles' bounds cross (time).
CellRange terrain_window(const std::vector<const TriangleMesh*>& meshes, const XyGrid& g,
                         const Eigen::AlignedBox3d& region) {
  CellRange window{g.nx, -1, g.ny, -1};
  double visits = 0.0;
  for_each_triangle(meshes, g, region,
                    [&](const Vec3&, const Vec3&, const Vec3&, const CellRange& c) {
                      window = {std::min(window.i0, c.i0), std::max(window.i1, c.i1),
                                std::min(window.j0, c.j0), std::max(window.j1, c.j1)};
                      visits += cell_count(c);
                    });
  if (window.i1 < window.i0) return window;
  const double cells = cell_count(window);
  if (cells > kMaxTerrainCells) {
    throw Error(fmt::format(
        "/obstacles/terrain_cell_m: a {:g} m height field over the terrain's {:.6g} x {:.6g} m "
        "in the map is {:.3g} cells (at most {:.3g}): expected a terrain_cell_m of at least "
        "{:.3g} m, or a smaller map",
        g.cell, (window.i1 - window.i0 + 1) * g.cell, (window.j1 - window.j0 + 1) * g.cell, cells,
        kMaxTerrainCells, g.cell * std::sqrt(cells / kMaxTerrainCells)));
  }
  if (visits > kMaxTerrainVisits) {
    throw Error(fmt::format(
        "/obstacles/terrain_cell_m: the terrain's triangles cross {:.3g} cells of {:g} m (at "
        "most {:.3g}): expected a larger terrain_cell_m, or fewer overlapping triangles",
        visits, g.cell, kMaxTerrainVisits));
  }
  return window;
}

// Raises the cells the triangle crosses (global `cells`) to its highest clipped point over each.
void raise_cells(const Vec3& a, const Vec3& b, const Vec3& d, const CellRange& cells,
                 HeightField* field, std::vector<Vec3>* poly, std::vector<Vec3>* tmp) {
  for (int j = cells.j0 - field->window.j0; j <= cells.j1 - field->window.j0; ++j) {
    for (int i = cells.i0 - field->window.i0; i <= cells.i1 - field->window.i0; ++i) {
      poly->assign({a, b, d});
      clip_axis(*poly, 0, field->edge_x(i), false, tmp);
      clip_axis(*tmp, 0, field->edge_x(i + 1), true, poly);
      clip_axis(*poly, 1, field->edge_y(j), false, tmp);
      clip_axis(*tmp, 1, field->edge_y(j + 1), true, poly);
      if (poly->empty()) continue;
      double& h = field->top[field->local(i, j)];
      for (const Vec3& p : *poly) h = std::max(h, p.z());
    }
  }
}

// Greedy rectangles in row order: from each cell not yet used, as far along x as the tops stay
// within the tolerance, then as many rows up as the whole width does.
std::vector<Eigen::AlignedBox3d> merge_columns(const HeightField& f,
                                               const TerrainColumnSettings& settings) {
  const int nx = f.width();
  const int ny = f.height();
  std::vector<Eigen::AlignedBox3d> out;
  std::vector<bool> used(f.top.size(), false);
  const auto open = [&](int i, int j) {
    const std::size_t k = f.local(i, j);
    return !used[k] && f.top[k] > kNone && f.top[k] > settings.min_top_z;
  };
  const double tol = settings.merge_tolerance_m;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (!open(i, j)) continue;
      double lo = f.at(i, j);
      double hi = lo;
      int i1 = i;
      while (i1 + 1 < nx && open(i1 + 1, j) &&
             std::max(hi, f.at(i1 + 1, j)) - std::min(lo, f.at(i1 + 1, j)) <= tol) {
        ++i1;
        lo = std::min(lo, f.at(i1, j));
        hi = std::max(hi, f.at(i1, j));
      }
      int j1 = j;
      for (;;) {
        if (j1 + 1 >= ny) break;
        double rlo = lo, rhi = hi;
        bool ok = true;
        for (int k = i; k <= i1 && ok; ++k) {
          if (!open(k, j1 + 1)) {
            ok = false;
            break;
          }
          rlo = std::min(rlo, f.at(k, j1 + 1));
          rhi = std::max(rhi, f.at(k, j1 + 1));
          ok = rhi - rlo <= tol;
        }
        if (!ok) break;
        ++j1;
        lo = rlo;
        hi = rhi;
      }
      for (int jj = j; jj <= j1; ++jj) {
        for (int ii = i; ii <= i1; ++ii) used[f.local(ii, jj)] = true;
      }
      out.emplace_back(Vec3(f.edge_x(i), f.edge_y(j), settings.bottom_z),
                       Vec3(f.edge_x(i1 + 1), f.edge_y(j1 + 1), std::max(hi, settings.bottom_z)));
    }
  }
  return out;
}

}  // namespace

std::vector<Eigen::AlignedBox3d> terrain_columns(const std::vector<const TriangleMesh*>& meshes,
                                                 const Eigen::AlignedBox3d& region,
                                                 const TerrainColumnSettings& settings) {
  if (region.isEmpty() || !(settings.cell_m > 0)) return {};
  HeightField field;
  field.region = region;
  XyGrid& g = field.g;
  g.cell = settings.cell_m;
  g.x0 = region.min().x();
  g.y0 = region.min().y();
  // Counted in double first: a 2e6 m map at 0.5 m is 4e6 cells a side, an int would do, but
  // not without the check (the cell is at least 0.5 m by the scene's range, not here).
  const double nx = std::max(1.0, std::ceil((region.max().x() - g.x0) / g.cell - 1e-9));
  const double ny = std::max(1.0, std::ceil((region.max().y() - g.y0) / g.cell - 1e-9));
  if (!(nx <= kMaxTerrainSide && ny <= kMaxTerrainSide)) {
    throw Error(fmt::format(
        "/obstacles/terrain_cell_m: a {:g} m height field over the map's {:.6g} x {:.6g} m has "
        "{:.3g} x {:.3g} cells (at most {:.3g} a side): expected a larger terrain_cell_m",
        g.cell, region.sizes().x(), region.sizes().y(), nx, ny, kMaxTerrainSide));
  }
  g.nx = static_cast<int>(nx);
  g.ny = static_cast<int>(ny);
  field.window = terrain_window(meshes, g, region);
  if (field.window.i1 < field.window.i0) return {};  // no terrain in the region
  field.top.assign(
      static_cast<std::size_t>(field.width()) * static_cast<std::size_t>(field.height()), kNone);
  std::vector<Vec3> poly, tmp;
  for_each_triangle(meshes, g, region,
                    [&](const Vec3& a, const Vec3& b, const Vec3& d, const CellRange& cells) {
                      raise_cells(a, b, d, cells, &field, &poly, &tmp);
                    });
  return merge_columns(field, settings);
}

}  // namespace uavrhc
