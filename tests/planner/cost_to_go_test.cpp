// The cost-to-go terminal cost and the rest condition (issue 10), against hand-computed detours
// and with the real solver.
#include "planner/internal/cost_to_go.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <optional>
#include <random>
#include <vector>

#include "planner/city_generator.h"
#include "planner/internal/horizon_problem.h"
#include "planner/internal/receding_horizon.h"
#include "planner/internal/terminal_target.h"
#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "test_solver.h"
#include "test_support.h"
#include "world/obstacle_boxes.h"

using namespace uavrhc;
using uavrhc::test::boxes;
using uavrhc::test::check_invariants;
using uavrhc::test::open_scene;
using Metric = CostToGoSettings::Metric;

namespace {

const std::filesystem::path kScenes = UAVRHC_SCENES_DIR;

Scene scene_with(const Eigen::Vector3d& goal, Metric metric) {
  Scene s = open_scene({0, 0, 0}, {100, 100, 10}, {80, 40, 5}, goal);
  s.planner.cost_to_go.metric = metric;
  return s;
}

StrategySpec fixed_horizon(int n) { return {"fixed", n}; }

double polyline_length(const CostToGo& g, const std::vector<Eigen::Vector3d>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += g.metric(path[i] - path[i - 1]);
  return length;
}

std::vector<TurnedBox> turned(const std::vector<Eigen::AlignedBox3d>& list) {
  return {list.begin(), list.end()};
}

// Every segment of the path is clear of every box (sampled densely, independently of sees()).
// (Sampled in each box's own frame: the box less 1e-6 m on every side holds no sample.)
void check_clear(const std::vector<Eigen::Vector3d>& path, const std::vector<TurnedBox>& list) {
  int samples = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    for (int q = 0; q <= 20; ++q) {
      const Eigen::Vector3d p = path[i - 1] + (q / 20.0) * (path[i] - path[i - 1]);
      for (const auto& b : list) CHECK_FALSE(b.interior_contains(p, 1e-6));
      ++samples;
    }
  }
  CHECK(samples > 20);
}

}  // namespace

TEST_CASE("cost-to-go around a wall equals the hand-computed detour", "[planner][cost_to_go]") {
  // A full-height wall x in [40, 60], y in [0, 80]; from (80, 40) to (20, 40) the path goes
  // round its end at y = 80.
  const std::vector<Eigen::AlignedBox3d> wall{
      {Eigen::Vector3d(40, 0, -1), Eigen::Vector3d(60, 80, 11)}};
  const Eigen::Vector3d goal(20, 40, 5), from(80, 40, 5);
  // 1-norm: 60 across plus 40 up to y = 80 and 40 back.
  const Scene l1 = scene_with(goal, Metric::kL1);
  const CostToGo g1(l1, turned(wall));
  REQUIRE(g1.cost_from(from));
  CHECK(*g1.cost_from(from) == Approx(140.0).margin(1e-4));
  // inf-norm (per-axis limits): (80, 40) -> (60, 80): 40; -> (40, 80): 20; -> (20, 40): 40.
  const Scene linf = scene_with(goal, Metric::kLimits);
  const CostToGo ginf(linf, turned(wall));
  REQUIRE(ginf.cost_from(from));
  CHECK(*ginf.cost_from(from) == Approx(100.0).margin(1e-4));
  // inf + 0.5 l1: the same corners, (-20, 40): 40 + 30; (-20, 0): 20 + 10; (-20, -40): 40 + 30.
  const Scene mixed = scene_with(goal, Metric::kInfL1);
  const CostToGo gmix(mixed, turned(wall));
  REQUIRE(gmix.cost_from(from));
  CHECK(*gmix.cost_from(from) == Approx(170.0).margin(1e-3));
  // In sight of the goal the cost is the straight distance.
  CHECK(*g1.cost_from({20, 90, 5}) == Approx(50.0 + 0.0).margin(1e-4));
  CHECK(*ginf.cost_from({30, 60, 7}) == Approx(20.0).margin(1e-4));
  CHECK(*gmix.cost_from({30, 60, 7}) == Approx(20.0 + 0.5 * 32.0).margin(1e-4));
  // The MILP's facets (max over the normals of n . d) give each metric exactly.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-50.0, 50.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d d(coordinate(rng), coordinate(rng), coordinate(rng));
    const double closed[3] = {d.lpNorm<1>(), d.lpNorm<Eigen::Infinity>(),
                              d.lpNorm<Eigen::Infinity>() + 0.5 * d.lpNorm<1>()};
    const CostToGo* graphs[3] = {&g1, &ginf, &gmix};
    for (int m = 0; m < 3; ++m) {
      double facets = -1e300;
      for (const Eigen::Vector3d& n : graphs[m]->metric_normals())
        facets = std::max(facets, n.dot(d));
      CHECK(facets == Approx(closed[m]).margin(1e-9));
      CHECK(graphs[m]->metric(d) == Approx(closed[m]).margin(1e-9));
    }
  }
  // The path is clear and as long as the cost.
  for (const CostToGo* g : {&g1, &ginf, &gmix}) {
    const auto path = g->path_from(from);
    REQUIRE(path.size() > 2);
    CHECK(path.front() == from);
    CHECK(path.back() == goal);
    CHECK(polyline_length(*g, path) == Approx(*g->cost_from(from)).margin(1e-3));
    check_clear(path, turned(wall));
  }
}

