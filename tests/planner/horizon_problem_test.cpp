#include "planner/internal/horizon_problem.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "planner/internal/terminal_target.h"
#include "test_solver.h"
#include "test_support.h"

using namespace uavrhc;

namespace {

double solve_optimum(const Scene& s, const ObstacleSet& o, int n) {
  const HorizonProblem p(s, o, s.mission.start, n);
  const MilpSolution r = test::solve(p.model());
  REQUIRE(r.status == SolveStatus::kOptimal);
  return r.objective;
}

}  // namespace

TEST_CASE("1-step and 2-step problems have their hand-derived optima", "[planner][horizon]") {
  // From rest at 0 to p_f = (1, 0, 0), dt = 1, a = b... weights a = c = 1, b = 0.01.
  Scene s = test::open_scene({-10, -10, -10}, {10, 10, 10}, {0, 0, 0}, {1, 0, 0});
  const ObstacleSet none;
  // N = 1: p1 = u/2, v1 = u, cost |u/2 - 1| + |u| + 0.01 |u|; for 0 <= u <= 2 it is
  // 1 + 0.51 u, for u < 0 larger: optimum u = 0, cost 1.
  CHECK(solve_optimum(s, none, 1) == Approx(1.0).margin(1e-9));
  // N = 2: p1 = u0/2, v1 = u0, p2 = 1.5 u0 + 0.5 u1, v2 = u0 + u1. u0 = 1, u1 = -1 reaches the
  // goal at rest: stage |0.5 - 1| + |1| = 1.5, terminal 0, inputs 0.02: 1.52. A grid search
  // over (u0, u1) (step 0.01, all the kinks' intersections on it) confirms it is the minimum.
  double grid = 1e9;
  for (int i = -500; i <= 500; ++i) {
    for (int j = -500; j <= 500; ++j) {
      const double u0 = i * 0.01, u1 = j * 0.01;
      const double p1 = u0 / 2, v1 = u0, p2 = 1.5 * u0 + 0.5 * u1, v2 = u0 + u1;
      grid = std::min(grid, std::abs(p1 - 1) + std::abs(v1) + std::abs(p2 - 1) + std::abs(v2) +
                                0.01 * (std::abs(u0) + std::abs(u1)));
    }
  }
  CHECK(grid == Approx(1.52).margin(1e-12));
  CHECK(solve_optimum(s, none, 2) == Approx(1.52).margin(1e-9));
}

TEST_CASE("reachable boxes contain every simulated trajectory", "[planner][horizon]") {
  const Scene s = test::open_scene({-100, -100, -100}, {100, 100, 100}, {0, 0, 0}, {1, 0, 0});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State x0;
  x0.velocity = Eigen::Vector3d(7, -3, 0);
  const auto reach = reachable_boxes(x0, 10, s.mission.vehicle, 1.0, s.world.map);
  for (int trial = 0; trial < 500; ++trial) {
    Eigen::Vector3d p = x0.position, v = x0.velocity;
    for (int i = 1; i <= 10; ++i) {
      Eigen::Vector3d a(u(rng), u(rng), u(rng));
      a *= 5.0;
      if (trial % 3 == 0) a = a.cwiseSign() * 5.0;  // bang-bang extremes
      Eigen::Vector3d vn = (v + a).cwiseMax(-10.0).cwiseMin(10.0);
      a = vn - v;
      p += v + 0.5 * a;
      v = vn;
      REQUIRE(reach[static_cast<std::size_t>(i)].exteriorDistance(p) < 1e-9);
    }
  }
}

TEST_CASE("pruned optimised formulation has the baseline's optimum", "[planner][horizon]") {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    auto [s, o] = test::random_scene(seed);
    for (Avoidance mode : {Avoidance::kSamples, Avoidance::kSegments}) {
      s.planner.avoidance = mode;
      const int n = 5 + static_cast<int>(seed % 4);
      s.planner.formulation = Formulation::kOptimised;
      const double opt = solve_optimum(s, o, n);
      const HorizonProblem pruned(s, o, s.mission.start, n);
      s.planner.formulation = Formulation::kBaseline;
      const double base = solve_optimum(s, o, n);
      const HorizonProblem full(s, o, s.mission.start, n);
      INFO("seed " << seed << " mode " << to_string(mode) << " N " << n);
      CHECK(opt == Approx(base).epsilon(1e-6));
      CHECK(pruned.binaries() <= full.binaries());
    }
  }
}

