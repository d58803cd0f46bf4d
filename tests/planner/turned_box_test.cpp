// Boxes turned about the vertical (obstacles.orientation "walls"): the planner avoids them by
// their own faces. Expected values come from the axis-aligned formulation of the same geometry
// (a quarter turn maps per-axis limits and 1-norm costs onto themselves), from the baseline
// formulation, and from the triangle checker (FCL) against each box's closed mesh.
#include "world/turned_box.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "planner/internal/cost_to_go.h"
#include "planner/internal/horizon_problem.h"
#include "planner/internal/receding_horizon.h"
#include "planner/internal/terminal_target.h"
#include "test_solver.h"
#include "test_support.h"
#include "world/collision_check.h"

using namespace uavrhc;
using Eigen::AlignedBox3d;
using Eigen::Vector3d;

namespace {

ObstacleSet turned_set(const std::vector<TurnedBox>& list) {
  ObstacleSet set;
  int i = 0;
  for (const TurnedBox& b : list) {
    set.boxes.push_back(ObstacleBox{"box" + std::to_string(i++), -1, b, b});
  }
  return set;
}

// A quarter turn counter-clockwise: (x, y) -> (-y, x).
Vector3d quarter(const Vector3d& p) { return {-p.y(), p.x(), p.z()}; }

double solve_optimum(const Scene& s, const ObstacleSet& o, int n) {
  const HorizonProblem p(s, o, s.mission.start, n);
  const MilpSolution r = test::solve(p.model());
  REQUIRE(r.status == SolveStatus::kOptimal);
  return r.objective;
}

// The flown motion clear of every box, by FCL against the boxes' closed meshes. The planner
// keeps the chords between samples out of the (already inflated) boxes; the motion is a
// parabola within |a| dt^2 / 8 <= sqrt(3) a_max dt^2 / 8 of its chord, so it must clear the
// boxes shrunk by that much.
void require_clear(const Scene& s, const Trajectory& t, const std::vector<TurnedBox>& boxes) {
  const double deviation =
      std::sqrt(3.0) * s.mission.vehicle.a_max * s.planner.dt * s.planner.dt / 8.0;
  std::vector<TurnedBox> shrunk;
  for (const TurnedBox& b : boxes) shrunk.push_back(b.grown(-deviation - 2e-3));
  std::vector<std::string> names(boxes.size(), "box");
  const CollisionChecker checker(shrunk, names);
  VerificationOptions vo;
  vo.radius = 1e-3;
  const VerificationReport report = checker.verify(t, vo);
  INFO(report.contacts.size() << " contacts");
  REQUIRE(report.collision_free);
}

// `count` boxes, each turned by yaw_deg[0] + yaw_deg[1] u degrees, its corner at
// corner[0] + corner[1] u and its size size[0] + size[1] u (x, y; u uniform in [0, 1]), from
// z = -1 to 13, at least `start_gap` from the scene's start and `goal_gap` from its goal.
struct Field {
  double yaw_deg[2];
  double corner_x[2], corner_y[2];
  double size_x[2], size_y[2];
  double start_gap, goal_gap;
  std::size_t count;
};
std::vector<TurnedBox> random_field(std::mt19937& rng, const Field& f, const Scene& s) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<TurnedBox> list;
  while (list.size() < f.count) {
    const double yaw = (f.yaw_deg[0] + f.yaw_deg[1] * u01(rng)) * M_PI / 180;
    const Vector3d lo(f.corner_x[0] + f.corner_x[1] * u01(rng),
                      f.corner_y[0] + f.corner_y[1] * u01(rng), -1.0);
    const Vector3d size(f.size_x[0] + f.size_x[1] * u01(rng), f.size_y[0] + f.size_y[1] * u01(rng),
                        14);
    const TurnedBox b(AlignedBox3d(lo, lo + size), yaw);
    if (b.exterior_distance(s.mission.start.position) < f.start_gap ||
        b.exterior_distance(s.mission.goal.position) < f.goal_gap) {
      continue;
    }
    list.push_back(b);
  }
  return list;
}

}  // namespace

