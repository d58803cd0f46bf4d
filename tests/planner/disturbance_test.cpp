// The disturbed vehicle (issue 32): its fine-step integration against closed forms, the
// Dryden gusts' sampled statistics against their autocorrelation functions, the seeds.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "planner/disturbed_plant.h"
#include "planner/planner.h"
#include "planner/strategy.h"
#include "test_support.h"

using namespace uavrhc;

namespace {

// dv/dt = a + k (w - v), integrated by classical Runge-Kutta at a step of 1e-4 s: a reference
// that shares no code with drag_step's closed form.
State rk4(State x, const Eigen::Vector3d& a, const Eigen::Vector3d& w, double k, double t) {
  const int n = static_cast<int>(std::lround(t / 1e-4));
  const double h = t / n;
  const auto f = [&](const Eigen::Vector3d& v) -> Eigen::Vector3d { return a + k * (w - v); };
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d v = x.velocity;
    const Eigen::Vector3d k1 = f(v), k2 = f(v + 0.5 * h * k1), k3 = f(v + 0.5 * h * k2),
                          k4 = f(v + h * k3);
    // p' = v: its stages are the velocity's own.
    x.position +=
        h / 6.0 * (v + 2.0 * (v + 0.5 * h * k1) + 2.0 * (v + 0.5 * h * k2) + (v + h * k3));
    x.velocity += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

}  // namespace

TEST_CASE("with nothing on, the fine steps add up to the planner's parabola to 1e-9",
          "[planner][disturbance]") {
  DisturbedPlant plant{Disturbance{}};
  State x;
  x.position = {3, -2, 7};
  x.velocity = {0.5, 1.5, -0.25};
  plant.reset(x);
  const std::vector<Eigen::Vector3d> inputs = {{1, 0, -1}, {-0.3, 0.7, 0.2}, {0, 0, 0}, {2, -2, 1}};
  for (const Eigen::Vector3d& u : inputs) {
    plant.step(u, 1.0);
    // The closed form of a constant-acceleration step (PAPER.md section 1), written out here.
    x.position += x.velocity + 0.5 * u;
    x.velocity += u;
    CHECK((plant.state().position - x.position).norm() < 1e-9);
    CHECK((plant.state().velocity - x.velocity).norm() < 1e-9);
  }
  CHECK(plant.dense().size() == 4 * 100 + 1);  // 0.01 s steps, and the start
  CHECK(plant.dense().back().t == Approx(4.0).margin(1e-12));
}

TEST_CASE("drag and wind: the closed-form step against Runge-Kutta, and a crosswind by hand",
          "[planner][disturbance]") {
  State x;
  x.position = {1, 2, 3};
  x.velocity = {4, -1, 0.5};
  const Eigen::Vector3d a(0.3, -0.2, 1.0), w(-2, 5, 0);
  for (double k : {0.05, 0.3, 2.0}) {
    const State exact = drag_step(x, a, w, k, 0.7);
    const State ref = rk4(x, a, w, k, 0.7);
    CHECK((exact.position - ref.position).norm() < 1e-9);
    CHECK((exact.velocity - ref.velocity).norm() < 1e-9);
  }
  // A vehicle at rest, commanded nothing, in a 5 m/s crosswind with drag 0.3 1/s. Its own
  // drag cancelled (the default), the wind pushes at 0.3 * 5 = 1.5 m/s^2: after one second
  // v = 1.5 m/s, p = 0.75 m.
  Disturbance d;
  d.wind = {0, 5, 0};
  DisturbedPlant pushed(d);
  pushed.reset(State{});
  pushed.step(Eigen::Vector3d::Zero(), 1.0);
  CHECK(pushed.state().velocity.y() == Approx(1.5).epsilon(1e-12));
  CHECK(pushed.state().position.y() == Approx(0.75).epsilon(1e-12));
  CHECK(pushed.state().position.x() == 0.0);
  // Its drag not cancelled: v = w (1 - e^{-k t}), p = w (t - (1 - e^{-k t}) / k).
  d.drag_compensated = false;
  DisturbedPlant plant(d);
  plant.reset(State{});
  plant.step(Eigen::Vector3d::Zero(), 1.0);
  const double e = std::exp(-0.3);
  CHECK(plant.state().velocity.y() == Approx(5.0 * (1.0 - e)).epsilon(1e-12));
  CHECK(plant.state().position.y() == Approx(5.0 * (1.0 - (1.0 - e) / 0.3)).epsilon(1e-12));
  // Drag 0: the same wind moves nothing (a point mass feels the air only through drag).
  d.drag_per_s = 0.0;
  DisturbedPlant vacuum(d);
  vacuum.reset(State{});
  vacuum.step(Eigen::Vector3d::Zero(), 1.0);
  CHECK(vacuum.state().position.norm() == 0.0);
  CHECK_FALSE(Disturbance{}.moves_vehicle());  // the default drag, cancelled, in still air
}

TEST_CASE("the acceleration error: a scale and a bias on the commanded input",
          "[planner][disturbance]") {
  Disturbance d;
  d.accel_scale = {0.05, 0, -0.1};
  d.accel_bias = {0, 0.2, 0};
  DisturbedPlant plant(d);
  plant.reset(State{});
  plant.step({2, 1, 1}, 2.0);
  const Eigen::Vector3d a(2.1, 1.2, 0.9);
  CHECK((plant.state().velocity - 2.0 * a).norm() < 1e-12);
  CHECK((plant.state().position - 2.0 * a).norm() < 1e-9);  // a t^2 / 2 with t = 2
}

TEST_CASE("Dryden gusts: sampled variance and autocorrelation match the MIL-F-8785C forms",
          "[planner][disturbance]") {
  // T = L / V = 1 s, sampled at 0.01 s for 20,000 s: about 10^4 correlation times, so the
  // estimates' standard error is about 1.5 % of sigma^2; the tolerance is 5 %.
  const double sigma = 2.0, length = 5.0, speed = 5.0, h = 0.01;
  const int n = 2000000;
  for (DrydenAxis::Form form : {DrydenAxis::Form::kLongitudinal, DrydenAxis::Form::kVertical}) {
    NormalSource source(42);
    DrydenAxis axis(form, sigma, length, speed, h, source);
    std::vector<double> x(static_cast<std::size_t>(n));
    for (double& v : x) {
      v = axis.value();
      axis.advance();
    }
    double mean = 0;
    for (double v : x) mean += v;
    mean /= n;
    CHECK(std::abs(mean) < 0.05 * sigma);
    for (double tau : {0.0, 0.5, 1.0, 2.0, 3.0}) {
      const int lag = static_cast<int>(std::lround(tau / h));
      double r = 0;
      for (int i = 0; i + lag < n; ++i) r += x[i] * x[i + lag];
      r /= n - lag;
      INFO("form " << static_cast<int>(form) << ", tau " << tau << ": sampled " << r
                   << ", closed form " << axis.autocorrelation(tau));
      CHECK(std::abs(r - axis.autocorrelation(tau)) < 0.05 * sigma * sigma);
    }
    // The two forms differ where it shows: at tau = 2 T the vertical form is 0, the
    // longitudinal e^{-2} sigma^2.
    if (form == DrydenAxis::Form::kVertical) CHECK(axis.autocorrelation(2.0) == 0.0);
  }
}

TEST_CASE("the same seed flies the same gusts, another seed others", "[planner][disturbance]") {
  Disturbance d;
  d.gust_sigma = {1, 1, 0.5};
  d.drag_per_s = 0.3;
  const auto flight = [&d](std::uint64_t seed) {
    d.seed = seed;
    DisturbedPlant plant(d);
    plant.reset(State{});
    for (int k = 0; k < 20; ++k) plant.step({0.1, 0, 0}, 1.0);
    return plant.dense();
  };
  const auto a = flight(7), b = flight(7), c = flight(8);
  REQUIRE(a.size() == b.size());
  bool same = true, differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    same = same && a[i].state.position == b[i].state.position;
    differs = differs || (a[i].state.position - c[i].state.position).norm() > 1e-3;
  }
  CHECK(same);
  CHECK(differs);
}

