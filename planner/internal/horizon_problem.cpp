#include "planner/internal/horizon_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "planner/internal/box_faces.h"
#include "planner/internal/limit_polytope.h"
#include "planner/internal/reachable_sets.h"
#include "world/error.h"

namespace uavrhc {

namespace {

// The share of the paper's stage term ||p_i - p_f||_1 the stages keep beside the estimate
// metric(p_i - q) + cost(q) of the terminal tie: 0.6 sigma, where sigma = metric((1, 1, 1) / 3)
// is the least the estimate falls per metre (1-norm) a position moves towards its node (the
// metric is convex and symmetric in the axes and their signs, so its least on the 1-norm
// sphere is at the octant's centre: 5/6 for inf_l1, so the share is 0.5; 1 for l1). The
// paper's term charges what the estimate charges little: an altitude away from the goal's,
// which inf_l1 counts by half and the closed-loop cost at every step. Below sigma, moving on
// along the path gains at every stage even straight away from the goal, so waiting behind a
// wall does not pay; the margin is for the stages' velocity terms, which charge any motion.
// Measured on paper scene one with inf_l1, N = 3..12: no share, N = 5 costs 7.9 % more than
// `full`; 0.5 (this), at most 5.8 % (N = 3), N = 5 1.8 %; sigma / 2, up to 8.1 % (N = 6);
// 0.6 to 1, N = 3 is trapped.
double stage_goal_share(const std::vector<Eigen::Vector3d>& normals) {
  double sigma = 0.0;
  for (const Eigen::Vector3d& n : normals) sigma = std::max(sigma, n.sum() / 3.0);
  return 0.6 * sigma;
}

constexpr const char* kAxis = "xyz";
std::string idx(const char* prefix, char axis, int i) {
  return std::string(prefix) + axis + "_" + std::to_string(i);
}

}  // namespace

bool terminal_rest(const Scene& scene) {
  return scene.planner.terminal_rest && scene.mission.goal.velocity.isZero(0.0);
}

HorizonProblem::HorizonProblem(const Scene& scene, const ObstacleSet& obstacles,
                               const State& current, int horizon, const PlannerLevers& levers,
                               const PairSet* only, const TerminalTarget* target,
                               const Eigen::Vector3d& known_accel)
    : HorizonProblem(scene, avoidance_boxes(scene, obstacles, levers), current, horizon, levers,
                     only, target, known_accel) {}

HorizonProblem::HorizonProblem(const Scene& scene, std::vector<TurnedBox> boxes,
                               const State& current, int horizon, const PlannerLevers& levers,
                               const PairSet* only, const TerminalTarget* target,
                               const Eigen::Vector3d& known_accel)
    : horizon_(horizon), current_(current), boxes_(std::move(boxes)), target_(target) {
  known_accel_ = known_accel;
  if (horizon < 1) {
    throw Error("horizon problem: expected a horizon N >= 1, got " + std::to_string(horizon));
  }
  const PlannerSettings& ps = scene.planner;
  const bool optimised = ps.formulation == Formulation::kOptimised;
  Shape shape;
  shape.optimised = optimised;
  shape.prune = optimised && levers.reach_pruning;
  shape.remove_faces = optimised && levers.face_removal;
  shape.tight_m = optimised && levers.tight_big_m;
  segments_ = ps.avoidance == Avoidance::kSegments;
  split_ = optimised && levers.split_variables;
  shape.floor_z = target != nullptr ? target->floor_z : -std::numeric_limits<double>::infinity();
  shape.reach = floored_reach(scene, current, horizon, shape.floor_z);
  robust_ = robust_margins(scene);
  if (robust_.on) {
    for (int g = 0; g < 2; ++g) {
      for (const TurnedBox& b : boxes_) grown_[g].push_back(b.grown(robust_.box_growth(b, g + 1)));
    }
  }

  add_quantities(scene, shape);
  add_dynamics(ps.dt);
  if (scene.mission.vehicle.limit_norm == LimitNorm::kPoly) add_poly_limits(scene.mission.vehicle);
  add_avoidance(shape, only);
  if (target != nullptr) {
    add_terminal_tie(scene, shape.reach, only, shape.remove_faces, shape.tight_m);
  }
  set_column_bounds();
}

// Every state and input component x with a cost weight |x - target|: with split variables
// x = target + x+ - x- (x+, x- >= 0, the cost on both, no rows); otherwise a column x and
// an epigraph slack s >= |x - target| (two rows), as a modelling language writes it.
int HorizonProblem::add_quantity(const std::string& name, double lo, double hi, double target,
                                 double weight) {
  Quantity q;
  q.lower = lo;
  q.upper = hi;
  if (split_) {
    q.offset = target;
    q.plus = model_.add_column(name + "_pos", 0.0, 0.0, weight);
    q.minus = model_.add_column(name + "_neg", 0.0, 0.0, weight);
  } else {
    q.plus = model_.add_column(name, lo, hi);
    const int slack = model_.add_column("s" + name, 0.0, MilpModel::kInf, weight);
    model_.add_row("s" + name + "_lo", {q.plus, slack}, {1.0, -1.0}, MilpModel::Sense::kLe, target);
    model_.add_row("s" + name + "_hi", {q.plus, slack}, {1.0, 1.0}, MilpModel::Sense::kGe, target);
  }
  quantities_.push_back(q);
  return static_cast<int>(quantities_.size()) - 1;
}

// Positions and velocities at steps 1..N (within the reachable boxes, above the floor; at rest
// at N with terminal_rest) and inputs at 0..N-1, with their cost weights.
void HorizonProblem::add_quantities(const Scene& scene, const Shape& shape) {
  const Vehicle& veh = scene.mission.vehicle;
  const CostWeights& w = scene.planner.weights;
  const auto& reach = shape.reach;
  const bool optimised = shape.optimised;
  const double floor_z = shape.floor_z;
  const int n = horizon_;
  p_q_.resize(3 * static_cast<std::size_t>(n));
  v_q_.resize(3 * static_cast<std::size_t>(n));
  u_q_.resize(3 * static_cast<std::size_t>(n));
  const auto tightened = [](double limit, double by) { return std::max(0.0, limit - by); };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) {
      // The total acceleration: the command (within its tightened limit, charged) plus the
      // known part.
      const double a = tightened(veh.a_max, robust_.input[RobustMargins::at(i)][j]);
      const double known = known_accel_[j];
      u_q_[3 * i + j] = add_quantity(idx("a", kAxis[j], i), known - a, known + a, known, w.b);
    }
  }
  // With the terminal tie the positions are charged through it (add_terminal_tie), and the
  // stages keep a share of the paper's term (stage_goal_share says why).
  const double goal_share = target_ != nullptr ? stage_goal_share(target_->normals) : 1.0;
  for (int i = 1; i <= n; ++i) {
    const auto& r = reach[static_cast<std::size_t>(i)];
    const double weight = i < n ? w.a : w.c;
    const double p_weight = i < n ? goal_share * weight : target_ != nullptr ? 0.0 : weight;
    const bool rest = i == n && terminal_rest(scene);
    const Eigen::Vector3d& in = robust_.position[RobustMargins::at(i)];
    for (int j = 0; j < 3; ++j) {
      const double map_lo = scene.world.map.min()[j] + in[j];
      const double map_hi = std::max(map_lo, scene.world.map.max()[j] - in[j]);
      const double lo = optimised ? std::max(map_lo, r.min()[j] - kGeomTol) : map_lo;
      const double hi = optimised ? std::min(map_hi, r.max()[j] + kGeomTol) : map_hi;
      const double floor = j == 2 ? std::min(std::max(lo, floor_z), hi) : lo;
      p_q_[3 * (i - 1) + j] =
          add_quantity(idx("p", kAxis[j], i), floor, hi, scene.mission.goal.position[j], p_weight);
    }
    for (int j = 0; j < 3; ++j) {
      // At rest (v = 0) the terminal state can stay where it is: P(k + 1) keeps a solution.
      const double v = tightened(veh.v_max, robust_.velocity[RobustMargins::at(i)][j]);
      const double v_lo = rest ? 0.0 : -v, v_hi = rest ? 0.0 : v;
      v_q_[3 * (i - 1) + j] =
          add_quantity(idx("v", kAxis[j], i), v_lo, v_hi, scene.mission.goal.velocity[j], weight);
    }
  }
}

