// Collision verification against exact references written here (never against FCL):
// point/segment-to-box distance (the distance to a convex set is convex along a line, so a
// ternary search finds its minimum), point-to-triangle distance (Ericson's closed form), and the
// parabola's minimum distance by golden-section search on short sub-intervals.
#include "world/collision_check.h"

#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "world/error.h"
#include "world/mesh.h"
#include "world/trajectory.h"

namespace uavrhc {
namespace {

using Vec3 = Eigen::Vector3d;
using Box = Eigen::AlignedBox3d;

constexpr double kInf = std::numeric_limits<double>::infinity();
// FCL's GJK distance is good to ~1e-6 m; the references are better than 1e-9 m.
constexpr double kSlack = 1e-7;

// ---- references --------------------------------------------------------------------------

double point_box_distance(const Vec3& x, const Box& box) {
  return (x - x.cwiseMax(box.min()).cwiseMin(box.max())).norm();
}

/// Convex in s, so ternary search converges to the minimum (0 when the segment enters the box).
double segment_box_distance(const Vec3& a, const Vec3& b, const Box& box) {
  double lo = 0.0, hi = 1.0;
  auto f = [&](double s) { return point_box_distance(a + s * (b - a), box); };
  for (int i = 0; i < 200; ++i) {
    const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
    (f(m1) < f(m2) ? hi : lo) = (f(m1) < f(m2) ? m2 : m1);
  }
  return std::min({f(0.0), f(1.0), f(0.5 * (lo + hi))});
}

/// Ericson, Real-Time Collision Detection, 5.1.5.
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double point_mesh_distance(const Vec3& p, const TriangleMesh& mesh) {
  double best = kInf;
  for (const auto& t : mesh.triangles) {
    const Vec3 q =
        closest_on_triangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
    best = std::min(best, (p - q).norm());
  }
  return best;
}

Vec3 parabola(const TrajectorySample& s, double tau) {
  return s.position + s.velocity * tau + 0.5 * s.acceleration * tau * tau;
}

/// Minimum over the trajectory of f(centre): golden-section search on 32 sub-intervals per
/// step (each nearly straight, where the distance to a convex piece is unimodal).
template <typename F>
double min_along(const Trajectory& trajectory, F f) {
  double best = kInf;
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int k = 0; k < trajectory.steps(); ++k) {
    const TrajectorySample& s = trajectory.samples[k];
    const int parts = 32;
    for (int j = 0; j < parts; ++j) {
      double lo = trajectory.dt * j / parts, hi = trajectory.dt * (j + 1) / parts;
      best = std::min({best, f(parabola(s, lo)), f(parabola(s, hi))});
      double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
      double f1 = f(parabola(s, x1)), f2 = f(parabola(s, x2));
      for (int i = 0; i < 60; ++i) {
        if (f1 < f2) {
          hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = f(parabola(s, x1));
        } else {
          lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = f(parabola(s, x2));
        }
      }
      best = std::min({best, f1, f2});
    }
  }
  return best;
}

// ---- helpers ----------------------------------------------------------------------------

/// Samples of the motion from p0, v0 under the given accelerations (one per step).
Trajectory make_trajectory(const Vec3& p0, const Vec3& v0, const std::vector<Vec3>& accel,
                           double dt, double t0 = 0.0) {
  Trajectory trajectory;
  trajectory.dt = dt;
  Vec3 p = p0, v = v0;
  for (size_t k = 0; k <= accel.size(); ++k) {
    TrajectorySample s;
    s.k = static_cast<int>(k);
    s.t = t0 + dt * static_cast<double>(k);
    s.position = p;
    s.velocity = v;
    s.acceleration = k < accel.size() ? accel[k] : Vec3::Zero();
    trajectory.samples.push_back(s);
    p = p + v * dt + 0.5 * s.acceleration * dt * dt;
    v = v + s.acceleration * dt;
  }
  return trajectory;
}

Trajectory chord(const Vec3& a, const Vec3& b, double dt = 1.0) {
  return make_trajectory(a, (b - a) / dt, {Vec3::Zero()}, dt);
}

Building box_building(const std::string& name, const Box& box) {
  Building building;
  building.name = name;
  building.mesh = box_mesh(box);
  return building;
}

/// A closed, convex house: a box with a gable roof (ridge along x), outward triangles.
Building house(const std::string& name, const Vec3& lo, const Vec3& hi, double ridge) {
  Building b;
  b.name = name;
  const double xm = lo.x(), xM = hi.x(), ym = lo.y(), yM = hi.y(), z0 = lo.z(), z1 = hi.z();
  const double yc = 0.5 * (ym + yM);
  b.mesh.vertices = {{xm, ym, z0}, {xM, ym, z0}, {xM, yM, z0}, {xm, yM, z0},    {xm, ym, z1},
                     {xM, ym, z1}, {xM, yM, z1}, {xm, yM, z1}, {xm, yc, ridge}, {xM, yc, ridge}};
  b.mesh.triangles = {{0, 3, 2}, {0, 2, 1},                             // floor
                      {0, 1, 5}, {0, 5, 4}, {2, 3, 7},     {2, 7, 6},   // long walls
                      {1, 2, 6}, {1, 6, 5}, {1 + 4, 6, 9},              // east wall + gable
                      {3, 0, 4}, {3, 4, 7}, {7, 4, 8},                  // west wall + gable
                      {4, 5, 9}, {4, 9, 8}, {6, 7, 8},     {6, 8, 9}};  // roof
  return b;
}

/// Signed distance to a convex closed mesh: negative inside (every face plane has x behind it).
double convex_signed_distance(const Vec3& x, const TriangleMesh& mesh) {
  double worst_plane = -kInf;
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    worst_plane = std::max(worst_plane, (b - a).cross(c - a).normalized().dot(x - a));
  }
  const double d = point_mesh_distance(x, mesh);
  return worst_plane < 0.0 ? -d : d;
}

