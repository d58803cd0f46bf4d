// Issue 34, item 2: verification reads a building's solid by the rule the covers use
// (world/solidity.h). Random closed and open boxes (closed, without floor, with a wall
// triangle missing, without roof, a lone roof plate, turned about the vertical), with chords
// through, tangent to and beside them, against an exact reference written here: the solid of
// each is a union of boxes (flat ones for the plate, the cup's floor and walls), and the
// distance from a segment to a box is convex along the segment (ternary search to machine
// precision; 0 when the segment enters the box, wholly inside too).
#include <Eigen/Geometry>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "world/collision_check.h"
#include "world/mesh.h"
#include "world/solidity.h"
#include "world/trajectory.h"
#include "world/turned_box.h"

namespace uavrhc {
namespace {

using Vec3 = Eigen::Vector3d;
using Box = Eigen::AlignedBox3d;

// FCL's GJK distance is good to ~1e-6 m; the references are better than 1e-9 m.
constexpr double kSlack = 1e-6;

double point_box_distance(const Vec3& x, const Box& box) {
  return (x - x.cwiseMax(box.min()).cwiseMin(box.max())).norm();
}

double segment_box_distance(const Vec3& a, const Vec3& b, const Box& box) {
  double lo = 0.0, hi = 1.0;
  const auto f = [&](double s) { return point_box_distance(a + s * (b - a), box); };
  for (int i = 0; i < 200; ++i) {
    const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
    if (f(m1) < f(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  return std::min({f(0.0), f(1.0), f(0.5 * (lo + hi))});
}

// The kinds of building, each with the solid the covers' rule gives it.
enum class Kind { kClosed, kNoFloor, kHole, kNoRoof, kPlate, kTurned };
constexpr Kind kKinds[] = {Kind::kClosed, Kind::kNoFloor, Kind::kHole,
                           Kind::kNoRoof, Kind::kPlate,   Kind::kTurned};

struct Case {
  Building building;
  std::vector<Box> solid;  // the solid: a union of boxes, in `frame`
  TurnedBox frame;         // the frame the solid's boxes are in (yaw 0 but for kTurned)
  SolidRule rule = SolidRule::kWinding;
};

// box_mesh's triangles: bottom 0-1, top 2-3, then the walls 4-11.
Case make_case(Kind kind, const Box& box, double yaw, std::mt19937* rng) {
  Case c;
  c.building.name = "b";
  c.building.mesh = box_mesh(box);
  c.frame = TurnedBox(Box(), 0.0);
  auto& tris = c.building.mesh.triangles;
  const Vec3 lo = box.min(), hi = box.max();
  const auto flat = [&](int axis, double at) {  // one face of the box as a flat box
    Box f = box;
    f.min()[axis] = at;
    f.max()[axis] = at;
    return f;
  };
  switch (kind) {
    case Kind::kClosed:
      c.solid = {box};
      break;
    case Kind::kNoFloor:  // Delft's LoD1 blocks: under the roof down to the base, the box
      tris.erase(tris.begin(), tris.begin() + 2);
      c.solid = {box};
      c.rule = SolidRule::kUnderSurface;
      break;
    case Kind::kHole:  // a wall triangle missing: still under the roof, the box
      tris.erase(tris.begin() + 4 + static_cast<std::ptrdiff_t>((*rng)() % 8));
      c.solid = {box};
      c.rule = SolidRule::kUnderSurface;
      break;
    case Kind::kNoRoof:  // a cup: its floor and its walls, no volume (the open top is air)
      tris.erase(tris.begin() + 2, tris.begin() + 4);
      c.solid = {flat(2, lo.z()), flat(0, lo.x()), flat(0, hi.x()), flat(1, lo.y()),
                 flat(1, hi.y())};
      c.rule = SolidRule::kUnderSurface;
      break;
    case Kind::kPlate:  // a lone roof: the plate (its base is its own height)
      tris = {tris[2], tris[3]};
      c.solid = {flat(2, hi.z())};
      c.rule = SolidRule::kUnderSurface;
      break;
    case Kind::kTurned:  // closed, turned about the vertical
      c.frame = TurnedBox(box, yaw);
      for (Vec3& v : c.building.mesh.vertices) v = c.frame.to_world(v);
      c.solid = {box};
      break;
  }
  return c;
}

double reference_distance(const Case& c, const Vec3& a, const Vec3& b) {
  const Vec3 la = c.frame.to_local(a), lb = c.frame.to_local(b);
  double d = std::numeric_limits<double>::infinity();
  for (const Box& s : c.solid) d = std::min(d, segment_box_distance(la, lb, s));
  return d;
}

Trajectory chord(const Vec3& a, const Vec3& b, double dt) {
  Trajectory t;
  t.dt = dt;
  t.samples.resize(2);
  t.samples[0].position = a;
  t.samples[0].velocity = (b - a) / dt;
  t.samples[1].k = 1;
  t.samples[1].t = dt;
  t.samples[1].position = b;
  t.samples[1].velocity = (b - a) / dt;
  return t;
}

}  // namespace

TEST_CASE("verification of open and closed boxes agrees with the solid the covers read",
          "[world][collision][property]") {
  std::mt19937 rng(3402);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  const double eps = 1e-3;
  int decided = 0, collisions = 0, entering = 0, near_tangent = 0, band = 0;
  int verdict_errors = 0, clearance_errors = 0, rule_errors = 0, tangent_errors = 0;
  for (int n = 0; n < 1500; ++n) {
    const Vec3 half(uniform(0.5, 4), uniform(0.5, 4), uniform(0.5, 4));
    const Vec3 centre(uniform(-5, 5), uniform(-5, 5), uniform(0, 5));
    const Box box(centre - half, centre + half);
    const double yaw = uniform(-0.7, 0.7);
    const double r = uniform(0.05, 1.0);
    for (const Kind kind : kKinds) {
      const Case c = make_case(kind, box, yaw, &rng);
      SolidRule rule = SolidRule::kWinding;
      analyse_mesh(c.building.mesh, &rule);
      if (rule != c.rule) ++rule_errors;
      const CollisionChecker checker({c.building});
      // A chord, in the box's frame: wholly inside the box, tangent to a face (within 1 % of
      // r), or passing a point of its surface (corners, edges, faces) at 0.3 to 1.7 r.
      const int mode = static_cast<int>(rng() % 4);
      Vec3 dir(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      dir.normalize();
      Vec3 mid;
      double len = uniform(0.1, 8.0);
      if (mode == 0) {
        mid = centre + Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)).cwiseProduct(half);
        len = uniform(0.0, 0.9) * half.minCoeff();
      } else if (mode == 1) {
        // Tangent: parallel to a face, over its middle, r (1 +- 1 %) from it.
        const int axis = static_cast<int>(rng() % 3);
        const double side = rng() % 2 == 0 ? -1.0 : 1.0;
        dir[axis] = 0.0;
        dir.normalize();
        mid = centre;
        for (int i = 0; i < 3; ++i) {
          if (i != axis) mid[i] += uniform(-0.5, 0.5) * half[i];
        }
        mid[axis] += side * (half[axis] + r * (1.0 + uniform(-1e-2, 1e-2)));
        len = uniform(0.0, 0.5) * half.minCoeff();
      } else {
        Vec3 target, outward = Vec3::Zero();
        for (int i = 0; i < 3; ++i) {
          int side = static_cast<int>(rng() % 3);  // 0: low face, 1: high face, 2: between
          if (i == 2 && outward.isZero()) side = static_cast<int>(rng() % 2);
          target[i] = side == 0   ? box.min()[i]
                      : side == 1 ? box.max()[i]
                                  : uniform(box.min()[i], box.max()[i]);
          if (side < 2) outward[i] = side == 0 ? -uniform(0.2, 1) : uniform(0.2, 1);
        }
        Vec3 off = outward + 0.3 * Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
        off -= off.dot(dir) * dir;
        off = off.normalized() * r * uniform(0.3, 1.7);
        mid = target + off;
      }
      const double shift = uniform(-0.5, 0.5) * len;
      Vec3 a = mid + (shift - 0.5 * len) * dir, b = mid + (shift + 0.5 * len) * dir;
      if (kind == Kind::kTurned) a = c.frame.to_world(a), b = c.frame.to_world(b);
      const double d = reference_distance(c, a, b);
      const VerificationReport report =
          checker.verify(chord(a, b, uniform(0.2, 2.0)), {r, eps, true, 100});
      if (std::abs(d - r) <= eps) {
        // Within the tolerance band either verdict is right; a clear one reports a clearance in
        // [0, eps] near this building (a tangent flight reported -r near '' before).
        ++band;
        if (report.collision_free &&
            !(report.min_clearance_m >= 0.0 && report.min_clearance_m <= eps + kSlack &&
              report.min_clearance_obstacle == "b")) {
          ++tangent_errors;
        }
        continue;
      }
      ++decided;
      if (std::abs(d - r) < 0.01) ++near_tangent;
      const bool expect_free = d > r;
      if (!expect_free) ++collisions;
      if (d == 0.0 && kind != Kind::kNoRoof && kind != Kind::kPlate) ++entering;
      if (report.collision_free != expect_free) {
        if (++verdict_errors <= 5) {
          WARN("case " << n << " kind " << static_cast<int>(kind) << " d=" << d << " r=" << r
                       << " reported free=" << report.collision_free);
        }
        continue;
      }
      // Clear: reported <= true <= reported + eps. In collision: minus the depth, at most 0.
      const double truth = d - r;
      const bool ok = expect_free ? report.min_clearance_m <= truth + kSlack &&
                                        report.min_clearance_m >= truth - eps - kSlack &&
                                        report.min_clearance_obstacle == "b"
                                  : report.min_clearance_m <= 0.0 && !report.contacts.empty() &&
                                        report.contacts[0].obstacle == "b";
      if (!ok && ++clearance_errors <= 5) {
        WARN("case " << n << " kind " << static_cast<int>(kind) << " d=" << d << " r=" << r
                     << " reported " << report.min_clearance_m);
      }
    }
  }
  INFO("decided " << decided << ", collisions " << collisions << ", entering a volume " << entering
                  << ", within 1 cm of tangent " << near_tangent << ", in the band " << band);
  CHECK(rule_errors == 0);
  CHECK(verdict_errors == 0);
  CHECK(clearance_errors == 0);
  CHECK(tangent_errors == 0);
  CHECK(decided > 6000);
  CHECK(collisions > 1500);
  CHECK(decided - collisions > 1500);
  CHECK(entering > 500);
  CHECK(near_tangent > 500);
  CHECK(band > 200);
}

}  // namespace uavrhc
