#include "planner/horizon_problem.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "planner/limit_polytope.h"
#include "world/error.h"

namespace uavrhc {

namespace {

constexpr double kBaselineBigM = 1e4;
constexpr double kBigMSlack = 1.0;  // m added to the tight big-M, so it is never borderline
constexpr const char* kAxis = "xyz";
// Plans are only feasible to the LP tolerance, so a state can sit a hair past a reachable
// extreme (braking exactly onto a face): geometric tests give that much slack.
constexpr double kGeomTol = 1e-6;

std::string idx(const char* prefix, char axis, int i) {
  return std::string(prefix) + axis + "_" + std::to_string(i);
}

// Face f: axis f / 2; side 0 keeps p below the box's min, side 1 above its max.
bool face_usable(const Eigen::AlignedBox3d& region, const Eigen::AlignedBox3d& box, int f) {
  const int j = f / 2;
  return (f % 2 == 0) ? region.min()[j] <= box.min()[j] + kGeomTol
                      : region.max()[j] >= box.max()[j] - kGeomTol;
}

bool face_holds(const Eigen::Vector3d& p, const Eigen::AlignedBox3d& box, int f, double tol) {
  const int j = f / 2;
  return (f % 2 == 0) ? p[j] <= box.min()[j] + tol : p[j] >= box.max()[j] - tol;
}

// Interiors overlap: touching a face is outside.
bool interiors_overlap(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  for (int j = 0; j < 3; ++j) {
    if (a.max()[j] <= b.min()[j] - kGeomTol || a.min()[j] >= b.max()[j] + kGeomTol) return false;
  }
  return true;
}

// Largest distance a point of `region` can be on the wrong side of face f (<= 0: never).
double overshoot(const Eigen::AlignedBox3d& region, const Eigen::AlignedBox3d& box, int f) {
  const int j = f / 2;
  return (f % 2 == 0) ? region.max()[j] - box.min()[j] : box.max()[j] - region.min()[j];
}

}  // namespace

std::vector<Eigen::AlignedBox3d> reachable_boxes(const State& current, int horizon,
                                                 const Vehicle& vehicle, double dt,
                                                 const Eigen::AlignedBox3d& map) {
  std::vector<Eigen::AlignedBox3d> out(static_cast<std::size_t>(horizon) + 1);
  Eigen::Vector3d p_hi = current.position, p_lo = current.position;
  Eigen::Vector3d v_hi = current.velocity, v_lo = current.velocity;
  out[0] = Eigen::AlignedBox3d(current.position, current.position);
  const double dv = vehicle.a_max * dt;
  for (int i = 1; i <= horizon; ++i) {
    for (int j = 0; j < 3; ++j) {
      // Greedy: the largest velocity at every step maximises every later position (the
      // position is the trapezoidal sum of the velocities).
      const double v_hi_next = std::min(v_hi[j] + dv, vehicle.v_max);
      const double v_lo_next = std::max(v_lo[j] - dv, -vehicle.v_max);
      p_hi[j] += 0.5 * (v_hi[j] + v_hi_next) * dt;
      p_lo[j] += 0.5 * (v_lo[j] + v_lo_next) * dt;
      v_hi[j] = v_hi_next;
      v_lo[j] = v_lo_next;
    }
    Eigen::AlignedBox3d box(p_lo.cwiseMax(map.min()).cwiseMin(map.max()),
                            p_hi.cwiseMin(map.max()).cwiseMax(map.min()));
    out[static_cast<std::size_t>(i)] = box;
  }
  return out;
}

HorizonProblem::HorizonProblem(const Scene& scene, const ObstacleSet& obstacles,
                               const State& current, int horizon, const PlannerLevers& levers)
    : horizon_(horizon), current_(current) {
  if (horizon < 1) {
    throw Error("horizon problem: expected a horizon N >= 1, got " + std::to_string(horizon));
  }
  const PlannerSettings& ps = scene.planner;
  const Vehicle& veh = scene.vehicle;
  const double dt = ps.dt;
  const bool optimised = ps.formulation == Formulation::kOptimised;
  const bool prune = optimised && levers.reach_pruning;
  const bool remove_faces = optimised && levers.face_removal;
  const bool tight_m = optimised && levers.tight_big_m;
  segments_ = ps.avoidance == Avoidance::kSegments;
  const int n = horizon;
  for (const ObstacleBox& b : obstacles.boxes) boxes_.push_back(b.inflated);

  const auto reach = reachable_boxes(current, n, veh, dt, scene.map);
  // Columns: states, inputs.
  p_col_.resize(3 * static_cast<std::size_t>(n));
  v_col_.resize(3 * static_cast<std::size_t>(n));
  u_col_.resize(3 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) {
      u_col_[3 * i + j] = model_.add_column(idx("a", kAxis[j], i), -veh.a_max, veh.a_max);
    }
  }
  for (int i = 1; i <= n; ++i) {
    const auto& r = reach[static_cast<std::size_t>(i)];
    for (int j = 0; j < 3; ++j) {
      const double lo =
          optimised ? std::max(scene.map.min()[j], r.min()[j] - kGeomTol) : scene.map.min()[j];
      const double hi =
          optimised ? std::min(scene.map.max()[j], r.max()[j] + kGeomTol) : scene.map.max()[j];
      p_col_[3 * (i - 1) + j] = model_.add_column(idx("p", kAxis[j], i), lo, hi);
    }
    for (int j = 0; j < 3; ++j) {
      v_col_[3 * (i - 1) + j] = model_.add_column(idx("v", kAxis[j], i), -veh.v_max, veh.v_max);
    }
  }
  auto p = [&](int i, int j) { return p_col_[3 * (i - 1) + j]; };
  auto v = [&](int i, int j) { return v_col_[3 * (i - 1) + j]; };
  auto u = [&](int i, int j) { return u_col_[3 * i + j]; };