bool names_contain(const VerificationReport& report, const std::string& name) {
  return std::any_of(report.contacts.begin(), report.contacts.end(),
                     [&](const Contact& c) { return c.obstacle == name; });
}

const Box kUnit(Vec3(0, 0, 0), Vec3(1, 1, 1));

}  // namespace

// ---- hand-built cases --------------------------------------------------------------------

TEST_CASE("a chord clipping a box corner by 1 cm collides, 1 cm clear does not",
          "[world][collision]") {
  const double r = 0.5;
  const Vec3 corner(1, 1, 1);
  const Vec3 normal = Vec3(1, 1, 1).normalized();
  const Vec3 along = Vec3(1, -1, 0).normalized();
  const CollisionChecker as_box({kUnit}, {"unit"});
  const CollisionChecker as_mesh({box_building("unit", kUnit)});
  for (double miss : {-0.01, 0.01}) {
    const Vec3 c = corner + (r + miss) * normal;
    const Trajectory t = chord(c - 3.0 * along, c + 3.0 * along);
    REQUIRE(segment_box_distance(t.samples[0].position, t.samples[1].position, kUnit) ==
            Approx(r + miss).margin(1e-9));
    for (const CollisionChecker* checker : {&as_box, &as_mesh}) {
      const VerificationReport report = checker->verify(t, {r, 1e-3, true, 100});
      CHECK(report.collision_free == (miss > 0));
      if (miss > 0) {
        CHECK(report.min_clearance_m == Approx(miss).margin(1e-3));
        CHECK(report.min_clearance_m <= miss + kSlack);
        CHECK(report.min_clearance_obstacle == "unit");
        CHECK((report.min_clearance_point - corner).norm() < 1e-3);
        CHECK(report.min_clearance_t == Approx(0.5).margin(1e-3));
      } else {
        REQUIRE(report.contacts.size() == 1);
        CHECK(report.contacts[0].obstacle == "unit");
        CHECK(report.contacts[0].depth == Approx(0.01).margin(1e-3));
        CHECK_FALSE(report.contacts[0].inside);
        CHECK(report.min_clearance_m == Approx(-0.01).margin(1e-3));
        CHECK_FALSE(report.touches_only_at_start);
      }
    }
  }
}