TEST_CASE("cost-to-go through a gap equals the hand-computed detour", "[planner][cost_to_go]") {
  // A wall across the map (y in [40, 60]) with a gap x in [80, 90]; from (20, 20) to (20, 80).
  const std::vector<Eigen::AlignedBox3d> wall{
      {Eigen::Vector3d(-1, 40, -1), Eigen::Vector3d(80, 60, 11)},
      {Eigen::Vector3d(90, 40, -1), Eigen::Vector3d(101, 60, 11)}};
  const Eigen::Vector3d goal(20, 80, 5), from(20, 20, 5);
  Scene l1 = scene_with(goal, Metric::kL1);
  l1.mission.start.position = from;
  const CostToGo g1(l1, turned(wall));
  // 1-norm: 60 out to x = 80, 60 back, 60 north.
  CHECK(*g1.cost_from(from) == Approx(180.0).margin(1e-4));
  Scene linf = scene_with(goal, Metric::kLimits);
  linf.mission.start.position = from;
  const CostToGo ginf(linf, turned(wall));
  // inf-norm: 60 to (80, 40), 20 through the gap, 60 to the goal.
  CHECK(*ginf.cost_from(from) == Approx(140.0).margin(1e-4));
  // Closing the gap leaves no path.
  std::vector<Eigen::AlignedBox3d> closed = wall;
  closed.push_back({Eigen::Vector3d(79, 39, -1), Eigen::Vector3d(91, 61, 11)});
  const CostToGo none(l1, turned(closed));
  CHECK_FALSE(none.cost_from(from));
  CHECK(none.path_from(from).empty());
}

TEST_CASE("a U-shaped trap: goal is trapped at N = 5, cost_to_go reaches",
          "[planner][cost_to_go]") {
  // The vehicle starts inside a U open to the south; the goal lies north of its closed end.
  Scene s = open_scene({0, 0, 0}, {120, 120, 10}, {60, 45, 5}, {60, 100, 5});
  s.planner.max_steps = 80;
  const ObstacleSet u = boxes({{Eigen::Vector3d(30, 60, -1), Eigen::Vector3d(90, 70, 11)},
                               {Eigen::Vector3d(30, 20, -1), Eigen::Vector3d(40, 70, 11)},
                               {Eigen::Vector3d(80, 20, -1), Eigen::Vector3d(90, 70, 11)}});
  const StrategySpec fixed5 = fixed_horizon(5);
  const RunResult goal = run_strategy(fixed5, s, u);
  CHECK_FALSE(goal.reached);
  check_invariants(s, u, goal);
  s.planner.terminal_cost = TerminalCost::kCostToGo;
  const RunResult ctg = run_strategy(fixed5, s, u);
  CHECK(ctg.reached);
  CHECK(ctg.graph_built);
  check_invariants(s, u, ctg);
  // Out of the U (25 m south to y = 20), round a wall, up to the goal: at least the 1-norm
  // detour 25 + 25 + 80 = 130 m at 10 m/s.
  REQUIRE(ctg.arrival_step);
  CHECK(*ctg.arrival_step >= 13);
  CHECK(ctg.reason.find("infeasible") == std::string::npos);
}

