// Internal (not installed): what a mesh-file reader (assimp, the glTF reader) hands to
// import_mesh, before filters, transforms, welding and splitting.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace uavrhc::internal {

/// One primitive set of one mesh referenced by one node, in the file's frame before the node
/// transform.
struct MeshPart {
  int node = 0;  ///< node index in traversal order
  std::string node_name;
  std::string mesh_name;
  int mesh_id = 0;  ///< parts with the same (node, mesh_id) are one mesh instance
  int material = 0;
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 3>> triangles;
  int points = 0;
  int lines = 0;
};

/// Everything a reader produced from one file.
struct MeshFileContent {
  std::vector<MeshPart> parts;
  double applied_unit = 1.0;   ///< unit scale the reader already applied (COLLADA <unit meter>)
  bool declares_unit = false;  ///< the format defines its unit (COLLADA, glTF)
};

/// Longest mesh or node name accepted (before any regular expression sees it: std::regex
/// recurses once per character).
constexpr std::size_t kMaxMeshNameLength = 1024;

}  // namespace uavrhc::internal
