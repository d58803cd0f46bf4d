#pragma once

// The faces of an avoidance box, as the horizon problem's rows, its terminal tie and its
// readback use them: face f of a box is its local axis f / 2, side 0 below the box's min, side 1
// above its max (TurnedBox: for an axis-aligned box the local axes are the world's).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cstddef>
#include <vector>

#include "world/turned_box.h"

namespace uavrhc {

// Plans are only feasible to the LP tolerance, so a state can sit a hair past a reachable
// extreme (braking exactly onto a face): geometric tests give that much slack.
inline constexpr double kGeomTol = 1e-6;
// How far a flown point may lie on the wrong side of the face that clears it: a plan is
// accepted with its chords clear to a millimetre (first_crossing: a rounded binary moves a
// big-M row by M times CBC's integrality tolerance), so the next problem's start, which no
// variable can move, counts a face it holds to a millimetre as held. Measured: a Delft flight
// among turned boxes stood 1e-5..1e-3 m past the face it had flown by, no face held both it
// and the next step's reach, and the problem was "infeasible" at once.
inline constexpr double kFlownTol = 1e-3;

// Big-M of the baseline formulation, and what the tight big-M adds (so it is never borderline).
inline constexpr double kBaselineBigM = 1e4;
inline constexpr double kBigMSlack = 1.0;  // m

// Face f: local axis f / 2 of the box; side 0 keeps p below the box's min, side 1 above its
// max (TurnedBox: for an axis-aligned box the local axes are the world's).
inline bool face_usable(const Eigen::AlignedBox3d& region, const TurnedBox& box, int f) {
  const int j = f / 2;
  const auto [lo, hi] = box.range(region, j);
  return (f % 2 == 0) ? lo <= box.local().min()[j] + kGeomTol
                      : hi >= box.local().max()[j] - kGeomTol;
}

inline bool face_holds(const Eigen::Vector3d& p, const TurnedBox& box, int f, double tol) {
  const int j = f / 2;
  const double x = box.to_local(p)[j];
  return (f % 2 == 0) ? x <= box.local().min()[j] + tol : x >= box.local().max()[j] - tol;
}

// How far p is outside face f of box (negative: inside its half-space).
inline double face_margin(const Eigen::Vector3d& p, const TurnedBox& box, int f) {
  const int j = f / 2;
  const double x = box.to_local(p)[j];
  return (f % 2 == 0) ? box.local().min()[j] - x : x - box.local().max()[j];
}

// Of `faces` (of `box`), the one that both a and b hold with the most room (the smaller of
// their distances outside it): its index in `faces`, or faces.size() when none holds for both.
// A MIP start fixed by it leaves the LP that completes it the most room.
inline std::size_t roomiest_face(const std::vector<int>& faces, const TurnedBox& box,
                                 const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  std::size_t chosen = faces.size();
  double room = -kFlownTol;
  for (std::size_t q = 0; q < faces.size(); ++q) {
    const double m = std::min(face_margin(a, box, faces[q]), face_margin(b, box, faces[q]));
    if (m >= room) {
      room = m;
      chosen = q;
    }
  }
  return chosen;
}

// Interiors overlap: touching counts as outside, within kGeomTol the other way (a region that
// overlaps by less still counts). Exact for a turned box too (separating axes).
inline bool interiors_overlap(const Eigen::AlignedBox3d& region, const TurnedBox& box) {
  return box.overlaps_interior(region, -kGeomTol);
}

// The planner's rule for a step from a to b past a box: both ends outside one face, or (for a
// turned box) the step's bounds apart from the box's world bounds along a world axis, where no
// face need hold both ends but the segment is clear all the same. Pruning leaves out exactly
// the pairs whose reachable region is apart from the box, so a plan of the pruned problem meets
// this rule for every box. For an axis-aligned box the second case implies the first.
// Recursive feasibility: a pruned pair stays pruned in the next problem (its reachable boxes
// of the shifted steps lie inside this one's), and the shifted plan's last point, outside
// the box, is outside one of its faces; deferred pairs and the terminal sight use faces only.
inline bool step_clear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const TurnedBox& box,
                       double tol) {
  for (int f = 0; f < 6; ++f) {
    if (face_holds(a, box, f, tol) && face_holds(b, box, f, tol)) return true;
  }
  if (box.axis_aligned()) return false;
  const Eigen::AlignedBox3d bounds = box.bounds();
  for (int j = 0; j < 3; ++j) {
    if (std::max(a[j], b[j]) <= bounds.min()[j] + tol) return true;
    if (std::min(a[j], b[j]) >= bounds.max()[j] - tol) return true;
  }
  return false;
}

// Largest distance a point of `region` can be on the wrong side of face f (<= 0: never).
inline double overshoot(const Eigen::AlignedBox3d& region, const TurnedBox& box, int f) {
  const int j = f / 2;
  const auto [lo, hi] = box.range(region, j);
  return (f % 2 == 0) ? hi - box.local().min()[j] : box.local().max()[j] - lo;
}

// The face's row coefficients on p_x, p_y, p_z: sign * axis(j), side 0 sign 1 (sign * p <=
// sign * bound), side 1 sign -1.
inline Eigen::Vector3d face_normal(const TurnedBox& box, int f) {
  return ((f % 2 == 0) ? 1.0 : -1.0) * box.axis(f / 2);
}
inline double face_bound(const TurnedBox& box, int f) {
  const int j = f / 2;
  return (f % 2 == 0) ? box.local().min()[j] : -box.local().max()[j];
}
// A face along one world axis (every face of an axis-aligned box, the top and bottom of a
// turned one): a bound on that coordinate can replace its row.
inline bool face_on_world_axis(const TurnedBox& box, int f) {
  return box.axis_aligned() || f / 2 == 2;
}

}  // namespace uavrhc