TEST_CASE("a roof in the ceiling's last metre: inf_l1 flies over it on the graph's own path",
          "[planner][cost_to_go]") {
  // A block across the whole map whose (inflated) top, 15.025 m, is above the 5 m sub-lattice's
  // 15 m level and 0.975 m under the 16 m ceiling: no waypoint lies over the roof, and with
  // inf_l1 a detour by the far edge's nodes costs more than standing at the near edge, where
  // Den Haag's street flight stalled. The nodes of the lattice path in sight
  // (path_nodes_in_sight) are candidates: the vehicle climbs into the slot and crosses.
  Scene s = open_scene({0, 0, 0}, {120, 120, 16}, {10, 10, 8}, {110, 110, 8});
  s.planner.terminal_cost = TerminalCost::kCostToGo;
  s.planner.cost_to_go.metric = Metric::kInfL1;
  s.planner.max_steps = 80;
  const ObstacleSet roof =
      boxes({{Eigen::Vector3d(33.875, -1, -1), Eigen::Vector3d(86.125, 121, 15.025)}});
  const CostToGo graph(s, {roof.boxes[0].inflated});
  const Eigen::Vector3d edge(33.8, 33.8, 15.5);  // at the near edge, in the slot
  const auto ahead =
      graph.path_nodes_in_sight(edge, Eigen::AlignedBox3d(edge.array() - 40, edge.array() + 40));
  REQUIRE_FALSE(ahead.empty());
  REQUIRE(graph.cost_from(edge));
  for (const auto& node : ahead) {
    CHECK(node.cost < *graph.cost_from(edge) - 1.0);  // ahead on the path
    CHECK(node.position.z() > 15.025);                // over the roof
    CHECK(graph.sees(edge, node.position));
  }
  for (int n : {5, 8}) {
    CAPTURE(n);
    const RunResult r = run_strategy(fixed_horizon(n), s, roof);
    CHECK(r.reached);
    check_invariants(s, roof, r);
    // 100 m on each horizontal axis at 10 m/s, from rest to rest: at least 11 steps.
    REQUIRE(r.arrival_step);
    CHECK(*r.arrival_step >= 11);
    CHECK(*r.arrival_step <= 16);
  }
}