  // Dynamics: x[i+1] = A x[i] + B u[i]; x[0] is a constant.
  const double h2 = 0.5 * dt * dt;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i == 0) {
        model_.add_row(idx("dp", kAxis[j], i), {p(1, j), u(0, j)}, {1.0, -h2},
                       MilpModel::Sense::kEq, current.position[j] + dt * current.velocity[j]);
        model_.add_row(idx("dv", kAxis[j], i), {v(1, j), u(0, j)}, {1.0, -dt},
                       MilpModel::Sense::kEq, current.velocity[j]);
      } else {
        model_.add_row(idx("dp", kAxis[j], i), {p(i + 1, j), p(i, j), v(i, j), u(i, j)},
                       {1.0, -1.0, -dt, -h2}, MilpModel::Sense::kEq, 0.0);
        model_.add_row(idx("dv", kAxis[j], i), {v(i + 1, j), v(i, j), u(i, j)}, {1.0, -1.0, -dt},
                       MilpModel::Sense::kEq, 0.0);
      }
    }
  }

  // Cost (6): 1-norm slacks over the full state and the input.
  const CostWeights& w = ps.weights;
  for (int i = 1; i <= n; ++i) {
    const double weight = i < n ? w.a : w.c;
    for (int j = 0; j < 6; ++j) {
      const bool pos = j < 3;
      const int axis = j % 3;
      const int x = pos ? p(i, axis) : v(i, axis);
      const double target = pos ? scene.goal.position[axis] : scene.goal.velocity[axis];
      const std::string name = idx(pos ? "sp" : "sv", kAxis[axis], i);
      const int s = model_.add_column(name, 0.0, MilpModel::kInf, weight);
      model_.add_row(name + "_lo", {x, s}, {1.0, -1.0}, MilpModel::Sense::kLe, target);
      model_.add_row(name + "_hi", {x, s}, {1.0, 1.0}, MilpModel::Sense::kGe, target);
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) {
      const std::string name = idx("sa", kAxis[j], i);
      const int s = model_.add_column(name, 0.0, MilpModel::kInf, w.b);
      model_.add_row(name + "_lo", {u(i, j), s}, {1.0, -1.0}, MilpModel::Sense::kLe, 0.0);
      model_.add_row(name + "_hi", {u(i, j), s}, {1.0, 1.0}, MilpModel::Sense::kGe, 0.0);
    }
  }

  // The `poly` limits: n . v <= scale * v_max, n . a <= scale * a_max.
  if (veh.limit_norm == LimitNorm::kPoly) {
    const LimitPolytope& poly = limit_polytope(veh.poly_facets);
    for (std::size_t f = 0; f < poly.normals.size(); ++f) {
      const Eigen::Vector3d& d = poly.normals[f];
      for (int i = 0; i < n; ++i) {
        std::vector<int> vc, uc;
        std::vector<double> coef;
        for (int j = 0; j < 3; ++j) {
          if (std::abs(d[j]) < 1e-15) continue;
          vc.push_back(v(i + 1, j));
          uc.push_back(u(i, j));
          coef.push_back(d[j]);
        }
        const std::string tag = std::to_string(i) + "_" + std::to_string(f);
        model_.add_row("lv_" + tag, vc, coef, MilpModel::Sense::kLe, poly.scale * veh.v_max);
        model_.add_row("la_" + tag, uc, coef, MilpModel::Sense::kLe, poly.scale * veh.a_max);
      }
    }
  }

  // Obstacle avoidance.
  std::vector<bool> used(boxes_.size(), false);
  for (std::size_t o = 0; o < boxes_.size(); ++o) {
    const Eigen::AlignedBox3d& box = boxes_[o];
    for (int i = 1; i <= n; ++i) {
      const auto& here = reach[static_cast<std::size_t>(i)];
      const auto& before = reach[static_cast<std::size_t>(i - 1)];
      const std::string tag = std::to_string(o) + "_" + std::to_string(i);
      BoxStep bs;
      bs.box = static_cast<int>(o);
      bs.step = i;
      const Eigen::AlignedBox3d region = segments_ ? here.merged(before) : here;
      if (prune && !interiors_overlap(region, box)) continue;
      for (int f = 0; f < 6; ++f) {
        const bool usable =
            face_usable(here, box, f) && (!segments_ || face_usable(before, box, f));
        if (usable || !remove_faces) bs.faces.push_back(f);
      }
      if (optimised && bs.faces.empty()) {
        trivially_infeasible_ = true;
        continue;
      }
      used[o] = true;
      if (bs.faces.size() == 1) {
        // One usable face: a bound, no binary (the previous sample, if a variable, too).
        const int f = bs.faces.front();
        const int j = f / 2;
        for (int step = segments_ ? i - 1 : i; step <= i; ++step) {
          if (step == 0) continue;
          auto& col = model_.column(p(step, j));
          if (f % 2 == 0) {
            col.upper = std::min(col.upper, box.min()[j]);
          } else {
            col.lower = std::max(col.lower, box.max()[j]);
          }
        }
        box_steps_.push_back(bs);
        continue;
      }
      std::vector<int> sum_cols;
      for (int f : bs.faces) {
        const int b = model_.add_binary("b_" + tag + "_" + std::to_string(f));
        bs.binaries.push_back(b);
        sum_cols.push_back(b);
        const int j = f / 2;
        const double sign = (f % 2 == 0) ? 1.0 : -1.0;  // side 0: p - M b <= lo
        const double bound = (f % 2 == 0) ? box.min()[j] : box.max()[j];
        for (int step = segments_ ? i - 1 : i; step <= i; ++step) {
          const auto& region = reach[static_cast<std::size_t>(step)];
          const std::string row = "o_" + tag + "_" + std::to_string(f) + (step < i ? "p" : "");
          double big_m = kBaselineBigM;
          const double over = overshoot(region, box, f);
          if (optimised && over <= 0.0) continue;  // every reachable point satisfies the face
          if (tight_m) big_m = over + kBigMSlack;
          if (step == 0) {
            if (optimised && face_holds(current.position, box, f, kGeomTol)) continue;
            // sign * p0 - M b <= sign * bound
            model_.add_row(row, {b}, {-big_m}, MilpModel::Sense::kLe,
                           sign * bound - sign * current.position[j]);
          } else {
            model_.add_row(row, {p(step, j), b}, {sign, -big_m}, MilpModel::Sense::kLe,
                           sign * bound);
          }
        }
      }
      model_.add_row("n_" + tag, sum_cols, std::vector<double>(sum_cols.size(), 1.0),
                     MilpModel::Sense::kLe, static_cast<double>(sum_cols.size()) - 1.0);
      box_steps_.push_back(bs);
    }
  }
  obstacles_used_ = static_cast<int>(std::count(used.begin(), used.end(), true));
}