TEST_CASE("turned boxes: the geometry against sampling", "[planner][turned]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int overlaps = 0, apart = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double yaw = 1.5 * u(rng);
    const Vector3d lo(10 * u(rng), 10 * u(rng), 0.0);
    const TurnedBox box(AlignedBox3d(lo, lo + Vector3d(2 + 6 * (u(rng) + 1), 3, 5)), yaw);
    const Vector3d c(12 * u(rng), 12 * u(rng), 2.5 + 3 * u(rng));
    const Vector3d h(0.2 + 3 * (u(rng) + 1), 0.2 + 3 * (u(rng) + 1), 0.5 + (u(rng) + 1));
    const AlignedBox3d region(c - h, c + h);
    // A grid over the region: any sample strictly inside the box proves an overlap.
    bool sample_inside = false;
    for (int i = 0; i <= 24 && !sample_inside; ++i)
      for (int j = 0; j <= 24 && !sample_inside; ++j)
        for (int k = 0; k <= 8 && !sample_inside; ++k) {
          const Vector3d p =
              region.min() + Vector3d(region.sizes().x() * i / 24, region.sizes().y() * j / 24,
                                      region.sizes().z() * k / 8);
          sample_inside = box.interior_contains(p, 1e-9);
        }
    if (sample_inside) {
      CHECK(box.overlaps_interior(region));
      CHECK_FALSE(box.clears(region));
      ++overlaps;
    }
    if (!box.overlaps_interior(region)) {
      CHECK_FALSE(sample_inside);
      ++apart;
    }
    // The range of a local axis over the region is that of its corners.
    for (int a = 0; a < 3; ++a) {
      double mn = INFINITY, mx = -INFINITY;
      for (int q = 0; q < 8; ++q) {
        const double v = box.to_local(region.corner(static_cast<AlignedBox3d::CornerType>(q)))[a];
        mn = std::min(mn, v);
        mx = std::max(mx, v);
      }
      const auto [rlo, rhi] = box.range(region, a);
      CHECK(rlo == Approx(mn).margin(1e-9));
      CHECK(rhi == Approx(mx).margin(1e-9));
    }
    // Both ends outside one face: every point of the segment is outside the box.
    const Vector3d a = region.min(), b = region.max();
    if (box.clears(a, b)) {
      for (int q = 0; q <= 100; ++q) CHECK_FALSE(box.interior_contains(a + (q / 100.0) * (b - a)));
    }
    // to_world inverts to_local; corners and bounds agree.
    CHECK((box.to_world(box.to_local(c)) - c).norm() < 1e-12);
    for (const Vector3d& corner : box.corners()) CHECK(box.bounds().contains(corner));
  }
  CHECK(overlaps > 40);  // both kinds of case occur
  CHECK(apart > 40);
}

TEST_CASE("a box turned a quarter turn is avoided as its axis-aligned twin", "[planner][turned]") {
  // A wall between start and goal, and the same world turned by 90 degrees with the wall as a
  // turned box (yaw pi / 2) whose local box is the original wall.
  const AlignedBox3d wall(Vector3d(20, -1, -1), Vector3d(26, 30, 12));
  Scene s = test::open_scene({0, 0, 0}, {50, 40, 10}, {5, 15, 3}, {45, 20, 4});
  const ObstacleSet axis = test::boxes({wall});
  Scene t = s;
  t.world.map = AlignedBox3d(Vector3d(-40, 0, 0), Vector3d(0, 50, 10));
  t.mission.start.position = quarter(s.mission.start.position);
  t.mission.goal.position = quarter(s.mission.goal.position);
  const ObstacleSet turned = turned_set({TurnedBox(wall, M_PI / 2)});
  for (Avoidance mode : {Avoidance::kSamples, Avoidance::kSegments}) {
    s.planner.avoidance = t.planner.avoidance = mode;
    for (int n : {4, 7}) {
      INFO(to_string(mode) << " N " << n);
      CHECK(solve_optimum(t, turned, n) == Approx(solve_optimum(s, axis, n)).epsilon(1e-6));
    }
  }
  // Whole flights: the same cost and arrival, and the turned flight is clear of the box.
  RunOptions options;
  const RunResult a = run_strategy({"fixed", 8}, s, axis, options);
  const RunResult b = run_strategy({"fixed", 8}, t, turned, options);
  REQUIRE(a.reached);
  REQUIRE(b.reached);
  CHECK(b.arrival_step == a.arrival_step);
  CHECK(b.cost == Approx(a.cost).epsilon(1e-5));
  require_clear(t, b.trajectory, {turned.boxes[0].inflated});
}

