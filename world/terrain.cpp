#include "world/terrain.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "world/internal/polygon_clip.h"

namespace uavrhc {
namespace {

using Vec3 = Eigen::Vector3d;

using internal::clip_axis;

}  // namespace

std::vector<Eigen::AlignedBox3d> terrain_columns(const std::vector<const TriangleMesh*>& meshes,
                                                 const Eigen::AlignedBox3d& region,
                                                 const TerrainColumnSettings& settings) {
  std::vector<Eigen::AlignedBox3d> out;
  if (region.isEmpty() || !(settings.cell_m > 0)) return out;
  const double c = settings.cell_m;
  const double x0 = region.min().x();
  const double y0 = region.min().y();
  const int nx = std::max(1, static_cast<int>(std::ceil((region.max().x() - x0) / c - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil((region.max().y() - y0) / c - 1e-9)));
  const double none = -std::numeric_limits<double>::infinity();
  std::vector<double> top(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), none);
  const auto cell_edge_x = [&](int i) { return std::min(x0 + i * c, region.max().x()); };
  const auto cell_edge_y = [&](int j) { return std::min(y0 + j * c, region.max().y()); };
  std::vector<Vec3> poly, tmp;
  for (const TriangleMesh* mesh : meshes) {
    for (const auto& t : mesh->triangles) {
      const Vec3& a = mesh->vertices[static_cast<std::size_t>(t[0])];
      const Vec3& b = mesh->vertices[static_cast<std::size_t>(t[1])];
      const Vec3& d = mesh->vertices[static_cast<std::size_t>(t[2])];
      const double xmin = std::min({a.x(), b.x(), d.x()});
      const double xmax = std::max({a.x(), b.x(), d.x()});
      const double ymin = std::min({a.y(), b.y(), d.y()});
      const double ymax = std::max({a.y(), b.y(), d.y()});
      if (!(xmax >= x0 && ymax >= y0 && xmin <= region.max().x() && ymin <= region.max().y()) ||
          !a.allFinite() || !b.allFinite() || !d.allFinite()) {
        continue;  // outside the region, or not finite (NaN fails every comparison)
      }
      const int i0 = std::clamp(static_cast<int>(std::floor((xmin - x0) / c)), 0, nx - 1);
      const int i1 = std::clamp(static_cast<int>(std::floor((xmax - x0) / c)), 0, nx - 1);
      const int j0 = std::clamp(static_cast<int>(std::floor((ymin - y0) / c)), 0, ny - 1);
      const int j1 = std::clamp(static_cast<int>(std::floor((ymax - y0) / c)), 0, ny - 1);
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) {
          poly.assign({a, b, d});
          clip_axis(poly, 0, cell_edge_x(i), false, &tmp);
          clip_axis(tmp, 0, cell_edge_x(i + 1), true, &poly);
          clip_axis(poly, 1, cell_edge_y(j), false, &tmp);
          clip_axis(tmp, 1, cell_edge_y(j + 1), true, &poly);
          if (poly.empty()) continue;
          double& h = top[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                          static_cast<std::size_t>(i)];
          for (const Vec3& p : poly) h = std::max(h, p.z());
        }
      }
    }
  }
  const auto at = [&](int i, int j) -> double {
    return top[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
               static_cast<std::size_t>(i)];
  };
  std::vector<bool> used(top.size(), false);
  const auto open = [&](int i, int j) {
    const std::size_t k =
        static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i);
    return !used[k] && top[k] > none && top[k] > settings.min_top_z;
  };
  const double tol = settings.merge_tolerance_m;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (!open(i, j)) continue;
      double lo = at(i, j);
      double hi = lo;
      int i1 = i;
      while (i1 + 1 < nx && open(i1 + 1, j) &&
             std::max(hi, at(i1 + 1, j)) - std::min(lo, at(i1 + 1, j)) <= tol) {
        ++i1;
        lo = std::min(lo, at(i1, j));
        hi = std::max(hi, at(i1, j));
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
          rlo = std::min(rlo, at(k, j1 + 1));
          rhi = std::max(rhi, at(k, j1 + 1));
          ok = rhi - rlo <= tol;
        }
        if (!ok) break;
        ++j1;
        lo = rlo;
        hi = rhi;
      }
      for (int jj = j; jj <= j1; ++jj) {
        for (int ii = i; ii <= i1; ++ii) {
          used[static_cast<std::size_t>(jj) * static_cast<std::size_t>(nx) +
               static_cast<std::size_t>(ii)] = true;
        }
      }
      out.emplace_back(
          Vec3(cell_edge_x(i), cell_edge_y(j), settings.bottom_z),
          Vec3(cell_edge_x(i1 + 1), cell_edge_y(j1 + 1), std::max(hi, settings.bottom_z)));
    }
  }
  return out;
}

}  // namespace uavrhc
