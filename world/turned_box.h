#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <utility>

namespace uavrhc {

/// A box turned about the vertical: the points p whose coordinates in the box's frame,
/// to_local(p) = (c x + s y, -s x + c y, z) with c = cos(yaw), s = sin(yaw), lie in `local`.
/// The frame turns about the world's origin, so boxes with the same yaw share one frame and
/// compare as axis-aligned boxes there. yaw = 0 is an axis-aligned box: `local` is then in
/// world coordinates, exactly (c = 1, s = 0).
///
/// The planner avoids a turned box by its six faces (local axis j, below `local.min()[j]` or
/// above `local.max()[j]`), exactly as an axis-aligned one: each face is a half-space of the
/// world, so every rule that holds for axis-aligned boxes (both ends of a segment outside one
/// face: the segment is clear) holds here.
class TurnedBox {
 public:
  TurnedBox() = default;
  /// An axis-aligned box.
  explicit TurnedBox(const Eigen::AlignedBox3d& box) : local_(box) {}
  /// `local` in the frame turned by `yaw` radians (counter-clockwise seen from above).
  TurnedBox(const Eigen::AlignedBox3d& local, double yaw)
      : local_(local),
        yaw_(yaw),
        c_(yaw == 0.0 ? 1.0 : std::cos(yaw)),
        s_(yaw == 0.0 ? 0.0 : std::sin(yaw)) {}

  const Eigen::AlignedBox3d& local() const { return local_; }
  Eigen::AlignedBox3d& local() { return local_; }
  double yaw() const { return yaw_; }
  bool axis_aligned() const { return yaw_ == 0.0; }
  bool isEmpty() const { return local_.isEmpty(); }
  /// The same frame: the two boxes compare as axis-aligned boxes in it.
  bool same_frame(const TurnedBox& other) const { return yaw_ == other.yaw_; }

  Eigen::Vector3d to_local(const Eigen::Vector3d& p) const {
    return {c_ * p.x() + s_ * p.y(), -s_ * p.x() + c_ * p.y(), p.z()};
  }
  Eigen::Vector3d to_world(const Eigen::Vector3d& q) const {
    return {c_ * q.x() - s_ * q.y(), s_ * q.x() + c_ * q.y(), q.z()};
  }
  /// The world direction of local axis j (a unit vector): local coordinate j of p is
  /// axis(j) . p.
  Eigen::Vector3d axis(int j) const {
    if (j == 0) return {c_, s_, 0.0};
    if (j == 1) return {-s_, c_, 0.0};
    return Eigen::Vector3d::UnitZ();
  }
  /// The range of local coordinate j over a world axis-aligned box (its support along axis(j)).
  std::pair<double, double> range(const Eigen::AlignedBox3d& world, int j) const {
    const Eigen::Vector3d a = axis(j);
    const Eigen::Vector3d centre = world.center(), half = 0.5 * world.sizes();
    const double mid = a.dot(centre), reach = a.cwiseAbs().dot(half);
    return {mid - reach, mid + reach};
  }
  /// The local box of a world axis-aligned box: the bounds of its points in this frame.
  Eigen::AlignedBox3d local_bounds(const Eigen::AlignedBox3d& world) const {
    Eigen::AlignedBox3d out;
    for (int j = 0; j < 3; ++j) {
      const auto [lo, hi] = range(world, j);
      out.min()[j] = lo;
      out.max()[j] = hi;
    }
    return out;
  }
  /// The corners in world coordinates (Eigen's corner order of `local`).
  std::array<Eigen::Vector3d, 8> corners() const {
    std::array<Eigen::Vector3d, 8> out;
    for (int i = 0; i < 8; ++i) {
      out[static_cast<std::size_t>(i)] =
          to_world(local_.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i)));
    }
    return out;
  }
  /// The world axis-aligned bounds.
  Eigen::AlignedBox3d bounds() const {
    if (axis_aligned() || local_.isEmpty()) return local_;
    Eigen::AlignedBox3d out;
    for (const Eigen::Vector3d& p : corners()) out.extend(p);
    return out;
  }
  Eigen::Vector3d center() const { return to_world(local_.center()); }
  /// Closed: the faces belong to the box.
  bool contains(const Eigen::Vector3d& p) const { return local_.contains(to_local(p)); }
  /// Strictly inside every face by more than `tol`.
  bool interior_contains(const Eigen::Vector3d& p, double tol = 0.0) const {
    const Eigen::Vector3d q = to_local(p);
    return ((q.array() > local_.min().array() + tol) && (q.array() < local_.max().array() - tol))
        .all();
  }
  /// Euclidean distance from p to the box (0 inside).
  double exterior_distance(const Eigen::Vector3d& p) const {
    return local_.exteriorDistance(to_local(p));
  }
  /// The box grown by `d` on every side (in its own frame).
  TurnedBox grown(double d) const {
    TurnedBox out = *this;
    out.local_.min().array() -= d;
    out.local_.max().array() += d;
    return out;
  }
  /// Whether the interiors of this box and a world axis-aligned box overlap by more than `tol`
  /// (separating axes: the world's x, y, z and the box's two turned axes; exact for these two
  /// convex solids).
  bool overlaps_interior(const Eigen::AlignedBox3d& world, double tol = 0.0) const {
    const Eigen::AlignedBox3d b = bounds();
    for (int j = 0; j < 3; ++j) {
      if (world.max()[j] <= b.min()[j] + tol || world.min()[j] >= b.max()[j] - tol) return false;
    }
    return !clears(world, tol);
  }
  /// Whether every point of a world axis-aligned box lies outside one face of this box (on it
  /// counts as outside, within `tol`): the rule the planner's segments use, for a whole region.
  bool clears(const Eigen::AlignedBox3d& world, double tol = 0.0) const {
    for (int j = 0; j < 3; ++j) {
      const auto [lo, hi] = range(world, j);
      if (hi <= local_.min()[j] + tol || lo >= local_.max()[j] - tol) return true;
    }
    return false;
  }
  /// Whether some point of a world axis-aligned box (its boundary included) is not outside any
  /// face: the closed regions may meet (exact for axis-aligned boxes, a superset for turned).
  bool meets(const Eigen::AlignedBox3d& world) const { return !clears(world, -1e-9); }
  /// Whether a and b lie outside one face (within `tol`): the segment between them is clear.
  bool clears(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol = 0.0) const {
    const Eigen::Vector3d qa = to_local(a), qb = to_local(b);
    for (int j = 0; j < 3; ++j) {
      if (std::max(qa[j], qb[j]) <= local_.min()[j] + tol) return true;
      if (std::min(qa[j], qb[j]) >= local_.max()[j] - tol) return true;
    }
    return false;
  }

 private:
  Eigen::AlignedBox3d local_;
  double yaw_ = 0.0;
  double c_ = 1.0;
  double s_ = 0.0;
};

}  // namespace uavrhc
