#include "planner/internal/horizon_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "planner/internal/limit_polytope.h"
#include "world/error.h"
#include "world/xy_grid.h"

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

constexpr double kBaselineBigM = 1e4;
constexpr double kBigMSlack = 1.0;  // m added to the tight big-M, so it is never borderline
constexpr const char* kAxis = "xyz";
// Plans are only feasible to the LP tolerance, so a state can sit a hair past a reachable
// extreme (braking exactly onto a face): geometric tests give that much slack.
constexpr double kGeomTol = 1e-6;
// How far a flown point may lie on the wrong side of the face that clears it: a plan is
// accepted with its chords clear to a millimetre (first_crossing: a rounded binary moves a
// big-M row by M times CBC's integrality tolerance), so the next problem's start, which no
// variable can move, counts a face it holds to a millimetre as held. Measured: a Delft flight
// among turned boxes stood 1e-5..1e-3 m past the face it had flown by, no face held both it
// and the next step's reach, and the problem was "infeasible" at once.
constexpr double kFlownTol = 1e-3;

std::string idx(const char* prefix, char axis, int i) {
  return std::string(prefix) + axis + "_" + std::to_string(i);
}

// Face f: local axis f / 2 of the box; side 0 keeps p below the box's min, side 1 above its
// max (TurnedBox: for an axis-aligned box the local axes are the world's).
bool face_usable(const Eigen::AlignedBox3d& region, const TurnedBox& box, int f) {
  const int j = f / 2;
  const auto [lo, hi] = box.range(region, j);
  return (f % 2 == 0) ? lo <= box.local().min()[j] + kGeomTol
                      : hi >= box.local().max()[j] - kGeomTol;
}

bool face_holds(const Eigen::Vector3d& p, const TurnedBox& box, int f, double tol) {
  const int j = f / 2;
  const double x = box.to_local(p)[j];
  return (f % 2 == 0) ? x <= box.local().min()[j] + tol : x >= box.local().max()[j] - tol;
}

// How far p is outside face f of box (negative: inside its half-space).
double face_margin(const Eigen::Vector3d& p, const TurnedBox& box, int f) {
  const int j = f / 2;
  const double x = box.to_local(p)[j];
  return (f % 2 == 0) ? box.local().min()[j] - x : x - box.local().max()[j];
}