TEST_CASE("measurement noise: zero-mean, its standard deviation, the true state untouched",
          "[planner][disturbance]") {
  Disturbance d;
  d.noise_position_m = 0.2;
  d.noise_velocity_m_s = 0.05;
  NoisySensing sensing(d);
  ExactDoubleIntegrator plant;
  State x;
  x.position = {10, 20, 30};
  plant.reset(x);
  double sum = 0, sum2 = 0, vsum2 = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const Observation o = sensing.observe(k, plant);
    const double e = o.state.position.x() - 10.0;
    sum += e;
    sum2 += e * e;
    vsum2 += o.state.velocity.y() * o.state.velocity.y();
  }
  CHECK(std::abs(sum / n) < 0.01);
  CHECK(std::sqrt(sum2 / n) == Approx(0.2).epsilon(0.03));
  CHECK(std::sqrt(vsum2 / n) == Approx(0.05).epsilon(0.03));
  CHECK(plant.state().position == x.position);
}

TEST_CASE("the planner on an undisturbed DisturbedPlant flies its plan to 1e-9",
          "[planner][disturbance]") {
  const Scene s = test::open_scene({0, 0, 0}, {200, 20, 10}, {5, 10, 5}, {185, 10, 5});
  const ObstacleSet none;
  DisturbedPlant plant{Disturbance{}};
  RunOptions options;
  options.plant = &plant;
  const RunResult r = run_strategy({"fixed", 6}, s, none, options);
  const RunResult exact = run_strategy({"fixed", 6}, s, none);
  REQUIRE(r.reached);
  REQUIRE(r.trajectory.samples.size() == exact.trajectory.samples.size());
  for (std::size_t k = 0; k + 1 < r.trajectory.samples.size(); ++k) {
    CHECK((r.trajectory.samples[k + 1].position - r.planned[k].position).norm() < 1e-9);
    CHECK((r.trajectory.samples[k].position - exact.trajectory.samples[k].position).norm() < 1e-9);
  }
}