TEST_CASE("two clear samples whose parabola bulges into a box between them collide",
          "[world][collision]") {
  const double r = 0.5;
  const Box box(Vec3(-1, -1, 0), Vec3(1, 1, 2));
  // z(tau) = 3 - 4 tau + 4 tau^2: z = 3 at both samples, 2 (the roof) at tau = 0.5.
  const Trajectory t = make_trajectory({-3, 0, 3}, {6, 0, -4}, {Vec3(0, 0, 8)}, 1.0);
  REQUIRE(t.samples[1].position.isApprox(Vec3(3, 0, 3)));
  REQUIRE(point_box_distance(t.samples[0].position, box) > r + 1.0);
  REQUIRE(point_box_distance(t.samples[1].position, box) > r + 1.0);
  REQUIRE(segment_box_distance(t.samples[0].position, t.samples[1].position, box) ==
          Approx(1.0));  // the chord alone is clear by 0.5 m
  const CollisionChecker as_box({box}, {"roof"});
  const CollisionChecker as_mesh({box_building("roof", box)});
  for (const CollisionChecker* checker : {&as_box, &as_mesh}) {
    const VerificationReport report = checker->verify(t, {r, 1e-3, true, 100});
    REQUIRE_FALSE(report.collision_free);
    REQUIRE(report.contacts.size() == 1);
    const Contact& c = report.contacts[0];
    CHECK(c.k == 0);
    CHECK(c.obstacle == "roof");
    // Reference first contact: scan, then bisect distance(p(tau)) = r.
    auto gap = [&](double tau) { return point_box_distance(parabola(t.samples[0], tau), box) - r; };
    double lo = 0.0, hi = 0.0;
    while (gap(hi) > 0.0) lo = hi, hi += 1e-4;
    for (int i = 0; i < 60; ++i) (gap(0.5 * (lo + hi)) > 0.0 ? lo : hi) = 0.5 * (lo + hi);
    // Early by at most the time to close eps (speed here is > 4 m/s), never late.
    CHECK(c.t <= hi + 1e-6);
    CHECK(c.t >= hi - 1e-3);
    CHECK(c.depth == Approx(0.5).margin(1e-3));  // the centre just touches the roof
    CHECK(point_box_distance(c.point, box) < 1e-9);
    CHECK((parabola(t.samples[0], c.t) - c.point).norm() == Approx(r).margin(2e-3));
  }
}

TEST_CASE("a sweep wholly inside a closed building collides", "[world][collision]") {
  const Box box(Vec3(0, 0, 0), Vec3(10, 10, 10));
  const Trajectory t = chord({3, 3, 3}, {6, 6, 6});
  const CollisionChecker as_box({box}, {"hall"});
  const CollisionChecker as_mesh({box_building("hall", box)});
  for (const CollisionChecker* checker : {&as_box, &as_mesh}) {
    const VerificationReport report = checker->verify(t, {0.5, 1e-3, true, 100});
    REQUIRE_FALSE(report.collision_free);
    REQUIRE(report.contacts.size() == 1);
    CHECK(report.contacts[0].inside);
    CHECK(report.contacts[0].obstacle == "hall");
    CHECK(report.contacts[0].t == 0.0);
    // Deepest at (5, 5, 5), 5 m from every face.
    CHECK(report.contacts[0].depth == Approx(0.5 + 5.0).margin(1e-6));
    CHECK(report.min_clearance_m == Approx(-5.5).margin(1e-6));
    CHECK(report.touches_only_at_start);  // it starts inside
  }
  // Open meshes get no inside test: the same box without its roof is not "inside".
  Building open = box_building("open", box);
  open.mesh.triangles.erase(open.mesh.triangles.begin() + 2, open.mesh.triangles.begin() + 4);
  CHECK(CollisionChecker({open}).verify(t, {0.5, 1e-3, true, 100}).collision_free);
}