TEST_CASE("segments keep chords clear and cost at least as much as samples", "[planner][horizon]") {
  // A thin wall the sample-only plan can cut a corner of.
  Scene s = test::open_scene({0, 0, 0}, {60, 60, 10}, {5, 5, 0}, {50, 50, 0});
  s.world.map.max().z() = 0.0;  // planar
  const ObstacleSet o =
      test::boxes({Eigen::AlignedBox3d(Eigen::Vector3d(20, 20, -5), Eigen::Vector3d(30, 30, 5))});
  s.planner.avoidance = Avoidance::kSamples;
  const double samples = solve_optimum(s, o, 10);
  s.planner.avoidance = Avoidance::kSegments;
  const HorizonProblem p(s, o, s.mission.start, 10);
  const MilpSolution r = test::solve(p.model());
  REQUIRE(r.status == SolveStatus::kOptimal);
  CHECK(r.objective >= samples - 1e-6);
  const HorizonPlan plan = p.plan(r.values);
  const auto& box = o.boxes[0].inflated;
  for (int i = 0; i < plan.horizon(); ++i) {
    for (int q = 0; q <= 20; ++q) {
      const double t = q / 20.0;
      const Eigen::Vector3d c = (1 - t) * plan.states[i].position + t * plan.states[i + 1].position;
      const Eigen::Vector3d inner_lo = box.local().min().array() + 1e-5;
      const Eigen::Vector3d inner_hi = box.local().max().array() - 1e-5;
      REQUIRE_FALSE(Eigen::AlignedBox3d(inner_lo, inner_hi).contains(c));
    }
  }
}

namespace {

Eigen::AlignedBox3d box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return {Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1)};
}

}  // namespace

