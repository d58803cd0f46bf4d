#include "world/mesh.h"

namespace uavrhc {

Eigen::AlignedBox3d TriangleMesh::bounds() const {
  Eigen::AlignedBox3d box;  // empty
  for (const auto& tri : triangles) {
    for (int index : tri) box.extend(vertices[index]);
  }
  return box;
}

void TriangleMesh::append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& tri : other.triangles) {
    triangles.push_back({tri[0] + offset, tri[1] + offset, tri[2] + offset});
  }
}

TriangleMesh box_mesh(const Eigen::AlignedBox3d& box) {
  const Eigen::Vector3d& lo = box.min();
  const Eigen::Vector3d& hi = box.max();
  TriangleMesh mesh;
  mesh.vertices = {{lo.x(), lo.y(), lo.z()}, {hi.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), lo.z()},
                   {lo.x(), hi.y(), lo.z()}, {lo.x(), lo.y(), hi.z()}, {hi.x(), lo.y(), hi.z()},
                   {hi.x(), hi.y(), hi.z()}, {lo.x(), hi.y(), hi.z()}};
  // Counter-clockwise seen from outside: bottom, top, south, east, north, west.
  mesh.triangles = {{0, 3, 2}, {0, 2, 1}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                    {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  return mesh;
}

}  // namespace uavrhc