// Of `faces` (of `box`), the one that both a and b hold with the most room (the smaller of
// their distances outside it): its index in `faces`, or faces.size() when none holds for both.
// A MIP start fixed by it leaves the LP that completes it the most room.
std::size_t roomiest_face(const std::vector<int>& faces, const TurnedBox& box,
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
bool interiors_overlap(const Eigen::AlignedBox3d& region, const TurnedBox& box) {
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
bool step_clear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const TurnedBox& box,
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
double overshoot(const Eigen::AlignedBox3d& region, const TurnedBox& box, int f) {
  const int j = f / 2;
  const auto [lo, hi] = box.range(region, j);
  return (f % 2 == 0) ? hi - box.local().min()[j] : box.local().max()[j] - lo;
}

// The face's row coefficients on p_x, p_y, p_z: sign * axis(j), side 0 sign 1 (sign * p <=
// sign * bound), side 1 sign -1.
Eigen::Vector3d face_normal(const TurnedBox& box, int f) {
  return ((f % 2 == 0) ? 1.0 : -1.0) * box.axis(f / 2);
}
double face_bound(const TurnedBox& box, int f) {
  const int j = f / 2;
  return (f % 2 == 0) ? box.local().min()[j] : -box.local().max()[j];
}
// A face along one world axis (every face of an axis-aligned box, the top and bottom of a
// turned one): a bound on that coordinate can replace its row.
bool face_on_world_axis(const TurnedBox& box, int f) { return box.axis_aligned() || f / 2 == 2; }

}  // namespace

namespace {

// The union of a and b when it is a box (of one frame).
std::optional<TurnedBox> box_union(const TurnedBox& ta, const TurnedBox& tb) {
  if (!ta.same_frame(tb)) return std::nullopt;
  const Eigen::AlignedBox3d& a = ta.local();
  const Eigen::AlignedBox3d& b = tb.local();
  constexpr double kTol = 1e-9;
  if (a.contains(b)) return ta;
  if (b.contains(a)) return tb;
  int differ = -1;
  for (int j = 0; j < 3; ++j) {
    const bool same =
        std::abs(a.min()[j] - b.min()[j]) <= kTol && std::abs(a.max()[j] - b.max()[j]) <= kTol;
    if (same) continue;
    if (differ >= 0) return std::nullopt;
    differ = j;
  }
  if (differ < 0) return ta;
  const int j = differ;
  if (a.max()[j] < b.min()[j] - kTol || b.max()[j] < a.min()[j] - kTol) return std::nullopt;
  return TurnedBox(a.merged(b), ta.yaw());
}

}  // namespace

namespace {

// The boxes whose closed bounds meet a query box, over the world's x-y grid (boxes grow when
// merged: they are re-inserted, and stale entries are filtered by the caller's own test); cells
// twice the boxes' mean spacing, at most 4096 a side.
// Boxes must not be empty.
XyBuckets<int> box_grid(const std::vector<TurnedBox>& boxes) {
  Eigen::AlignedBox3d bounds;
  for (const auto& b : boxes) bounds.extend(b.bounds());
  XyGrid g;
  g.x0 = bounds.min().x();
  g.y0 = bounds.min().y();
  const double area = std::max(1.0, bounds.sizes().head<2>().prod());
  g.cell = std::max(1.0, std::sqrt(area / std::max<std::size_t>(1, boxes.size())) * 2.0);
  g.nx = std::max(1, std::min(4096, static_cast<int>(bounds.sizes().x() / g.cell) + 1));
  g.ny = std::max(1, std::min(4096, static_cast<int>(bounds.sizes().y() / g.cell) + 1));
  XyBuckets<int> grid(g);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    grid.insert(static_cast<int>(i), g.cells_over(boxes[i].bounds()));
  }
  return grid;
}

// Boxes of one frame that touch (only those can merge).
bool touch(const TurnedBox& ta, const TurnedBox& tb) {
  if (!ta.same_frame(tb)) return false;
  const Eigen::AlignedBox3d& a = ta.local();
  const Eigen::AlignedBox3d& b = tb.local();
  constexpr double kTol = 1e-9;
  for (int j = 0; j < 3; ++j) {
    if (a.max()[j] < b.min()[j] - kTol || b.max()[j] < a.min()[j] - kTol) return false;
  }
  return true;
}

}  // namespace