TEST_CASE("merged avoidance boxes cover exactly the points the obstacle boxes cover",
          "[planner][horizon][merge]") {
  // Wall halves, a contained box, a stack of two, and boxes that must stay apart (an L, a
  // gap, a box that agrees on only one axis).
  const std::vector<Eigen::AlignedBox3d> list = {
      box(0, 0, 0, 10, 2, 5),    box(10, 0, 0, 20, 2, 5), box(20, 0, 0, 25, 2, 5),
      box(3, 0, 1, 4, 1, 2),     box(30, 0, 0, 34, 4, 6), box(30, 0, 6, 34, 4, 9),
      box(40, 0, 0, 44, 4, 6),   box(44, 0, 0, 48, 8, 6), box(50, 0, 0, 52, 2, 5),
      box(52.5, 0, 0, 54, 2, 5), box(0, 10, 0, 5, 15, 5), box(5, 10, 1, 9, 16, 5)};
  Scene s = test::open_scene({-5, -5, 0}, {60, 30, 20}, {-4, -4, 0}, {58, 28, 5});
  const ObstacleSet o = test::boxes(list);
  const auto merged = avoidance_boxes(s, o, PlannerLevers{});
  // Wall (3 + the contained one) -> 1, stack -> 1; the L, the gap and the last two stay.
  CHECK(merged.size() == 8);
  PlannerLevers off;
  off.merge_boxes = false;
  CHECK(avoidance_boxes(s, o, off).size() == list.size());
  auto inside = [](const auto& boxes, const Eigen::Vector3d& p) {
    for (const auto& b : boxes) {
      if (b.contains(p)) return true;
    }
    return false;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(-1, 56), y(-1, 17), z(-0.5, 10);
  for (int i = 0; i < 200000; ++i) {
    const Eigen::Vector3d p(x(rng), y(rng), z(rng));
    REQUIRE(inside(merged, p) == inside(list, p));
  }
}

TEST_CASE("constraint generation defers pairs and reports the ones a plan crosses",
          "[planner][horizon][generation]") {
  Scene s = test::open_scene({0, 0, 0}, {60, 60, 20}, {2, 2, 0}, {55, 52, 5});
  const ObstacleSet o = test::boxes({box(20, 15, -1, 35, 40, 25)});
  const int n = 12;
  const HorizonProblem whole(s, o, s.mission.start, n);
  const PairSet none(1, n);
  const HorizonProblem relaxed(s, o, s.mission.start, n, PlannerLevers{}, &none);
  CHECK(relaxed.binaries() == 0);
  CHECK(relaxed.deferred() > 0);
  const MilpSolution free_flight = test::solve(relaxed.model());
  REQUIRE(free_flight.status == SolveStatus::kOptimal);
  // Without the box the optimum flies the straight line through it.
  const auto crossed = relaxed.violated(relaxed.plan(free_flight.values));
  REQUIRE_FALSE(crossed.empty());
  for (const auto& [box, step] : crossed) {
    CHECK(box == 0);
    CHECK(step >= 1);
    CHECK(step <= n);
  }
  // The whole problem's optimum crosses nothing and costs more.
  const MilpSolution avoided = test::solve(whole.model());
  REQUIRE(avoided.status == SolveStatus::kOptimal);
  CHECK(whole.violated(whole.plan(avoided.values)).empty());
  CHECK(avoided.objective > free_flight.objective + 1.0);
  // The last check before a plan is flown sees the crossing whichever problem made the plan:
  // the first step whose segment meets the box's interior, found here by sampling the segments.
  const HorizonPlan through = relaxed.plan(free_flight.values);
  int first_inside = -1;
  const Eigen::AlignedBox3d b = o.boxes[0].inflated.local();
  for (int i = 1; i <= n && first_inside < 0; ++i) {
    const Eigen::Vector3d a = through.states[static_cast<std::size_t>(i) - 1].position;
    const Eigen::Vector3d c = through.states[static_cast<std::size_t>(i)].position;
    for (int q = 0; q <= 1000; ++q) {
      const Eigen::Vector3d p = a + (c - a) * (q / 1000.0);
      if ((p.array() > b.min().array() + 1e-3).all() &&
          (p.array() < b.max().array() - 1e-3).all()) {
        first_inside = i;
        break;
      }
    }
  }
  REQUIRE(first_inside > 0);
  const auto crossing = whole.first_crossing(through);
  REQUIRE(crossing);
  CHECK(crossing->first == 0);
  CHECK(crossing->second == first_inside);
  CHECK_FALSE(whole.first_crossing(whole.plan(avoided.values)));
}

TEST_CASE("the ground floor drops the low boxes' binaries and keeps the optimum",
          "[planner][horizon][cost_to_go]") {
  // Terrain cells standing on the map's floor (tops 2..6 m, as Den Haag's are 5-8 m below a
  // street-level flight), a hump that rises above the flight altitude off the straight line,
  // start and goal at 8 m.
  std::vector<Eigen::AlignedBox3d> terrain;
  for (int i = 0; i < 12; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double top = 2.0 + (i + j) % 5;
      terrain.push_back(box(10.0 * i, 10.0 * j, -1, 10.0 * i + 10, 10.0 * j + 10, top));
    }
  }
  const Eigen::AlignedBox3d hump = box(40, 0, -1, 50, 8, 9);
  std::vector<Eigen::AlignedBox3d> all = terrain;
  all.push_back(hump);
  const Scene s = test::open_scene({0, 0, 0}, {120, 40, 20}, {5, 20, 8}, {60, 22, 8});
  const ObstacleSet with_terrain = test::boxes(all);
  const ObstacleSet hump_only = test::boxes({hump});
  const int n = 6;
  const auto reach =
      reachable_boxes(s.mission.start, n, s.mission.vehicle, s.planner.dt, s.world.map);
  const auto boxes = avoidance_boxes(s, with_terrain, PlannerLevers{});

  // The floor: the highest terrain top below the flight (6 m); the hump (9 m) is above it.
  const double floor = ground_floor(boxes, s, reach, {}, s.mission.start);
  CHECK(floor == 6.0);
  // A guessed plan that dips to 4 m caps it there (the shifted previous plan stays feasible).
  std::vector<Eigen::Vector3d> guess(n + 1, s.mission.start.position);
  guess[3].z() = 4.0;
  CHECK(ground_floor(boxes, s, reach, guess, s.mission.start) == 4.0);

  TerminalTarget target;
  target.nodes = {s.mission.goal.position};
  target.costs = {0.0};
  for (int v = 0; v < 8; ++v) {
    target.normals.emplace_back(v & 1 ? 1.0 : -1.0, v & 2 ? 1.0 : -1.0, v & 4 ? 1.0 : -1.0);
  }
  TerminalTarget floored = target;
  floored.floor_z = floor;
  const HorizonProblem plain(s, with_terrain, s.mission.start, n, PlannerLevers{}, nullptr,
                             &target);
  const HorizonProblem over(s, with_terrain, s.mission.start, n, PlannerLevers{}, nullptr,
                            &floored);
  // The same floor over no terrain at all: the same free space above it.
  const HorizonProblem bare(s, hump_only, s.mission.start, n, PlannerLevers{}, nullptr, &floored);
  CHECK(plain.binaries() > 100);
  CHECK(over.binaries() == bare.binaries());
  CHECK(over.binaries() < plain.binaries() / 4);

  const MilpSolution a = test::solve(plain.model());
  const MilpSolution b = test::solve(over.model());
  const MilpSolution c = test::solve(bare.model());
  REQUIRE(a.status == SolveStatus::kOptimal);
  REQUIRE(b.status == SolveStatus::kOptimal);
  REQUIRE(c.status == SolveStatus::kOptimal);
  CHECK(b.objective == Approx(c.objective).margin(1e-6));
  // Without the floor the optimum stays above it anyway here, so the floor costs nothing.
  const HorizonPlan free_plan = plain.plan(a.values);
  double lowest = 1e9;
  for (const State& x : free_plan.states) lowest = std::min(lowest, x.position.z());
  REQUIRE(lowest >= floor - 1e-6);
  CHECK(b.objective == Approx(a.objective).margin(1e-6));
  for (const State& x : over.plan(b.values).states) CHECK(x.position.z() >= floor - 1e-6);
}

