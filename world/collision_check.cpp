// Collision verification of the true continuous motion.
//
// Method (README text)
// --------------------
// Between samples k and k+1 the centre moves on the parabola p(tau) = p_k + v_k tau + a_k tau^2/2,
// tau in [0, dt]. On a sub-interval of length h its distance from the chord joining the
// sub-interval's end points is at most e = ||a_k|| h^2 / 8 (the deviation is a_k s (h - s) / 2),
// so the sphere of radius r swept along that piece of the parabola lies inside the capsule of
// the chord with radius r + e.
//
// Verdict. Each step starts as one chord; its capsule (radius r + e) is tested with fcl::collide
// against each building's triangles (one BVHModel<OBBRSS> per building; planner boxes as
// fcl::Box, queried in the box's own frame) behind a DynamicAABBTree broadphase over the
// buildings. A capsule that touches nothing proves its piece clear. A capsule that touches
// something is halved until e <= eps/2; a leaf that still touches is a contact. Hence:
//   - a real contact (the centre closer than r to a triangle at some instant) is never missed;
//   - a contact is reported only if the centre comes within r + eps of a triangle (chord
//     within r + eps/2, parabola within eps/2 of the chord): a false alarm needs a true
//     clearance in [0, eps).
// A piece whose capsule touches no triangle can still lie wholly inside a closed building, so
// its start is tested for being inside every closed building whose bounds contain it (ray
// parity along three fixed generic directions, majority vote; a mesh is closed when every edge
// of it, vertices welded by position, is shared by exactly two triangles; boxes are closed).
// Open meshes get no inside test.
//
// Time of first contact. Within the first leaf of a contact, bisection (to 1e-9 dt) on
// s -> "the capsule from p(tau0) to p(s), radius r + ||a|| (s - tau0)^2 / 8, touches the
// building": never later than the true first contact, earlier at most by the time the vehicle
// needs to close eps.
//
// Contacts. Consecutive touching (or wholly inside) pieces with the same building form one
// contact: step k, time t, building, witness point (the building's point nearest the centre at
// t) and depth, r minus the least signed centre-to-surface distance (negative inside) found by a
// golden-section search along the contact's span in each step: exact for convex buildings, an
// underestimate possible for concave ones.
//
// Minimum clearance (when collision free; otherwise it is minus the largest depth). Best-first
// branch and bound over pieces: a piece whose chord lies at distance d from the nearest
// building (fcl::distance of the chord's capsule through the broadphase) has a parabola
// clearance in [d - e - r, d + e - r]; steps start with the cheaper bound from bounding boxes.
// Pieces are refined in order of their lower bound until the smallest lower bound is within eps
// of the best upper bound, and that lower bound is reported: reported <= true minimum <=
// reported + eps, with (k, t, building, point) where the best upper bound was found. FCL's
// distance uses its own GJK (GST_INDEP, tolerance 1e-10): libccd's GJK returned distances
// 6e-3 m too large on random capsule-box cases and wrong ones for a bare segment square to a
// face; GST_INDEP agreed with the closed form to 1e-7 m on 24,000 random cases.
//
// Not fcl::continuousCollide: against meshes its conservative advancement crashes or misses and
// its naive solver misses corner clips (TOOLCHAIN.md); the capsule test is exact for a chord and
// costs a few microseconds. Cost: a 200-step verification of the Den Haag tile (41k triangles)
// takes 2-15 ms (bench/verify_bench), most of it in the clearance search.

#include "world/collision_check.h"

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
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <queue>
#include <unordered_map>
#include <utility>

#include "world/error.h"
#include "world/parabola.h"
#include "world/vertex_weld.h"