std::vector<TurnedBox> avoidance_boxes(const Scene& scene, const ObstacleSet& obstacles,
                                       const PlannerLevers& levers) {
  std::vector<TurnedBox> boxes;
  for (const ObstacleBox& b : obstacles.boxes) boxes.push_back(b.inflated);
  if (scene.planner.formulation != Formulation::kOptimised || !levers.merge_boxes) return boxes;
  // Repeatedly merge the first pair (i, j), i < j in list order, whose union is a box, into i.
  // Only boxes that touch can merge, so candidates come from a grid; after a merge into i the
  // only pairs that can have become mergeable involve i, so the scan resumes with the rows
  // before i that touch it, then row i, and goes on: the same merges in the same order as a
  // scan that restarts from the first pair after each merge, in O(n k) instead of O(n^3).
  const int n = static_cast<int>(boxes.size());
  if (n < 2) return boxes;  // nothing to merge (and no bounds to grid)
  std::vector<char> alive(static_cast<std::size_t>(n), 1);
  XyBuckets<int> grid = box_grid(boxes);
  // Ids (ascending, unique) of the boxes inserted over cells that box i meets.
  auto near = [&](int i) {
    return grid.ids_over(grid.grid().cells_over(boxes[static_cast<std::size_t>(i)].bounds()));
  };
  // The first j > i (alive) whose union with i is a box, or -1.
  auto partner_after = [&](int i) {
    for (int j : near(i)) {
      if (j <= i || !alive[static_cast<std::size_t>(j)]) continue;
      if (!touch(boxes[static_cast<std::size_t>(i)], boxes[static_cast<std::size_t>(j)])) continue;
      if (box_union(boxes[static_cast<std::size_t>(i)], boxes[static_cast<std::size_t>(j)])) {
        return j;
      }
    }
    return -1;
  };
  auto merge = [&](int i, int j) {
    boxes[static_cast<std::size_t>(i)] =
        *box_union(boxes[static_cast<std::size_t>(i)], boxes[static_cast<std::size_t>(j)]);
    alive[static_cast<std::size_t>(j)] = 0;
    grid.insert(i, grid.grid().cells_over(boxes[static_cast<std::size_t>(i)].bounds()));
  };
  for (int i = 0; i < n; ++i) {
    if (!alive[static_cast<std::size_t>(i)]) continue;
    int row = i;
    for (int j = partner_after(row); j >= 0; j = partner_after(row)) {
      merge(row, j);
      // A row before `row` that now merges with it comes first.
      for (bool earlier = true; earlier;) {
        earlier = false;
        for (int r : near(row)) {
          if (r >= row || !alive[static_cast<std::size_t>(r)]) continue;
          if (!touch(boxes[static_cast<std::size_t>(r)], boxes[static_cast<std::size_t>(row)])) {
            continue;
          }
          if (box_union(boxes[static_cast<std::size_t>(r)], boxes[static_cast<std::size_t>(row)])) {
            merge(r, row);
            row = r;
            earlier = true;
            break;
          }
        }
      }
    }
    // Rows between `row` and i are unchanged: their pairs were already found non-mergeable.
  }
  std::vector<TurnedBox> out;
  for (int i = 0; i < n; ++i) {
    if (alive[static_cast<std::size_t>(i)]) out.push_back(boxes[static_cast<std::size_t>(i)]);
  }
  return out;
}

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

bool terminal_rest(const Scene& scene) {
  return scene.planner.terminal_rest && scene.mission.goal.velocity.isZero(0.0);
}

HorizonProblem::HorizonProblem(const Scene& scene, const ObstacleSet& obstacles,
                               const State& current, int horizon, const PlannerLevers& levers,
                               const PairSet* only, const TerminalTarget* target)
    : HorizonProblem(scene, avoidance_boxes(scene, obstacles, levers), current, horizon, levers,
                     only, target) {}

HorizonProblem::HorizonProblem(const Scene& scene, std::vector<TurnedBox> boxes,
                               const State& current, int horizon, const PlannerLevers& levers,
                               const PairSet* only, const TerminalTarget* target)
    : horizon_(horizon), current_(current), boxes_(std::move(boxes)), target_(target) {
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

  add_quantities(scene, shape);
  add_dynamics(ps.dt);
  if (scene.mission.vehicle.limit_norm == LimitNorm::kPoly) add_poly_limits(scene.mission.vehicle);
  add_avoidance(shape, only);
  if (target != nullptr) {
    add_terminal_tie(scene, shape.reach, only, shape.remove_faces, shape.tight_m);
  }
  set_column_bounds();
}

