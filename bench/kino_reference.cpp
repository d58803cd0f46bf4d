#include "bench/kino_reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace uavrhc::bench {

namespace {

using Vec3 = Eigen::Vector3d;

// Where f(t) = p + v t + u t^2 / 2 equals c, for t in (0, T): appended to `out`.
void roots(double p, double v, double u, double c, double t_end, std::vector<double>* out) {
  const double k = p - c;
  if (u == 0.0) {
    if (v != 0.0) {
      const double t = -k / v;
      if (t > 0.0 && t < t_end) out->push_back(t);
    }
    return;
  }
  const double disc = v * v - 2.0 * u * k;
  if (disc < 0.0) return;
  const double s = std::sqrt(disc);
  for (const double t : {(-v - s) / u, (-v + s) / u}) {
    if (t > 0.0 && t < t_end) out->push_back(t);
  }
}

double at(double p, double v, double u, double t) { return p + v * t + 0.5 * u * t * t; }

}  // namespace

KinoReference::KinoReference(const ObstacleSet& obstacles, const Eigen::AlignedBox3d& map,
                             double v_max, double a_max, double dt)
    : map_(map), v_max_(v_max), a_max_(a_max), dt_(dt) {
  for (const ObstacleBox& b : obstacles.boxes) {
    if (!b.inflated.isEmpty()) boxes_.push_back(b.inflated);
  }
  cell_ = std::max(1.0, v_max * dt + a_max * dt * dt);
  origin_ = map_.min().head<2>();
  nx_ = std::max(1, static_cast<int>(std::ceil(map_.sizes().x() / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(map_.sizes().y() / cell_)));
  buckets_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), {});
  for (std::size_t k = 0; k < boxes_.size(); ++k) {
    const Eigen::AlignedBox3d b = boxes_[k].bounds();
    const int i0 = std::clamp(static_cast<int>((b.min().x() - origin_.x()) / cell_), 0, nx_ - 1);
    const int i1 = std::clamp(static_cast<int>((b.max().x() - origin_.x()) / cell_), 0, nx_ - 1);
    const int j0 = std::clamp(static_cast<int>((b.min().y() - origin_.y()) / cell_), 0, ny_ - 1);
    const int j1 = std::clamp(static_cast<int>((b.max().y() - origin_.y()) / cell_), 0, ny_ - 1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        buckets_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                 static_cast<std::size_t>(i)]
            .push_back(static_cast<int>(k));
  }
}

// Whether the step from p with velocity v under control u for time t is clear by the planner's
// segment rule: its chord (the straight segment between the two samples; the boxes are
// inflated by a_max dt^2 / 8 for the parabola's deviation from it) stays in the (closed) map
// and outside every box's open interior. Exact: on the sub-intervals between the times where an
// axis crosses a box face, membership of every axis is constant, so the midpoints decide.
bool KinoReference::step_clear(const Vec3& p, const Vec3& v_step, const Vec3& u_step,
                               double t) const {
  Vec3 end;
  for (int a = 0; a < 3; ++a) end[a] = at(p[a], v_step[a], u_step[a], t);
  const Vec3 u = Vec3::Zero();
  const Vec3 lo = p.cwiseMin(end);
  const Vec3 hi = p.cwiseMax(end);
  if ((lo.array() < map_.min().array()).any() || (hi.array() > map_.max().array()).any()) {
    return false;
  }
  const int i0 = std::clamp(static_cast<int>((lo.x() - origin_.x()) / cell_), 0, nx_ - 1);
  const int i1 = std::clamp(static_cast<int>((hi.x() - origin_.x()) / cell_), 0, nx_ - 1);
  const int j0 = std::clamp(static_cast<int>((lo.y() - origin_.y()) / cell_), 0, ny_ - 1);
  const int j1 = std::clamp(static_cast<int>((hi.y() - origin_.y()) / cell_), 0, ny_ - 1);
  std::vector<double>& cuts = cuts_;
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      for (const int k : buckets_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                                  static_cast<std::size_t>(i)]) {
        // In the box's own frame (the world's for an axis-aligned box), where the chord is
        // still a straight line at constant velocity.
        const TurnedBox& turned = boxes_[static_cast<std::size_t>(k)];
        const Eigen::AlignedBox3d& b = turned.local();
        const Vec3 pl = turned.to_local(p), el = turned.to_local(end);
        const Vec3 vl = (el - pl) / t;
        if ((pl.cwiseMax(el).array() <= b.min().array()).any() ||
            (pl.cwiseMin(el).array() >= b.max().array()).any()) {
          continue;  // the step's bounds do not reach into the interior
        }
        cuts.assign({0.0, t});
        for (int a = 0; a < 3; ++a) {
          roots(pl[a], vl[a], u[a], b.min()[a], t, &cuts);
          roots(pl[a], vl[a], u[a], b.max()[a], t, &cuts);
        }
        std::sort(cuts.begin(), cuts.end());
        for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
          if (!(cuts[c + 1] > cuts[c])) continue;
          const double tm = 0.5 * (cuts[c] + cuts[c + 1]);
          bool inside = true;
          for (int a = 0; a < 3 && inside; ++a) {
            const double x = at(pl[a], vl[a], u[a], tm);
            inside = x > b.min()[a] && x < b.max()[a];
          }
          if (inside) return false;
        }
      }
    }
  }
  return true;
}

