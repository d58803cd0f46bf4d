#include "world/internal/obstacle_index.h"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/AABB.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <utility>

#include "world/internal/vertical_ray.h"
#include "world/solidity.h"
#include "world/xy_grid.h"

namespace uavrhc::internal {
namespace {

using Vec3 = Eigen::Vector3d;
using MeshBvh = fcl::BVHModel<fcl::OBBRSSd>;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The swept sphere of a chord: a capsule (FCL's is centred on its local z axis), or a sphere
/// for a chord of zero length.
struct Sweep {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  fcl::Transform3d pose = fcl::Transform3d::Identity();
};

Sweep make_sweep(const Vec3& from, const Vec3& to, double radius) {
  Sweep sweep;
  const Vec3 d = to - from;
  const double length = d.norm();
  if (length <= 1e-12 * std::max(1.0, from.norm())) {
    sweep.geometry = std::make_shared<fcl::Sphered>(radius);
    sweep.pose.translation() = from;
  } else {
    sweep.geometry = std::make_shared<fcl::Capsuled>(radius, length);
    sweep.pose.linear() =
        Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), d / length).toRotationMatrix();
    sweep.pose.translation() = 0.5 * (from + to);
  }
  return sweep;
}

Sweep make_sweep(const Chord& chord) { return make_sweep(chord.from, chord.to, chord.radius); }

struct Obstacle {
  std::string name;
  Eigen::AlignedBox3d bounds;
  bool is_box = false;
  Vec3 centre = Vec3::Zero();  // boxes live in their own frame, centred here
  SolidRule rule = SolidRule::kWinding;
  TriangleMesh mesh;  // meshes: the triangles as given, for the inside test
  // Meshes of many triangles: the triangles by the x-y cells their bounds meet, so that the
  // inside test's vertical ray looks only at those over its cell (a terrain TIN of 5,595
  // triangles was looked at whole for every piece flown over it).
  std::optional<XyBuckets<std::uint32_t>> cells;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  std::unique_ptr<fcl::CollisionObjectd> object;  // in the broadphase
};

fcl::Transform3d in_obstacle_frame(const Obstacle& obstacle, const fcl::Transform3d& pose) {
  if (!obstacle.is_box) return pose;
  fcl::Transform3d local = pose;
  local.translation() -= obstacle.centre;
  return local;
}

bool sweep_touches(const Obstacle& obstacle, const Sweep& sweep) {
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(obstacle.geometry.get(), fcl::Transform3d::Identity(), sweep.geometry.get(),
               in_obstacle_frame(obstacle, sweep.pose), request, result);
  return result.isCollision();
}

Nearest nearest_on(const Obstacle& obstacle, const Sweep& sweep) {
  fcl::DistanceRequestd request(true);
  request.gjk_solver_type = fcl::GST_INDEP;
  request.distance_tolerance = 1e-10;
  fcl::DistanceResultd result;
  fcl::distance(obstacle.geometry.get(), fcl::Transform3d::Identity(), sweep.geometry.get(),
                in_obstacle_frame(obstacle, sweep.pose), request, result);
  Nearest nearest;
  if (result.min_distance <= 0.0) {
    nearest.distance = -1.0;
    return nearest;
  }
  nearest.distance = result.min_distance;
  // The obstacle is the first object and sits at identity (its own frame): nearest_points[0] is
  // on it in that frame whatever FCL's frame convention for the second object.
  nearest.point = result.nearest_points[0];
  if (obstacle.is_box) nearest.point += obstacle.centre;
  return nearest;
}

/// Distance from a point to the obstacle's surface (and the nearest surface point).
Nearest surface_distance(const Obstacle& obstacle, const Vec3& x) {
  if (obstacle.is_box) {
    // Exact and cheap for a box: clamp outside, nearest face inside.
    const Vec3& lo = obstacle.bounds.min();
    const Vec3& hi = obstacle.bounds.max();
    Nearest nearest;
    if (!obstacle.bounds.contains(x)) {
      nearest.point = x.cwiseMax(lo).cwiseMin(hi);
      nearest.distance = (x - nearest.point).norm();
      return nearest;
    }
    nearest.distance = kInf;
    for (int axis = 0; axis < 3; ++axis) {
      for (double face : {lo[axis], hi[axis]}) {
        const double d = std::abs(x[axis] - face);
        if (d < nearest.distance) {
          nearest.distance = d;
          nearest.point = x;
          nearest.point[axis] = face;
        }
      }
    }
    return nearest;
  }
  Sweep point;
  point.geometry = std::make_shared<fcl::Sphered>(0.0);
  point.pose.translation() = x;
  Nearest nearest = nearest_on(obstacle, point);
  if (nearest.distance < 0.0) {  // on the surface
    nearest.distance = 0.0;
    nearest.point = x;
  }
  return nearest;
}

/// Möller–Trumbore: does the ray x + s dir (s > 0) cross the triangle?
bool holds_inside(const Obstacle& obstacle, const Vec3& x) {
  if (!obstacle.bounds.contains(x)) return false;
  if (obstacle.is_box) return true;
  // By the rule the covers read the solid with (world/solidity.h): a point under an open
  // surface is inside too.
  std::vector<Crossing> crossings;
  std::vector<Interval> solid;
  // The ray at (x, y) meets only triangles whose bounds hold (x, y): all of them are listed in
  // its cell, in index order, so the answer is that of all the triangles.
  const std::vector<std::uint32_t>* near =
      obstacle.cells ? &obstacle.cells->at(obstacle.cells->grid().column(x.x()),
                                           obstacle.cells->grid().row(x.y()))
                     : nullptr;
  return inside_along_ray(obstacle.mesh, obstacle.rule, obstacle.bounds.min().z(), x, near,
                          &crossings, &solid);
}

// The triangles by cells of about kTrianglesPerCell each (at most 1024 a side), for meshes of
// more than that.
std::optional<XyBuckets<std::uint32_t>> triangle_cells(const TriangleMesh& mesh,
                                                       const Eigen::AlignedBox3d& bounds) {
  constexpr double kTrianglesPerCell = 16.0;
  const double n = static_cast<double>(mesh.triangles.size());
  if (n <= kTrianglesPerCell) return std::nullopt;
  XyGrid g;
  g.x0 = bounds.min().x();
  g.y0 = bounds.min().y();
  const double area = std::max(1e-6, bounds.sizes().x() * bounds.sizes().y());
  g.cell = std::max(1e-3, std::sqrt(area * kTrianglesPerCell / n));
  g.nx = static_cast<int>(std::clamp(std::ceil(bounds.sizes().x() / g.cell), 1.0, 1024.0));
  g.ny = static_cast<int>(std::clamp(std::ceil(bounds.sizes().y() / g.cell), 1.0, 1024.0));
  XyBuckets<std::uint32_t> cells(g);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    Eigen::AlignedBox3d tb;
    for (const int v : mesh.triangles[t]) tb.extend(mesh.vertices[static_cast<std::size_t>(v)]);
    cells.insert(static_cast<std::uint32_t>(t), g.cells_over(tb));
  }
  return cells;
}

