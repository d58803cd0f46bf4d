#include "planner/internal/terminal_target.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "planner/internal/horizon_problem.h"

namespace uavrhc {

namespace {
constexpr int kVisibilityChecks = 4000;  // candidates tested for sight, at most, per solve
constexpr double kFloorTol = 1e-6;
}  // namespace

double ground_floor(const std::vector<TurnedBox>& boxes, const Scene& scene,
                    const std::vector<Eigen::AlignedBox3d>& reach,
                    const std::vector<Eigen::Vector3d>& guess, const State& current) {
  // The cap: the floor must hold for the current position, every guessed position (the
  // shifted previous plan stays feasible: recursive feasibility), the goal, and the highest
  // reachable altitude of every step (some plan stays above it whatever the vertical speed).
  double cap = std::min(current.position.z(), scene.mission.goal.position.z());
  for (const Eigen::Vector3d& p : guess) cap = std::min(cap, p.z());
  Eigen::AlignedBox3d region = reach.front();
  for (const auto& r : reach) {
    cap = std::min(cap, r.max().z());
    region.extend(r);
  }
  double floor = -std::numeric_limits<double>::infinity();
  for (const auto& b : boxes) {
    // Stands on the map's floor (terrain cells, low buildings), lies wholly below the cap,
    // and is within reach: above its top every step clears it by its top face.
    const Eigen::AlignedBox3d& local = b.local();
    if (local.min().z() > scene.world.map.min().z() + kFloorTol || local.max().z() > cap) continue;
    if (!b.meets(region)) continue;
    floor = std::max(floor, local.max().z());
  }
  return floor;
}

TerminalTarget terminal_target(const CostToGo& graph, const Scene& scene, const State& current,
                               int horizon, const std::vector<Eigen::Vector3d>& guess,
                               const std::optional<CostToGo::Node>& previous) {
  TerminalTarget t;
  t.normals = graph.metric_normals();
  const double dt = scene.planner.dt;
  const auto reach = reachable_boxes(current, horizon, scene.mission.vehicle, dt, scene.world.map);
  Eigen::AlignedBox3d region = reach.back();
  const double margin = scene.mission.vehicle.v_max * dt;
  region.min().array() -= margin;
  region.max().array() += margin;
  const Eigen::Vector3d from = guess.empty() ? current.position : guess.back();
  auto add = [&](const Eigen::Vector3d& q, double cost) {
    for (const auto& p : t.nodes) {
      if ((p - q).lpNorm<Eigen::Infinity>() < 1e-9) return -1;
    }
    t.nodes.push_back(q);
    t.costs.push_back(cost);
    return static_cast<int>(t.nodes.size()) - 1;
  };
  if (previous) t.start_node = add(previous->position, previous->cost);
  const CostToGo::Node& goal = graph.waypoint(graph.goal_waypoint());
  if (reach.back().contains(goal.position)) add(goal.position, goal.cost);
  std::vector<CostToGo::Node> pool;
  for (int w : graph.waypoints_in(region)) pool.push_back(graph.waypoint(w));
  for (double z : {from.z(), current.position.z()}) {
    for (const CostToGo::Node& node : graph.edge_nodes(region, z)) pool.push_back(node);
  }
  for (const Eigen::Vector3d& p : {from, current.position}) {
    for (const CostToGo::Node& node : graph.top_edge_nodes(region, p)) pool.push_back(node);
    for (const CostToGo::Node& node : graph.path_nodes_in_sight(p, region)) pool.push_back(node);
  }
  // Nodes below the ground floor are kept only as the previous plan's node or the goal (the
  // floor is below both): p_N above the floor rarely sees them, and each costs binaries.
  t.floor_z = ground_floor(graph.boxes(), scene, reach, guess, current);
  std::vector<std::pair<double, int>> scored;
  for (std::size_t w = 0; w < pool.size(); ++w) {
    if (pool[w].position.z() < t.floor_z - kFloorTol) continue;
    scored.emplace_back(graph.metric(from - pool[w].position) + pool[w].cost, static_cast<int>(w));
  }
  std::sort(scored.begin(), scored.end());
  int offered = 0, checks = 0;
  for (const auto& [score, w] : scored) {
    if (offered >= scene.planner.cost_to_go.candidates || checks >= kVisibilityChecks) break;
    const CostToGo::Node& node = pool[static_cast<std::size_t>(w)];
    ++checks;
    if (!graph.sees(from, node.position) && !graph.sees(current.position, node.position)) continue;
    const int index = add(node.position, node.cost);
    if (index < 0) continue;
    if (t.start_node < 0 && graph.sees(from, node.position)) t.start_node = index;
    ++offered;
  }
  if (t.nodes.empty()) add(goal.position, goal.cost);
  if (guess.empty()) t.start_node = -1;
  return t;
}

int steps_at_limits(double length, const Vehicle& vehicle, double dt) {
  const double v = vehicle.v_max, a = vehicle.a_max;
  const double t = length >= v * v / a ? length / v + v / a : 2.0 * std::sqrt(length / a);
  return static_cast<int>(std::ceil(t / dt - 1e-9));
}

std::vector<Eigen::Vector3d> path_guess(const CostToGo& graph, const Eigen::Vector3d& p,
                                        const Vehicle& vehicle, double dt, int horizon,
                                        double speed_factor) {
  const std::vector<Eigen::Vector3d> path = graph.shortcut(graph.path_from(p));
  if (path.empty()) return {};
  // Lengths in the norm of the vehicle's limits (the inf-norm for per-axis limits: a diagonal
  // is flown as fast as an axis), not in the cost-to-go's metric.
  auto flown = [&vehicle](const Eigen::Vector3d& d) {
    return vehicle.limit_norm == LimitNorm::kInf ? d.lpNorm<Eigen::Infinity>() : d.norm();
  };
  std::vector<double> along{0.0};
  for (std::size_t i = 1; i < path.size(); ++i) {
    along.push_back(along.back() + flown(path[i] - path[i - 1]));
  }
  // Rest to rest in T = horizon dt at v and a: v (T - v / a) when T reaches cruise, else
  // a (T / 2)^2; the stretch flown is that long at most.
  const double v = speed_factor * vehicle.v_max, a = speed_factor * vehicle.a_max;
  const double t_total = horizon * dt;
  const double length = std::min(
      along.back(), t_total >= 2.0 * v / a ? v * (t_total - v / a) : a * 0.25 * t_total * t_total);
  const double t_acc = std::min(v / a, std::sqrt(length / a));
  const double v_top = a * t_acc, d_acc = 0.5 * a * t_acc * t_acc;
  const double t_cruise = v_top > 0.0 ? std::max(0.0, (length - 2.0 * d_acc) / v_top) : 0.0;
  auto distance_at = [&](double t) {
    if (t <= t_acc) return 0.5 * a * t * t;
    if (t <= t_acc + t_cruise) return d_acc + v_top * (t - t_acc);
    const double tb = std::min(t - t_acc - t_cruise, t_acc);
    return std::min(length, d_acc + v_top * t_cruise + v_top * tb - 0.5 * a * tb * tb);
  };
  auto at = [&](double s) {
    std::size_t seg = 1;
    while (seg + 1 < path.size() && along[seg] < s) ++seg;
    if (path.size() == 1) return path.front();
    const double span = along[seg] - along[seg - 1];
    const double f = span > 0.0 ? std::clamp((s - along[seg - 1]) / span, 0.0, 1.0) : 1.0;
    return Eigen::Vector3d(path[seg - 1] + f * (path[seg] - path[seg - 1]));
  };
  // A step whose chord would cut a corner of the path (its two samples on either side of a
  // vertex, not outside one face of every box) ends at the vertex instead, and the rest of
  // the flight is that much later: the segment rule holds for every step of the guess.
  std::vector<Eigen::Vector3d> out{path.front()};
  double previous = 0.0, delay = 0.0;
  for (int i = 1; i <= horizon; ++i) {
    double s = std::max(previous, distance_at(i * dt) - delay);
    Eigen::Vector3d q = at(s);
    if (!graph.sees(out.back(), q)) {
      for (std::size_t w = 1; w < path.size(); ++w) {
        if (along[w] > previous + 1e-9) {
          delay += s - std::min(s, along[w]);
          s = std::min(s, along[w]);
          q = at(s);
          break;
        }
      }
    }
    out.push_back(q);
    previous = s;
  }
  return out;
}

}  // namespace uavrhc