namespace uavrhc {
namespace {

constexpr double kMaxCoordinate = 1e7;              // m
constexpr double kMaxTrajectorySpeed = 1e5;         // m/s
constexpr double kMaxTrajectoryAcceleration = 1e6;  // m/s^2

using Vec3 = Eigen::Vector3d;
using MeshBvh = fcl::BVHModel<fcl::OBBRSSd>;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// One step of the motion, parametrised by the fraction f = tau / dt in [0, 1].
struct Step {
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  Vec3 a = Vec3::Zero();
  double t0 = 0.0;
  double dt = 1.0;

  Vec3 at(double f) const { return parabola_position(p, v, a, f * dt); }
  double deviation(double f0, double f1) const {
    const double h = (f1 - f0) * dt;
    return a.norm() * h * h / 8.0;
  }
  double time(double f) const { return t0 + f * dt; }
};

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

struct Obstacle {
  std::string name;
  Eigen::AlignedBox3d bounds;
  bool is_box = false;
  Vec3 centre = Vec3::Zero();  // boxes live in their own frame, centred here
  bool closed = false;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  std::vector<Vec3> vertices;  // meshes: for the inside test
  std::vector<std::array<int, 3>> triangles;
  std::unique_ptr<fcl::CollisionObjectd> object;  // in the broadphase
};

fcl::Transform3d in_obstacle_frame(const Obstacle& obstacle, const fcl::Transform3d& pose) {
  if (!obstacle.is_box) return pose;
  fcl::Transform3d local = pose;
  local.translation() -= obstacle.centre;
  return local;
}

bool touches(const Obstacle& obstacle, const Sweep& sweep) {
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(obstacle.geometry.get(), fcl::Transform3d::Identity(), sweep.geometry.get(),
               in_obstacle_frame(obstacle, sweep.pose), request, result);
  return result.isCollision();
}

struct Nearest {
  double distance = kInf;     // negative: the geometries intersect
  Vec3 point = Vec3::Zero();  // on the obstacle, world frame
  int obstacle = -1;
};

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
Nearest point_distance(const Obstacle& obstacle, const Vec3& x) {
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
bool ray_hits(const Vec3& x, const Vec3& dir, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a;
  const Vec3 e2 = c - a;
  const Vec3 h = dir.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-300) return false;
  const double inv = 1.0 / det;
  const Vec3 s = x - a;
  const double u = inv * s.dot(h);
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 q = s.cross(e1);
  const double v = inv * dir.dot(q);
  if (v < 0.0 || u + v > 1.0) return false;
  return inv * e2.dot(q) > 0.0;
}

bool is_inside(const Obstacle& obstacle, const Vec3& x) {
  if (!obstacle.bounds.contains(x)) return false;
  if (obstacle.is_box) return true;
  if (!obstacle.closed) return false;
  // Generic directions make a ray through an edge or vertex practically impossible; the vote
  // absorbs the rare one that does.
  static const std::array<Vec3, 3> kDirections = {Vec3(0.5773, 0.5877, 0.5668).normalized(),
                                                  Vec3(-0.6421, 0.3127, 0.7001).normalized(),
                                                  Vec3(0.2171, -0.8814, -0.4195).normalized()};
  int votes = 0;
  for (const Vec3& dir : kDirections) {
    int crossings = 0;
    for (const auto& tri : obstacle.triangles) {
      if (ray_hits(x, dir, obstacle.vertices[tri[0]], obstacle.vertices[tri[1]],
                   obstacle.vertices[tri[2]])) {
        ++crossings;
      }
    }
    votes += crossings % 2;
  }
  return votes >= 2;
}

/// Every edge of the mesh, welded by exact vertex position, is shared by exactly two triangles.
bool is_closed(const TriangleMesh& mesh) {
  const std::vector<int> id = weld_vertices(mesh.vertices, kExactWeld);
  std::map<std::pair<int, int>, int> edges;
  for (const auto& tri : mesh.triangles) {
    for (int e = 0; e < 3; ++e) {
      const int a = id[tri[e]];
      const int b = id[tri[(e + 1) % 3]];
      if (a == b) return false;  // degenerate triangle: not a clean closed surface
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  }
  if (edges.empty()) return false;
  for (const auto& [edge, count] : edges) {
    if (count != 2) return false;
  }
  return true;
}

/// A piece of a step, [f0, f1] as fractions of dt (dyadic, so ends of neighbours compare equal).
struct Piece {
  int k = 0;
  double f0 = 0.0;
  double f1 = 1.0;
  bool inside = false;  // touches no surface, centre inside (else: a touching leaf)
};

struct Episode {
  int obstacle = -1;
  std::vector<Piece> pieces;
};

bool continues(const Piece& last, const Piece& next) {
  return (last.k == next.k && last.f1 == next.f0) ||
         (last.f1 == 1.0 && next.f0 == 0.0 && next.k == last.k + 1);
}

}  // namespace

// A mesh as an obstacle: its triangles in a BVH (closed: an inside test by rays).
static Obstacle mesh_obstacle(const std::string& name, const TriangleMesh& mesh) {
  Obstacle obstacle;
  obstacle.name = name;
  obstacle.bounds = mesh.bounds();
  obstacle.closed = is_closed(mesh);
  obstacle.vertices = mesh.vertices;
  obstacle.triangles = mesh.triangles;
  auto bvh = std::make_shared<MeshBvh>();
  std::vector<fcl::Vector3d> vertices(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& tri : mesh.triangles) triangles.emplace_back(tri[0], tri[1], tri[2]);
  bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  bvh->addSubModel(vertices, triangles);
  bvh->endModel();
  bvh->computeLocalAABB();
  obstacle.geometry = bvh;
  return obstacle;
}

struct CollisionChecker::Impl {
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
                      if (touches(d->impl->obstacles[i], *d->sweep)) d->hits->push_back(i);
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
                      if (is_inside(d->impl->obstacles[i], d->x)) d->found->push_back(i);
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