// A mesh as an obstacle: the boundary of its solid (solid_boundary(): under an open surface,
// the walls and the base of the volume under it too) in a BVH, and its triangles for the inside
// test.
Obstacle mesh_obstacle(const std::string& name, const TriangleMesh& mesh) {
  Obstacle obstacle;
  obstacle.name = name;
  obstacle.bounds = mesh.bounds();
  analyse_mesh(mesh, &obstacle.rule);
  obstacle.mesh = mesh;
  obstacle.cells = triangle_cells(mesh, obstacle.bounds);
  const TriangleMesh boundary = solid_boundary(mesh, obstacle.rule);
  auto bvh = std::make_shared<MeshBvh>();
  std::vector<fcl::Vector3d> vertices(boundary.vertices.begin(), boundary.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(boundary.triangles.size());
  for (const auto& tri : boundary.triangles) triangles.emplace_back(tri[0], tri[1], tri[2]);
  bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  bvh->addSubModel(vertices, triangles);
  bvh->endModel();
  bvh->computeLocalAABB();
  obstacle.geometry = bvh;
  return obstacle;
}

}  // namespace

struct ObstacleIndex::Impl {
  std::vector<Obstacle> obstacles;
  fcl::DynamicAABBTreeCollisionManagerd manager;

  void add(Obstacle obstacle) {
    obstacle.object = std::make_unique<fcl::CollisionObjectd>(obstacle.geometry);
    if (obstacle.is_box) obstacle.object->setTranslation(obstacle.centre);
    obstacle.object->computeAABB();
    obstacles.push_back(std::move(obstacle));
  }