TEST_CASE("a trajectory that only touches at the start is reported as such", "[world][collision]") {
  const double r = 0.5;
  // Starts 0.3 m from the east face (inside the sphere) and flies east.
  const Trajectory away =
      make_trajectory({1.3, 0.5, 0.5}, {1, 0, 0}, {Vec3::Zero(), Vec3(0, 0.5, 0)}, 1.0, 10.0);
  const CollisionChecker checker({box_building("unit", kUnit)});
  const VerificationReport report = checker.verify(away, {r, 1e-3, true, 100});
  REQUIRE_FALSE(report.collision_free);
  CHECK(report.touches_only_at_start);
  REQUIRE(report.contacts.size() == 1);
  CHECK(report.contacts[0].k == 0);
  CHECK(report.contacts[0].t == 10.0);
  CHECK(report.contacts[0].depth == Approx(0.2).margin(1e-6));
  CHECK(report.contacts[0].point.isApprox(Vec3(1, 0.5, 0.5)));

  // The same start, then a second building later: not only at the start.
  const Box later(Vec3(3.2, 0, 0), Vec3(4, 1, 1));
  const CollisionChecker two({box_building("unit", kUnit), box_building("later", later)});
  const VerificationReport both = two.verify(away, {r, 1e-3, true, 100});
  REQUIRE(both.contacts.size() == 2);
  CHECK_FALSE(both.touches_only_at_start);
  CHECK(both.contacts[1].obstacle == "later");
  CHECK(both.contacts[1].k == 1);
  // x(t) = 2.3 + (t - 11) reaches 3.2 - 0.5 = 2.7 at t = 11.4.
  CHECK(both.contacts[1].t == Approx(11.4).margin(1e-3));
  CHECK(both.contacts[1].t <= 11.4 + 1e-6);

  // A clear trajectory is not "touching at the start".
  const VerificationReport clear =
      checker.verify(chord({2, 0.5, 0.5}, {5, 0.5, 0.5}), {r, 1e-3, true, 100});
  CHECK(clear.collision_free);
  CHECK_FALSE(clear.touches_only_at_start);
  CHECK(clear.min_clearance_m == Approx(0.5).margin(1e-3));
  CHECK(clear.min_clearance_t == Approx(0.0).margin(1e-6));
}

TEST_CASE("a hovering vehicle (zero-length chords) and a single sample are spheres",
          "[world][collision]") {
  const CollisionChecker checker({kUnit}, {"unit"});
  for (double gap : {0.49, 0.51}) {
    const Trajectory hover =
        make_trajectory({0.5, 0.5, 1.0 + gap}, Vec3::Zero(), {Vec3::Zero(), Vec3::Zero()}, 1.0);
    Trajectory single = hover;
    single.samples.resize(1);
    for (const Trajectory* t : std::vector<const Trajectory*>{&hover, &single}) {
      const VerificationReport report = checker.verify(*t, {0.5, 1e-3, true, 100});
      CHECK(report.collision_free == (gap > 0.5));
      CHECK(report.min_clearance_m == Approx(gap - 0.5).margin(1e-3));
    }
  }
}