TEST_CASE("a MIP start from rest along the graph's path rounds the corner and completes",
          "[planner][cost_to_go][start]") {
  // At rest east of a wall (x in [40, 60], y < 80, through the map's south edge) that hides
  // the goal: the path goes north round the wall's end. Over N = 8 steps at 80 % of the limits (8
  // m/s, 4 m/s^2) a flight from rest to rest covers 48 m, past the corner 37 m away, and the
  // samples at 32 and 40 m lie on either side of it: the guess must round it, not cut it.
  Scene s = open_scene({0, 0, 0}, {100, 100, 10}, {80, 43, 5}, {20, 40, 5});
  s.planner.terminal_cost = TerminalCost::kCostToGo;
  const ObstacleSet wall = boxes({{Eigen::Vector3d(40, -1, -1), Eigen::Vector3d(60, 80, 11)}});
  const CostToGo graph(s, avoidance_boxes(s, wall, PlannerLevers{}));
  const Vehicle& v = s.mission.vehicle;
  const int n = 8;
  const State rest = s.mission.start;
  const auto guess = path_guess(graph, rest.position, v, s.planner.dt, n);
  REQUIRE(guess.size() == static_cast<std::size_t>(n) + 1);
  CHECK(guess.front() == rest.position);
  // Every step's chord is clear of the inflated wall (sampled, apart from sees()), and no step
  // is faster than 80 % of v_max on any axis.
  check_clear(guess, {wall.boxes[0].inflated});
  for (int i = 1; i <= n; ++i) {
    CHECK((guess[i] - guess[i - 1]).lpNorm<Eigen::Infinity>() <=
          0.8 * v.v_max * s.planner.dt + 1e-9);
  }
  // It rounds the corner: it ends on or north of the wall's north face, west of its east face.
  CHECK(guess.back().y() >= wall.boxes[0].inflated.local().max().y() - 1e-9);
  CHECK(guess.back().x() < 60.0);
  // Completed by an LP (binaries fixed by the guess): a point of the model, clear of the wall,
  // at rest at its end, and nearer the goal by the cost-to-go than where it starts.
  const TerminalTarget target = terminal_target(graph, s, rest, n, guess, std::nullopt);
  const HorizonProblem problem(s, wall, rest, n, PlannerLevers{}, nullptr, &target);
  const auto fixed = problem.mip_start(guess);
  REQUIRE_FALSE(fixed.empty());
  MilpSolution spent;
  const std::vector<double> x = complete_start(problem.model(), fixed, test::test_solver(),
                                               test::planner_options(30.0), spent);
  REQUIRE(x.size() == static_cast<std::size_t>(problem.model().num_columns()));
  CHECK(problem.model().max_violation(x) < 1e-6);
  CHECK(spent.solve_s > 0.0);
  const HorizonPlan plan = problem.plan(x);
  std::vector<Eigen::Vector3d> flown;
  for (const State& st : plan.states) flown.push_back(st.position);
  check_clear(flown, {wall.boxes[0].inflated});
  CHECK_FALSE(problem.first_crossing(plan));
  CHECK(plan.states.back().velocity.norm() < 1e-6);
  REQUIRE(graph.cost_from(plan.states.back().position));
  CHECK(*graph.cost_from(plan.states.back().position) < *graph.cost_from(rest.position) - 20.0);
  // Every binary flipped (outside opposite faces of the wall at once, all nodes but one
  // chosen): no point of the model has them, and the start does not complete.
  auto broken = fixed;
  for (auto& [name, value] : broken) value = 1.0 - value;
  CHECK(complete_start(problem.model(), broken, test::test_solver(), test::planner_options(30.0),
                       spent)
            .empty());
}

TEST_CASE("paper scene one with cost_to_go: every N from 3 to 19 reaches, N = 5 within 5 %",
          "[planner][cost_to_go][paper]") {
  Scene s = load_scene(kScenes / "paper_scene_one.json");
  s.planner.terminal_cost = TerminalCost::kCostToGo;
  const ObstacleSet o = extract_obstacles(s);
  const RunResult best = run_strategy({"full"}, s, o);
  REQUIRE(best.reached);
  int reached = 0;
  for (int n = 3; n <= 19; ++n) {
    CAPTURE(n);
    const RunResult r = run_strategy(fixed_horizon(n), s, o);
    CHECK(r.reached);
    reached += r.reached;
    check_invariants(s, o, r);
    // Issue 10: N = 5 within 5 % of full (measured 1.8 %); every N within 5.8 % (N = 3).
    if (r.reached && n == 5) CHECK(r.cost <= 1.05 * best.cost);
    if (r.reached) CHECK(r.cost <= 1.07 * best.cost);
  }
  CHECK(reached == 17);
}

