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
#include "world/vertex_weld.h"
#include "world/xy_grid.h"

namespace uavrhc {
namespace {

using Vec3 = Eigen::Vector3d;

int find(std::vector<int>* parent, int i) {
  while ((*parent)[static_cast<std::size_t>(i)] != i) {
    int& p = (*parent)[static_cast<std::size_t>(i)];
    p = (*parent)[static_cast<std::size_t>(p)];
    i = p;
  }
  return i;
}

// The raster's cells of one plane: the cells of `g`, sampled at their centres.
struct Plane {
  const XyGrid& g;
  double z;
  std::uint8_t& at(std::vector<std::uint8_t>* cells, int i, int j) const {
    return (*cells)[g.index(i, j)];
  }
};

// Marks the cells whose centre lies in the triangle's projection and below the triangle (its
// height there >= z), and above `base`.
void mark_under(const Vec3& a, const Vec3& b, const Vec3& c, double base, const Plane& plane,
                std::vector<std::uint8_t>* cells) {
  const XyGrid& g = plane.g;
  const double z = plane.z;
  if (z < base || !a.allFinite() || !b.allFinite() || !c.allFinite()) return;
  const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  if (det == 0.0) return;
  if (std::max({a.z(), b.z(), c.z()}) < z) return;
  const int i0 = g.first_centre_column(std::min({a.x(), b.x(), c.x()}));
  const int i1 = g.first_centre_column(std::max({a.x(), b.x(), c.x()}));
  const int j0 = g.first_centre_row(std::min({a.y(), b.y(), c.y()}));
  const int j1 = g.first_centre_row(std::max({a.y(), b.y(), c.y()}));
  for (int j = j0; j < j1 + 1 && j < g.ny; ++j) {
    for (int i = i0; i < i1 + 1 && i < g.nx; ++i) {
      const double px = g.centre_x(i) - a.x();
      const double py = g.centre_y(j) - a.y();
      // Barycentric coordinates (u for b, v for c).
      const double u = (px * (c.y() - a.y()) - py * (c.x() - a.x())) / det;
      const double v = (py * (b.x() - a.x()) - px * (b.y() - a.y())) / det;
      if (u < 0 || v < 0 || u + v > 1) continue;
      const double h = a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z());
      if (h >= z) plane.at(cells, i, j) = 1;
    }
  }
}

// mark_under() for the listed triangles of a mesh (every one when `tris` is null).
void mark_under_mesh(const TriangleMesh& m, const std::vector<std::size_t>* tris, double base,
                     const Plane& plane, std::vector<std::uint8_t>* cells) {
  const std::size_t count = tris != nullptr ? tris->size() : m.triangles.size();
  for (std::size_t k = 0; k < count; ++k) {
    const auto& t = m.triangles[tris != nullptr ? (*tris)[k] : k];
    mark_under(m.vertices[static_cast<std::size_t>(t[0])],
               m.vertices[static_cast<std::size_t>(t[1])],
               m.vertices[static_cast<std::size_t>(t[2])], base, plane, cells);
  }
}

// A building's connected components (by shared vertex positions, kExactWeld: what the file
// joins), each the list of its triangles, with the welded id of every vertex.
struct Components {
  std::vector<int> id;
  std::map<int, std::vector<std::size_t>> triangles;  // by root: deterministic
};

Components components_of(const TriangleMesh& m) {
  Components out;
  int distinct = 0;
  out.id = weld_vertices(m.vertices, kExactWeld, &distinct);
  distinct = static_cast<int>(m.vertices.size()) - distinct;
  std::vector<int> parent(static_cast<std::size_t>(distinct));
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& t : m.triangles) {
    const int r0 = find(&parent, out.id[static_cast<std::size_t>(t[0])]);
    for (int k = 1; k < 3; ++k) {
      const int rk = find(&parent, out.id[static_cast<std::size_t>(t[k])]);
      if (rk != r0) parent[static_cast<std::size_t>(rk)] = r0;
    }
  }
  for (std::size_t ti = 0; ti < m.triangles.size(); ++ti) {
    out.triangles[find(&parent, out.id[static_cast<std::size_t>(m.triangles[ti][0])])].push_back(
        ti);
  }
  return out;
}