HorizonPlan HorizonProblem::plan(const std::vector<double>& values) const {
  if (values.size() != static_cast<std::size_t>(model_.num_columns())) {
    throw Error("HorizonProblem::plan: expected " + std::to_string(model_.num_columns()) +
                " values, got " + std::to_string(values.size()));
  }
  HorizonPlan out;
  out.states.push_back(current_);
  for (int i = 1; i <= horizon_; ++i) {
    State s;
    for (int j = 0; j < 3; ++j) {
      s.position[j] = values[static_cast<std::size_t>(p_col_[3 * (i - 1) + j])];
      s.velocity[j] = values[static_cast<std::size_t>(v_col_[3 * (i - 1) + j])];
    }
    out.states.push_back(s);
  }
  for (int i = 0; i < horizon_; ++i) {
    Eigen::Vector3d a;
    for (int j = 0; j < 3; ++j) a[j] = values[static_cast<std::size_t>(u_col_[3 * i + j])];
    out.inputs.push_back(a);
  }
  return out;
}

std::vector<std::pair<std::string, double>> HorizonProblem::mip_start(
    const std::vector<Eigen::Vector3d>& guess) const {
  std::vector<std::pair<std::string, double>> start;
  if (guess.size() != static_cast<std::size_t>(horizon_) + 1) return start;
  const auto& cols = model_.columns();
  for (const BoxStep& bs : box_steps_) {
    if (bs.binaries.empty()) continue;
    const auto& box = boxes_[static_cast<std::size_t>(bs.box)];
    std::size_t chosen = bs.faces.size();
    for (std::size_t q = 0; q < bs.faces.size() && chosen == bs.faces.size(); ++q) {
      const int f = bs.faces[q];
      const bool ok =
          face_holds(guess[static_cast<std::size_t>(bs.step)], box, f, 1e-6) &&
          (!segments_ || face_holds(guess[static_cast<std::size_t>(bs.step) - 1], box, f, 1e-6));
      if (ok) chosen = q;
    }
    if (chosen == bs.faces.size()) return {};  // the guess crosses a box: no start
    for (std::size_t q = 0; q < bs.binaries.size(); ++q) {
      start.emplace_back(cols[static_cast<std::size_t>(bs.binaries[q])].name,
                         q == chosen ? 0.0 : 1.0);
    }
  }
  return start;
}

}  // namespace uavrhc