TEST_CASE("a crosswind: each step pushed by what the estimate has not yet learnt, by hand",
          "[planner][disturbance]") {
  // An open flight; a 5 m/s wind across it (+y), drag 0.3 1/s cancelled for the vehicle's own
  // speed: the wind's push is 1.5 m/s^2, whatever the state. The controller's estimate starts
  // at 0 and moves half-way to what each step implies, so the push it has not learnt at step k
  // is r_k = 1.5 / 2^k, and one step of dt = 1 s leaves the vehicle r_k / 2 m and r_k m/s off
  // its plan (toward +y).
  Scene s = test::open_scene({0, 0, 0}, {100, 30, 10}, {5, 9, 5}, {95, 9, 5});
  s.disturbance.wind = {0, 5, 0};
  const RunResult r = run_strategy({"fixed", 8}, s, ObstacleSet{});
  INFO(r.reason);
  REQUIRE(r.reached);
  const auto& t = r.trajectory.samples;
  REQUIRE(r.planned.size() == t.size() - 1);
  REQUIRE(t.size() >= 10);
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    const double unlearnt = 1.5 / std::pow(2.0, static_cast<double>(k));
    const Eigen::Vector3d dp = t[k + 1].position - r.planned[k].position;
    const Eigen::Vector3d dv = t[k + 1].velocity - r.planned[k].velocity;
    CHECK((dp - Eigen::Vector3d(0, 0.5 * unlearnt, 0)).norm() < 1e-9);
    CHECK((dv - Eigen::Vector3d(0, unlearnt, 0)).norm() < 1e-9);
  }
  CHECK(r.max_deviation_m() == Approx(0.75).margin(1e-9));
  // The dense path at 0.01 s: the flown samples are on it.
  REQUIRE(r.flown_dense.size() == 100 * (t.size() - 1) + 1);
  for (std::size_t k = 0; k < t.size(); ++k) {
    CHECK((r.flown_dense[100 * k].state.position - t[k].position).norm() < 1e-9);
  }
  // Undisturbed: the flight is its plan.
  s.disturbance = Disturbance{};
  const RunResult calm = run_strategy({"fixed", 8}, s, ObstacleSet{});
  CHECK(calm.max_deviation_m() < 1e-9);
  CHECK(calm.flown_dense.empty());
}