// How a component's solid is read: an open surface; closed with every edge used as often in
// each direction (consistently wound: by the winding number, so an inner shell wound inwards is
// a cavity); closed but wound inconsistently (by parity).
enum class Closure { kOpen, kWinding, kParity };

Closure closure_of(const TriangleMesh& m, const std::vector<int>& id,
                   const std::vector<std::size_t>& tris) {
  struct Use {
    int count = 0;
    int net = 0;  // uses low -> high minus uses high -> low
  };
  std::map<std::pair<int, int>, Use> edges;
  for (std::size_t ti : tris) {
    const auto& t = m.triangles[ti];
    for (int k = 0; k < 3; ++k) {
      const int a = id[static_cast<std::size_t>(t[k])];
      const int c = id[static_cast<std::size_t>(t[(k + 1) % 3])];
      Use& u = edges[{std::min(a, c), std::max(a, c)}];
      ++u.count;
      u.net += a < c ? 1 : -1;
    }
  }
  bool even = true, balanced = true;
  for (const auto& [e, u] : edges) {
    even = even && u.count % 2 == 0;
    balanced = balanced && u.net == 0;
  }
  return !even ? Closure::kOpen : balanced ? Closure::kWinding : Closure::kParity;
}

// Where a row's scanline crosses a plane section, and which way: +1 entering the solid (its
// surface faces -x there), -1 leaving.
struct RowCrossing {
  double x;
  int sign;
};

// The section of closed components cut by the plane, filled scanline by scanline: with
// `winding`, where the crossings' signs sum to a number other than 0 (the union of
// overlapping parts, without their cavities); otherwise even-odd. `rows` is scratch space,
// one list of crossings per row.
void fill_section(const TriangleMesh& m, const std::vector<std::size_t>& tris, bool winding,
                  const Plane& plane, std::vector<std::vector<RowCrossing>>* rows,
                  std::vector<std::uint8_t>* solid) {
  const XyGrid& g = plane.g;
  const double z = plane.z;
  for (auto& row : *rows) row.clear();
  int jmin = g.ny, jmax = -1;
  for (std::size_t ti : tris) {
    const auto& t = m.triangles[ti];
    Vec3 v[3];
    for (int k = 0; k < 3; ++k) v[k] = m.vertices[static_cast<std::size_t>(t[k])];
    // Plane sections: a vertex is above when its z > plane.
    Vec3 ends[2];
    int found = 0;
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = v[k];
      const Vec3& q = v[(k + 1) % 3];
      if ((p.z() > z) != (q.z() > z)) ends[found++] = p + (z - p.z()) / (q.z() - p.z()) * (q - p);
    }
    if (found != 2) continue;
    const Vec3& p = ends[0];
    const Vec3& q = ends[1];
    if (!p.allFinite() || !q.allFinite() || p.y() == q.y()) continue;
    // The section runs along z x n (the solid on its left, seen from above); crossing it in +x
    // enters the solid where it runs towards -y.
    const Vec3 n = (v[1] - v[0]).cross(v[2] - v[0]);
    const double along = (q - p).dot(Vec3(-n.y(), n.x(), 0.0));
    const double dy = along >= 0.0 ? q.y() - p.y() : p.y() - q.y();  // oriented
    const int sign = dy < 0.0 ? 1 : -1;
    // Rows whose centre y lies in [ylo, yhi).
    const int ja = g.first_centre_row(std::min(p.y(), q.y()));
    const int jb = g.first_centre_row(std::max(p.y(), q.y()));
    for (int j = ja; j < jb; ++j) {
      const double y = g.centre_y(j);
      (*rows)[static_cast<std::size_t>(j)].push_back(
          {p.x() + (y - p.y()) / (q.y() - p.y()) * (q.x() - p.x()), sign});
    }
    if (ja < jb) {
      jmin = std::min(jmin, ja);
      jmax = std::max(jmax, jb - 1);
    }
  }
  for (int j = jmin; j <= jmax; ++j) {
    std::vector<RowCrossing>& xs = (*rows)[static_cast<std::size_t>(j)];
    std::sort(xs.begin(), xs.end(),
              [](const RowCrossing& a, const RowCrossing& b) { return a.x < b.x; });
    int w = 0;
    for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
      w += winding ? xs[k].sign : 1;
      if (winding ? w == 0 : w % 2 == 0) continue;
      const int ia = g.first_centre_column(xs[k].x);
      const int ib = g.first_centre_column(xs[k + 1].x);
      for (int i = ia; i < ib; ++i) plane.at(solid, i, j) = 1;
    }
  }
}