TEST_CASE("contacts are listed per building and episode, up to max_contacts",
          "[world][collision]") {
  // A row of five boxes along x, flown through at their mid height.
  std::vector<Box> boxes;
  std::vector<std::string> names;
  for (int i = 0; i < 5; ++i) {
    boxes.emplace_back(Vec3(4.0 * i, 0, 0), Vec3(4.0 * i + 1, 1, 1));
    names.push_back("b" + std::to_string(i));
  }
  const Trajectory t =
      make_trajectory({-2, 0.5, 0.5}, {2, 0, 0}, std::vector<Vec3>(12, Vec3::Zero()), 1.0);
  const CollisionChecker checker(boxes, names);
  const VerificationReport all = checker.verify(t, {0.25, 1e-3, true, 100});
  REQUIRE(all.contacts.size() == 5);
  for (int i = 0; i < 5; ++i) {
    CHECK(all.contacts[i].obstacle == names[i]);
    const double t_contact = (4.0 * i - 0.25 + 2.0) / 2.0;  // x = -2 + 2 t reaches the face
    CHECK(all.contacts[i].t == Approx(t_contact).margin(1e-3));
    CHECK(all.contacts[i].k == static_cast<int>(std::floor(t_contact)));
    CHECK(all.contacts[i].inside);
    CHECK(all.contacts[i].depth == Approx(0.25 + 0.5).margin(1e-6));  // at the box centre
  }
  const VerificationReport two = checker.verify(t, {0.25, 1e-3, true, 2});
  CHECK(two.contacts.size() == 2);
  CHECK_FALSE(two.collision_free);
  // None listed: the verdict and the deepest point still come from the first episode (the
  // sphere's centre passes through b0's centre: 0.25 + 0.5 deep).
  const VerificationReport none = checker.verify(t, {0.25, 1e-3, true, 0});
  CHECK(none.contacts.empty());
  CHECK_FALSE(none.collision_free);
  CHECK(none.min_clearance_obstacle == names[0]);
  CHECK(none.min_clearance_m == Approx(-0.75).margin(1e-6));
}

TEST_CASE("bad input throws uavrhc::Error", "[world][collision]") {
  REQUIRE_THROWS_WITH(CollisionChecker({kUnit}, {}), Catch::Contains("1 boxes but 0 names"));
  REQUIRE_THROWS_WITH(CollisionChecker({Box()}, {"empty"}), Catch::Contains("box 'empty'"));
  const CollisionChecker checker({kUnit}, {"unit"});
  REQUIRE_THROWS_WITH(checker.verify(Trajectory{}, {}), Catch::Contains("no samples"));
  const Trajectory t = chord({5, 5, 5}, {6, 6, 6});
  REQUIRE_THROWS_WITH(checker.verify(t, {-1.0, 1e-3, true, 100}), Catch::Contains("radius"));
  REQUIRE_THROWS_WITH(checker.verify(t, {0.5, 0.0, true, 100}), Catch::Contains("tolerance"));
  Building broken = box_building("broken", kUnit);
  broken.mesh.triangles[0][1] = 99;
  REQUIRE_THROWS_AS(CollisionChecker({broken}), Error);
}

// ---- random cases ------------------------------------------------------------------------