std::vector<Eigen::AlignedBox3d> HorizonProblem::floored_reach(const Scene& scene,
                                                               const State& current, int n,
                                                               double floor_z) {
  auto reach =
      reachable_boxes(current, n, scene.mission.vehicle, scene.planner.dt, scene.world.map);
  if (floor_z > scene.world.map.min().z()) {
    // The ground floor: positions at steps 1..N stay above it (terminal_target keeps it below
    // the vehicle, its guess, the goal and the highest reachable altitude of every step).
    for (int i = 1; i <= n; ++i) {
      auto& r = reach[static_cast<std::size_t>(i)];
      r.min().z() = std::min(std::max(r.min().z(), floor_z), r.max().z());
    }
  }
  return reach;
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
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) {
      u_q_[3 * i + j] = add_quantity(idx("a", kAxis[j], i), -veh.a_max, veh.a_max, 0.0, w.b);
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
    for (int j = 0; j < 3; ++j) {
      const double lo = optimised ? std::max(scene.world.map.min()[j], r.min()[j] - kGeomTol)
                                  : scene.world.map.min()[j];
      const double hi = optimised ? std::min(scene.world.map.max()[j], r.max()[j] + kGeomTol)
                                  : scene.world.map.max()[j];
      const double floor = j == 2 ? std::min(std::max(lo, floor_z), hi) : lo;
      p_q_[3 * (i - 1) + j] =
          add_quantity(idx("p", kAxis[j], i), floor, hi, scene.mission.goal.position[j], p_weight);
    }
    for (int j = 0; j < 3; ++j) {
      // At rest (v = 0) the terminal state can stay where it is: P(k + 1) keeps a solution.
      const double v_lo = rest ? 0.0 : -veh.v_max, v_hi = rest ? 0.0 : veh.v_max;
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
  const int n = horizon_;
  const State& current = current_;
  const auto& reach = shape.reach;
  const bool optimised = shape.optimised, prune = shape.prune;
  const bool remove_faces = shape.remove_faces, tight_m = shape.tight_m;
  const double floor_z = shape.floor_z;
  auto p = [&](int i, int j) { return p_q_[3 * (i - 1) + j]; };
  std::vector<bool> used(boxes_.size(), false);
  for (std::size_t o = 0; o < boxes_.size(); ++o) {
    const TurnedBox& box = boxes_[o];
    for (int i = 1; i <= n; ++i) {
      const auto& here = reach[static_cast<std::size_t>(i)];
      const auto& before = reach[static_cast<std::size_t>(i - 1)];
      const std::string tag = std::to_string(o) + "_" + std::to_string(i);
      BoxStep bs;
      bs.box = static_cast<int>(o);
      bs.step = i;
      const Eigen::AlignedBox3d region = segments_ ? here.merged(before) : here;
      if (prune && !interiors_overlap(region, box)) continue;
      // Below the ground floor: every position of the problem clears it by its top face.
      if (box.local().max().z() <= floor_z + kGeomTol) continue;
      for (int f = 0; f < 6; ++f) {
        // Step 1 starts at the current position (the region `before` is that point).
        const bool from =
            i == 1 ? face_holds(current.position, box, f, kFlownTol) : face_usable(before, box, f);
        const bool usable = face_usable(here, box, f) && (!segments_ || from);
        if (usable || !remove_faces) bs.faces.push_back(f);
      }
      if (optimised && bs.faces.empty()) {
        trivially_infeasible_ = true;
        continue;
      }
      if (only != nullptr && bs.faces.size() > 1 && !only->contains(static_cast<int>(o), i)) {
        deferred_.push_back(bs);
        continue;
      }
      used[o] = true;
      if (bs.faces.size() == 1) {
        // One usable face: a bound (a row without a binary for a turned box's side), the
        // previous sample, if a variable, too.
        const int f = bs.faces.front();
        for (int step = segments_ ? i - 1 : i; step <= i; ++step) {
          if (step == 0) continue;
          if (face_on_world_axis(box, f)) {
            const int j = f / 2;
            Quantity& q = quantities_[static_cast<std::size_t>(p(step, j))];
            if (f % 2 == 0) {
              q.upper = std::min(q.upper, box.local().min()[j]);
            } else {
              q.lower = std::max(q.lower, box.local().max()[j]);
            }
          } else {
            add_face_row("o_" + tag + "_" + std::to_string(f) + (step < i ? "p" : ""), box, f, step,
                         -1, 0.0);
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
        for (int step = segments_ ? i - 1 : i; step <= i; ++step) {
          const auto& region = reach[static_cast<std::size_t>(step)];
          const std::string row = "o_" + tag + "_" + std::to_string(f) + (step < i ? "p" : "");
          double big_m = kBaselineBigM;
          const double over = overshoot(region, box, f);
          if (optimised && over <= 0.0) continue;  // every reachable point satisfies the face
          if (tight_m) big_m = over + kBigMSlack;
          if (step == 0 && optimised && face_holds(current.position, box, f, kFlownTol)) continue;
          add_face_row(row, box, f, step, b, big_m);
        }
      }
      model_.add_row("n_" + tag, sum_cols, std::vector<double>(sum_cols.size(), 1.0),
                     MilpModel::Sense::kLe, static_cast<double>(sum_cols.size()) - 1.0);
      box_steps_.push_back(bs);
    }
  }
  obstacles_used_ = static_cast<int>(std::count(used.begin(), used.end(), true));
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

void HorizonProblem::add_terminal_tie(const Scene& scene,
                                      const std::vector<Eigen::AlignedBox3d>& reach,
                                      const PairSet* only, bool remove_faces, bool tight_m) {
  const TerminalTarget& t = *target_;
  const int n = horizon_;
  const std::size_t nodes = t.nodes.size();
  if (nodes == 0 || t.costs.size() != nodes || t.normals.empty()) {
    throw Error("horizon problem: the terminal target needs nodes, their costs and normals");
  }
  const CostWeights& w = scene.planner.weights;
  // Every position's estimate includes the node's cost-to-go: n - 1 stages and the terminal.
  const double node_weight = w.a * (n - 1) + w.c;
  for (std::size_t q = 0; q < nodes; ++q) {
    node_columns_.push_back(model_.add_binary("l_" + std::to_string(q), node_weight * t.costs[q]));
  }
  model_.add_row("l_sum", node_columns_, std::vector<double>(nodes, 1.0), MilpModel::Sense::kEq,
                 1.0);
  // d_i >= normal . (p_i - sum_q l_q node_q) for every normal: d_i >= metric(p_i - node).
  for (int i = 1; i <= n; ++i) {
    const int d =
        model_.add_column("d_" + std::to_string(i), 0.0, MilpModel::kInf, i < n ? w.a : w.c);
    for (std::size_t f = 0; f < t.normals.size(); ++f) {
      const Eigen::Vector3d& nf = t.normals[f];
      std::vector<std::pair<int, double>> qs, cols;
      for (int j = 0; j < 3; ++j) {
        if (std::abs(nf[j]) > 1e-15) qs.emplace_back(p_q_[3 * (i - 1) + j], nf[j]);
      }
      for (std::size_t q = 0; q < nodes; ++q) {
        const double c = nf.dot(t.nodes[q]);
        if (c != 0.0) cols.emplace_back(node_columns_[q], -c);
      }
      cols.emplace_back(d, -1.0);
      add_row("d_" + std::to_string(i) + "_" + std::to_string(f), qs, cols, MilpModel::Sense::kLe,
              0.0);
    }
  }
  // Visibility: p_N and the chosen node outside one face of every box.
  const Eigen::AlignedBox3d& here = reach[static_cast<std::size_t>(n)];
  for (std::size_t o = 0; o < boxes_.size(); ++o) {
    const TurnedBox& box = boxes_[o];
    // Skip a box every node clears by a face that every reachable p_N holds. Sight is by a face
    // only (not by step_clear()'s world axes): the next problem's p_N region is not inside this
    // one's, and the shifted plan's end must see its node there too.
    bool matters = false;
    for (std::size_t q = 0; q < nodes && !matters; ++q) {
      bool clear = false;
      for (int f = 0; f < 6 && !clear; ++f) {
        clear = overshoot(here, box, f) <= 0.0 && face_holds(t.nodes[q], box, f, kGeomTol);
      }
      matters = !clear;
    }
    if (!matters) continue;
    BoxStep bs;
    bs.box = static_cast<int>(o);
    bs.step = n + 1;
    for (int f = 0; f < 6; ++f) {
      if (face_usable(here, box, f) || !remove_faces) bs.faces.push_back(f);
    }
    if (bs.faces.empty()) {
      trivially_infeasible_ = true;
      continue;
    }
    if (only != nullptr && !only->contains(bs.box, n + 1)) {
      deferred_visibility_.push_back(bs);
      continue;
    }
    auto bad_nodes = [&](int f) {
      std::vector<int> out;
      for (std::size_t q = 0; q < nodes; ++q) {
        if (!face_holds(t.nodes[q], box, f, kGeomTol)) out.push_back(static_cast<int>(q));
      }
      return out;
    };
    if (bs.faces.size() == 1) {
      const int f = bs.faces.front();
      if (face_on_world_axis(box, f)) {
        const int j = f / 2;
        Quantity& pq = quantities_[static_cast<std::size_t>(p_q_[3 * (n - 1) + j])];
        if (f % 2 == 0) {
          pq.upper = std::min(pq.upper, box.local().min()[j]);
        } else {
          pq.lower = std::max(pq.lower, box.local().max()[j]);
        }
      } else {
        add_face_row("c_" + std::to_string(o) + "_" + std::to_string(f), box, f, n, -1, 0.0);
      }
      for (int q : bad_nodes(f))
        model_.column(node_columns_[static_cast<std::size_t>(q)]).upper = 0.0;
      visibility_.push_back(bs);
      continue;
    }
    const std::string tag = std::to_string(o);
    std::vector<int> sum_cols;
    for (int f : bs.faces) {
      const int b = model_.add_binary("c_" + tag + "_" + std::to_string(f));
      bs.binaries.push_back(b);
      sum_cols.push_back(b);
      const double over = overshoot(here, box, f);
      if (over > 0.0) {
        const double big_m = tight_m ? over + kBigMSlack : kBaselineBigM;
        add_face_row("c_" + tag + "_" + std::to_string(f), box, f, n, b, big_m);
      }
      const std::vector<int> bad = bad_nodes(f);
      if (!bad.empty()) {
        std::vector<int> cols;
        std::vector<double> coefs;
        for (int q : bad) {
          cols.push_back(node_columns_[static_cast<std::size_t>(q)]);
          coefs.push_back(1.0);
        }
        cols.push_back(b);
        coefs.push_back(-1.0);
        model_.add_row("cn_" + tag + "_" + std::to_string(f), std::move(cols), std::move(coefs),
                       MilpModel::Sense::kLe, 0.0);
      }
    }
    model_.add_row("cs_" + tag, sum_cols, std::vector<double>(sum_cols.size(), 1.0),
                   MilpModel::Sense::kLe, static_cast<double>(sum_cols.size()) - 1.0);
    visibility_.push_back(bs);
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

double HorizonProblem::value(int quantity, const std::vector<double>& values) const {
  const Quantity& q = quantities_[static_cast<std::size_t>(quantity)];
  double x = q.offset + values[static_cast<std::size_t>(q.plus)];
  if (q.minus >= 0) x -= values[static_cast<std::size_t>(q.minus)];
  return x;
}

std::vector<std::pair<int, int>> HorizonProblem::violated(const HorizonPlan& plan) const {
  constexpr double kTol = 1e-6;
  std::vector<std::pair<int, int>> out;
  for (const BoxStep& bs : deferred_) {
    const auto& box = boxes_[static_cast<std::size_t>(bs.box)];
    const Eigen::Vector3d& here = plan.states[static_cast<std::size_t>(bs.step)].position;
    const Eigen::Vector3d& before = plan.states[static_cast<std::size_t>(bs.step) - 1].position;
    // By a face, not by step_clear()'s world axes: a deferred pair's region meets the box, and
    // the next problem (the shifted plan) may hold the pair, which only a face can satisfy.
    // Step 1 starts at the current position, held to kFlownTol as in add_avoidance.
    const double before_tol = bs.step == 1 ? kFlownTol : kTol;
    const bool clear = std::any_of(bs.faces.begin(), bs.faces.end(), [&](int f) {
      return face_holds(here, box, f, kTol) &&
             (!segments_ || face_holds(before, box, f, before_tol));
    });
    if (!clear) out.emplace_back(bs.box, bs.step);
  }
  if (target_ != nullptr && plan.terminal_node >= 0) {
    const Eigen::Vector3d& end = plan.states.back().position;
    const Eigen::Vector3d& node = target_->nodes[static_cast<std::size_t>(plan.terminal_node)];
    for (const BoxStep& bs : deferred_visibility_) {
      const auto& box = boxes_[static_cast<std::size_t>(bs.box)];
      const bool clear = std::any_of(bs.faces.begin(), bs.faces.end(), [&](int f) {
        return face_holds(end, box, f, kTol) && face_holds(node, box, f, kTol);
      });
      if (!clear) out.emplace_back(bs.box, bs.step);
    }
  }
  return out;
}

std::optional<std::pair<int, int>> HorizonProblem::first_crossing(const HorizonPlan& plan) const {
  constexpr double kTol = kFlownTol;
  for (int i = 1; i < static_cast<int>(plan.states.size()); ++i) {
    const Eigen::Vector3d& here = plan.states[static_cast<std::size_t>(i)].position;
    const Eigen::Vector3d& before = plan.states[static_cast<std::size_t>(i) - 1].position;
    for (std::size_t o = 0; o < boxes_.size(); ++o) {
      if (!step_clear(segments_ ? before : here, here, boxes_[o], kTol)) {
        return std::make_pair(static_cast<int>(o), i);
      }
    }
  }
  return std::nullopt;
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
      s.position[j] = value(p_q_[3 * (i - 1) + j], values);
      s.velocity[j] = value(v_q_[3 * (i - 1) + j], values);
    }
    out.states.push_back(s);
  }
  for (int i = 0; i < horizon_; ++i) {
    Eigen::Vector3d a;
    for (int j = 0; j < 3; ++j) a[j] = value(u_q_[3 * i + j], values);
    out.inputs.push_back(a);
  }
  double best = 0.5;
  for (std::size_t q = 0; q < node_columns_.size(); ++q) {
    const double l = values[static_cast<std::size_t>(node_columns_[q])];
    if (l > best) {
      best = l;
      out.terminal_node = static_cast<int>(q);
    }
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
    // For `segments`: both ends of the step.
    const Eigen::Vector3d& p = guess[static_cast<std::size_t>(bs.step)];
    const std::size_t chosen = roomiest_face(
        bs.faces, box, p, segments_ ? guess[static_cast<std::size_t>(bs.step) - 1] : p);
    if (chosen == bs.faces.size()) return {};  // the guess crosses a box: no start
    for (std::size_t q = 0; q < bs.binaries.size(); ++q) {
      start.emplace_back(cols[static_cast<std::size_t>(bs.binaries[q])].name,
                         q == chosen ? 0.0 : 1.0);
    }
  }
  if (target_ == nullptr || node_columns_.empty()) return start;
  // The node: the target's start node if the guess's end sees it by the model's visibility
  // boxes, else the first candidate that it sees; none: no start.
  const Eigen::Vector3d& end = guess.back();
  auto faces_seen = [&](const Eigen::Vector3d& q, std::vector<std::size_t>* chosen) {
    for (const BoxStep& bs : visibility_) {
      if (bs.binaries.empty()) continue;
      const auto& box = boxes_[static_cast<std::size_t>(bs.box)];
      const std::size_t face = roomiest_face(bs.faces, box, end, q);
      if (face == bs.faces.size()) return false;
      if (chosen != nullptr) chosen->push_back(face);
    }
    return true;
  };
  const int count = static_cast<int>(node_columns_.size());
  int node = -1;
  for (int pass = -1; pass < count && node < 0; ++pass) {
    const int candidate = pass < 0 ? target_->start_node : pass;
    if (candidate < 0 || candidate >= count) continue;
    if (faces_seen(target_->nodes[static_cast<std::size_t>(candidate)], nullptr)) node = candidate;
  }
  if (node < 0) return {};  // the guess's end sees no node
  std::vector<std::size_t> chosen;
  faces_seen(target_->nodes[static_cast<std::size_t>(node)], &chosen);
  for (int i = 0; i < count; ++i) {
    start.emplace_back(
        cols[static_cast<std::size_t>(node_columns_[static_cast<std::size_t>(i)])].name,
        i == node ? 1.0 : 0.0);
  }
  std::size_t next = 0;
  for (const BoxStep& bs : visibility_) {
    if (bs.binaries.empty()) continue;
    for (std::size_t k = 0; k < bs.binaries.size(); ++k) {
      start.emplace_back(cols[static_cast<std::size_t>(bs.binaries[k])].name,
                         k == chosen[next] ? 0.0 : 1.0);
    }
    ++next;
  }
  return start;
}

}  // namespace uavrhc
