#include "world/cover_measure.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "world/error.h"

namespace uavrhc {
namespace {

using Vec3 = Eigen::Vector3d;

struct Raster {
  double x0 = 0, y0 = 0, r = 1;
  int nx = 0, ny = 0;
  double cx(int i) const { return x0 + (i + 0.5) * r; }
  double cy(int j) const { return y0 + (j + 0.5) * r; }
  // First cell index whose centre is >= v (clamped to [0, n]).
  int first_at_or_after(double v, double origin, int n) const {
    const double k = std::ceil((v - origin) / r - 0.5);
    return static_cast<int>(std::clamp(k, 0.0, static_cast<double>(n)));
  }
};

int find(std::vector<int>* parent, int i) {
  while ((*parent)[static_cast<std::size_t>(i)] != i) {
    int& p = (*parent)[static_cast<std::size_t>(i)];
    p = (*parent)[static_cast<std::size_t>(p)];
    i = p;
  }
  return i;
}

// Marks the cells whose centre lies in the triangle's projection and below the triangle (its
// height there >= z), and above `base`.
void mark_under(const Vec3& a, const Vec3& b, const Vec3& c, double z, double base, const Raster& g,
                std::vector<std::uint8_t>* cells) {
  if (z < base || !a.allFinite() || !b.allFinite() || !c.allFinite()) return;
  const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  if (det == 0.0) return;
  if (std::max({a.z(), b.z(), c.z()}) < z) return;
  const int i0 = g.first_at_or_after(std::min({a.x(), b.x(), c.x()}), g.x0, g.nx);
  const int i1 = g.first_at_or_after(std::max({a.x(), b.x(), c.x()}), g.x0, g.nx);
  const int j0 = g.first_at_or_after(std::min({a.y(), b.y(), c.y()}), g.y0, g.ny);
  const int j1 = g.first_at_or_after(std::max({a.y(), b.y(), c.y()}), g.y0, g.ny);
  for (int j = j0; j < j1 + 1 && j < g.ny; ++j) {
    for (int i = i0; i < i1 + 1 && i < g.nx; ++i) {
      const double px = g.cx(i) - a.x();
      const double py = g.cy(j) - a.y();
      // Barycentric coordinates (u for b, v for c).
      const double u = (px * (c.y() - a.y()) - py * (c.x() - a.x())) / det;
      const double v = (py * (b.x() - a.x()) - px * (b.y() - a.y())) / det;
      if (u < 0 || v < 0 || u + v > 1) continue;
      const double h = a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z());
      if (h >= z)
        (*cells)[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
                 static_cast<std::size_t>(i)] = 1;
    }
  }
}

// Enclosed air (raster_at_z): the components of non-solid cells that touch no edge of the
// raster, kept where a building's triangle lies above every cell.
void mark_enclosed(const std::vector<Building>& buildings, double z, const Raster& g,
                   AltitudeRaster* out) {
  const std::vector<std::uint8_t>& solid = out->solid;
  const std::size_t nx = static_cast<std::size_t>(g.nx), ny = static_cast<std::size_t>(g.ny);
  const std::size_t n = nx * ny;
  // 1: reached from the edge, 2: in a component away from the edge.
  std::vector<std::uint8_t> state(n, 0);
  // Breadth first: the queue holds a front, not a path (a raster of 10^7-10^8 cells).
  std::deque<std::size_t> queue;
  auto flood = [&](std::size_t seed, std::uint8_t mark, std::vector<std::size_t>* cells) {
    queue.assign(1, seed);
    state[seed] = mark;
    while (!queue.empty()) {
      const std::size_t k = queue.front();
      queue.pop_front();
      if (cells != nullptr) cells->push_back(k);
      const std::size_t i = k % nx, j = k / nx;
      const std::size_t next[4] = {i > 0 ? k - 1 : n, i + 1 < nx ? k + 1 : n, j > 0 ? k - nx : n,
                                   j + 1 < ny ? k + nx : n};
      for (std::size_t m : next) {
        if (m < n && state[m] == 0 && solid[m] == 0) {
          state[m] = mark;
          queue.push_back(m);
        }
      }
    }
  };
  for (std::size_t i = 0; i < nx; ++i) {
    for (std::size_t k : {i, (ny - 1) * nx + i}) {
      if (state[k] == 0 && solid[k] == 0) flood(k, 1, nullptr);
    }
  }
  for (std::size_t j = 0; j < ny; ++j) {
    for (std::size_t k : {j * nx, j * nx + nx - 1}) {
      if (state[k] == 0 && solid[k] == 0) flood(k, 1, nullptr);
    }
  }
  bool any = false;
  for (std::size_t k = 0; k < n && !any; ++k) any = state[k] == 0 && solid[k] == 0;
  if (!any) return;
  // Which cells have a building's triangle above them.
  std::vector<std::uint8_t> roofed(n, 0);
  for (const Building& b : buildings) {
    if (b.terrain) continue;
    const TriangleMesh& m = b.mesh;
    for (const auto& t : m.triangles) {
      mark_under(m.vertices[static_cast<std::size_t>(t[0])],
                 m.vertices[static_cast<std::size_t>(t[1])],
                 m.vertices[static_cast<std::size_t>(t[2])], z, -INFINITY, g, &roofed);
    }
  }
  std::vector<std::size_t> cells;
  for (std::size_t k = 0; k < n; ++k) {
    if (state[k] != 0 || solid[k] != 0) continue;
    cells.clear();
    flood(k, 2, &cells);
    const bool covered =
        std::all_of(cells.begin(), cells.end(), [&](std::size_t c) { return roofed[c] != 0; });
    if (covered) {
      for (std::size_t c : cells) out->enclosed[c] = 1;
    }
  }
}

}  // namespace