TEST_CASE("turned boxes: the pruned formulation against the baseline, flights clear",
          "[planner][turned]") {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    std::mt19937 rng(seed);
    Scene s = test::open_scene({0, 0, 0}, {60, 60, 20}, {2, 2, 0}, {55, 52, 5});
    const std::vector<TurnedBox> list =
        random_field(rng, {{10, 60}, {10, 30}, {5, 30}, {4, 10}, {3, 4}, 2.0, 2.0, 3}, s);
    const ObstacleSet o = turned_set(list);
    const int n = 5 + static_cast<int>(seed % 3);
    for (Avoidance mode : {Avoidance::kSamples, Avoidance::kSegments}) {
      s.planner.avoidance = mode;
      s.planner.formulation = Formulation::kOptimised;
      const double opt = solve_optimum(s, o, n);
      s.planner.formulation = Formulation::kBaseline;
      const double base = solve_optimum(s, o, n);
      INFO("seed " << seed << " " << to_string(mode) << " N " << n);
      // Samples: a point outside a convex box is outside one of its faces, so pruning the
      // boxes a step's reachable box misses changes nothing. Segments: the pruned problem also
      // accepts a step whose bounds lie apart from a box along a world axis (clear, though no
      // face holds both ends), so it can only be cheaper.
      if (mode == Avoidance::kSamples) {
        CHECK(opt == Approx(base).epsilon(1e-6));
      } else {
        CHECK(opt <= base * (1 + 1e-6));
      }
    }
    s.planner.formulation = Formulation::kOptimised;
    s.planner.avoidance = Avoidance::kSegments;
    const RunResult r = run_strategy({"fixed", 8}, s, o, RunOptions{});
    REQUIRE(r.reached);
    test::check_invariants(s, o, r);
    require_clear(s, r.trajectory, list);
  }
}

TEST_CASE("the cost-to-go around a quarter-turned wall equals the detour", "[planner][turned]") {
  // The axis-aligned case of cost_to_go_test ("single wall"), turned by 90 degrees: the wall
  // x in [40, 60], y in [0, 80] becomes the turned box of that local box at yaw pi / 2.
  Scene s =
      test::open_scene({-100, 0, 0}, {0, 100, 10}, quarter({80, 40, 5}), quarter({20, 40, 5}));
  s.mission.vehicle.limit_norm = LimitNorm::kInf;
  s.planner.terminal_cost = TerminalCost::kCostToGo;
  s.planner.cost_to_go.metric = CostToGoSettings::Metric::kL1;
  const TurnedBox wall(AlignedBox3d(Vector3d(40, 0, -1), Vector3d(60, 80, 11)), M_PI / 2);
  const CostToGo graph(s, {wall});
  const auto cost = graph.cost_from(s.mission.start.position);
  REQUIRE(cost);
  // 1-norm: 60 across plus 40 up to the wall's end and 40 back (its end is at y = 80 locally,
  // x = -80 in the world).
  CHECK(*cost == Approx(140.0).margin(1e-4));
  // The graph's path is clear of the wall (sampled in the wall's frame).
  const auto path = graph.path_from(s.mission.start.position);
  REQUIRE(path.size() > 2);
  for (std::size_t i = 1; i < path.size(); ++i) {
    for (int q = 0; q <= 20; ++q) {
      CHECK_FALSE(wall.interior_contains(path[i - 1] + (q / 20.0) * (path[i] - path[i - 1]), 1e-6));
    }
  }
}

