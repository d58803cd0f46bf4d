// Sutherland-Hodgman clipping of a polygon against one axis-aligned half-space, used by the
// footprint cover and the terrain columns to clip triangles to raster cells.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace uavrhc::internal {

/// Clips `in` to x[axis] >= plane (keep_low false) or x[axis] <= plane (keep_low true) into
/// `out`; points on the plane are set exactly to it. An empty `out`: the polygon misses.
inline void clip_axis(const std::vector<Eigen::Vector3d>& in, int axis, double plane, bool keep_low,
                      std::vector<Eigen::Vector3d>* out) {
  out->clear();
  const std::size_t n = in.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& a = in[i];
    const Eigen::Vector3d& b = in[(i + 1) % n];
    const bool ia = keep_low ? a[axis] <= plane : a[axis] >= plane;
    const bool ib = keep_low ? b[axis] <= plane : b[axis] >= plane;
    if (ia) out->push_back(a);
    if (ia != ib) {
      Eigen::Vector3d p = a + (plane - a[axis]) / (b[axis] - a[axis]) * (b - a);
      p[axis] = plane;
      out->push_back(p);
    }
  }
}

}  // namespace uavrhc::internal