double raster_cells(const Eigen::AlignedBox3d& region, double cell_m) {
  const double nx = std::floor(region.sizes().x() / cell_m);
  const double ny = std::floor(region.sizes().y() / cell_m);
  return std::max(0.0, nx) * std::max(0.0, ny);
}

AltitudeRaster raster_at_z(const std::vector<Building>& buildings,
                           const std::vector<Eigen::AlignedBox3d>& boxes,
                           const Eigen::AlignedBox3d& region, double z, double cell_m) {
  return raster_at_z(buildings, std::vector<TurnedBox>(boxes.begin(), boxes.end()), region, z,
                     cell_m);
}

AltitudeRaster raster_at_z(const std::vector<Building>& buildings,
                           const std::vector<TurnedBox>& boxes, const Eigen::AlignedBox3d& region,
                           double z, double cell_m) {
  const double cells = raster_cells(region, cell_m);
  if (!(cell_m > 0.0) || !std::isfinite(cells) || cells > kMaxRasterCells) {
    throw Error(
        fmt::format("raster_at_z: a {:.6g} m raster over {:.6g} x {:.6g} m is {:.3g} cells "
                    "(at most {:.3g}, cell > 0)",
                    cell_m, region.sizes().x(), region.sizes().y(), cells, kMaxRasterCells));
  }
  AltitudeRaster out;
  out.cell_m = cell_m;
  Raster g;
  g.x0 = region.min().x();
  g.y0 = region.min().y();
  g.r = cell_m;
  g.nx = std::max(0, static_cast<int>(std::floor(region.sizes().x() / cell_m)));
  g.ny = std::max(0, static_cast<int>(std::floor(region.sizes().y() / cell_m)));
  const std::size_t n = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  out.nx = g.nx;
  out.ny = g.ny;
  out.solid.assign(n, 0);
  out.enclosed.assign(n, 0);
  out.boxed.assign(n, 0);
  if (n == 0) return out;
  std::vector<std::uint8_t>& solid = out.solid;
  std::vector<std::vector<double>> rows(static_cast<std::size_t>(g.ny));

  for (const Building& b : buildings) {
    const TriangleMesh& m = b.mesh;
    if (m.empty()) continue;
    const double base = b.terrain ? -INFINITY : m.bounds().min().z();
    if (b.terrain) {
      for (const auto& t : m.triangles) {
        mark_under(m.vertices[static_cast<std::size_t>(t[0])],
                   m.vertices[static_cast<std::size_t>(t[1])],
                   m.vertices[static_cast<std::size_t>(t[2])], z, base, g, &solid);
      }
      continue;
    }
    // Components by shared vertex positions.
    std::map<std::tuple<double, double, double>, int> weld;
    std::vector<int> id(m.vertices.size());
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      const Vec3& p = m.vertices[v];
      id[v] = weld.emplace(std::make_tuple(p.x(), p.y(), p.z()), static_cast<int>(weld.size()))
                  .first->second;
    }
    std::vector<int> parent(weld.size());
    std::iota(parent.begin(), parent.end(), 0);
    for (const auto& t : m.triangles) {
      const int r0 = find(&parent, id[static_cast<std::size_t>(t[0])]);
      for (int k = 1; k < 3; ++k) {
        const int rk = find(&parent, id[static_cast<std::size_t>(t[k])]);
        if (rk != r0) parent[static_cast<std::size_t>(rk)] = r0;
      }
    }
    std::map<int, std::vector<std::size_t>> components;
    for (std::size_t ti = 0; ti < m.triangles.size(); ++ti) {
      components[find(&parent, id[static_cast<std::size_t>(m.triangles[ti][0])])].push_back(ti);
    }
    for (const auto& [root, tris] : components) {
      std::map<std::pair<int, int>, int> edge_count;
      for (std::size_t ti : tris) {
        const auto& t = m.triangles[ti];
        for (int k = 0; k < 3; ++k) {
          const int a = id[static_cast<std::size_t>(t[k])];
          const int c = id[static_cast<std::size_t>(t[(k + 1) % 3])];
          ++edge_count[{std::min(a, c), std::max(a, c)}];
        }
      }
      bool closed = true;
      for (const auto& [e, count] : edge_count) closed = closed && count % 2 == 0;
      if (!closed) {
        for (std::size_t ti : tris) {
          const auto& t = m.triangles[ti];
          mark_under(m.vertices[static_cast<std::size_t>(t[0])],
                     m.vertices[static_cast<std::size_t>(t[1])],
                     m.vertices[static_cast<std::size_t>(t[2])], z, base, g, &solid);
        }
        continue;
      }
      // Plane sections: a vertex is above when its z > plane.
      for (auto& row : rows) row.clear();
      int jmin = g.ny, jmax = -1;
      for (std::size_t ti : tris) {
        const auto& t = m.triangles[ti];
        Vec3 v[3];
        for (int k = 0; k < 3; ++k) v[k] = m.vertices[static_cast<std::size_t>(t[k])];
        Vec3 ends[2];
        int found = 0;
        for (int k = 0; k < 3; ++k) {
          const Vec3& p = v[k];
          const Vec3& q = v[(k + 1) % 3];
          if ((p.z() > z) != (q.z() > z))
            ends[found++] = p + (z - p.z()) / (q.z() - p.z()) * (q - p);
        }
        if (found != 2) continue;
        const Vec3& p = ends[0];
        const Vec3& q = ends[1];
        if (!p.allFinite() || !q.allFinite() || p.y() == q.y()) continue;
        const double ylo = std::min(p.y(), q.y());
        const double yhi = std::max(p.y(), q.y());
        // Rows whose centre y lies in [ylo, yhi).
        const int ja = g.first_at_or_after(ylo, g.y0, g.ny);
        const int jb = g.first_at_or_after(yhi, g.y0, g.ny);
        for (int j = ja; j < jb; ++j) {
          const double y = g.cy(j);
          rows[static_cast<std::size_t>(j)].push_back(p.x() + (y - p.y()) / (q.y() - p.y()) *
                                                                  (q.x() - p.x()));
        }
        if (ja < jb) {
          jmin = std::min(jmin, ja);
          jmax = std::max(jmax, jb - 1);
        }
      }
      for (int j = jmin; j <= jmax; ++j) {
        std::vector<double>& xs = rows[static_cast<std::size_t>(j)];
        std::sort(xs.begin(), xs.end());
        for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
          const int ia = g.first_at_or_after(xs[k], g.x0, g.nx);
          const int ib = g.first_at_or_after(xs[k + 1], g.x0, g.nx);
          for (int i = ia; i < ib; ++i) {
            solid[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
                  static_cast<std::size_t>(i)] = 1;
          }
        }
      }
    }
  }

  mark_enclosed(buildings, z, g, &out);

  std::vector<std::uint8_t>& boxed = out.boxed;
  for (const TurnedBox& turned : boxes) {
    const Eigen::AlignedBox3d& local = turned.local();
    if (local.isEmpty() || !(z >= local.min().z() && z <= local.max().z()) ||
        !local.min().allFinite() || !local.max().allFinite()) {
      continue;
    }
    const Eigen::AlignedBox3d box = turned.bounds();
    if (!turned.axis_aligned()) {
      // Every cell centre in the bounds, tested in the box's frame (closed, like the fill).
      const int ia = g.first_at_or_after(box.min().x(), g.x0, g.nx);
      const int ib = g.first_at_or_after(std::nextafter(box.max().x(), INFINITY), g.x0, g.nx);
      const int ja = g.first_at_or_after(box.min().y(), g.y0, g.ny);
      const int jb = g.first_at_or_after(std::nextafter(box.max().y(), INFINITY), g.y0, g.ny);
      for (int j = ja; j < jb; ++j) {
        for (int i = ia; i < ib; ++i) {
          if (turned.contains(Eigen::Vector3d(g.cx(i), g.y0 + (j + 0.5) * g.r, z))) {
            boxed[static_cast<std::size_t>(j) * g.nx + static_cast<std::size_t>(i)] = 1;
          }
        }
      }
      continue;
    }
    const int ia = g.first_at_or_after(box.min().x(), g.x0, g.nx);
    const int ib = g.first_at_or_after(std::nextafter(box.max().x(), INFINITY), g.x0, g.nx);
    const int ja = g.first_at_or_after(box.min().y(), g.y0, g.ny);
    const int jb = g.first_at_or_after(std::nextafter(box.max().y(), INFINITY), g.y0, g.ny);
    for (int j = ja; j < jb; ++j) {
      std::fill(
          boxed.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(j) * g.nx + ia),
          boxed.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(j) * g.nx + ib),
          std::uint8_t{1});
    }
  }
  return out;
}

