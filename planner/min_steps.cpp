#include "planner/min_steps.h"

#include <cmath>
#include <memory>
#include <string>

#include "planner/internal/limit_polytope.h"
#include "planner/milp_model.h"
#include "world/error.h"
#include "world/kinematics.h"

namespace uavrhc {

namespace {

// Is there an input sequence of exactly m steps from `from` to `to`?
bool feasible_in(int m, const State& from, const State& to, const Vehicle& veh, double dt,
                 const Eigen::AlignedBox3d& map, MilpSolver& solver) {
  MilpModel model;
  std::vector<int> p(3 * static_cast<std::size_t>(m) + 3), v(p.size()), u(3 * m);
  for (int j = 0; j < 3; ++j) {
    p[j] = -1;
    v[j] = -1;
  }
  for (int i = 1; i <= m; ++i) {
    for (int j = 0; j < 3; ++j) {
      const bool last = i == m;
      const double plo = last ? to.position[j] : map.min()[j];
      const double phi = last ? to.position[j] : map.max()[j];
      const double vlo = last ? to.velocity[j] : -veh.v_max;
      const double vhi = last ? to.velocity[j] : veh.v_max;
      p[3 * i + j] = model.add_column("p" + std::to_string(3 * i + j), plo, phi);
      v[3 * i + j] = model.add_column("v" + std::to_string(3 * i + j), vlo, vhi);
    }
  }
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < 3; ++j) {
      u[3 * i + j] = model.add_column("u" + std::to_string(3 * i + j), -veh.a_max, veh.a_max);
    }
  }
  const double h2 = 0.5 * dt * dt;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int pn = p[3 * (i + 1) + j], vn = v[3 * (i + 1) + j], ui = u[3 * i + j];
      if (i == 0) {
        model.add_row("dp", {pn, ui}, {1.0, -h2}, MilpModel::Sense::kEq,
                      from.position[j] + dt * from.velocity[j]);
        model.add_row("dv", {vn, ui}, {1.0, -dt}, MilpModel::Sense::kEq, from.velocity[j]);
      } else {
        model.add_row("dp", {pn, p[3 * i + j], v[3 * i + j], ui}, {1.0, -1.0, -dt, -h2},
                      MilpModel::Sense::kEq, 0.0);
        model.add_row("dv", {vn, v[3 * i + j], ui}, {1.0, -1.0, -dt}, MilpModel::Sense::kEq, 0.0);
      }
    }
  }
  if (veh.limit_norm == LimitNorm::kPoly) {
    const LimitPolytope& poly = limit_polytope(veh.poly_facets);
    for (const Eigen::Vector3d& d : poly.normals) {
      for (int i = 0; i < m; ++i) {
        model.add_row("lv", {v[3 * (i + 1)], v[3 * (i + 1) + 1], v[3 * (i + 1) + 2]},
                      {d[0], d[1], d[2]}, MilpModel::Sense::kLe, poly.scale * veh.v_max);
        model.add_row("la", {u[3 * i], u[3 * i + 1], u[3 * i + 2]}, {d[0], d[1], d[2]},
                      MilpModel::Sense::kLe, poly.scale * veh.a_max);
      }
    }
  }
  SolveOptions options;
  options.time_limit_s = 60.0;
  options.hints.presolve = false;  // as the planner's LPs: measured faster on these models
  const MilpSolution s = solver.solve(model, options);
  // A failed solver is not "no trajectory": it must not read as bad input (exit 2).
  if (s.status == SolveStatus::kError) throw SolverFailure("minimum_steps: " + s.message);
  return s.status == SolveStatus::kOptimal;
}

}  // namespace

int minimum_steps_between(const State& from, const State& to, const Vehicle& vehicle, double dt,
                          const Eigen::AlignedBox3d& map, MilpSolver& solver, int max_steps) {
  const double dp = (to.position - from.position).lpNorm<Eigen::Infinity>();
  const double dv = (to.velocity - from.velocity).lpNorm<Eigen::Infinity>();
  if (dp == 0.0 && dv == 0.0) return 0;
  // Every step moves at most v_max * dt per axis.
  const double by_speed = std::ceil(dp / (vehicle.v_max * dt) - 1e-9);
  const int cap = max_steps > 0 ? max_steps : 1000000;
  if (!(by_speed <= cap)) {
    throw Error("minimum_steps: at v_max the goal is more than max_steps = " + std::to_string(cap) +
                " steps away");
  }
  const int lower = std::max(1, static_cast<int>(by_speed));
  // The kinematic bound (acceleration too) is cheap: start the LP scan there.
  const int bound = steps_lower_bound(from, to, vehicle, dt, cap);
  if (bound > cap) {
    throw Error("minimum_steps: under the vehicle's limits the goal state needs more than " +
                std::to_string(cap) + " steps (planner.max_steps)");
  }
  const int first = std::max(lower, bound - 1);
  const int last = max_steps > 0 ? max_steps : lower + 1000;
  for (int m = first; m <= last; ++m) {
    if (feasible_in(m, from, to, vehicle, dt, map, solver)) return m;
  }
  throw Error("minimum_steps: no obstacle-free trajectory reaches the goal state within " +
              std::to_string(last) +
              " steps; check goal.velocity against vehicle.v_max and the map bounds");
}

int minimum_steps_between(const State& from, const State& to, const Vehicle& vehicle, double dt,
                          const Eigen::AlignedBox3d& map, int max_steps) {
  const std::unique_ptr<MilpSolver> solver = make_cbc_solver();
  return minimum_steps_between(from, to, vehicle, dt, map, *solver, max_steps);
}

int minimum_steps(const Scene& scene, MilpSolver& solver) {
  return minimum_steps_between(scene.mission.start, scene.mission.goal, scene.mission.vehicle,
                               scene.planner.dt, scene.world.map, solver, scene.planner.max_steps);
}

int minimum_steps(const Scene& scene) {
  const std::unique_ptr<MilpSolver> solver = make_cbc_solver();
  return minimum_steps(scene, *solver);
}

}  // namespace uavrhc