TEST_CASE("the cost-to-go's sight is the face rule against every box", "[planner][turned]") {
  // CostToGo::sees looks boxes up in an x-y index; the expected value is the face rule
  // (TurnedBox::clears) over all boxes, one by one. A segment past a turned box's corner can
  // lie apart from the box's world bounds and still have no face that holds both ends; the
  // MILP then needs a face too, so a graph guess accepted there gave no MIP start (Delft,
  // walls, N = 12: "no solution" at k = 0).
  std::mt19937 rng(23);
  Scene s = test::open_scene({0, 0, 0}, {200, 200, 12}, {2, 2, 4}, {198, 198, 4});
  const std::vector<TurnedBox> list =
      random_field(rng, {{10, 70}, {10, 170}, {10, 170}, {6, 20}, {3, 12}, 3.0, 3.0, 40}, s);
  const CostToGo graph(s, list);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int blocked = 0, clear = 0, past_bounds = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vector3d a(200 * u01(rng), 200 * u01(rng), 4);
    const double angle = 2 * M_PI * u01(rng), length = 1 + 14 * u01(rng);
    const Vector3d b = a + length * Vector3d(std::cos(angle), std::sin(angle), 0);
    bool expected = true;
    for (const TurnedBox& box : list) {
      if (box.clears(a, b, 1e-6)) continue;
      expected = false;
      const AlignedBox3d seg(a.cwiseMin(b), a.cwiseMax(b));
      past_bounds += !box.bounds().intersects(seg);
    }
    CAPTURE(trial, a.transpose(), b.transpose());
    REQUIRE(graph.sees(a, b) == expected);
    (expected ? clear : blocked) += 1;
  }
  // Not vacuous: both verdicts, and the corner case itself.
  CHECK(clear > 2000);
  CHECK(blocked > 2000);
  CHECK(past_bounds > 20);
}

TEST_CASE("turned boxes: flights with the cost-to-go are never infeasible in flight",
          "[planner][turned][rest]") {
  // Fields of turned boxes between start and goal, flown from full speed with short horizons:
  // every in-flight problem has the shifted previous plan (at rest, tied to its node), so none
  // may be infeasible; the chords stay clear (check_invariants samples them in each box's
  // frame) and the flown motion misses every box (FCL).
  int flights = 0, reached = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::mt19937 rng(100 + seed);
    Scene s = test::open_scene({0, 0, 0}, {100, 100, 12}, {5, 5, 4}, {92, 90, 4});
    s.mission.start.velocity = {10, 10, 0};
    s.planner.terminal_cost = TerminalCost::kCostToGo;
    s.planner.max_steps = 80;
    const std::vector<TurnedBox> list =
        random_field(rng, {{5, 80}, {15, 60}, {15, 60}, {6, 18}, {3, 5}, 20.0, 3.0, 6}, s);
    const ObstacleSet o = turned_set(list);
    for (int n : {3, 5, 8}) {
      CAPTURE(seed, n);
      const RunResult r = run_strategy({"fixed", n}, s, o, RunOptions{});
      for (const SolveRecord& rec : r.solves) CHECK(rec.status != SolveStatus::kInfeasible);
      CHECK(r.reason.find("infeasible") == std::string::npos);
      test::check_invariants(s, o, r);
      require_clear(s, r.trajectory, list);
      reached += r.reached;
      ++flights;
    }
  }
  CHECK(flights == 18);
  CHECK(reached >= 15);  // walled-in goals aside, the cost-to-go reaches
}