AltitudeCoverage measure_at_z(const std::vector<Building>& buildings,
                              const std::vector<Eigen::AlignedBox3d>& boxes,
                              const Eigen::AlignedBox3d& region, double z, double cell_m) {
  return measure_at_z(buildings, std::vector<TurnedBox>(boxes.begin(), boxes.end()), region, z,
                      cell_m);
}

AltitudeCoverage measure_at_z(const std::vector<Building>& buildings,
                              const std::vector<TurnedBox>& boxes,
                              const Eigen::AlignedBox3d& region, double z, double cell_m) {
  AltitudeCoverage out;
  out.z = z;
  out.cell_m = cell_m;
  const AltitudeRaster r = raster_at_z(buildings, boxes, region, z, cell_m);
  const std::vector<std::uint8_t>& solid = r.solid;
  const std::vector<std::uint8_t>& boxed = r.boxed;
  const std::vector<std::uint8_t>& enclosed = r.enclosed;
  const std::size_t n = solid.size();
  if (n == 0) return out;
  std::size_t s = 0, e = 0, blocked = 0, uncovered = 0;
  for (std::size_t k = 0; k < n; ++k) {
    s += solid[k];
    e += enclosed[k];
    if (boxed[k] && !solid[k] && !enclosed[k]) ++blocked;
    if (solid[k] && !boxed[k]) ++uncovered;
  }
  const double a = cell_m * cell_m;
  out.region_m2 = static_cast<double>(n) * a;
  out.solid_m2 = static_cast<double>(s) * a;
  out.enclosed_m2 = static_cast<double>(e) * a;
  out.free_air_m2 = out.region_m2 - out.solid_m2 - out.enclosed_m2;
  out.blocked_m2 = static_cast<double>(blocked) * a;
  out.uncovered_m2 = static_cast<double>(uncovered) * a;
  return out;
}

}  // namespace uavrhc