TEST_CASE("random chords against random boxes agree with the closed form outside the band",
          "[world][collision]") {
  std::mt19937 rng(20170526);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  const double eps = 1e-3;
  int decided = 0, collisions = 0, band = 0;
  int verdict_errors = 0, clearance_errors = 0;
  for (int n = 0; n < 10000; ++n) {
    const Vec3 half(uniform(0.2, 3), uniform(0.2, 3), uniform(0.2, 3));
    const Vec3 centre(uniform(-5, 5), uniform(-5, 5), uniform(-5, 5));
    const Box box(centre - half, centre + half);
    const double r = uniform(0.05, 1.0);
    // Aim at a point on a corner, an edge or a face, passing it at about the radius on the
    // outside (along the outward normal cone there, made square to the chord).
    Vec3 target, outward = Vec3::Zero();
    for (int i = 0; i < 3; ++i) {
      int mode = static_cast<int>(rng() % 3);  // 0: low side, 1: high side, 2: in between
      if (i == 2 && outward.isZero()) mode = static_cast<int>(rng() % 2);
      target[i] = mode == 0   ? box.min()[i]
                  : mode == 1 ? box.max()[i]
                              : uniform(box.min()[i], box.max()[i]);
      if (mode < 2) outward[i] = (mode == 0 ? -1.0 : 1.0) * uniform(0.2, 1.0);
    }
    Vec3 dir(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    dir.normalize();
    Vec3 off = outward + 0.3 * Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    off -= off.dot(dir) * dir;
    off = off.normalized() * r * uniform(0.5, 1.5);
    const Vec3 mid = target + off;
    const double len = n % 20 == 0 ? 0.0 : uniform(0.1, 6.0);  // some spheres
    const double shift = uniform(-0.5, 0.5) * len;
    const Vec3 a = mid + (shift - 0.5 * len) * dir, b = mid + (shift + 0.5 * len) * dir;
    const double d = segment_box_distance(a, b, box);

    const Trajectory t = chord(a, b, uniform(0.2, 2.0));
    const CollisionChecker as_box({box}, {"box"});
    const CollisionChecker as_mesh({box_building("box", box)});
    for (const CollisionChecker* checker : {&as_box, &as_mesh}) {
      const VerificationReport report = checker->verify(t, {r, eps, true, 100});
      if (std::abs(d - r) <= eps) {
        ++band;
        continue;
      }
      ++decided;
      const bool expect_free = d > r;
      if (!expect_free) ++collisions;
      if (report.collision_free != expect_free) {
        ++verdict_errors;
        continue;
      }
      // Clearance: reported <= true <= reported + eps when clear; minus the depth (r - d)
      // otherwise, and at most -r when the centre enters the box.
      const double truth = d - r;
      const bool ok = expect_free || d > 1e-9 ? report.min_clearance_m <= truth + kSlack &&
                                                    report.min_clearance_m >= truth - eps - kSlack
                                              : report.min_clearance_m <= -r + kSlack;
      if (!ok) {
        if (++clearance_errors > 5) continue;
        WARN("case " << n << " d=" << d << " r=" << r << " free=" << expect_free << " reported="
                     << report.min_clearance_m << " mesh=" << (checker == &as_mesh));
      }
    }
  }
  INFO("decided " << decided << ", collisions " << collisions << ", in band " << band);
  CHECK(verdict_errors == 0);
  CHECK(clearance_errors == 0);
  CHECK(decided > 19000);
  CHECK(collisions > 4000);
  CHECK(decided - collisions > 4000);
}

TEST_CASE("random parabolas against random boxes agree with the reference outside the band",
          "[world][collision]") {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  int decided = 0, collisions = 0, verdict_errors = 0, clearance_errors = 0;
  for (int n = 0; n < 2000; ++n) {
    const Vec3 half(uniform(0.2, 3), uniform(0.2, 3), uniform(0.2, 3));
    const Box box(-half, half);
    const double r = uniform(0.1, 1.0);
    const double eps = n % 2 == 0 ? 1e-3 : 1e-2;
    const double dt = uniform(0.3, 2.0);
    // Start beside the box, fly past it with a random, sizeable acceleration.
    const Vec3 p0 = Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)).normalized() *
                    (half.norm() + uniform(0.5, 3.0));
    const Vec3 v0 = (Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)) * 0.5 - p0) / dt;
    const Vec3 acc = Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)) * 8.0 / (dt * dt);
    const Trajectory t = make_trajectory(p0, v0, {acc, -acc}, dt);
    const double d = min_along(t, [&](const Vec3& x) { return point_box_distance(x, box); });
    const CollisionChecker as_box({box}, {"box"});
    const CollisionChecker as_mesh({box_building("box", box)});
    for (const CollisionChecker* checker : {&as_box, &as_mesh}) {
      const VerificationReport report = checker->verify(t, {r, eps, true, 100});
      if (std::abs(d - r) <= eps) continue;
      ++decided;
      const bool expect_free = d > r;
      collisions += expect_free ? 0 : 1;
      if (report.collision_free != expect_free) {
        ++verdict_errors;
        continue;
      }
      if (expect_free && !(report.min_clearance_m <= d - r + kSlack &&
                           report.min_clearance_m >= d - r - eps - kSlack)) {
        ++clearance_errors;
        WARN("case " << n << " d=" << d << " r=" << r << " eps=" << eps << " reported="
                     << report.min_clearance_m << " mesh=" << (checker == &as_mesh));
      }
    }
  }
  INFO("decided " << decided << ", collisions " << collisions);
  CHECK(verdict_errors == 0);
  CHECK(clearance_errors == 0);
  CHECK(collisions > 500);
  CHECK(decided - collisions > 500);
}