  void finish() {
    for (size_t i = 0; i < obstacles.size(); ++i) {
      obstacles[i].object->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(i + 1)));
      manager.registerObject(obstacles[i].object.get());
    }
    manager.setup();
  }

  static int index_of(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b) {
    void* data = a->getUserData() != nullptr ? a->getUserData() : b->getUserData();
    return static_cast<int>(reinterpret_cast<std::intptr_t>(data)) - 1;
  }

  /// Obstacles whose surface the sweep touches.
  void touched(const Sweep& sweep, std::vector<int>* hits) const {
    hits->clear();
    if (obstacles.empty()) return;
    fcl::CollisionObjectd query(sweep.geometry, sweep.pose);
    struct Data {
      const Impl* impl;
      const Sweep* sweep;
      std::vector<int>* hits;
    } data{this, &sweep, hits};
    manager.collide(&query, &data,
                    [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw) {
                      auto* d = static_cast<Data*>(raw);
                      const int i = index_of(a, b);
                      if (sweep_touches(d->impl->obstacles[i], *d->sweep)) d->hits->push_back(i);
                      return false;
                    });
    std::sort(hits->begin(), hits->end());  // deterministic order whatever the tree does
  }

  /// Closed obstacles that contain the point.
  void containing(const Vec3& x, std::vector<int>* found) const {
    found->clear();
    if (obstacles.empty()) return;
    fcl::CollisionObjectd query(std::make_shared<fcl::Sphered>(0.0),
                                fcl::Transform3d(Eigen::Translation3d(x)));
    struct Data {
      const Impl* impl;
      Vec3 x;
      std::vector<int>* found;
    } data{this, x, found};
    manager.collide(&query, &data,
                    [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw) {
                      auto* d = static_cast<Data*>(raw);
                      const int i = index_of(a, b);
                      if (holds_inside(d->impl->obstacles[i], d->x)) d->found->push_back(i);
                      return false;
                    });
    std::sort(found->begin(), found->end());
  }

  /// A lower bound on the sweep's distance to every obstacle: the distance between AABBs.
  double aabb_distance(const Sweep& sweep) const {
    if (obstacles.empty()) return kInf;
    fcl::CollisionObjectd query(sweep.geometry, sweep.pose);
    struct Data {
      double best;
      const fcl::AABBd* box;
    } data{kInf, &query.getAABB()};
    manager.distance(
        &query, &data,
        [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw, double& dist) {
          auto* d = static_cast<Data*>(raw);
          const fcl::CollisionObjectd* other = a->getUserData() != nullptr ? a : b;
          d->best = std::min(d->best, other->getAABB().distance(*d->box));
          dist = d->best;
          return d->best <= 0.0;
        });
    return data.best;
  }

  /// The nearest obstacle to the sweep (distance negative when it intersects one).
  Nearest nearest(const Sweep& sweep) const {
    Nearest best;
    if (obstacles.empty()) return best;
    fcl::CollisionObjectd query(sweep.geometry, sweep.pose);
    struct Data {
      const Impl* impl;
      const Sweep* sweep;
      Nearest* best;
    } data{this, &sweep, &best};
    manager.distance(
        &query, &data,
        [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw, double& dist) {
          auto* d = static_cast<Data*>(raw);
          const int i = index_of(a, b);
          Nearest n = nearest_on(d->impl->obstacles[i], *d->sweep);
          n.obstacle = i;
          // Ties go to the lower index so the answer does not depend on the tree's order.
          if (n.distance < d->best->distance ||
              (n.distance == d->best->distance && i < d->best->obstacle)) {
            *d->best = n;
          }
          dist = std::max(0.0, d->best->distance);
          return d->best->distance < 0.0;  // intersecting: nothing is nearer
        });
    return best;
  }
};

ObstacleIndex::ObstacleIndex() : impl_(std::make_unique<Impl>()) {}
ObstacleIndex::~ObstacleIndex() = default;
ObstacleIndex::ObstacleIndex(ObstacleIndex&&) noexcept = default;
ObstacleIndex& ObstacleIndex::operator=(ObstacleIndex&&) noexcept = default;

void ObstacleIndex::add_mesh(const std::string& name, const TriangleMesh& mesh) {
  impl_->add(mesh_obstacle(name, mesh));
}

void ObstacleIndex::add_box(const std::string& name, const Eigen::AlignedBox3d& box) {
  Obstacle obstacle;
  obstacle.name = name;
  obstacle.bounds = box;
  obstacle.is_box = true;
  obstacle.centre = box.center();
  const Vec3 size = box.sizes();
  obstacle.geometry = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
  impl_->add(std::move(obstacle));
}

void ObstacleIndex::finish() { impl_->finish(); }

bool ObstacleIndex::empty() const { return impl_->obstacles.empty(); }

int ObstacleIndex::size() const { return static_cast<int>(impl_->obstacles.size()); }

SolidRule ObstacleIndex::rule(int obstacle) const {
  return impl_->obstacles[static_cast<std::size_t>(obstacle)].rule;
}

const std::string& ObstacleIndex::name(int obstacle) const {
  return impl_->obstacles[static_cast<std::size_t>(obstacle)].name;
}

void ObstacleIndex::touched(const Chord& chord, std::vector<int>* hits) const {
  impl_->touched(make_sweep(chord), hits);
}

bool ObstacleIndex::touches(int obstacle, const Chord& chord) const {
  return sweep_touches(impl_->obstacles[static_cast<std::size_t>(obstacle)], make_sweep(chord));
}

void ObstacleIndex::containing(const Eigen::Vector3d& x, std::vector<int>* found) const {
  impl_->containing(x, found);
}

bool ObstacleIndex::is_inside(int obstacle, const Eigen::Vector3d& x) const {
  return holds_inside(impl_->obstacles[static_cast<std::size_t>(obstacle)], x);
}

double ObstacleIndex::aabb_distance(const Chord& chord) const {
  return impl_->aabb_distance(make_sweep(chord));
}

Nearest ObstacleIndex::nearest(const Chord& chord) const {
  return impl_->nearest(make_sweep(chord));
}

Nearest ObstacleIndex::point_distance(int obstacle, const Eigen::Vector3d& x) const {
  return surface_distance(impl_->obstacles[static_cast<std::size_t>(obstacle)], x);
}

}  // namespace uavrhc::internal