TEST_CASE("a start a millimetre past the face it flew by still uses that face",
          "[planner][horizon][rest]") {
  // A plan is accepted with its chords clear to a millimetre (a rounded binary moves a big-M
  // row), so the vehicle can stand 0.5 mm past the face that cleared it. Here it stands just
  // past x = 10, beside the box's corner (y = 12 above its y <= 10), and moves on in -x, -y:
  // every point it can reach at step 1 has x < 10 and y in [4.5, 9.5], so x <= 10 is the only
  // face both ends can hold. With the start held to 1e-6 no face was left ("infeasible" at
  // once); the chord it flies is clear all the same (it leaves x = 10 at y = 12).
  Scene s = test::open_scene({-40, -40, 0}, {40, 40, 20}, {10.0005, 12, 5}, {-30, -30, 5});
  s.mission.start.velocity = {-10, -5, 0};
  s.planner.terminal_rest = false;  // N = 1 cannot brake from v_max: the face alone is tested
  const ObstacleSet o =
      test::boxes({Eigen::AlignedBox3d(Eigen::Vector3d(10, 0, -1), Eigen::Vector3d(20, 10, 30))});
  for (int n : {1, 3}) {
    CAPTURE(n);
    const HorizonProblem p(s, o, s.mission.start, n);
    REQUIRE_FALSE(p.trivially_infeasible());
    const MilpSolution r = test::solve(p.model());
    REQUIRE(r.status == SolveStatus::kOptimal);
    const HorizonPlan plan = p.plan(r.values);
    // Independent of the model: the flown chords sampled against the box's interior.
    const Eigen::AlignedBox3d inside(Eigen::Vector3d(10 + 1e-3, 1e-3, -1),
                                     Eigen::Vector3d(20 - 1e-3, 10 - 1e-3, 30));
    for (std::size_t i = 1; i < plan.states.size(); ++i) {
      const Eigen::Vector3d a = plan.states[i - 1].position, b = plan.states[i].position;
      for (int q = 0; q <= 200; ++q) CHECK_FALSE(inside.contains(a + (q / 200.0) * (b - a)));
    }
  }
}
