// The FCL side of collision verification (world/collision_check.cpp): obstacles (meshes in a
// BVH, planner boxes as primitives) behind a broadphase tree, and the queries the search asks
// of them. FCL stays in obstacle_index.cpp.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "world/mesh.h"
#include "world/solidity.h"

namespace uavrhc::internal {

/// The sphere of `radius` swept along the segment from -> to: a capsule (a sphere when the
/// segment has no length).
struct Chord {
  Eigen::Vector3d from;
  Eigen::Vector3d to;
  double radius;
};

/// The nearest obstacle point found by a distance query.
struct Nearest {
  double distance = std::numeric_limits<double>::infinity();  ///< negative: they intersect
  Eigen::Vector3d point = Eigen::Vector3d::Zero();            ///< on the obstacle, world frame
  int obstacle = -1;
};

/// Obstacles in FCL: each mesh a BVH (OBBRSS) of its triangles, each axis-aligned box an
/// fcl::Box queried in its own frame, all behind a dynamic AABB tree. Queries report obstacles
/// by their index in order of addition, sorted, so answers do not depend on the tree's order.
/// Build with add_mesh()/add_box(), then finish() once. Movable, not copyable.
class ObstacleIndex {
 public:
  ObstacleIndex();
  ~ObstacleIndex();
  ObstacleIndex(ObstacleIndex&&) noexcept;
  ObstacleIndex& operator=(ObstacleIndex&&) noexcept;
  ObstacleIndex(const ObstacleIndex&) = delete;
  ObstacleIndex& operator=(const ObstacleIndex&) = delete;

  /// A mesh (its vertices finite, its indices valid: checked by the caller), as the solid its
  /// triangles allow (SolidRule, read by analyse_mesh() as the covers read it): contacts with
  /// the solid's boundary (solid_boundary()), and inside it by the rule.
  void add_mesh(const std::string& name, const TriangleMesh& mesh);
  /// A closed axis-aligned box (finite, not empty).
  void add_box(const std::string& name, const Eigen::AlignedBox3d& box);
  /// Builds the broadphase tree; call once, after the last add.
  void finish();

  bool empty() const;
  int size() const;
  const std::string& name(int obstacle) const;
  /// How the obstacle's solid is read (a box: kWinding).
  SolidRule rule(int obstacle) const;

  /// The obstacles whose surface the chord's capsule touches.
  void touched(const Chord& chord, std::vector<int>* hits) const;
  /// Whether the capsule touches that obstacle's surface.
  bool touches(int obstacle, const Chord& chord) const;
  /// The obstacles that hold x inside them.
  void containing(const Eigen::Vector3d& x, std::vector<int>* found) const;
  /// Whether x lies inside the obstacle.
  bool is_inside(int obstacle, const Eigen::Vector3d& x) const;
  /// A lower bound on the capsule's distance to every obstacle: the distance between AABBs.
  double aabb_distance(const Chord& chord) const;
  /// The nearest obstacle to the capsule (distance negative when it intersects one; ties to
  /// the lower index).
  Nearest nearest(const Chord& chord) const;
  /// The distance from x to the obstacle's surface and the nearest surface point.
  Nearest point_distance(int obstacle, const Eigen::Vector3d& x) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uavrhc::internal
