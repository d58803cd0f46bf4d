#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "world/obstacle_boxes.h"

namespace uavrhc::bench {

/// A second, turn-aware reference for the city section (issue 10): the fewest steps from the
/// start at rest to the goal at rest for the planner's own discrete model (the double
/// integrator with step dt, |v_i| <= v_max and |u_i| <= a_max per axis), restricted to
/// controls u_x, u_y in {-a_max, 0, +a_max}, u_z in {-a_max / 2, 0, +a_max / 2} and a vertical
/// speed of at most a_max dt, except for the last two steps.
///
/// Method: with those controls and dt, the states reachable from the start lie on a lattice:
/// positions start + (h i, h j, h l / 2) with h = a_max dt^2 / 2, velocities a_max dt (s, t,
/// r / 2) with |s|, |t| <= floor(v_max / (a_max dt)), |r| <= 2. Breadth-first search over
/// (position, velocity) in steps, 27 controls a step; a step is allowed by the planner's segment
/// rule: its chord (every point of the segment between the two samples, exactly; the boxes are
/// inflated by a_max dt^2 / 8 for the parabola's deviation from its chord) meets no inflated
/// box's open interior and stays in the map. From every state reached, the goal at rest is tried in
/// 0, 1 or 2 more steps with any controls in [-a_max, a_max] (solved per axis in closed form, the
/// steps checked the same way).
///
/// Bounds: every flight it finds is one the planner's model can fly clear of the inflated
/// boxes (its samples and the segments between them included), so the planner's optimum M*
/// is at most this; the planner may beat it where a control off the lattice saves a step.
/// Written apart from the planner (it shares only the inflated boxes).
class KinoReference {
 public:
  /// Needs v_max >= a_max dt (else nullopt from steps()).
  KinoReference(const ObstacleSet& obstacles, const Eigen::AlignedBox3d& map, double v_max,
                double a_max, double dt);

  /// Steps from `start` (at rest) to `goal` (at rest); nullopt when the search finds no way
  /// within `max_steps` (or the lattice does not apply).
  std::optional<int> steps(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                           int max_steps = 400) const;

  /// Transitions tested by the last steps() call (for the bench's report).
  long long last_transitions() const { return transitions_; }

 private:
  // The goal at rest from (q, v) in 0, 1 or 2 steps with controls in [-a_max, a_max] (off the
  // lattice), the steps flown checked like any other; nullopt when none does it.
  std::optional<int> steps_to_rest_at(const Eigen::Vector3d& goal, const Eigen::Vector3d& q,
                                      const Eigen::Vector3d& v) const;
  bool step_clear(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& u,
                  double t) const;

  std::vector<TurnedBox> boxes_;  // open interiors, each in its own frame
  Eigen::AlignedBox3d map_;
  double v_max_, a_max_, dt_;
  // A bucket grid over the boxes (cell ~ the farthest a step can go).
  double cell_ = 1.0;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> buckets_;
  mutable long long transitions_ = 0;
  mutable std::vector<double> cuts_;  // scratch of step_clear
};

}  // namespace uavrhc::bench