// Dynamics: x[i+1] = A x[i] + B u[i]; x[0] is a constant.
void HorizonProblem::add_dynamics(double dt) {
  const int n = horizon_;
  const State& current = current_;
  auto p = [&](int i, int j) { return p_q_[3 * (i - 1) + j]; };
  auto v = [&](int i, int j) { return v_q_[3 * (i - 1) + j]; };
  auto u = [&](int i, int j) { return u_q_[3 * i + j]; };
  const double h2 = 0.5 * dt * dt;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i == 0) {
        add_row(idx("dp", kAxis[j], i), {{p(1, j), 1.0}, {u(0, j), -h2}}, {}, MilpModel::Sense::kEq,
                current.position[j] + dt * current.velocity[j]);
        add_row(idx("dv", kAxis[j], i), {{v(1, j), 1.0}, {u(0, j), -dt}}, {}, MilpModel::Sense::kEq,
                current.velocity[j]);
      } else {
        add_row(idx("dp", kAxis[j], i),
                {{p(i + 1, j), 1.0}, {p(i, j), -1.0}, {v(i, j), -dt}, {u(i, j), -h2}}, {},
                MilpModel::Sense::kEq, 0.0);
        add_row(idx("dv", kAxis[j], i), {{v(i + 1, j), 1.0}, {v(i, j), -1.0}, {u(i, j), -dt}}, {},
                MilpModel::Sense::kEq, 0.0);
      }
    }
  }
}

