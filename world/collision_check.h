#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "world/flight_limits.h"
#include "world/mesh.h"
#include "world/obstacle_boxes.h"
#include "world/solidity.h"
#include "world/trajectory.h"
#include "world/turned_box.h"

namespace uavrhc {

/// One contact between the vehicle's sphere and a building along the true motion.
struct Contact {
  int k = 0;             ///< step: the contact lies on the motion from sample k to k+1
  double t = 0.0;        ///< time of (first) contact along the trajectory, s
  std::string obstacle;  ///< building name
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< a witness point on the building
  double depth = 0.0;   ///< penetration estimate, m (radius minus the centre's distance)
  bool inside = false;  ///< the sphere's centre is inside the building's solid
  /// How the building's solid is read (SolidRule, as the covers read it): under an open surface
  /// the volume under its triangles is the building.
  SolidRule rule = SolidRule::kWinding;
};

struct VerificationOptions {
  double radius = 0.5;      ///< the vehicle's sphere, m
  double tolerance = 1e-3;  ///< eps, m: contacts are never missed, and reported only when the
                            ///< clearance is below eps; the clearance is accurate to eps
  bool compute_clearance = true;
  int max_contacts = 100;  ///< stop listing contacts after this many (the verdict is exact)
};

/// The verdict on a trajectory. Its samples must lie within +-1e7 m, +-1e5 m/s, +-1e6 m/s^2
/// (CollisionChecker::verify throws Error beyond).
struct VerificationReport {
  bool collision_free = true;
  bool within_limits = true;    ///< set by check_flight_limits(): inside the map, under v_max
  std::string limit_violation;  ///< the first limit violation, when not within_limits
  std::vector<Contact> contacts;
  bool touches_only_at_start = false;  ///< every contact is at t = 0 (the start state)
  double min_clearance_m = 0.0;        ///< min over the motion of the distance between the sphere
                                       ///< surface and any building (negative inside a contact:
                                       ///< minus the largest depth); when clear, within
                                       ///< [true - tolerance, true].
                                       ///< 0 when clear and compute_clearance is false; +infinity
                                       ///< when the checker holds no obstacles
  int min_clearance_k = 0;
  double min_clearance_t = 0.0;
  std::string min_clearance_obstacle;
  Eigen::Vector3d min_clearance_point = Eigen::Vector3d::Zero();  ///< on the building
  int chords_checked = 0;  ///< capsule tests of the verdict (chords after subdivision)
  /// The buildings checked against, by how their solid is read (analyse_mesh(), the rule of
  /// the covers): closed and consistently wound (winding number), closed but wound
  /// inconsistently (parity), open surfaces (the volume under their triangles down to their
  /// lowest point is solid: a flight into a building through a missing wall or floor collides).
  int solids_winding = 0;
  int solids_parity = 0;
  int solids_open = 0;
};

/// One line on how the report's buildings were read, e.g. "solids as the covers read them: 159
/// closed (winding number), 1 open surface (the volume under its triangles)"; empty when
/// every solid is closed and consistently wound (or there are none).
std::string solids_note(const VerificationReport& report);

/// Checks the true continuous motion of a sphere against the buildings' solids, each read from
/// its triangles by the rule the covers use (SolidRule): a building is its closed surface's
/// inside (winding number, or parity), or for an open surface the volume under its triangles
/// (FCL against solid_boundary()).
/// Non-copyable (owns the BVHs), movable.
///
/// @code
/// CollisionChecker checker(world.buildings);
/// VerificationReport report = checker.verify(trajectory, {.radius = mission.vehicle.radius});
/// @endcode
class CollisionChecker {
 public:
  explicit CollisionChecker(const std::vector<Building>& buildings);
  /// Boxes as closed box obstacles (the second check, against the planner's boxes).
  CollisionChecker(const std::vector<Eigen::AlignedBox3d>& boxes,
                   const std::vector<std::string>& names);
  /// Turned boxes too (each a closed 12-triangle mesh unless axis-aligned).
  CollisionChecker(const std::vector<TurnedBox>& boxes, const std::vector<std::string>& names);
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  VerificationReport verify(const Trajectory& trajectory, const VerificationOptions& options) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Sets `report->within_limits` and `limit_violation` (first_limit_violation()): `verify` of the
/// program reports such a trajectory, never as "collision free".
void check_flight_limits(const Trajectory& trajectory, const FlightLimits& limits,
                         VerificationReport* report);

/// A checker against the planner's raw boxes (each named by its building): the second check,
/// beside the real triangles.
CollisionChecker raw_box_checker(const std::vector<ObstacleBox>& boxes);

}  // namespace uavrhc
