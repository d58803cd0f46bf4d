#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace uavrhc {

/// An indexed triangle mesh in world coordinates (East, North, Up; metres).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;

  bool empty() const { return triangles.empty(); }
  /// Axis-aligned bounds of the vertices that triangles use (empty box when there are none).
  Eigen::AlignedBox3d bounds() const;
  /// Appends another mesh, re-indexing its triangles.
  void append(const TriangleMesh& other);
};

/// One building: its name (from the mesh/node name or the scene file) and its real triangles.
/// The planner sees only its boxes; collision verification uses the triangles.
struct Building {
  std::string name;
  TriangleMesh mesh;
  /// Which `buildings` entry of the scene file this came from.
  int source_index = 0;
  /// Ground (a `"terrain": true` mesh entry): height-field columns instead of building boxes;
  /// verified against like any building.
  bool terrain = false;
};

/// Builds the 12-triangle closed mesh of an axis-aligned box (outward orientation).
TriangleMesh box_mesh(const Eigen::AlignedBox3d& box);

}  // namespace uavrhc