TEST_CASE("random trajectories through a multi-building mesh city", "[world][collision]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  std::vector<Building> city;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const Vec3 lo(15.0 * i + uniform(0, 3), 15.0 * j + uniform(0, 3), 0);
      const Vec3 size(uniform(4, 9), uniform(4, 9), uniform(5, 25));
      const std::string name = "b" + std::to_string(i) + std::to_string(j);
      if ((i + j) % 3 == 0) {
        city.push_back(house(name, lo, lo + size, lo.z() + size.z() + uniform(1, 4)));
      } else {
        city.push_back(box_building(name, Box(lo, lo + size)));
      }
    }
  }
  // The references: signed distance of the centre to each (convex) building.
  const double r = 0.5, eps = 1e-3;
  const CollisionChecker checker(city);
  int free_runs = 0, colliding_runs = 0, errors = 0;
  for (int run = 0; run < 40; ++run) {
    const Vec3 p0(uniform(-5, 60), uniform(-5, 60), uniform(2, 30));
    const Vec3 v0(uniform(-4, 4), uniform(-4, 4), uniform(-1, 1));
    std::vector<Vec3> accel;
    for (int k = 0; k < 12; ++k) {
      accel.emplace_back(uniform(-2, 2), uniform(-2, 2), uniform(-1, 1));
    }
    const Trajectory t = make_trajectory(p0, v0, accel, 1.0);
    const VerificationReport report = checker.verify(t, {r, eps, true, 1000});
    double nearest = kInf;
    for (const Building& b : city) {
      const double d =
          min_along(t, [&](const Vec3& x) { return convex_signed_distance(x, b.mesh); });
      nearest = std::min(nearest, d);
      if (d < r - eps && !names_contain(report, b.name)) {
        ++errors;
        UNSCOPED_INFO("run " << run << ": missed " << b.name << " at distance " << d);
      }
      if (d > r + eps && names_contain(report, b.name)) {
        ++errors;
        UNSCOPED_INFO("run " << run << ": false contact " << b.name << " at distance " << d);
      }
    }
    if (std::abs(nearest - r) <= eps) continue;
    if (nearest > r) {
      ++free_runs;
      CHECK(report.collision_free);
      CHECK(report.min_clearance_m <= nearest - r + kSlack);
      CHECK(report.min_clearance_m >= nearest - r - eps - kSlack);
      CHECK(report.min_clearance_k >= 0);
      CHECK(report.min_clearance_k < t.steps());
    } else {
      ++colliding_runs;
      CHECK_FALSE(report.collision_free);
      for (const Contact& c : report.contacts) {
        const Building& b = *std::find_if(city.begin(), city.end(),
                                          [&](const Building& x) { return x.name == c.obstacle; });
        // The witness point lies on the building's surface.
        CHECK(point_mesh_distance(c.point, b.mesh) < 1e-6);
        // At the reported first contact the centre is within r + eps of the building.
        const int k = c.k;
        const Vec3 centre = parabola(t.samples[k], c.t - t.samples[k].t);
        CHECK(convex_signed_distance(centre, b.mesh) <= r + eps + kSlack);
      }
    }
  }
  INFO("free " << free_runs << ", colliding " << colliding_runs);
  CHECK(errors == 0);
  CHECK(free_runs >= 5);
  CHECK(colliding_runs >= 5);
}

}  // namespace uavrhc
