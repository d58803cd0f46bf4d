#include "planner/min_steps.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "planner/internal/limit_polytope.h"
#include "test_support.h"
#include "world/error.h"

using namespace uavrhc;

namespace {

// Largest rest-to-rest displacement in m steps of the discrete double integrator: the
// velocity samples v_j (v_0 = v_m = 0) change by at most a*dt per step and stay within
// v_max, and the displacement is the trapezoidal sum of the samples, so the pointwise largest
// profile v_j = min(a dt j, a dt (m - j), v_max) is the maximum.
double max_rest_to_rest(int m, double v_max, double a_max, double dt) {
  double d = 0.0;
  for (int j = 0; j < m; ++j) {
    const double v0 = std::min({a_max * dt * j, a_max * dt * (m - j), v_max});
    const double v1 = std::min({a_max * dt * (j + 1), a_max * dt * (m - j - 1), v_max});
    d += 0.5 * (v0 + v1) * dt;
  }
  return d;
}

int brute_force_steps(double distance, double v_max, double a_max, double dt) {
  int m = 0;
  while (max_rest_to_rest(m, v_max, a_max, dt) < distance - 1e-9) ++m;
  return m;
}

}  // namespace

TEST_CASE("1-D rest-to-rest M_min matches the bang-bang count", "[planner][min_steps]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dist(0.5, 150.0);
  for (auto [v_max, a_max, dt] :
       {std::tuple{10.0, 5.0, 1.0}, std::tuple{4.0, 3.0, 0.5}, std::tuple{12.5, 5.0, 1.0}}) {
    for (int trial = 0; trial < 8; ++trial) {
      const double d = dist(rng);
      Scene s = test::open_scene({-200, -10, -10}, {200, 10, 10}, {0, 0, 0}, {d, 0, 0});
      s.mission.vehicle.v_max = v_max;
      s.mission.vehicle.a_max = a_max;
      s.planner.dt = dt;
      INFO("d = " << d << " v_max = " << v_max << " a_max = " << a_max << " dt = " << dt);
      CHECK(minimum_steps(s) == brute_force_steps(d, v_max, a_max, dt));
    }
  }
  // Hand count for the paper's limits: the velocity profile
  // 0,5,10,5,0 (m = 4) covers 2.5+7.5+7.5+2.5 = 20 m; m = 5: 0,5,10,10,5,0 covers 30 m.
  Scene s = test::open_scene({-50, -50, -50}, {50, 50, 50}, {0, 0, 0}, {30, 0, 0});
  CHECK(minimum_steps(s) == 5);
  s.mission.goal.position.x() = 30.5;
  CHECK(minimum_steps(s) == 6);
}

TEST_CASE("3-D M_min with per-axis limits is the largest per-axis count", "[planner][min_steps]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> dist(-60.0, 60.0);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector3d g(dist(rng), dist(rng), dist(rng) / 3);
    const Scene s = test::open_scene({-70, -70, -70}, {70, 70, 70}, {0, 0, 0}, g);
    int expected = 0;
    for (int j = 0; j < 3; ++j)
      expected = std::max(expected, brute_force_steps(std::abs(g[j]), 10, 5, 1));
    CHECK(minimum_steps(s) == expected);
  }
  const Scene still = test::open_scene({-1, -1, -1}, {1, 1, 1}, {0, 0, 0}, {0, 0, 0});
  CHECK(minimum_steps(still) == 0);
}

TEST_CASE("the paper's scene one has M_min = 13 with inf limits", "[planner][min_steps]") {
  const Scene s = test::open_scene({30, -60, 0}, {105, 60, 40}, {65, -60, 0}, {98, 50, 10});
  // The N axis: 110 m; brute force gives 13 steps (the paper's M_min).
  CHECK(brute_force_steps(110, 10, 5, 1) == 13);
  CHECK(minimum_steps(s) == 13);
}

TEST_CASE("poly limits: the polytope is inscribed in the ball and contains its scaled copy",
          "[planner][min_steps][poly]") {
  CHECK(limit_polytope(4).scale == Approx(1.0 / std::sqrt(3.0)));  // the inscribed cube
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (int facets : {6, 8, 12}) {
    const LimitPolytope& poly = limit_polytope(facets);
    for (int trial = 0; trial < 2000; ++trial) {
      const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      double t = 1e9;  // farthest point of the polytope along d
      for (const auto& n : poly.normals) {
        if (n.dot(d) > 1e-12) t = std::min(t, poly.scale / n.dot(d));
      }
      REQUIRE(t <= 1.0 + 1e-9);
      REQUIRE(t >= poly.scale - 1e-12);
    }
  }
  CHECK_THROWS_AS(limit_polytope(3), Error);
  // Poly is stricter than inf: at least as many steps.
  Scene s = test::open_scene({-70, -70, -70}, {70, 70, 70}, {0, 0, 0}, {40, 40, 0});
  const int inf_steps = minimum_steps(s);
  s.mission.vehicle.limit_norm = LimitNorm::kPoly;
  CHECK(minimum_steps(s) >= inf_steps);
}