std::optional<int> KinoReference::steps_to_rest_at(const Eigen::Vector3d& goal,
                                                   const Eigen::Vector3d& q,
                                                   const Eigen::Vector3d& v) const {
  const Vec3 d = goal - q;
  constexpr double kTol = 1e-6;
  if (d.cwiseAbs().maxCoeff() <= kTol && v.cwiseAbs().maxCoeff() <= kTol) return 0;
  // n = 1: u = -v / dt, displacement v dt / 2.
  const Vec3 u1 = -v / dt_;
  if ((d - 0.5 * dt_ * v).cwiseAbs().maxCoeff() <= kTol &&
      u1.cwiseAbs().maxCoeff() <= a_max_ + kTol && step_clear(q, v, u1, dt_)) {
    return 1;
  }
  // n = 2: u0 = (d - 1.5 v dt) / dt^2, u1 = -v / dt - u0.
  const Vec3 c0 = (d - 1.5 * dt_ * v) / (dt_ * dt_);
  const Vec3 c1 = -v / dt_ - c0;
  const Vec3 mid_v = v + dt_ * c0;
  if (c0.cwiseAbs().maxCoeff() <= a_max_ + kTol && c1.cwiseAbs().maxCoeff() <= a_max_ + kTol &&
      mid_v.cwiseAbs().maxCoeff() <= v_max_ + kTol && step_clear(q, v, c0, dt_)) {
    const Vec3 mid = q + dt_ * v + 0.5 * dt_ * dt_ * c0;
    if (step_clear(mid, mid_v, c1, dt_)) return 2;
  }
  return std::nullopt;
}

namespace {

// The search's lattice: positions in units of h = a dt^2 / 2 from the start (within the map),
// velocities in units of w = a dt (within v_max; vertically within kVz), one byte a state.
struct Lattice {
  static constexpr int kVz = 2;
  struct Node {
    int p[3], s[3];
  };
  Eigen::Vector3d start, h, w;
  int vm = 0, lo[3] = {0, 0, 0}, n[3] = {0, 0, 0};

