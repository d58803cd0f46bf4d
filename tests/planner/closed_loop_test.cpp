// The flight as a closed loop (issue 31): a plant, a sensing and a controller plug in apart,
// and the loop records what was flown apart from what was planned.
#include "planner/closed_loop.h"

#include <catch2/catch.hpp>
#include <string>

#include "planner/planner.h"
#include "planner/strategy.h"
#include "test_support.h"

using namespace uavrhc;

namespace {

// The exact double integrator, then a constant displacement: a plant the planner does not know.
class OffsetPlant final : public Plant {
 public:
  explicit OffsetPlant(Eigen::Vector3d offset) : offset_(std::move(offset)) {}
  void reset(const State& start) override { x_ = start; }
  State state() const override { return x_; }
  void step(const Eigen::Vector3d& u, double dt) override {
    // Written out here, not step_dynamics(): the closed form of PAPER.md section 1.
    x_.position += dt * x_.velocity + 0.5 * dt * dt * u + offset_;
    x_.velocity += dt * u;
  }

 private:
  Eigen::Vector3d offset_;
  State x_;
};

// Holds still (never a step toward the goal): the stall limit ends its flight.
class StandStill final : public Controller {
 public:
  Command step(const Observation& o, FlightEvents&) override {
    ++calls;
    Command c;
    c.predicted = o.state;
    return c;
  }
  double distance_to_goal(const Observation& o) const override { return o.state.position.norm(); }
  int calls = 0;
};

}  // namespace

TEST_CASE("the loop ends a flight that makes no progress at stall_steps, and at max_steps",
          "[planner][closed_loop]") {
  Scene s = test::open_scene({-10, -10, -10}, {10, 10, 10}, {5, 0, 0}, {-5, 0, 0});
  ExactDoubleIntegrator plant;
  PerfectSensing sensing;
  StandStill still;
  const FlightRecord stalled = fly(plant, sensing, still, Termination{}.with_steps(100, 7), s);
  CHECK_FALSE(stalled.reached);
  CHECK(still.calls == 7);  // steps 0..6; at k = 7 no closer approach for 7 steps
  CHECK(stalled.flown.size() == 8);
  CHECK(stalled.planned.size() == 7);
  CHECK(stalled.notes ==
        "no progress: no closer approach to the goal for 7 steps (stall_steps) "
        "(k = 7)");
  StandStill again;
  const FlightRecord capped = fly(plant, sensing, again, Termination{}.with_steps(3, 7), s);
  CHECK(again.calls == 3);
  CHECK(capped.notes == "not reached after max_steps = 3 steps (k = 3)");
}

TEST_CASE("a plant the planner does not know: flown and planned recorded apart",
          "[planner][closed_loop]") {
  // An open 180 m flight; the plant drifts 1 mm east every step (within the goal tolerance of
  // 1 cm, so the flight still ends at the goal).
  const Scene s = test::open_scene({0, 0, 0}, {200, 20, 10}, {5, 10, 5}, {185, 10, 5});
  const ObstacleSet none;
  const Eigen::Vector3d drift(1e-3, 0, 0);
  OffsetPlant offset(drift);
  RunOptions options;
  options.plant = &offset;
  const RunResult r = run_strategy({"fixed", 6}, s, none, options);
  REQUIRE(r.reached);
  const auto& t = r.trajectory.samples;
  REQUIRE(t.size() >= 8);
  REQUIRE(r.planned.size() == t.size() - 1);
  std::vector<bool> solved(t.size(), false);  // the steps whose plan was made there
  for (const SolveRecord& rec : r.solves) {
    if (!rec.preflight && !rec.fallback) solved[static_cast<std::size_t>(rec.k)] = true;
  }
  int compared = 0;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    // The flown state: the plant's own rule from the flown state and the applied input.
    const double dt = s.planner.dt;
    const Eigen::Vector3d p =
        t[k].position + dt * t[k].velocity + 0.5 * dt * dt * t[k].acceleration + drift;
    CHECK((t[k + 1].position - p).norm() < 1e-9);
    // A plan made at step k predicted the double integrator from the state it observed: off by
    // one step's drift (a plan flown out to the goal drifts a step more each step).
    if (!solved[k]) continue;
    CHECK((t[k + 1].position - r.planned[k].position - drift).norm() < 1e-9);
    CHECK((t[k + 1].velocity - r.planned[k].velocity).norm() < 1e-9);
    ++compared;
  }
  CHECK(compared >= 5);
  // The same flight on the exact plant: the plan is what is flown.
  const RunResult exact = run_strategy({"fixed", 6}, s, none);
  REQUIRE(exact.reached);
  for (std::size_t k = 0; k + 1 < exact.trajectory.samples.size(); ++k) {
    CHECK((exact.trajectory.samples[k + 1].position - exact.planned[k].position).norm() < 1e-9);
  }
}