TEST_CASE("robust tightening: along the same wall the flown path never enters the margin",
          "[planner][disturbance][robust]") {
  // A wall (already inflated: its faces are the vehicle centre's limit) at y >= 9.5 along the
  // straight line from start to goal at y = 9, and a 4 m/s wind toward it: the push is
  // 1.2 m/s^2, so the first step, before the controller's estimate has learnt it, carries the
  // vehicle 0.6 m, past the face 0.5 m away. Against the estimate (within the bound) a step's
  // error is at most w = 2 (0.6 m, 1.2 m/s). By hand (robust_margins.h): positions tightened
  // 1.2 m at step 1 and 2.4 m from step 2, velocities 2.4 and 4.8 m/s, inputs 4.8 and
  // 7.2 m/s^2 (u_0 not at all): the vehicle has a_max = 10.
  Scene s = test::open_scene({0, 0, 0}, {100, 30, 10}, {5, 9, 5}, {95, 9, 5});
  s.planner.goal_tol_position = 1.0;
  s.planner.goal_tol_velocity = 2.0;
  const ObstacleSet wall =
      test::boxes({Eigen::AlignedBox3d(Eigen::Vector3d(20, 9.5, 0), Eigen::Vector3d(80, 20, 10))});
  s.mission.vehicle.a_max = 10.0;
  s.disturbance.wind = {0, 4, 0};
  s.planner.robust = true;
  const RunResult r = run_strategy({"fixed", 8}, s, wall);
  INFO(r.reason);
  CHECK(r.reached);
  int solved = 0;
  for (const SolveRecord& rec : r.solves) {
    if (rec.preflight) continue;
    CHECK(rec.status == SolveStatus::kOptimal);  // every problem feasible, and proven
    CHECK_FALSE(rec.fallback);
    ++solved;
  }
  CHECK(solved >= 10);
  double deepest = -1e9;
  for (const TimedState& x : r.flown_dense) {
    const Eigen::Vector3d& p = x.state.position;
    if (p.x() > 20 && p.x() < 80) deepest = std::max(deepest, p.y() - 9.5);
  }
  INFO("closest to the inflated face: " << -deepest << " m");
  CHECK(deepest < 0.0);
  // The map and the speed limit hold for the flown path too.
  for (const TimedState& x : r.flown_dense) {
    CHECK(s.world.map.exteriorDistance(x.state.position) <= 1e-9);
    CHECK(x.state.velocity.lpNorm<Eigen::Infinity>() <= s.mission.vehicle.v_max + 1e-9);
  }
  // The same flight without the tightening: pushed into the margin, and from inside it the
  // problems are infeasible.
  s.planner.robust = false;
  const RunResult bare = run_strategy({"fixed", 8}, s, wall);
  double bare_deepest = -1e9;
  for (const TimedState& x : bare.flown_dense) {
    const Eigen::Vector3d& p = x.state.position;
    if (p.x() > 20 && p.x() < 80) bare_deepest = std::max(bare_deepest, p.y() - 9.5);
  }
  CHECK(bare_deepest > 0.0);
}

