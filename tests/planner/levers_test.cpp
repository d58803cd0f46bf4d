#include <catch2/catch.hpp>
#include <vector>

#include "planner/internal/receding_horizon.h"
#include "planner/planner.h"
#include "test_support.h"

using namespace uavrhc;

TEST_CASE("every speed lever leaves the optimum of P(k, N) unchanged", "[planner][levers]") {
  using Set = void (*)(PlannerLevers&);
  const std::vector<Set> off = {
      [](PlannerLevers& l) { l.reach_pruning = false; },
      [](PlannerLevers& l) { l.face_removal = false; },
      [](PlannerLevers& l) { l.tight_big_m = false; },
      [](PlannerLevers& l) { l.mip_start = false; },
      [](PlannerLevers& l) { l.preprocess_off = false; },
      [](PlannerLevers& l) { l.light_cuts = false; },
      [](PlannerLevers& l) { l.no_heuristics_with_start = false; },
      [](PlannerLevers& l) { l.constraint_generation = false; },
      [](PlannerLevers& l) { l.split_variables = false; },
      [](PlannerLevers& l) { l.merge_boxes = false; },
  };
  for (unsigned seed = 1; seed <= 5; ++seed) {
    // Seed 5: a wall cut into three boxes (merged into one) between start and goal.
    auto [s, o] = seed <= 4
                      ? test::random_scene(seed)
                      : std::pair{test::open_scene({0, 0, 0}, {60, 60, 20}, {2, 2, 0}, {55, 52, 5}),
                                  test::boxes({Eigen::AlignedBox3d(Eigen::Vector3d(10, 25, -1),
                                                                   Eigen::Vector3d(25, 31, 25)),
                                               Eigen::AlignedBox3d(Eigen::Vector3d(25, 25, -1),
                                                                   Eigen::Vector3d(40, 31, 25)),
                                               Eigen::AlignedBox3d(Eigen::Vector3d(40, 25, -1),
                                                                   Eigen::Vector3d(52, 31, 25)),
                                               Eigen::AlignedBox3d(Eigen::Vector3d(30, 40, -1),
                                                                   Eigen::Vector3d(38, 48, 12))})};
    for (Avoidance mode : {Avoidance::kSamples, Avoidance::kSegments}) {
      s.planner.avoidance = mode;
      const int n = 6 + static_cast<int>(seed % 3);
      // The second step of a run: P(1, N) with the shifted first plan as the MIP start.
      const HorizonSolve first = solve_horizon(s, o, s.mission.start, 0, n, {}, SolveContext{});
      REQUIRE(first.plan);
      const State x1 = first.plan->states[1];
      const auto guess = shifted_guess(*first.plan, 1, n);
      const HorizonSolve all_on = solve_horizon(s, o, x1, 1, n, {guess}, SolveContext{});
      REQUIRE(all_on.record.status == SolveStatus::kOptimal);
      for (std::size_t q = 0; q < off.size(); ++q) {
        SolveContext context;
        off[q](context.levers);
        const HorizonSolve r = solve_horizon(s, o, x1, 1, n, {guess}, context);
        INFO("seed " << seed << " " << to_string(mode) << " lever " << q);
        REQUIRE(r.record.status == SolveStatus::kOptimal);
        CHECK(r.record.objective == Approx(all_on.record.objective).epsilon(1e-6));
        if (q < 3) CHECK(r.record.binaries >= all_on.record.binaries);
      }
    }
  }
}