  int nv() const { return 2 * vm + 1; }
  static int nvz() { return 2 * kVz + 1; }
  std::size_t states() const {
    return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) *
           static_cast<std::size_t>(n[2]) * static_cast<std::size_t>(nv()) *
           static_cast<std::size_t>(nv()) * static_cast<std::size_t>(nvz());
  }
  std::size_t id(const Node& st) const {
    std::size_t k = static_cast<std::size_t>(st.p[2] - lo[2]);
    k = k * static_cast<std::size_t>(n[1]) + static_cast<std::size_t>(st.p[1] - lo[1]);
    k = k * static_cast<std::size_t>(n[0]) + static_cast<std::size_t>(st.p[0] - lo[0]);
    k = k * static_cast<std::size_t>(nv()) + static_cast<std::size_t>(st.s[0] + vm);
    k = k * static_cast<std::size_t>(nv()) + static_cast<std::size_t>(st.s[1] + vm);
    return k * static_cast<std::size_t>(nvz()) + static_cast<std::size_t>(st.s[2] + kVz);
  }
  Eigen::Vector3d position(const Node& st) const {
    return start + h.cwiseProduct(Eigen::Vector3d(st.p[0], st.p[1], st.p[2]));
  }
  Eigen::Vector3d velocity(const Node& st) const {
    return w.cwiseProduct(Eigen::Vector3d(st.s[0], st.s[1], st.s[2]));
  }
  // The node control `ctl` leads to from `st`, or false when it leaves the lattice. In units of
  // h: a step moves by 2 s + c (v dt = 2 s h, u dt^2 / 2 = c h).
  bool successor(const Node& st, const int* ctl, Node* to) const {
    for (int a = 0; a < 3; ++a) {
      to->s[a] = st.s[a] + ctl[a];
      to->p[a] = st.p[a] + 2 * st.s[a] + ctl[a];
      const int limit = a == 2 ? kVz : vm;
      if (to->s[a] < -limit || to->s[a] > limit || to->p[a] < lo[a] || to->p[a] >= lo[a] + n[a]) {
        return false;
      }
    }
    return true;
  }
};

}  // namespace

std::optional<int> KinoReference::steps(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                        int max_steps) const {
  transitions_ = 0;
  // Vertically the controls are +-a_max / 2 (a finer lattice: street bands are a few metres
  // high) and the speed at most a_max dt.
  const Vec3 ctl_unit(a_max_, a_max_, 0.5 * a_max_);
  Lattice lat;
  lat.start = start;
  lat.h = 0.5 * dt_ * dt_ * ctl_unit;  // position units
  lat.w = dt_ * ctl_unit;              // velocity units
  lat.vm = static_cast<int>(std::floor(v_max_ / lat.w.x() + 1e-9));
  if (lat.vm < 1 || !(lat.h.x() > 0)) return std::nullopt;
  for (int a = 0; a < 3; ++a) {
    lat.lo[a] = static_cast<int>(std::ceil((map_.min()[a] - start[a]) / lat.h[a] - 1e-9));
    const int hi = static_cast<int>(std::floor((map_.max()[a] - start[a]) / lat.h[a] + 1e-9));
    lat.n[a] = hi - lat.lo[a] + 1;
    if (lat.n[a] <= 0) return std::nullopt;
  }
  if (lat.states() > (std::size_t{1} << 31)) return std::nullopt;  // beyond a bench's memory
  std::vector<std::uint8_t> seen(lat.states(), 0);
  std::vector<Lattice::Node> frontier{Lattice::Node{{0, 0, 0}, {0, 0, 0}}}, next;
  seen[lat.id(frontier[0])] = 1;
  int best = std::numeric_limits<int>::max();
  for (int level = 0; level <= max_steps && level < best && !frontier.empty(); ++level) {
    for (const Lattice::Node& st : frontier) {
      if (const auto more = steps_to_rest_at(goal, lat.position(st), lat.velocity(st))) {
        best = std::min(best, level + *more);
      }
    }
    if (level + 1 >= best) break;
    next.clear();
    for (const Lattice::Node& st : frontier) {
      const Vec3 p = lat.position(st);
      const Vec3 v = lat.velocity(st);
      for (int c = 0; c < 27; ++c) {
        const int ctl[3] = {c % 3 - 1, (c / 3) % 3 - 1, c / 9 - 1};
        Lattice::Node to;
        if (!lat.successor(st, ctl, &to)) continue;
        const std::size_t k = lat.id(to);
        if (seen[k]) continue;
        ++transitions_;
        if (!step_clear(p, v, ctl_unit.cwiseProduct(Vec3(ctl[0], ctl[1], ctl[2])), dt_)) continue;
        seen[k] = 1;
        next.push_back(to);
      }
    }
    std::swap(frontier, next);
  }
  if (best == std::numeric_limits<int>::max()) return std::nullopt;
  return best;
}

}  // namespace uavrhc::bench
