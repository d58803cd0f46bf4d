// Solids along vertical rays: the arithmetic behind SolidRule (world/solidity.h), shared by the
// footprint cover's columns and the solidity tests. Inline: the cover calls vertical_hit() once
// per triangle and column.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

#include "world/mesh.h"
#include "world/solidity.h"

namespace uavrhc::internal {

using Interval = std::pair<double, double>;

/// Signed edge function of p against the line a -> b, computed with the endpoints in a fixed
/// order so that the two triangles sharing an edge get exactly opposite values.
inline double edge_fn(double ax, double ay, double bx, double by, double px, double py) {
  const bool swap = bx < ax || (bx == ax && by < ay);
  if (swap) {
    std::swap(ax, bx);
    std::swap(ay, by);
  }
  const double d = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
  return swap ? -d : d;
}

/// One non-vertical triangle as seen from above, counter-clockwise in projection.
struct Projected {
  Eigen::Vector3d v[3] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                          Eigen::Vector3d::Zero()};
  int sign = 0;  ///< +1 when the original winding faces up (normal z > 0), -1 down
};

/// The triangle seen from above; false when it is vertical (no area in projection).
inline bool make_projected(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c, Projected* out) {
  const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  if (area == 0.0) return false;
  out->sign = area > 0 ? 1 : -1;
  out->v[0] = a;
  out->v[1] = area > 0 ? b : c;
  out->v[2] = area > 0 ? c : b;
  return true;
}

/// Whether the vertical line through (x, y) passes through the projected triangle; points on
/// an edge belong to exactly one of two triangles that share it (a top-left rule), so a ray
/// along a shared edge is counted once. Sets *z to the triangle's height there.
inline bool vertical_hit(const Projected& t, double x, double y, double* z) {
  double w[3];
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d& a = t.v[k];
    const Eigen::Vector3d& b = t.v[(k + 1) % 3];
    const double e = edge_fn(a.x(), a.y(), b.x(), b.y(), x, y);
    if (e < 0) return false;
    if (e == 0) {
      // Counter-clockwise: the interior is on the left. Keep edges that point "down or left".
      const bool top_left = b.y() < a.y() || (b.y() == a.y() && b.x() < a.x());
      if (!top_left) return false;
    }
    w[(k + 2) % 3] = e;
  }
  const double sum = w[0] + w[1] + w[2];
  if (!(sum > 0)) return false;
  *z = (w[0] * t.v[0].z() + w[1] * t.v[1].z() + w[2] * t.v[2].z()) / sum;
  return true;
}

/// Where a vertical line crosses a triangle, and which way the triangle faces.
struct Crossing {
  double z;
  int sign;
};

/// The solid intervals along a vertical line from its crossings (any order; sorted here, top
/// down) under `rule`; `base` is the kUnderSurface solid's bottom.
void solid_intervals(std::vector<Crossing>* crossings, SolidRule rule, double base,
                     std::vector<Interval>* out);

/// Whether p lies in the solid by the vertical ray through it: inside_solid() over the
/// triangles `subset` lists (every triangle when null; in index order either way, so a subset
/// that holds every triangle the ray hits gives the same answer); `base` is the kUnderSurface
/// solid's bottom (the mesh's lowest point). `crossings` and `solid` are scratch space.
bool inside_along_ray(const TriangleMesh& mesh, SolidRule rule, double base,
                      const Eigen::Vector3d& p, const std::vector<std::uint32_t>* subset,
                      std::vector<Crossing>* crossings, std::vector<Interval>* solid);

}  // namespace uavrhc::internal