TEST_CASE("constraint generation's first sight pairs are the boxes a link passes near",
          "[planner][turned][generation]") {
  // A street at 45 degrees, lined on both sides by blocks turned with it, and links along its
  // axis from the guess's end to three nodes. Expected by sampling each link in each box's
  // frame (independent of the face rule): a box is taken exactly when a sample lies within the
  // margin of it. The links' world bounds, the rule before, hold most of the blocks.
  const double yaw = M_PI / 4, margin = 1.0;
  const Vector3d u(std::cos(yaw), std::sin(yaw), 0), w(-std::sin(yaw), std::cos(yaw), 0);
  const Vector3d origin(20, 20, 0);
  auto street = [&](double along, double across) {
    return Vector3d(origin + along * u + across * w + Vector3d(0, 0, 4));
  };
  auto block = [&](double x0, double x1, double y0, double y1) {
    // Local coordinates of the box's frame are world coordinates turned by -yaw.
    const TurnedBox probe(AlignedBox3d(Vector3d::Zero(), Vector3d::Zero()), yaw);
    const Vector3d o = probe.to_local(origin);
    return TurnedBox(
        AlignedBox3d(Vector3d(o.x() + x0, o.y() + y0, -1), Vector3d(o.x() + x1, o.y() + y1, 13)),
        yaw);
  };
  std::vector<TurnedBox> list;
  for (double a = 0; a < 140; a += 10) {
    list.push_back(block(a, a + 8, 5, 11));    // the street's left side
    list.push_back(block(a, a + 8, -11, -5));  // its right side
  }
  const std::size_t rows = list.size();
  list.push_back(block(70, 74, -2, 2));       // in the street: the far link crosses it
  list.push_back(block(40, 44, 0.5, 3));      // 0.5 m beside the links
  list.push_back(block(100, 104, -3, -1.5));  // 1.5 m beside the far link: beyond the margin
  const Vector3d from = street(5, 0);
  const std::vector<Vector3d> nodes = {street(30, 0), street(60, 0), street(120, 0)};
  PairSet set(static_cast<int>(list.size()), 9);
  add_sight_pairs_near(set, list, from, nodes, margin, 9);
  int taken = 0, in_bounds = 0;
  AlignedBox3d links(from, from);
  for (const Vector3d& q : nodes) links.extend(q);
  for (std::size_t o = 0; o < list.size(); ++o) {
    bool near = false;
    for (const Vector3d& q : nodes) {
      for (int i = 0; i <= 4000 && !near; ++i) {
        const Vector3d local = list[o].to_local(from + (i / 4000.0) * (q - from));
        near = (local.array() >= list[o].local().min().array() - margin - 1e-9).all() &&
               (local.array() <= list[o].local().max().array() + margin + 1e-9).all();
      }
    }
    CAPTURE(o);
    CHECK(set.contains(static_cast<int>(o), 9) == near);
    taken += near;
    in_bounds += o < rows && list[o].bounds().intersects(links);
  }
  CHECK(taken == 2);  // the box in the street and the one 0.5 m beside it
  CHECK(in_bounds > 10);
}

TEST_CASE("turned boxes: constraint generation keeps P(k, N)'s optimum with the terminal tie",
          "[planner][turned][generation]") {
  // The optimum with the generated pairs (avoidance and sight) against the full problem's,
  // from rest and from speed, among random fields of turned boxes.
  int cases = 0, generated_rounds = 0, fewer = 0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    std::mt19937 rng(300 + seed);
    Scene s = test::open_scene({0, 0, 0}, {100, 100, 12}, {5, 5, 4}, {92, 90, 4});
    s.planner.terminal_cost = TerminalCost::kCostToGo;
    const std::vector<TurnedBox> list =
        random_field(rng, {{5, 80}, {15, 60}, {15, 60}, {6, 18}, {3, 5}, 10.0, 3.0, 10}, s);
    const ObstacleSet o = turned_set(list);
    const std::vector<TurnedBox> boxes = avoidance_boxes(s, o, PlannerLevers{});
    const CostToGo graph(s, boxes);
    for (const Vector3d& velocity : {Vector3d(0, 0, 0), Vector3d(8, 6, 0)}) {
      State current = s.mission.start;
      current.velocity = velocity;
      const int n = 7;
      const auto guess = path_guess(graph, current.position, s.mission.vehicle, s.planner.dt, n);
      const TerminalTarget target = terminal_target(graph, s, current, n, guess, std::nullopt);
      SolveContext with;
      with.termination = Termination::after(240.0);  // both solves within it
      with.cost_to_go = &graph;
      with.boxes = &boxes;
      SolveContext without = with;
      without.levers.constraint_generation = false;
      std::vector<std::vector<Vector3d>> guesses;
      if (velocity.isZero()) guesses.push_back(guess);
      const HorizonSolve a = solve_horizon(s, o, current, 0, n, guesses, with, &target);
      const HorizonSolve b = solve_horizon(s, o, current, 0, n, guesses, without, &target);
      CAPTURE(seed, velocity.transpose());
      REQUIRE(a.record.status == SolveStatus::kOptimal);
      REQUIRE(b.record.status == SolveStatus::kOptimal);
      CHECK(a.record.objective == Approx(b.record.objective).epsilon(1e-6));
      CHECK(a.record.binaries <= b.record.binaries);
      fewer += a.record.binaries < b.record.binaries;
      generated_rounds += a.record.rounds > 1;
      ++cases;
    }
  }
  CHECK(cases == 16);
  CHECK(fewer >= 12);            // not vacuous: pairs were left out (15 of 16 when written)
  CHECK(generated_rounds >= 2);  // and some optima crossed a deferred pair (3 when written)
}