// The `poly` limits: n . v <= scale * v_max, n . a <= scale * a_max.
void HorizonProblem::add_poly_limits(const Vehicle& veh) {
  const int n = horizon_;
  auto v = [&](int i, int j) { return v_q_[3 * (i - 1) + j]; };
  auto u = [&](int i, int j) { return u_q_[3 * i + j]; };
  const LimitPolytope& poly = limit_polytope(veh.poly_facets);
  for (std::size_t f = 0; f < poly.normals.size(); ++f) {
    const Eigen::Vector3d& d = poly.normals[f];
    for (int i = 0; i < n; ++i) {
      std::vector<std::pair<int, double>> vt, ut;
      for (int j = 0; j < 3; ++j) {
        if (std::abs(d[j]) < 1e-15) continue;
        vt.emplace_back(v(i + 1, j), d[j]);
        ut.emplace_back(u(i, j), d[j]);
      }
      const std::string tag = std::to_string(i) + "_" + std::to_string(f);
      add_row("lv_" + tag, vt, {}, MilpModel::Sense::kLe, poly.scale * veh.v_max);
      add_row("la_" + tag, ut, {}, MilpModel::Sense::kLe, poly.scale * veh.a_max);
    }
  }
}

// Obstacle avoidance: per (box, step) in reach, its usable faces; one face is a bound, more
// are binaries with big-M rows (deferred when `only` leaves the pair out).
void HorizonProblem::add_avoidance(const Shape& shape, const PairSet* only) {
  std::vector<bool> used(boxes_.size(), false);
  for (std::size_t o = 0; o < boxes_.size(); ++o) {
    for (int i = 1; i <= horizon_; ++i) {
      if (add_box_step(shape, only, static_cast<int>(o), i)) used[o] = true;
    }
  }
  obstacles_used_ = static_cast<int>(std::count(used.begin(), used.end(), true));
}

bool HorizonProblem::add_box_step(const Shape& shape, const PairSet* only, int o, int i) {
  const TurnedBox& box = box_at(static_cast<std::size_t>(o), i);
  const TurnedBox& box0 = box_at(static_cast<std::size_t>(o), 0);  // the measured state's
  const auto& here = shape.reach[static_cast<std::size_t>(i)];
  const auto& before = shape.reach[static_cast<std::size_t>(i - 1)];
  const std::string tag = std::to_string(o) + "_" + std::to_string(i);
  BoxStep bs;
  bs.box = o;
  bs.step = i;
  const Eigen::AlignedBox3d region = segments_ ? here.merged(before) : here;
  if (shape.prune && !interiors_overlap(region, box)) return false;
  // Below the ground floor: every position of the problem clears it by its top face.
  if (box.local().max().z() <= shape.floor_z + kGeomTol) return false;
  for (int f = 0; f < 6; ++f) {
    // Step 1 starts at the current position (the region `before` is that point).
    const bool from =
        i == 1 ? face_holds(current_.position, box0, f, kFlownTol) : face_usable(before, box, f);
    const bool usable = face_usable(here, box, f) && (!segments_ || from);
    if (usable || !shape.remove_faces) bs.faces.push_back(f);
  }
  if (shape.optimised && bs.faces.empty()) {
    trivially_infeasible_ = true;
    return false;
  }
  if (only != nullptr && bs.faces.size() > 1 && !only->contains(o, i)) {
    deferred_.push_back(bs);
    return false;
  }
  if (bs.faces.size() == 1) {
    // One usable face: a bound (a row without a binary for a turned box's side), the previous
    // sample, if a variable, too.
    const int f = bs.faces.front();
    for (int step = segments_ ? i - 1 : i; step <= i; ++step) {
      if (step == 0) continue;
      add_face_bound("o_" + tag + "_" + std::to_string(f) + (step < i ? "p" : ""), box, f, step);
    }
  } else {
    add_face_choice(shape, tag, bs);
  }
  box_steps_.push_back(bs);
  return true;
}