  /// The verdict's pieces that touch or lie inside a building, grouped into episodes.
  std::vector<Episode> find_episodes(const std::vector<Step>& steps, double r,
                                     double leaf_deviation, int* chords_checked) const;
  /// Sets the report's minimum clearance of a collision-free motion (obstacles present).
  void search_min_clearance(const std::vector<Step>& steps, double r, double eps,
                            VerificationReport* report) const;
};

CollisionChecker::CollisionChecker(const std::vector<Building>& buildings)
    : impl_(std::make_unique<Impl>()) {
  for (const Building& building : buildings) {
    if (building.mesh.empty()) continue;
    for (const auto& tri : building.mesh.triangles) {
      for (int index : tri) {
        if (index < 0 || index >= static_cast<int>(building.mesh.vertices.size())) {
          throw Error(fmt::format(
              "collision check: building '{}' has a triangle index {} outside its {} vertices",
              building.name, index, building.mesh.vertices.size()));
        }
      }
    }
    for (std::size_t v = 0; v < building.mesh.vertices.size(); ++v) {
      // Checked before FCL sees them: NaN vertices crashed its AABB tree and hid triangles.
      if (!(building.mesh.vertices[v].cwiseAbs().maxCoeff() <= kMaxCoordinate)) {
        throw Error(fmt::format(
            "collision check: building '{}' vertex {} is ({}, {}, {}): "
            "expected finite coordinates within +-{:g} m",
            building.name, v, building.mesh.vertices[v].x(), building.mesh.vertices[v].y(),
            building.mesh.vertices[v].z(), kMaxCoordinate));
      }
    }
    impl_->add(mesh_obstacle(building.name, building.mesh));
  }
  impl_->finish();
}

CollisionChecker::CollisionChecker(const std::vector<Eigen::AlignedBox3d>& boxes,
                                   const std::vector<std::string>& names)
    : CollisionChecker(std::vector<TurnedBox>(boxes.begin(), boxes.end()), names) {}

CollisionChecker::CollisionChecker(const std::vector<TurnedBox>& turned,
                                   const std::vector<std::string>& names)
    : impl_(std::make_unique<Impl>()) {
  const std::vector<TurnedBox>& boxes = turned;
  if (boxes.size() != names.size()) {
    throw Error(fmt::format("collision check: {} boxes but {} names (expected one name a box)",
                            boxes.size(), names.size()));
  }
  for (size_t i = 0; i < boxes.size(); ++i) {
    const Eigen::AlignedBox3d& box = boxes[i].local();
    if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite()) {
      throw Error(
          fmt::format("collision check: box '{}' is empty or not finite (expected min <= "
                      "max, finite)",
                      names[i]));
    }
    if (!boxes[i].axis_aligned()) {
      // A turned box: its closed 12-triangle mesh in the world frame.
      TriangleMesh mesh = box_mesh(box);
      for (Vec3& v : mesh.vertices) v = boxes[i].to_world(v);
      impl_->add(mesh_obstacle(names[i], mesh));
      continue;
    }
    Obstacle obstacle;
    obstacle.name = names[i];
    obstacle.bounds = box;
    obstacle.is_box = true;
    obstacle.closed = true;
    obstacle.centre = box.center();
    const Vec3 size = box.sizes();
    obstacle.geometry = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
    impl_->add(std::move(obstacle));
  }
  impl_->finish();
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

namespace {

// --- Input checks. ----------------------------------------------------------------------------

void check_verify_inputs(const Trajectory& trajectory, const VerificationOptions& options) {
  if (trajectory.empty()) throw Error("collision check: the trajectory has no samples");
  if (!(trajectory.dt > 0.0) || !std::isfinite(trajectory.dt)) {
    throw Error(fmt::format("collision check: trajectory dt is {} (expected a positive number)",
                            trajectory.dt));
  }
  if (!(options.radius >= 0.0) || !std::isfinite(options.radius)) {
    throw Error(fmt::format("collision check: radius is {} (expected >= 0)", options.radius));
  }
  if (!(options.tolerance > 0.0) || !std::isfinite(options.tolerance)) {
    throw Error(fmt::format("collision check: tolerance is {} (expected > 0)", options.tolerance));
  }
  for (const TrajectorySample& s : trajectory.samples) {
    if (!s.position.allFinite() || !s.velocity.allFinite() || !s.acceleration.allFinite()) {
      throw Error(fmt::format("collision check: trajectory sample k = {} is not finite", s.k));
    }
    // Beyond these the capsule arithmetic loses the precision of the verdict (a 1e18 m/s
    // trajectory through a wall was "collision free").
    if (!(s.position.cwiseAbs().maxCoeff() <= kMaxCoordinate) ||
        !(s.velocity.cwiseAbs().maxCoeff() <= kMaxTrajectorySpeed) ||
        !(s.acceleration.cwiseAbs().maxCoeff() <= kMaxTrajectoryAcceleration)) {
      throw Error(
          fmt::format("collision check: trajectory sample k = {} lies beyond +-{:g} m, "
                      "+-{:g} m/s or +-{:g} m/s^2",
                      s.k, kMaxCoordinate, kMaxTrajectorySpeed, kMaxTrajectoryAcceleration));
    }
  }
}

/// The steps of the motion: a single sample is a motionless sphere; otherwise one Step per
/// consecutive pair of samples.
std::vector<Step> trajectory_steps(const Trajectory& trajectory) {
  std::vector<Step> steps;
  const int step_count = std::max(1, trajectory.steps());
  for (int k = 0; k < step_count; ++k) {
    const TrajectorySample& s = trajectory.samples[k];
    Step step;
    step.p = s.position;
    step.t0 = s.t;
    step.dt = trajectory.dt;
    if (trajectory.steps() > 0) {
      step.v = s.velocity;
      step.a = s.acceleration;
    }
    steps.push_back(step);
  }
  return steps;
}

// --- Contacts: first contact time, witness, depth. ------------------------------------------

/// The deepest point of all contacts: the clearance of a trajectory in collision.
struct Deepest {
  double signed_distance = kInf;
  int k = 0;
  double t = 0.0;
  Vec3 point = Vec3::Zero();
  int obstacle = -1;
};

struct ContactsFound {
  std::vector<Contact> contacts;  // sorted by time, then building
  bool all_at_start = true;       // every episode starts at the trajectory's start
  Deepest deepest;
};

/// The fraction of dt at which the episode's first piece first touches the obstacle:
/// bisection on the capsule from the piece's start (never later than the true first contact).
double first_contact_fraction(const Obstacle& obstacle, const Step& step, const Piece& first,
                              double r) {
  if (first.inside) return first.f0;
  auto touches_until = [&](double f) {
    return touches(obstacle,
                   make_sweep(step.at(first.f0), step.at(f), r + step.deviation(first.f0, f)));
  };
  if (touches_until(first.f0)) return first.f0;
  double lo = first.f0;
  double hi = first.f1;
  while ((hi - lo) > 1e-9) {
    const double mid = 0.5 * (lo + hi);
    (touches_until(mid) ? hi : lo) = mid;
  }
  return hi;
}

/// The least signed centre-to-surface distance (negative inside) over the episode, sampled at
/// its first contact, at the ends of its span in each step and at a golden-section minimum
/// within each span. Sets `contact->inside` and lowers `deepest`.
double least_signed_distance(const Obstacle& obstacle, int obstacle_index,
                             const std::vector<Step>& steps, const Episode& episode,
                             double f_contact, Contact* contact, Deepest* deepest) {
  double least = kInf;
  auto consider = [&](double signed_distance, int k, double f, const Vec3& point) {
    if (signed_distance < least) least = signed_distance;
    if (signed_distance < deepest->signed_distance) {
      *deepest = {signed_distance, k, steps[k].time(f), point, obstacle_index};
    }
  };
  auto sample = [&](int k, double f) {
    const Vec3 x = steps[k].at(f);
    const Nearest n = point_distance(obstacle, x);
    const bool in = is_inside(obstacle, x);
    contact->inside = contact->inside || in;
    consider(in ? -n.distance : n.distance, k, f, n.point);
  };
  sample(episode.pieces.front().k, f_contact);
  // Per step, over the span of the episode's pieces in it: the ends, and a golden-section
  // search for the deepest point (the signed distance to a convex building is convex along a
  // line, so this is exact for convex buildings and nearly straight pieces; a sample
  // otherwise).
  for (size_t i = 0; i < episode.pieces.size();) {
    const int k = episode.pieces[i].k;
    const double span_lo = episode.pieces[i].f0;
    double span_hi = episode.pieces[i].f1;
    for (; i < episode.pieces.size() && episode.pieces[i].k == k; ++i) {
      contact->inside = contact->inside || episode.pieces[i].inside;
      span_hi = episode.pieces[i].f1;
    }
    sample(k, span_lo);
    sample(k, span_hi);
    constexpr double kGolden = 0.6180339887498949;
    auto signed_at = [&](double f) {
      const Vec3 x = steps[k].at(f);
      const double d = point_distance(obstacle, x).distance;
      return is_inside(obstacle, x) ? -d : d;
    };
    double lo = span_lo, hi = span_hi;
    double x1 = hi - kGolden * (hi - lo), x2 = lo + kGolden * (hi - lo);
    double v1 = signed_at(x1), v2 = signed_at(x2);
    for (int iteration = 0; iteration < 40; ++iteration) {
      if (v1 < v2) {
        hi = x2, x2 = x1, v2 = v1, x1 = hi - kGolden * (hi - lo), v1 = signed_at(x1);
      } else {
        lo = x1, x1 = x2, v1 = v2, x2 = lo + kGolden * (hi - lo), v2 = signed_at(x2);
      }
    }
    sample(k, v1 < v2 ? x1 : x2);
  }
  return least;
}

/// One contact per episode (at most `max_contacts` listed; every episode counts for
/// `all_at_start`, the listed ones for the deepest point).
ContactsFound describe_contacts(const std::vector<Obstacle>& obstacles,
                                const std::vector<Step>& steps,
                                const std::vector<Episode>& episodes, double r, double start_time,
                                int max_contacts) {
  ContactsFound found;
  for (const Episode& episode : episodes) {
    const Obstacle& obstacle = obstacles[episode.obstacle];
    const Piece& first = episode.pieces.front();
    const Step& step = steps[first.k];
    const double f_contact = first_contact_fraction(obstacle, step, first, r);
    const bool at_start = first.k == 0 && f_contact == 0.0;
    found.all_at_start = found.all_at_start && at_start;
    // Past the listing limit an episode only counts for all_at_start, except that the first one
    // is always measured, so that a collision has a deepest point even with max_contacts <= 0.
    const bool listed = static_cast<int>(found.contacts.size()) < max_contacts;
    if (!listed && found.deepest.obstacle >= 0) continue;

    Contact contact;
    contact.k = first.k;
    contact.t = at_start ? start_time : step.time(f_contact);
    contact.obstacle = obstacle.name;
    const Vec3 centre = step.at(f_contact);
    contact.point = point_distance(obstacle, centre).point;
    const double least = least_signed_distance(obstacle, episode.obstacle, steps, episode,
                                               f_contact, &contact, &found.deepest);
    contact.depth = r - least;
    if (listed) found.contacts.push_back(contact);
  }
  std::stable_sort(found.contacts.begin(), found.contacts.end(),
                   [](const Contact& a, const Contact& b) {
                     return a.t < b.t || (a.t == b.t && a.obstacle < b.obstacle);
                   });
  return found;
}

/// A piece of the clearance search with a lower bound on its clearance.
struct ClearanceNode {
  double lower;
  int k;
  double f0;
  double f1;
  bool exact;  // lower from the chord's distance (else from bounding boxes only)
  bool operator>(const ClearanceNode& o) const {
    return lower > o.lower || (lower == o.lower && (k > o.k || (k == o.k && f0 > o.f0)));
  }
};

}  // namespace

// --- Verdict: every piece whose swept sphere touches or lies inside a building. ------------

std::vector<Episode> CollisionChecker::Impl::find_episodes(const std::vector<Step>& steps, double r,
                                                           double leaf_deviation,
                                                           int* chords_checked) const {
  std::vector<Episode> episodes;
  std::unordered_map<int, int> open_episode;  // obstacle -> its latest episode
  auto add_piece = [&](int obstacle, const Piece& piece) {
    auto it = open_episode.find(obstacle);
    if (it != open_episode.end() && continues(episodes[it->second].pieces.back(), piece)) {
      episodes[it->second].pieces.push_back(piece);
      return;
    }
    open_episode[obstacle] = static_cast<int>(episodes.size());
    episodes.push_back({obstacle, {piece}});
  };
  std::vector<int> hits;
  std::vector<int> inside;
  // Explicit stack, right half pushed first, so pieces come out in time order.
  for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
    const Step& step = steps[k];
    std::vector<std::pair<double, double>> stack = {{0.0, 1.0}};
    while (!stack.empty()) {
      const auto [f0, f1] = stack.back();
      stack.pop_back();
      const double deviation = step.deviation(f0, f1);
      const Vec3 p0 = step.at(f0);
      touched(make_sweep(p0, step.at(f1), r + deviation), &hits);
      ++*chords_checked;
      if (!hits.empty() && deviation > leaf_deviation) {
        const double fm = 0.5 * (f0 + f1);
        stack.push_back({fm, f1});
        stack.push_back({f0, fm});
        continue;
      }
      for (int i : hits) add_piece(i, {k, f0, f1, false});
      // Touching no surface of a building, the piece is wholly inside it or wholly outside.
      containing(p0, &inside);
      for (int i : inside) {
        if (!std::binary_search(hits.begin(), hits.end(), i)) add_piece(i, {k, f0, f1, true});
      }
    }
  }
  return episodes;
}

// --- Minimum clearance: best-first branch and bound over pieces. ----------------------------

void CollisionChecker::Impl::search_min_clearance(const std::vector<Step>& steps, double r,
                                                  double eps, VerificationReport* report) const {
  const double leaf_deviation = 0.5 * eps;
  // Chord distances are measured with a capsule of this radius, added back: libccd's GJK
  // returns wrong (too large) distances for a bare segment square to a face.
  const double probe = r > 0.0 ? r : 0.5 * eps;
  std::priority_queue<ClearanceNode, std::vector<ClearanceNode>, std::greater<ClearanceNode>> queue;
  double best_upper = kInf;
  auto evaluate = [&](int k, double f0, double f1) {
    const Step& step = steps[k];
    const Vec3 a = step.at(f0);
    const Vec3 b = step.at(f1);
    const double deviation = step.deviation(f0, f1);
    Nearest n = nearest(make_sweep(a, b, probe));
    if (n.obstacle < 0) return;  // nothing in reach (cannot happen with obstacles present)
    if (n.distance < 0.0) {      // the chord is within `probe` of a surface: a lower bound only
      queue.push({-r - deviation, k, f0, f1, true});
      return;
    }
    n.distance += probe;  // centre line to surface
    const double upper = n.distance + deviation - r;
    if (upper < best_upper) {
      best_upper = upper;
      const Vec3 ab = b - a;
      const double u = ab.squaredNorm() > 0.0
                           ? std::clamp((n.point - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0)
                           : 0.0;
      report->min_clearance_k = k;
      report->min_clearance_t = step.time(f0 + u * (f1 - f0));
      report->min_clearance_obstacle = obstacles[n.obstacle].name;
      report->min_clearance_point = n.point;
    }
    queue.push({n.distance - deviation - r, k, f0, f1, true});
  };
  // Whole steps start with the cheap bound (box to box), so steps far from every building never
  // need an exact distance.
  for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
    const Step& step = steps[k];
    const double aabb = aabb_distance(make_sweep(step.at(0.0), step.at(1.0), probe));
    queue.push({aabb + probe - step.deviation(0.0, 1.0) - r, k, 0.0, 1.0, false});
  }
  double lower_bound = kInf;
  while (!queue.empty()) {
    const ClearanceNode node = queue.top();
    queue.pop();
    if (node.lower >= best_upper - eps) {
      lower_bound = node.lower;
      break;
    }
    if (!node.exact) {
      evaluate(node.k, node.f0, node.f1);
      continue;
    }
    // A leaf always stops the search: its bounds are at most eps apart (one that crosses a
    // surface cannot occur after a clear verdict; its bound is then reported as it is).
    if (steps[node.k].deviation(node.f0, node.f1) <= leaf_deviation) {
      lower_bound = node.lower;
      break;
    }
    const double fm = 0.5 * (node.f0 + node.f1);
    evaluate(node.k, node.f0, fm);
    evaluate(node.k, fm, node.f1);
  }
  report->min_clearance_m = std::min(lower_bound, best_upper);
}

VerificationReport CollisionChecker::verify(const Trajectory& trajectory,
                                            const VerificationOptions& options) const {
  check_verify_inputs(trajectory, options);
  const Impl& impl = *impl_;
  const double r = options.radius;
  const double eps = options.tolerance;
  const std::vector<Step> steps = trajectory_steps(trajectory);

  VerificationReport report;
  const std::vector<Episode> episodes =
      impl.find_episodes(steps, r, 0.5 * eps, &report.chords_checked);
  ContactsFound found = describe_contacts(impl.obstacles, steps, episodes, r,
                                          trajectory.samples.front().t, options.max_contacts);
  report.collision_free = episodes.empty();
  report.touches_only_at_start = !episodes.empty() && found.all_at_start;
  report.contacts = std::move(found.contacts);

  if (!report.collision_free) {
    const Deepest& deepest = found.deepest;
    report.min_clearance_m = deepest.signed_distance - r;
    report.min_clearance_k = deepest.k;
    report.min_clearance_t = deepest.t;
    report.min_clearance_obstacle = impl.obstacles[deepest.obstacle].name;
    report.min_clearance_point = deepest.point;
    return report;
  }
  if (!options.compute_clearance) return report;
  if (impl.obstacles.empty()) {
    report.min_clearance_m = kInf;
    return report;
  }
  impl.search_min_clearance(steps, r, eps, &report);
  return report;
}

void check_flight_limits(const Trajectory& trajectory, const FlightLimits& limits,
                         VerificationReport* report) {
  report->within_limits = true;
  report->limit_violation.clear();
  const double dt = trajectory.dt;
  const auto& samples = trajectory.samples;
  for (std::size_t k = 0; k < samples.size() && report->within_limits; ++k) {
    const TrajectorySample& s = samples[k];
    const double v_max = limits.v_max;
    const double speed =
        limits.speed_norm_2 ? s.velocity.norm() : s.velocity.lpNorm<Eigen::Infinity>();
    // Velocity is linear in time between samples: its norm peaks at a sample.
    if (speed > v_max * (1 + 1e-6) + 1e-9) {
      report->within_limits = false;
      report->limit_violation =
          fmt::format("speed {:.6g} m/s at step {} (t = {:.3f} s) exceeds v_max = {} m/s ({})",
                      speed, k, s.t, v_max, limits.speed_norm_2 ? "2-norm" : "per axis");
    }
    if (report->within_limits) {
      const Eigen::AlignedBox3d& map = limits.map;
      const bool last = k + 1 == samples.size();
      for (int j = 0; j < 3 && report->within_limits; ++j) {
        // Extremes of p_j(tau) = p + v tau + a tau^2 / 2 on [0, dt] (the sample alone on the
        // last row). Samples must lie in the map; the parabola may bulge out of it by its
        // largest distance from the chord, |a| dt^2 / 8, as the planner's (its map
        // constraints hold at the samples).
        double lo = s.position[j];
        double hi = lo;
        double slack = 1e-6;
        if (!last) {
          const double p1 = parabola_position(s.position, s.velocity, s.acceleration, dt)[j];
          lo = std::min(lo, p1);
          hi = std::max(hi, p1);
          if (s.acceleration[j] != 0.0) {
            const double tau = -s.velocity[j] / s.acceleration[j];
            if (tau > 0 && tau < dt) {
              const double pe = parabola_position(s.position, s.velocity, s.acceleration, tau)[j];
              lo = std::min(lo, pe);
              hi = std::max(hi, pe);
            }
          }
          slack += std::abs(s.acceleration[j]) * dt * dt / 8;
        }
        const bool sample_out =
            s.position[j] < map.min()[j] - 1e-6 || s.position[j] > map.max()[j] + 1e-6;
        if (sample_out || lo < map.min()[j] - slack || hi > map.max()[j] + slack) {
          report->within_limits = false;
          report->limit_violation = fmt::format(
              "the trajectory leaves the map at step {} (t = {:.3f} s): {} {:.6g} .. {:.6g} "
              "outside [{}, {}]",
              k, s.t, "xyz"[j], lo, hi, map.min()[j], map.max()[j]);
        }
      }
    }
  }
}

CollisionChecker raw_box_checker(const std::vector<ObstacleBox>& boxes) {
  std::vector<TurnedBox> raw;
  std::vector<std::string> names;
  raw.reserve(boxes.size());
  names.reserve(boxes.size());
  for (const ObstacleBox& b : boxes) {
    raw.push_back(b.raw);
    names.push_back(b.building);
  }
  return CollisionChecker(raw, names);
}

}  // namespace uavrhc