// The real solid of one building on the plane: terrain where its surface lies above a cell;
// the consistently wound closed components together by their winding number, each
// inconsistently wound one by parity, each open one by its triangles above and its base below.
void mark_solid(const Building& b, const Plane& plane, std::vector<std::vector<RowCrossing>>* rows,
                std::vector<std::uint8_t>* solid) {
  const TriangleMesh& m = b.mesh;
  if (m.empty()) return;
  if (b.terrain) {
    mark_under_mesh(m, nullptr, -INFINITY, plane, solid);
    return;
  }
  const double base = m.bounds().min().z();
  const Components components = components_of(m);
  std::vector<std::size_t> wound;  // the triangles of every consistently wound component
  for (const auto& [root, tris] : components.triangles) {
    switch (closure_of(m, components.id, tris)) {
      case Closure::kWinding:
        wound.insert(wound.end(), tris.begin(), tris.end());
        break;
      case Closure::kParity:
        fill_section(m, tris, false, plane, rows, solid);
        break;
      case Closure::kOpen:
        mark_under_mesh(m, &tris, base, plane, solid);
        break;
    }
  }
  if (!wound.empty()) fill_section(m, wound, true, plane, rows, solid);
}

// Enclosed air (raster_at_z): the components of non-solid cells that touch no edge of the
// raster, kept where a building's triangle lies above every cell.
void mark_enclosed(const std::vector<Building>& buildings, const Plane& plane,
                   AltitudeRaster* out) {
  const XyGrid& g = plane.g;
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
    if (!b.terrain) mark_under_mesh(b.mesh, nullptr, -INFINITY, plane, &roofed);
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

// Marks the cells whose centre the box holds on the plane (closed, like the fill).
void mark_boxed(const TurnedBox& turned, const Plane& plane, std::vector<std::uint8_t>* boxed) {
  const XyGrid& g = plane.g;
  const double z = plane.z;
  const Eigen::AlignedBox3d& local = turned.local();
  if (local.isEmpty() || !(z >= local.min().z() && z <= local.max().z()) ||
      !local.min().allFinite() || !local.max().allFinite()) {
    return;
  }
  const Eigen::AlignedBox3d box = turned.bounds();
  const int ia = g.first_centre_column(box.min().x());
  const int ib = g.first_centre_column(std::nextafter(box.max().x(), INFINITY));
  const int ja = g.first_centre_row(box.min().y());
  const int jb = g.first_centre_row(std::nextafter(box.max().y(), INFINITY));
  for (int j = ja; j < jb; ++j) {
    if (turned.axis_aligned()) {
      std::fill(boxed->begin() + static_cast<std::ptrdiff_t>(g.index(ia, j)),
                boxed->begin() + static_cast<std::ptrdiff_t>(g.index(ib, j)), std::uint8_t{1});
      continue;
    }
    // Every cell centre in the bounds, tested in the box's frame.
    for (int i = ia; i < ib; ++i) {
      if (turned.contains(Eigen::Vector3d(g.centre_x(i), g.centre_y(j), z))) {
        plane.at(boxed, i, j) = 1;
      }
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
  // Cells of cell_m from the region's min corner, whole cells only (the grid may be empty).
  XyGrid g;
  g.x0 = region.min().x();
  g.y0 = region.min().y();
  g.cell = cell_m;
  g.nx = std::max(0, static_cast<int>(std::floor(region.sizes().x() / cell_m)));
  g.ny = std::max(0, static_cast<int>(std::floor(region.sizes().y() / cell_m)));
  AltitudeRaster out;
  out.cell_m = cell_m;
  out.nx = g.nx;
  out.ny = g.ny;
  const std::size_t n = g.size();
  out.solid.assign(n, 0);
  out.enclosed.assign(n, 0);
  out.boxed.assign(n, 0);
  if (n == 0) return out;
  const Plane plane{g, z};
  std::vector<std::vector<RowCrossing>> rows(static_cast<std::size_t>(g.ny));
  for (const Building& b : buildings) mark_solid(b, plane, &rows, &out.solid);
  mark_enclosed(buildings, plane, &out);
  for (const TurnedBox& turned : boxes) mark_boxed(turned, plane, &out.boxed);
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