TEST_CASE("the scene file's disturbance: every field read, bad values refused by pointer",
          "[planner][disturbance][scene]") {
  const std::string base = R"({"map": {"min": [0, 0, 0], "max": [100, 100, 50]},
    "start": {"position": [5, 5, 0]}, "goal": {"position": [95, 95, 10]},
    "planner": {"robust": true}, "disturbance": )";
  const Scene s = parse_scene(base + R"({"wind_m_s": [1, -2, 0.5],
      "gust": {"sigma_m_s": [1, 1, 0.5], "length_m": [100, 100, 50], "speed_m_s": 4},
      "accel_bias_m_s2": [0, 0, -0.1], "accel_scale": [0.05, 0.05, 0], "drag_per_s": 0.4,
      "drag_compensated": false, "noise": {"position_m": 0.1, "velocity_m_s": 0.05},
      "seed": 17, "step_s": 0.02, "bound_sigmas": 2.5}})",
                              "s.json");
  const Disturbance& d = s.disturbance;
  CHECK(s.planner.robust);
  CHECK(d.wind == Eigen::Vector3d(1, -2, 0.5));
  CHECK(d.gust_sigma == Eigen::Vector3d(1, 1, 0.5));
  CHECK(d.gust_length == Eigen::Vector3d(100, 100, 50));
  CHECK(d.gust_speed_m_s == 4.0);
  CHECK(d.accel_bias == Eigen::Vector3d(0, 0, -0.1));
  CHECK(d.accel_scale == Eigen::Vector3d(0.05, 0.05, 0));
  CHECK(d.drag_per_s == 0.4);
  CHECK_FALSE(d.drag_compensated);
  CHECK(d.noise_position_m == 0.1);
  CHECK(d.noise_velocity_m_s == 0.05);
  CHECK(d.seed == 17);
  CHECK(d.step_s == 0.02);
  CHECK(d.bound_sigmas == 2.5);
  // Absent: no disturbance at all.
  const Scene calm = parse_scene(base.substr(0, base.find(R"(, "disturbance")")) + "}", "s.json");
  CHECK_FALSE(calm.disturbance.active());
  const auto refused = [&](const std::string& field, const std::string& message) {
    CHECK_THROWS_WITH(parse_scene(base + field + "}", "s.json"), Catch::Contains(message));
  };
  refused(R"({"wind_m_s": [1, 2]})", "s.json: /disturbance/wind_m_s: expected");
  refused(R"({"gust": {"sigma_m_s": [1, -1, 0]}})",
          "s.json: /disturbance/gust/sigma_m_s: expected three numbers, each in [0, 50]");
  refused(R"({"step_s": 0.5, "x": 1})", "s.json: /disturbance/x: unknown field");
  refused(R"({"gust": {"sigma": 1}})", "s.json: /disturbance/gust/sigma: unknown field");
}

TEST_CASE("a flown path past the trajectory's row cap is refused before planning",
          "[planner][disturbance][scene]") {
  // dt = 10 s at the finest step, 1e-4 s: 100,000 fine steps a step, over 200 steps 2e7 samples
  // (1.1 GB of states); the cap is a trajectory file's 100,000 rows.
  Scene s = test::open_scene({0, 0, 0}, {100, 30, 10}, {5, 9, 5}, {95, 9, 5});
  s.world.file = "s.json";
  s.planner.dt = 10.0;
  s.disturbance.wind = {0, 1, 0};
  s.disturbance.step_s = 1e-4;
  CHECK_THROWS_WITH(run_strategy({"fixed", 8}, s, ObstacleSet{}),
                    Catch::Contains("s.json: /disturbance/step_s: 0.0001 s gives 20000001 fine "
                                    "steps over /planner/max_steps = 200") &&
                        Catch::Contains("at most 100000"));
  // Under the cap it flies: 400 fine steps of 0.025 s a step over 200 steps, 80,001 rows.
  s.disturbance.step_s = 0.025;
  CHECK_NOTHROW(validate_query(s, ObstacleSet{}));
}
