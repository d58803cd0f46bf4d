#include "world/terrain.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "world/internal/polygon_clip.h"
#include "world/xy_grid.h"

namespace uavrhc {
namespace {

using Vec3 = Eigen::Vector3d;

using internal::clip_axis;

constexpr double kNone = -std::numeric_limits<double>::infinity();

// The height field: per cell of `g` the highest terrain point over it (kNone: none). Cell edges
// stop at the region's max corner (the last cells may be narrower).
struct HeightField {
  XyGrid g;
  Eigen::AlignedBox3d region;
  std::vector<double> top;
  double edge_x(int i) const { return std::min(g.x_at(i), region.max().x()); }
  double edge_y(int j) const { return std::min(g.y_at(j), region.max().y()); }
  double at(int i, int j) const { return top[g.index(i, j)]; }
};

// Raises the cells the triangle crosses to its highest clipped point over each.
void raise_cells(const Vec3& a, const Vec3& b, const Vec3& d, HeightField* field,
                 std::vector<Vec3>* poly, std::vector<Vec3>* tmp) {
  const Eigen::AlignedBox3d& region = field->region;
  const double xmin = std::min({a.x(), b.x(), d.x()});
  const double xmax = std::max({a.x(), b.x(), d.x()});
  const double ymin = std::min({a.y(), b.y(), d.y()});
  const double ymax = std::max({a.y(), b.y(), d.y()});
  if (!(xmax >= field->g.x0 && ymax >= field->g.y0 && xmin <= region.max().x() &&
        ymin <= region.max().y()) ||
      !a.allFinite() || !b.allFinite() || !d.allFinite()) {
    return;  // outside the region, or not finite (NaN fails every comparison)
  }
  const CellRange cells = field->g.cells_over(xmin, xmax, ymin, ymax);
  for (int j = cells.j0; j <= cells.j1; ++j) {
    for (int i = cells.i0; i <= cells.i1; ++i) {
      poly->assign({a, b, d});
      clip_axis(*poly, 0, field->edge_x(i), false, tmp);
      clip_axis(*tmp, 0, field->edge_x(i + 1), true, poly);
      clip_axis(*poly, 1, field->edge_y(j), false, tmp);
      clip_axis(*tmp, 1, field->edge_y(j + 1), true, poly);
      if (poly->empty()) continue;
      double& h = field->top[field->g.index(i, j)];
      for (const Vec3& p : *poly) h = std::max(h, p.z());
    }
  }
}

// Greedy rectangles in row order: from each cell not yet used, as far along x as the tops stay
// within the tolerance, then as many rows up as the whole width does.
std::vector<Eigen::AlignedBox3d> merge_columns(const HeightField& f,
                                               const TerrainColumnSettings& settings) {
  const XyGrid& g = f.g;
  std::vector<Eigen::AlignedBox3d> out;
  std::vector<bool> used(f.top.size(), false);
  const auto open = [&](int i, int j) {
    const std::size_t k = g.index(i, j);
    return !used[k] && f.top[k] > kNone && f.top[k] > settings.min_top_z;
  };
  const double tol = settings.merge_tolerance_m;
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      if (!open(i, j)) continue;
      double lo = f.at(i, j);
      double hi = lo;
      int i1 = i;
      while (i1 + 1 < g.nx && open(i1 + 1, j) &&
             std::max(hi, f.at(i1 + 1, j)) - std::min(lo, f.at(i1 + 1, j)) <= tol) {
        ++i1;
        lo = std::min(lo, f.at(i1, j));
        hi = std::max(hi, f.at(i1, j));
      }
      int j1 = j;
      for (;;) {
        if (j1 + 1 >= g.ny) break;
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
        for (int ii = i; ii <= i1; ++ii) used[g.index(ii, jj)] = true;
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
  g.nx = std::max(1, static_cast<int>(std::ceil((region.max().x() - g.x0) / g.cell - 1e-9)));
  g.ny = std::max(1, static_cast<int>(std::ceil((region.max().y() - g.y0) / g.cell - 1e-9)));
  field.top.assign(g.size(), kNone);
  std::vector<Vec3> poly, tmp;
  for (const TriangleMesh* mesh : meshes) {
    for (const auto& t : mesh->triangles) {
      raise_cells(mesh->vertices[static_cast<std::size_t>(t[0])],
                  mesh->vertices[static_cast<std::size_t>(t[1])],
                  mesh->vertices[static_cast<std::size_t>(t[2])], &field, &poly, &tmp);
    }
  }
  return merge_columns(field, settings);
}

}  // namespace uavrhc