TEST_CASE("recursive feasibility: at v_max toward a wall, N = 2..5 never end infeasible",
          "[planner][cost_to_go][rest]") {
  // Start at full speed 25 m from a wall that hides the goal.
  Scene s = open_scene({0, 0, 0}, {120, 120, 10}, {60, 10, 5}, {60, 100, 5});
  s.mission.start.velocity = {0, 10, 0};
  s.planner.max_steps = 60;
  const ObstacleSet wall = boxes({{Eigen::Vector3d(20, 35, -1), Eigen::Vector3d(100, 45, 11)}});
  int flights = 0;
  for (const TerminalCost cost : {TerminalCost::kGoal, TerminalCost::kCostToGo}) {
    s.planner.terminal_cost = cost;
    for (int n = 2; n <= 5; ++n) {
      CAPTURE(to_string(cost), n);
      const RunResult r = run_strategy(fixed_horizon(n), s, wall);
      for (const SolveRecord& rec : r.solves) CHECK(rec.status != SolveStatus::kInfeasible);
      CHECK(r.reason.find("infeasible") == std::string::npos);
      check_invariants(s, wall, r);
      if (cost == TerminalCost::kCostToGo) CHECK(r.reached);
      ++flights;
    }
  }
  CHECK(flights == 8);
  // Without the rest condition the same flight can be infeasible: the guarantee is the rest.
  s.planner.terminal_rest = false;
  s.planner.terminal_cost = TerminalCost::kGoal;
  int infeasible = 0;
  for (int n = 2; n <= 5; ++n) {
    const RunResult r = run_strategy(fixed_horizon(n), s, wall);
    for (const SolveRecord& rec : r.solves) infeasible += rec.status == SolveStatus::kInfeasible;
  }
  CHECK(infeasible > 0);
}

TEST_CASE("every plan ends at rest and the adaptive horizon shrinks one step at a time",
          "[planner][cost_to_go][rest]") {
  Scene s = load_scene(kScenes / "paper_scene_one.json");
  s.planner.terminal_cost = TerminalCost::kCostToGo;
  const ObstacleSet o = extract_obstacles(s);
  const RunResult r = run_strategy({"adaptive"}, s, o);
  CHECK(r.reached);
  CHECK(r.m_star_source == "search");
  int previous = 0, inflight = 0;
  for (const SolveRecord& rec : r.solves) {
    if (rec.preflight) continue;
    if (previous > 0) CHECK(rec.horizon >= previous - 1);
    previous = rec.horizon;
    ++inflight;
  }
  CHECK(inflight > 3);
  // A plan from the start with the rest condition ends with zero velocity.
  const HorizonSolve h = solve_horizon(s, o, s.mission.start, 0, 6, {}, SolveContext{});
  REQUIRE(h.plan);
  CHECK(h.plan->states.back().velocity.norm() < 1e-6);
}

TEST_CASE("run notes list each kind of event once with its count and steps", "[planner][notes]") {
  FlightEvents events;
  for (int k = 3; k <= 40; ++k) events.add("time limit", k);
  events.add("fell back", 7);
  CHECK(events.text() == "time limit (38 times, k = 3..40); fell back (k = 7)");
}

TEST_CASE("street-grid cities are reproducible, walled and connected", "[planner][cost_to_go]") {
  int walls = 0;
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    StreetCityOptions o;
    o.seed = seed;
    const Scene a = generate_street_city(o), b = generate_street_city(o);
    REQUIRE(a.world.buildings.size() == b.world.buildings.size());
    for (std::size_t i = 0; i < a.world.buildings.size(); ++i) {
      CHECK(a.world.buildings[i].mesh.bounds().min() == b.world.buildings[i].mesh.bounds().min());
      CHECK(a.world.buildings[i].mesh.bounds().max() == b.world.buildings[i].mesh.bounds().max());
      walls += a.world.buildings[i].name.rfind("wall_", 0) == 0;
    }
    const ObstacleSet boxes_of_a = extract_obstacles(a);
    REQUIRE_NOTHROW(validate_query(a, boxes_of_a));
    const CostToGo graph(a, avoidance_boxes(a, boxes_of_a, PlannerLevers{}));
    const auto cost = graph.cost_from(a.mission.start.position);
    REQUIRE(cost);  // the walls never disconnect the streets
    const double straight = (a.mission.goal.position - a.mission.start.position).lpNorm<1>();
    CHECK(*cost >= straight - 1e-6);
    // The graph's path is clear of every box.
    check_clear(graph.path_from(a.mission.start.position), graph.boxes());
  }
  CHECK(walls > 10);
}
