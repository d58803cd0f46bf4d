// The paper's qualitative findings (PAPER.md section 5) on scenes/paper_scene_one.json, with the
// real planner and CBC. Every number compared comes from the runs themselves.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>

#include "planner/planner.h"
#include "test_support.h"

using namespace uavrhc;

namespace {

using test::run;

int max_inflight_binaries(const RunResult& r) {
  int m = 0;
  for (const auto& rec : r.solves) {
    if (!rec.preflight) m = std::max(m, rec.binaries);
  }
  return m;
}

}  // namespace

TEST_CASE("paper scene one: the paper's qualitative findings", "[planner][paper]") {
  const Scene s = load_scene(std::filesystem::path(UAVRHC_SCENES_DIR) / "paper_scene_one.json");
  const ObstacleSet o = extract_obstacles(s);
  const RunResult full = run(s, o, "full");
  REQUIRE(full.reached);
  REQUIRE(full.m_star);
  CHECK(full.m_min == 13);  // PAPER.md: v_max 10, a_max 5, inf norm
  CHECK(*full.m_star > full.m_min);
  CHECK(*full.arrival_step == *full.m_star);
  test::check_invariants(s, o, full);

  const std::vector<int> horizons = {3, 5, 8, 10, 14};
  std::map<int, RunResult> fixed;
  for (int n : horizons) fixed.emplace(n, run(s, o, "fixed", n));

  // (Plain blocks, not SECTIONs: a SECTION would rerun every solve above once per section.)
  {  // A small N is trapped and reported as not reached.
    const RunResult& small = fixed.at(3);
    CHECK_FALSE(small.reached);
    CHECK_FALSE(small.arrival_step);
    CHECK_THAT(small.reason, Catch::Contains("no progress"));
    // Trapped means it ends far from the goal, not just short of it.
    CHECK((small.trajectory.samples.back().position - s.mission.goal.position).norm() > 20.0);
  }

  {  // Smaller N: higher cost and later arrival (never better, and strictly worse from the
     // smallest N that reaches to the largest); full beats every fixed N.
    std::vector<int> reached;
    for (int n : horizons) {
      if (fixed.at(n).reached) reached.push_back(n);
    }
    REQUIRE(reached.size() >= 3);
    for (std::size_t i = 0; i + 1 < reached.size(); ++i) {
      const RunResult& smaller = fixed.at(reached[i]);
      const RunResult& bigger = fixed.at(reached[i + 1]);
      CAPTURE(reached[i], reached[i + 1], smaller.cost, bigger.cost);
      CHECK(smaller.cost >= bigger.cost - 1e-6);
      CHECK(*smaller.arrival_step >= *bigger.arrival_step);
    }
    const RunResult& smallest = fixed.at(reached.front());
    const RunResult& largest = fixed.at(reached.back());
    CHECK(smallest.cost > largest.cost + 1e-3);
    CHECK(*smallest.arrival_step > *largest.arrival_step);
    CHECK(*smallest.arrival_step > *full.arrival_step);
    // A trapped (not reached) N is the extreme of "later": it never arrives.
    CHECK(reached.front() > horizons.front());
    for (const auto& [n, r] : fixed) {
      CAPTURE(n, r.cost, full.cost);
      if (r.reached) CHECK(full.cost <= r.cost + 1e-6);
      if (r.reached) CHECK(*r.arrival_step >= *full.arrival_step);
    }
  }

  {  // Adaptive reaches within 2 % of full with smaller problems than the full solve.
    const RunResult adaptive = run(s, o, "adaptive");
    REQUIRE(adaptive.reached);
    test::check_invariants(s, o, adaptive);
    CAPTURE(adaptive.cost, full.cost);
    CHECK(adaptive.cost <= 1.02 * full.cost);
    CHECK(adaptive.cost >= full.cost - 1e-6);  // full is the optimum
    REQUIRE(adaptive.inflight_count() > 0);
    const SolveRecord& full_solve = full.solves.back();
    CHECK_FALSE(full_solve.preflight);
    CHECK(max_inflight_binaries(adaptive) < full_solve.binaries);
    int max_rows = 0;
    for (const auto& rec : adaptive.solves) {
      if (!rec.preflight) max_rows = std::max(max_rows, rec.constraints);
    }
    CHECK(max_rows < full_solve.constraints);
  }
}