void HorizonProblem::add_face_choice(const Shape& shape, const std::string& tag, BoxStep& bs) {
  const int i = bs.step;
  std::vector<int> sum_cols;
  for (int f : bs.faces) {
    const int b = model_.add_binary("b_" + tag + "_" + std::to_string(f));
    bs.binaries.push_back(b);
    sum_cols.push_back(b);
    for (int step = segments_ ? i - 1 : i; step <= i; ++step) {
      const auto& region = shape.reach[static_cast<std::size_t>(step)];
      // Step 0 is the measured state: held to the box as given.
      const TurnedBox& held = box_at(static_cast<std::size_t>(bs.box), step == 0 ? 0 : i);
      const std::string row = "o_" + tag + "_" + std::to_string(f) + (step < i ? "p" : "");
      double big_m = kBaselineBigM;
      const double over = overshoot(region, held, f);
      if (shape.optimised && over <= 0.0) continue;  // every reachable point satisfies the face
      if (shape.tight_m) big_m = over + kBigMSlack;
      if (step == 0 && shape.optimised && face_holds(current_.position, held, f, kFlownTol)) {
        continue;
      }
      add_face_row(row, held, f, step, b, big_m);
    }
  }
  model_.add_row("n_" + tag, sum_cols, std::vector<double>(sum_cols.size(), 1.0),
                 MilpModel::Sense::kLe, static_cast<double>(sum_cols.size()) - 1.0);
}

void HorizonProblem::add_face_bound(const std::string& name, const TurnedBox& box, int f,
                                    int step) {
  if (face_on_world_axis(box, f)) {
    const int j = f / 2;
    Quantity& q = quantities_[static_cast<std::size_t>(p_q_[3 * (step - 1) + j])];
    if (f % 2 == 0) {
      q.upper = std::min(q.upper, box.local().min()[j]);
    } else {
      q.lower = std::max(q.lower, box.local().max()[j]);
    }
  } else {
    add_face_row(name, box, f, step, -1, 0.0);
  }
}

// The ranges are final (one-face boxes tighten positions): set the columns' bounds.
void HorizonProblem::set_column_bounds() {
  for (const Quantity& q : quantities_) {
    if (split_) {
      // x in [lo, hi] for x = t + x+ - x-: x+ in [(lo - t)+, (hi - t)+], x- in
      // [(t - hi)+, (t - lo)+]; every x has the representation min(x+, x-) = 0 there.
      auto& plus = model_.column(q.plus);
      auto& minus = model_.column(q.minus);
      plus.lower = std::max(0.0, q.lower - q.offset);
      plus.upper = std::max(0.0, q.upper - q.offset);
      minus.lower = std::max(0.0, q.offset - q.upper);
      minus.upper = std::max(0.0, q.offset - q.lower);
    } else {
      auto& col = model_.column(q.plus);
      col.lower = q.lower;
      col.upper = q.upper;
    }
  }
}

void HorizonProblem::add_face_row(const std::string& name, const TurnedBox& box, int f, int step,
                                  int binary, double big_m) {
  const Eigen::Vector3d normal = face_normal(box, f);
  const double bound = face_bound(box, f);
  std::vector<std::pair<int, double>> columns;
  if (binary >= 0) columns.emplace_back(binary, -big_m);
  if (step == 0) {
    // normal . p0 - M b <= bound, p0 a constant.
    std::vector<int> cols;
    std::vector<double> coefs;
    for (const auto& [c, v] : columns) {
      cols.push_back(c);
      coefs.push_back(v);
    }
    model_.add_row(name, std::move(cols), std::move(coefs), MilpModel::Sense::kLe,
                   bound - normal.dot(current_.position));
    return;
  }
  std::vector<std::pair<int, double>> quantities;
  for (int j = 0; j < 3; ++j) {
    if (normal[j] != 0.0) quantities.emplace_back(p_q_[3 * (step - 1) + j], normal[j]);
  }
  add_row(name, quantities, columns, MilpModel::Sense::kLe, bound);
}

void HorizonProblem::add_row(const std::string& name,
                             const std::vector<std::pair<int, double>>& quantities,
                             const std::vector<std::pair<int, double>>& columns,
                             MilpModel::Sense sense, double rhs) {
  std::vector<int> cols;
  std::vector<double> coefs;
  for (const auto& [index, coef] : quantities) {
    const Quantity& q = quantities_[static_cast<std::size_t>(index)];
    cols.push_back(q.plus);
    coefs.push_back(coef);
    if (q.minus >= 0) {
      cols.push_back(q.minus);
      coefs.push_back(-coef);
    }
    rhs -= coef * q.offset;
  }
  for (const auto& [col, coef] : columns) {
    cols.push_back(col);
    coefs.push_back(coef);
  }
  model_.add_row(name, std::move(cols), std::move(coefs), sense, rhs);
}

}  // namespace uavrhc
