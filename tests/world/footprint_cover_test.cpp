// Footprint covers (issue 11): boxes that contain a building's solid and stay within max_error_m
// of it. Expected values come from the solids' own closed forms (rotated boxes: inside tests and
// distances in their local frames), not from the cover's raster.
#include "world/footprint_cover.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "skip.h"
#include "world/collision_check.h"
#include "world/cover_bound.h"
#include "world/cover_measure.h"
#include "world/error.h"
#include "world/obstacle_boxes.h"

namespace fs = std::filesystem;
using Eigen::AlignedBox3d;
using Eigen::Vector3d;
using namespace uavrhc;

namespace {

// A box in its own frame, turned by `angle` about +z and moved by `offset`.
struct Piece {
  AlignedBox3d local;
  double angle = 0.0;
  Vector3d offset = Vector3d::Zero();
  Vector3d to_world(const Vector3d& q) const {
    return Eigen::AngleAxisd(angle, Vector3d::UnitZ()) * q + offset;
  }
  Vector3d to_local(const Vector3d& p) const {
    return Eigen::AngleAxisd(-angle, Vector3d::UnitZ()) * (p - offset);
  }
  double distance(const Vector3d& p) const {
    const Vector3d q = to_local(p);
    const Vector3d c = q.cwiseMax(local.min()).cwiseMin(local.max());
    return (q - c).norm();
  }
  bool contains(const Vector3d& p, double tol = 0.0) const {
    const Vector3d q = to_local(p);
    return (q.array() >= local.min().array() - tol).all() &&
           (q.array() <= local.max().array() + tol).all();
  }
  TriangleMesh mesh() const {
    TriangleMesh m = box_mesh(local);
    for (auto& v : m.vertices) v = to_world(v);
    return m;
  }
};

double distance(const std::vector<Piece>& solid, const Vector3d& p) {
  double d = INFINITY;
  for (const Piece& s : solid) d = std::min(d, s.distance(p));
  return d;
}

bool in_union(const std::vector<AlignedBox3d>& boxes, const Vector3d& p, double tol = 1e-9) {
  for (const auto& b : boxes) {
    if ((p.array() >= b.min().array() - tol).all() && (p.array() <= b.max().array() + tol).all())
      return true;
  }
  return false;
}

// In the frame of each box (to the tolerance on every side).
bool in_union(const std::vector<TurnedBox>& boxes, const Vector3d& p, double tol = 1e-9) {
  for (const auto& b : boxes) {
    if (b.grown(tol).contains(p)) return true;
  }
  return false;
}

// Every point of the solid (a grid of `step` in each piece's frame, faces included) is in a box.
template <typename Box>
void require_solid_covered(const std::vector<Piece>& solid, const std::vector<Box>& boxes,
                           double step) {
  int checked = 0;
  for (const Piece& s : solid) {
    const Vector3d size = s.local.sizes();
    const int nx = static_cast<int>(std::ceil(size.x() / step));
    const int ny = static_cast<int>(std::ceil(size.y() / step));
    const int nz = static_cast<int>(std::ceil(size.z() / step));
    for (int k = 0; k <= nz; ++k) {
      for (int j = 0; j <= ny; ++j) {
        for (int i = 0; i <= nx; ++i) {
          const Vector3d q =
              s.local.min() + Vector3d(size.x() * i / nx, size.y() * j / ny, size.z() * k / nz);
          const Vector3d p = s.to_world(q);
          INFO("solid point " << p.transpose());
          REQUIRE(in_union(boxes, p, 1e-7));
          ++checked;
        }
      }
    }
  }
  CHECK(checked > 1000);
}

// No box point farther than max_error from the solid: each box sampled on a grid of `step`
// (corners included).
void require_within(const std::vector<Piece>& solid, const std::vector<AlignedBox3d>& boxes,
                    double max_error, double step) {
  double worst = 0.0;
  for (const auto& b : boxes) {
    const Vector3d size = b.sizes();
    const int nx = std::max(1, static_cast<int>(std::ceil(size.x() / step)));
    const int ny = std::max(1, static_cast<int>(std::ceil(size.y() / step)));
    const int nz = std::max(1, static_cast<int>(std::ceil(size.z() / step)));
    for (int k = 0; k <= nz; ++k) {
      for (int j = 0; j <= ny; ++j) {
        for (int i = 0; i <= nx; ++i) {
          const Vector3d p =
              b.min() + Vector3d(size.x() * i / nx, size.y() * j / ny, size.z() * k / nz);
          worst = std::max(worst, distance(solid, p));
        }
      }
    }
  }
  INFO("farthest box point from the solid: " << worst << " m");
  REQUIRE(worst <= max_error + 1e-9);
}

TriangleMesh union_mesh(const std::vector<Piece>& solid) {
  TriangleMesh m;
  for (const Piece& s : solid) m.append(s.mesh());
  return m;
}

// An L-shaped prism as one closed manifold surface (the caps fanned from the reflex corner).
TriangleMesh l_prism(double angle, const Vector3d& offset, double height) {
  const std::vector<Eigen::Vector2d> poly = {{8, 8}, {8, 20}, {0, 20}, {0, 0}, {20, 0}, {20, 8}};
  TriangleMesh m;
  const Eigen::AngleAxisd rot(angle, Vector3d::UnitZ());
  for (double z : {0.0, height}) {
    for (const auto& p : poly) m.vertices.push_back(rot * Vector3d(p.x(), p.y(), z) + offset);
  }
  const int n = static_cast<int>(poly.size());
  for (int i = 1; i + 1 < n; ++i) {
    m.triangles.push_back({0, i + 1, i});          // bottom, facing down
    m.triangles.push_back({n, n + i, n + i + 1});  // top, facing up
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.push_back({i, j, n + j});
    m.triangles.push_back({i, n + j, n + i});
  }
  return m;
}

// A 30 x 30 m ring around a 14 x 14 m courtyard, turned by 30 degrees, as four closed bars
// that touch.
std::vector<Piece> courtyard_ring() {
  const double kAngle = 30.0 * M_PI / 180.0;
  const Vector3d kOffset(100, 50, 2);
  return {{AlignedBox3d(Vector3d(0, 0, 0), Vector3d(30, 8, 15)), kAngle, kOffset},
          {AlignedBox3d(Vector3d(0, 22, 0), Vector3d(30, 30, 15)), kAngle, kOffset},
          {AlignedBox3d(Vector3d(0, 8, 0), Vector3d(8, 22, 15)), kAngle, kOffset},
          {AlignedBox3d(Vector3d(22, 8, 0), Vector3d(30, 22, 15)), kAngle, kOffset}};
}

Scene street_scene(const std::vector<Piece>& slabs, CoverMode cover, const Vector3d& start,
                   const Vector3d& goal) {
  Scene s;
  s.world.name = "rotated-street";
  s.world.map = AlignedBox3d(Vector3d(-40, -5, 0), Vector3d(40, 45, 10));
  for (std::size_t i = 0; i < slabs.size(); ++i) {
    Building b;
    b.name = "slab" + std::to_string(i);
    b.mesh = slabs[i].mesh();
    s.world.buildings.push_back(b);
  }
  s.world.obstacles.cover = cover;
  s.mission.start.position = start;
  s.mission.goal.position = goal;
  s.planner.time_limit_s = 60;
  return s;
}

}  // namespace

// The real tiles' scene files, and whether their data is absent (then the case is reported
// skipped, or fails under UAVRHC_REQUIRE_DATA=1: test::skip()).
constexpr const char* kRealTiles[] = {"cities/fuerth.json", "cities/delft.json",
                                      "cities/denhaag.json"};
bool city_data_absent() {
  const fs::path cities = fs::path(UAVRHC_SHARED_DATA_DIR) / "cities";
  return !fs::exists(cities) &&
         uavrhc::test::skip("real city data absent (" + cities.string() + ")");
}

TEST_CASE("a 45-degree slab: covered, within 1 m, and its street stays open", "[world][cover]") {
  const double kAngle = M_PI / 4;
  const Vector3d kOffset(0, 0, 0);
  // Two 30 x 8 m slabs, 12 m high, with an 8 m street between them (local y in [8, 16]).
  const Piece a{AlignedBox3d(Vector3d(0, 0, 0), Vector3d(30, 8, 12)), kAngle, kOffset};
  const Piece b{AlignedBox3d(Vector3d(0, 16, 0), Vector3d(30, 24, 12)), kAngle, kOffset};
  for (double max_error : {1.0, 0.5}) {
    const FootprintCover cover = footprint_cover(a.mesh(), max_error);
    INFO("max_error " << max_error << ": " << cover.boxes.size() << " boxes");
    CHECK(cover.rule == SolidRule::kWinding);
    REQUIRE(cover.boxes.size() >= 4);
    require_solid_covered({a}, cover.boxes, 0.25);
    require_within({a}, cover.boxes, max_error, 0.25);
    // Blocked air beside the walls (the independent rasteriser): a staircase whose teeth reach
    // out to d from a wall blocks d / 2 per metre of it (each tooth a right triangle with its
    // hypotenuse on the wall, its height d). Teeth at the full error would block
    // max_error / 2 per metre of the 76 m perimeter; the cover's teeth reach only as far as
    // covering needs.
    Building slab;
    slab.name = "slab";
    slab.mesh = a.mesh();
    const AlignedBox3d region(Vector3d(-10, -5, 0), Vector3d(30, 30, 15));
    const AltitudeCoverage at = measure_at_z({slab}, cover.boxes, region, 6.0, 0.05);
    INFO("blocked beside the slab at 6 m: " << at.blocked_m2 << " m^2");
    CHECK(at.solid_m2 == Approx(240.0).epsilon(0.01));
    CHECK(at.uncovered_m2 == 0.0);
    CHECK(at.blocked_m2 > 0.0);
    CHECK(at.blocked_m2 < 0.5 * max_error * 76.0);
  }

  const Vector3d start = a.to_world(Vector3d(8, 12, 3));
  const Vector3d goal = a.to_world(Vector3d(26, 12, 3));
  // The bounding box of slab a holds the whole street: with `bbox` the start is blocked.
  const AlignedBox3d bbox_a = a.mesh().bounds();
  REQUIRE(bbox_a.contains(start));
  const Scene blocked = street_scene({a, b}, CoverMode::kBbox, start, goal);
  REQUIRE_THROWS_AS(validate_query(blocked, extract_obstacles(blocked)), Error);

  const Scene open = street_scene({a, b}, CoverMode::kFootprint, start, goal);
  const ObstacleSet obstacles = extract_obstacles(open);
  REQUIRE_NOTHROW(validate_query(open, obstacles));
  RunOptions options;
  const RunResult run = run_strategy({"full"}, open, obstacles, options);
  REQUIRE(run.reached);
  const CollisionChecker checker(open.world.buildings);
  VerificationOptions vo;
  vo.radius = open.mission.vehicle.radius;
  const VerificationReport report = checker.verify(run.trajectory, vo);
  CHECK(report.collision_free);
  // It flew down the street: every sample between the slabs (local y in (8, 16)).
  for (const auto& sample : run.trajectory.samples) {
    const Vector3d q = a.to_local(sample.position);
    CHECK(q.y() > 8.0);
    CHECK(q.y() < 16.0);
  }
}

// The courtyard of the ring: every point of it more than 1 m from the bars is in no box.
template <typename Box>
void require_courtyard_open(const std::vector<Piece>& ring, const std::vector<Box>& boxes) {
  int open_points = 0;
  for (double x = 8; x <= 22; x += 0.5) {
    for (double y = 8; y <= 22; y += 0.5) {
      for (double z : {0.5, 7.0, 14.5}) {
        const Vector3d p = ring[0].to_world(Vector3d(x, y, z));
        if (distance(ring, p) <= 1.0) continue;
        ++open_points;
        INFO("courtyard point " << p.transpose());
        REQUIRE_FALSE(in_union(boxes, p));
      }
    }
  }
  CHECK(open_points > 300);
}

// No point of any turned box at or above `floor_z` farther than max_error from the solid: each
// box sampled on a grid of `step` in its own frame (corners included).
void require_within(const std::vector<Piece>& solid, const std::vector<TurnedBox>& boxes,
                    double max_error, double step, double floor_z) {
  double worst = 0.0;
  int checked = 0;
  for (const TurnedBox& b : boxes) {
    const Vector3d size = b.local().sizes();
    const int nx = std::max(1, static_cast<int>(std::ceil(size.x() / step)));
    const int ny = std::max(1, static_cast<int>(std::ceil(size.y() / step)));
    const int nz = std::max(1, static_cast<int>(std::ceil(size.z() / step)));
    for (int k = 0; k <= nz; ++k) {
      for (int j = 0; j <= ny; ++j) {
        for (int i = 0; i <= nx; ++i) {
          const Vector3d p = b.to_world(
              b.local().min() + Vector3d(size.x() * i / nx, size.y() * j / ny, size.z() * k / nz));
          if (p.z() < floor_z) continue;
          worst = std::max(worst, distance(solid, p));
          ++checked;
        }
      }
    }
  }
  INFO("farthest box point from the solid: " << worst << " m");
  CHECK(checked > 100);
  REQUIRE(worst <= max_error + 1e-9);
}

TEST_CASE("boxes turned to the walls: slabs and a courtyard ring in a few boxes, streets open",
          "[world][cover][turned]") {
  // The walls' direction, against the closed form (modulo 90 degrees, in (-45, 45]; within
  // half a degree of the axes: the axes).
  for (double deg : {45.0, 30.0, -20.0, 60.0, 0.3, 0.0}) {
    const Piece slab{AlignedBox3d(Vector3d(0, 0, 0), Vector3d(30, 8, 12)), deg * M_PI / 180.0,
                     Vector3d(5, 5, 0)};
    const TriangleMesh m = slab.mesh();
    const double expected = deg == 60.0 ? -30.0 : std::abs(deg) < 0.5 ? 0.0 : deg;
    INFO("slab turned " << deg << " degrees");
    CHECK(wall_yaw({&m}) == Approx(expected * M_PI / 180.0).margin(1e-9));
  }

  // Two 30 x 8 m slabs turned by 30 degrees, an 8 m street between them (local y in [8, 16]).
  const double kAngle = M_PI / 6;
  const Piece a{AlignedBox3d(Vector3d(0, 0, 0), Vector3d(30, 8, 12)), kAngle, Vector3d(0, 0, 0)};
  const Piece b{AlignedBox3d(Vector3d(0, 16, 0), Vector3d(30, 24, 12)), kAngle, Vector3d(0, 0, 0)};
  const Vector3d start = a.to_world(Vector3d(8, 12, 3));
  const Vector3d goal = a.to_world(Vector3d(26, 12, 3));
  for (CoverMode cover : {CoverMode::kBbox, CoverMode::kFootprint}) {
    INFO("cover " << to_string(cover));
    Scene open = street_scene({a, b}, cover, start, goal);
    open.world.map = AlignedBox3d(Vector3d(-40, -5, 0), Vector3d(40, 45, 10));
    open.world.obstacles.orientation = BoxOrientation::kWalls;
    const ObstacleSet obstacles = extract_obstacles(open);
    // One box a slab: `bbox` exactly its solid (clipped to the map's 10 m, extended below the
    // floor), `footprint` within its max_error of 1 m (its raster's columns are a third of it).
    const bool exact = cover == CoverMode::kBbox;
    REQUIRE(obstacles.boxes.size() == 2);
    std::vector<TurnedBox> raw;
    for (const ObstacleBox& ob : obstacles.boxes) {
      CHECK(ob.raw.yaw() == Approx(kAngle).margin(1e-9));
      raw.push_back(ob.raw);
    }
    Piece a_in_map = a, b_in_map = b;
    a_in_map.local.max().z() = b_in_map.local.max().z() = 10.0;
    require_solid_covered({a_in_map, b_in_map}, raw, 0.25);
    require_within({a_in_map, b_in_map}, raw, exact ? 1e-6 : 1.0, 0.5, 0.0);
    // The street is open: at 6 m the boxes block (almost) no free air: `bbox` the raster's edge
    // cells, `footprint` what its columns reach past the walls (less than a third of the error
    // along the 2 x 76 m of wall).
    const AltitudeCoverage at = measure_at_z(open.world.buildings, raw, open.world.map, 6.0, 0.05);
    CHECK(at.solid_m2 == Approx(480.0).epsilon(0.01));
    CHECK(at.uncovered_m2 == 0.0);
    INFO("blocked at 6 m: " << at.blocked_m2 << " m^2");
    CHECK(at.blocked_m2 < (exact ? 1.0 : 152.0 / 3.0));
    // A flight down the street, verified against the triangles.
    REQUIRE_NOTHROW(validate_query(open, obstacles));
    const RunResult run = run_strategy({"full"}, open, obstacles, RunOptions{});
    REQUIRE(run.reached);
    const CollisionChecker checker(open.world.buildings);
    VerificationOptions vo;
    vo.radius = open.mission.vehicle.radius;
    CHECK(checker.verify(run.trajectory, vo).collision_free);
    for (const auto& sample : run.trajectory.samples) {
      const Vector3d q = a.to_local(sample.position);
      CHECK(q.y() > 8.0);
      CHECK(q.y() < 16.0);
    }
  }

  // The courtyard ring (four touching bars, 30 degrees) covered together, turned to its walls:
  // a box a bar at most, the courtyard open.
  const std::vector<Piece> ring = courtyard_ring();
  Scene rs = street_scene(ring, CoverMode::kFootprint, Vector3d(0, 0, 5), Vector3d(1, 1, 5));
  rs.world.map = AlignedBox3d(Vector3d(50, 30, 0), Vector3d(150, 120, 20));
  rs.world.obstacles.orientation = BoxOrientation::kWalls;
  const ObstacleSet ro = extract_obstacles(rs);
  CHECK(ro.boxes.size() <= 4);
  std::vector<TurnedBox> ring_boxes;
  for (const ObstacleBox& ob : ro.boxes) ring_boxes.push_back(ob.raw);
  require_solid_covered(ring, ring_boxes, 0.5);
  require_within(ring, ring_boxes, 1.0, 0.5, 2.0);
  require_courtyard_open(ring, ring_boxes);
}

TEST_CASE("a courtyard building and an L: solid covered, courtyard open", "[world][cover]") {
  const std::vector<Piece> ring = courtyard_ring();
  const FootprintCover cover = footprint_cover(union_mesh(ring), 1.0);
  CHECK(cover.rule == SolidRule::kWinding);
  require_solid_covered(ring, cover.boxes, 0.5);
  require_within(ring, cover.boxes, 1.0, 0.5);
  // The bars as four buildings covered together: the same guarantees.
  std::vector<TriangleMesh> bars;
  for (const Piece& p : ring) bars.push_back(p.mesh());
  const FootprintCover together = footprint_cover(
      std::vector<const TriangleMesh*>{&bars[0], &bars[1], &bars[2], &bars[3]}, 1.0);
  require_solid_covered(ring, together.boxes, 0.5);
  require_within(ring, together.boxes, 1.0, 0.5);
  require_courtyard_open(ring, cover.boxes);

  // The L as one manifold surface, turned by 20 degrees; its inner corner stays open.
  const TriangleMesh l = l_prism(20.0 * M_PI / 180.0, Vector3d(-50, 10, 0), 9.0);
  const std::vector<Piece> l_solid = {
      {AlignedBox3d(Vector3d(0, 0, 0), Vector3d(20, 8, 9)), 20.0 * M_PI / 180.0, {-50, 10, 0}},
      {AlignedBox3d(Vector3d(0, 8, 0), Vector3d(8, 20, 9)), 20.0 * M_PI / 180.0, {-50, 10, 0}}};
  const FootprintCover lc = footprint_cover(l, 1.0);
  CHECK(lc.rule == SolidRule::kWinding);
  CHECK(lc.defects.boundary_edges == 0);
  require_solid_covered(l_solid, lc.boxes, 0.25);
  require_within(l_solid, lc.boxes, 1.0, 0.25);
  const Vector3d corner = l_solid[0].to_world(Vector3d(15, 15, 4));
  CHECK_FALSE(in_union(lc.boxes, corner));

  // The same L wound inconsistently (parity) and without its bottom (open): still covered.
  TriangleMesh flipped = l;
  std::swap(flipped.triangles[3][1], flipped.triangles[3][2]);
  const FootprintCover fc = footprint_cover(flipped, 1.0);
  CHECK(fc.rule == SolidRule::kParity);
  CHECK(fc.defects.inconsistent_edges == 3);
  require_solid_covered(l_solid, fc.boxes, 0.5);
  require_within(l_solid, fc.boxes, 1.0, 0.5);
  TriangleMesh open = l;
  open.triangles.clear();
  for (std::size_t t = 0; t < l.triangles.size(); ++t) {
    if (t % 2 != 0 || t >= 8) open.triangles.push_back(l.triangles[t]);  // drop the bottom
  }
  const FootprintCover oc = footprint_cover(open, 1.0);
  CHECK(oc.rule == SolidRule::kUnderSurface);
  CHECK(oc.defects.boundary_edges == 6);
  require_solid_covered(l_solid, oc.boxes, 0.5);
  require_within(l_solid, oc.boxes, 1.0, 0.5);
}

// 5,000 points (a quarter of the default) keep these cases short under ASan; every edge walk of
// the synthetic solids fits in it.
static CoverBoundLimits test_limits() {
  CoverBoundLimits l;
  l.points = 5000;
  return l;
}

// The witnesses of a lower bound, checked against the solid's closed form: each lies on the solid,
// and every two are at least max_error apart and have a point of their bounding box (on a
// 5 x 5 x 5 grid) farther than max_error from the solid.
static void require_witnesses(const std::vector<Piece>& solid, const CoverBound& bound,
                              double max_error) {
  REQUIRE(bound.witnesses.size() == static_cast<std::size_t>(bound.boxes));
  for (const Vector3d& w : bound.witnesses) REQUIRE(distance(solid, w) <= 1e-9);
  for (std::size_t i = 0; i < bound.witnesses.size(); ++i) {
    for (std::size_t j = i + 1; j < bound.witnesses.size(); ++j) {
      const Vector3d lo = bound.witnesses[i].cwiseMin(bound.witnesses[j]);
      const Vector3d hi = bound.witnesses[i].cwiseMax(bound.witnesses[j]);
      double farthest = 0.0;
      for (int k = 0; k < 125; ++k) {
        const Vector3d f(0.25 * (k % 5), 0.25 * ((k / 5) % 5), 0.25 * (k / 25));
        farthest = std::max(farthest, distance(solid, lo + f.cwiseProduct(hi - lo)));
      }
      INFO("witnesses " << bound.witnesses[i].transpose() << " and "
                        << bound.witnesses[j].transpose());
      REQUIRE(farthest > max_error);
    }
  }
}

TEST_CASE("a lower bound on the boxes of any cover: one for a block, also of 97,200 triangles",
          "[world][cover][bound]") {
  // An axis-aligned block: one box is a cover, and every cover has one.
  const Piece block{AlignedBox3d(Vector3d(0, 0, 0), Vector3d(20, 10, 8)), 0.0, {5, 5, 0}};
  const TriangleMesh block_mesh = block.mesh();
  const CoverBound one = cover_lower_bound({&block_mesh}, 1.0);
  CHECK(one.boxes == 1);
  CHECK(one.candidates > 1000);

  // The same block as 97,200 small triangles: the work stays bounded (points thinned to
  // 20,000, the search cut at a budget of 10^8 triangle looks, a twentieth of the default, to
  // keep the case short under ASan) and no false conflict appears.
  TriangleMesh fine;
  {
    constexpr int kN = 90;  // cells per face side
    const AlignedBox3d box = block.local;
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const int base = static_cast<int>(fine.vertices.size());
        for (int j = 0; j <= kN; ++j) {
          for (int i = 0; i <= kN; ++i) {
            Vector3d p;
            p[axis] = side == 0 ? box.min()[axis] : box.max()[axis];
            p[u] = box.min()[u] + box.sizes()[u] * i / kN;
            p[v] = box.min()[v] + box.sizes()[v] * j / kN;
            fine.vertices.push_back(block.to_world(p));
          }
        }
        for (int j = 0; j < kN; ++j) {
          for (int i = 0; i < kN; ++i) {
            const int a = base + j * (kN + 1) + i, b = a + 1, c = a + kN + 1, d = c + 1;
            if (side == 1) {
              fine.triangles.push_back({a, b, d});
              fine.triangles.push_back({a, d, c});
            } else {
              fine.triangles.push_back({a, d, b});
              fine.triangles.push_back({a, c, d});
            }
          }
        }
      }
    }
  }
  REQUIRE(fine.triangles.size() == 97200);
  SolidRule fine_rule = SolidRule::kUnderSurface;
  analyse_mesh(fine, &fine_rule);
  CHECK(fine_rule == SolidRule::kWinding);
  CoverBoundLimits budget;
  budget.work = 100'000'000;
  const CoverBound fine_bound = cover_lower_bound({&fine}, 1.0, budget);
  CHECK(fine_bound.boxes == 1);
  CHECK(fine_bound.candidates == 20000);
}

TEST_CASE("a lower bound on the boxes of any cover: the 45-degree slab's closed form",
          "[world][cover][bound]") {
  // The 45-degree slab (30 x 8 x 12 m). Closed form: two points of a top edge at angle theta to
  // the axes, s apart, have their bounding box's outer corner s sin(2 theta) / 2 from the wall,
  // at the wall's height; so points more than 2 max_error / sin(2 theta) apart conflict, and one
  // edge of length L alone holds ceil(L sin(2 theta) / (2 max_error)) of them. The bound's walks
  // step max_error / 8: it may miss one.
  const Piece slab{AlignedBox3d(Vector3d(0, 0, 0), Vector3d(30, 8, 12)), M_PI / 4, {0, 0, 0}};
  const TriangleMesh slab_mesh = slab.mesh();
  for (double max_error : {1.0, 0.5}) {
    const CoverBound bound = cover_lower_bound({&slab_mesh}, max_error, test_limits());
    const std::size_t boxes = footprint_cover(slab_mesh, max_error).boxes.size();
    INFO("max_error " << max_error << ": bound " << bound.boxes << ", footprint " << boxes);
    CHECK(bound.boxes >= static_cast<int>(std::ceil(30.0 / (2.0 * max_error))) - 1);
    CHECK(static_cast<std::size_t>(bound.boxes) <= boxes);
    require_witnesses({slab}, bound, max_error);
  }
}

TEST_CASE("a lower bound on the boxes of any cover: certified, and never above a cover",
          "[world][cover][bound]") {
  // The courtyard ring as four touching bars (one group): below the cover of the group.
  const std::vector<Piece> ring = courtyard_ring();
  const double kAngle = ring.front().angle;
  std::vector<TriangleMesh> bars;
  for (const Piece& p : ring) bars.push_back(p.mesh());
  const std::vector<const TriangleMesh*> group = {&bars[0], &bars[1], &bars[2], &bars[3]};
  const CoverBound ring_bound = cover_lower_bound(group, 1.0, test_limits());
  const std::size_t ring_boxes = footprint_cover(group, 1.0).boxes.size();
  INFO("ring: bound " << ring_bound.boxes << ", footprint " << ring_boxes);
  CHECK(ring_bound.boxes >= static_cast<int>(std::ceil(30.0 * std::sin(2 * kAngle) / 2.0)) - 1);
  CHECK(static_cast<std::size_t>(ring_bound.boxes) <= ring_boxes);
  require_witnesses(ring, ring_bound, 1.0);

  // Open (no bottom) and inconsistently wound: the walls under an open surface count as solid.
  const TriangleMesh l = l_prism(20.0 * M_PI / 180.0, Vector3d(-50, 10, 0), 9.0);
  const std::vector<Piece> l_solid = {
      {AlignedBox3d(Vector3d(0, 0, 0), Vector3d(20, 8, 9)), 20.0 * M_PI / 180.0, {-50, 10, 0}},
      {AlignedBox3d(Vector3d(0, 8, 0), Vector3d(8, 20, 9)), 20.0 * M_PI / 180.0, {-50, 10, 0}}};
  TriangleMesh open = l;
  open.triangles.clear();
  for (std::size_t t = 0; t < l.triangles.size(); ++t) {
    if (t % 2 != 0 || t >= 8) open.triangles.push_back(l.triangles[t]);  // drop the bottom
  }
  TriangleMesh flipped = l;
  std::swap(flipped.triangles[3][1], flipped.triangles[3][2]);
  for (const TriangleMesh* m : std::vector<const TriangleMesh*>{&l, &open, &flipped}) {
    const CoverBound bound = cover_lower_bound({m}, 1.0, test_limits());
    const std::size_t boxes = footprint_cover(*m, 1.0).boxes.size();
    INFO("L: bound " << bound.boxes << ", footprint " << boxes);
    CHECK(bound.boxes >= 4);
    CHECK(static_cast<std::size_t>(bound.boxes) <= boxes);
    require_witnesses(l_solid, bound, 1.0);
  }
}

TEST_CASE("the lower bound on a real tile stays below its cover, group by group",
          "[world][cover][bound][city]") {
  if (city_data_absent()) return;
  Scene scene = load_scene(fs::path(UAVRHC_SCENES_DIR) / "cities/fuerth.json");
  AlignedBox3d tile;
  for (const Building& b : scene.world.buildings) tile.extend(b.mesh.bounds());
  const auto groups = cover_clusters(scene.world.buildings, tile);
  int buildings = 0, bound = 0, boxes = 0;
  for (const auto& g : groups) {
    std::vector<const TriangleMesh*> meshes;
    for (std::size_t i : g) meshes.push_back(&scene.world.buildings[i].mesh);
    buildings += static_cast<int>(g.size());
    const CoverBound lb = cover_lower_bound(meshes, 1.0);
    const int n = static_cast<int>(footprint_cover(meshes, 1.0).boxes.size());
    INFO("group of " << scene.world.buildings[g.front()].name << ": bound " << lb.boxes
                     << ", footprint " << n);
    CHECK(lb.boxes >= 1);
    CHECK(lb.boxes <= n);
    // Every witness is on a triangle of the group: a point the cover must hold.
    for (const Vector3d& w : lb.witnesses) {
      bool on = false;
      for (const TriangleMesh* m : meshes) {
        for (const auto& t : m->triangles) {
          const Vector3d& a = m->vertices[static_cast<std::size_t>(t[0])];
          const Vector3d& b = m->vertices[static_cast<std::size_t>(t[1])];
          const Vector3d& c = m->vertices[static_cast<std::size_t>(t[2])];
          const Vector3d n3 = (b - a).cross(c - a);
          if (n3.norm() < 1e-12) continue;
          const double off = std::abs(n3.normalized().dot(w - a));
          const double area = n3.norm();
          const double u = (c - b).cross(w - b).dot(n3) / (area * area);
          const double v = (a - c).cross(w - c).dot(n3) / (area * area);
          if (off < 1e-6 && u >= -1e-9 && v >= -1e-9 && u + v <= 1 + 1e-9) on = true;
        }
      }
      REQUIRE(on);
    }
    bound += lb.boxes;
    boxes += n;
  }
  INFO(buildings << " buildings in " << groups.size() << " groups: bound " << bound
                 << ", footprint " << boxes);
  CHECK(buildings == 111);
  CHECK(bound > 2 * static_cast<int>(groups.size()));
}

// Calls f on the points of a lattice of `sub` steps along two edges of every triangle.
template <typename F>
void for_each_triangle_point(const TriangleMesh& mesh, int sub, F&& f) {
  for (const auto& t : mesh.triangles) {
    const Vector3d& p0 = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Vector3d& p1 = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Vector3d& p2 = mesh.vertices[static_cast<std::size_t>(t[2])];
    for (int i = 0; i <= sub; ++i) {
      for (int j = 0; i + j <= sub; ++j) f(p0 + (p1 - p0) * i / sub + (p2 - p0) * j / sub);
    }
  }
}

// The scene's buildings without its terrain entries, and their meshes' overall bounds.
std::pair<std::vector<Building>, AlignedBox3d> buildings_and_bounds(const Scene& scene) {
  std::vector<Building> only_buildings;
  AlignedBox3d tile;
  for (const Building& b : scene.world.buildings) {
    if (b.terrain) continue;
    only_buildings.push_back(b);
    tile.extend(b.mesh.bounds());
  }
  return {only_buildings, tile};
}

// The planner's boxes (touching buildings covered together) over the whole tile hold every
// triangle point (sampled) and the solid's cross-section at 5 m.
static void require_planner_boxes_hold(Scene scene, const std::vector<Building>& only_buildings,
                                       const AlignedBox3d& tile, BoxOrientation orientation,
                                       const char* file) {
  scene.world.obstacles.cover = CoverMode::kFootprint;
  scene.world.map = AlignedBox3d(tile.min() - Vector3d(1, 1, 1), tile.max() + Vector3d(1, 1, 1));
  scene.world.obstacles.orientation = orientation;
  INFO(file << ", orientation " << to_string(orientation));
  const ObstacleSet set = extract_obstacles(scene);
  REQUIRE(set.boxes.size() > 200);
  int turned = 0;
  for (const ObstacleBox& ob : set.boxes) turned += !ob.raw.axis_aligned();
  CHECK((orientation == BoxOrientation::kWalls) == (turned > 0));
  constexpr double kBucket = 10.0;
  const auto key = [&](double x, double y) {
    return std::make_pair(static_cast<int>(std::floor((x - tile.min().x()) / kBucket)),
                          static_cast<int>(std::floor((y - tile.min().y()) / kBucket)));
  };
  std::map<std::pair<int, int>, std::vector<TurnedBox>> buckets;
  for (const ObstacleBox& ob : set.boxes) {
    const AlignedBox3d bounds = ob.raw.bounds();
    const auto k0 = key(bounds.min().x(), bounds.min().y());
    const auto k1 = key(bounds.max().x(), bounds.max().y());
    for (int i = k0.first; i <= k1.first; ++i) {
      for (int j = k0.second; j <= k1.second; ++j) buckets[{i, j}].push_back(ob.raw);
    }
  }
  long planner_points = 0;
  for (const Building& b : only_buildings) {
    for_each_triangle_point(b.mesh, 3, [&](const Vector3d& p) {
      ++planner_points;
      if (!in_union(buckets[key(p.x(), p.y())], p, 1e-6)) {
        FAIL(file << ": building '" << b.name << "': triangle point " << p.transpose()
                  << " in none of the planner's boxes");
      }
    });
  }
  CHECK(planner_points > 20000);
  std::vector<TurnedBox> raw;
  for (const ObstacleBox& ob : set.boxes) raw.push_back(ob.raw);
  CHECK(measure_at_z(only_buildings, raw, tile, 5.0, 0.2).uncovered_m2 == 0.0);
}

TEST_CASE("footprint covers of the real tiles hold every triangle point", "[world][cover][city]") {
  if (city_data_absent()) return;
  for (const char* file : kRealTiles) {
    Scene scene = load_scene(fs::path(UAVRHC_SCENES_DIR) / file);
    int buildings = 0;
    long points = 0;
    std::vector<AlignedBox3d> all;
    for (const Building& b : scene.world.buildings) {
      if (b.terrain) continue;
      const FootprintCover cover = footprint_cover(b.mesh, 1.0);
      ++buildings;
      for_each_triangle_point(b.mesh, 6, [&](const Vector3d& p) {
        ++points;
        if (!in_union(cover.boxes, p, 1e-6)) {
          FAIL(file << ": building '" << b.name << "': triangle point " << p.transpose()
                    << " in none of its " << cover.boxes.size() << " boxes");
        }
      });
      // Per building, on its own raster (offsets differ from the tile's), at three heights.
      AlignedBox3d own = b.mesh.bounds();
      own.extend(own.min() - Vector3d(2, 2, 0)).extend(own.max() + Vector3d(2, 2, 0));
      for (double z : {2.0, 5.0, 8.0}) {
        const AltitudeCoverage mine = measure_at_z({b}, cover.boxes, own, z, 0.2);
        if (mine.uncovered_m2 > 0) {
          FAIL(file << ": building '" << b.name << "': " << mine.uncovered_m2
                    << " m^2 of its solid at z = " << z << " in no box");
        }
      }
      all.insert(all.end(), cover.boxes.begin(), cover.boxes.end());
    }
    INFO(file << ": " << buildings << " buildings, " << points << " triangle points");
    CHECK(buildings > 100);
    CHECK(points > 90000);
    // The solid's cross-section at 5 m (an independent rasteriser) lies in the boxes.
    const auto [only_buildings, tile] = buildings_and_bounds(scene);
    const AltitudeCoverage at = measure_at_z(only_buildings, all, tile, 5.0, 0.2);
    CHECK(at.solid_m2 > 1000);
    CHECK(at.uncovered_m2 == 0.0);

    // The planner's boxes over the whole tile, in the world's axes (turned to the walls: the
    // next case).
    require_planner_boxes_hold(scene, only_buildings, tile, BoxOrientation::kAxes, file);
  }
}

// Apart from the case above so that CI's ASan stage can leave it out (62 s there with both).
TEST_CASE("the planner's boxes turned to the walls hold every triangle point of the real tiles",
          "[world][cover][city][turned]") {
  if (city_data_absent()) return;
  for (const char* file : kRealTiles) {
    Scene scene = load_scene(fs::path(UAVRHC_SCENES_DIR) / file);
    const auto [only_buildings, tile] = buildings_and_bounds(scene);
    require_planner_boxes_hold(scene, only_buildings, tile, BoxOrientation::kWalls, file);
  }
}

TEST_CASE("the measurement rasteriser against closed forms", "[world][cover]") {
  // A 20 x 10 slab turned by 30 degrees, its bounding box as the only box.
  const Piece slab{AlignedBox3d(Vector3d(0, 0, 0), Vector3d(20, 10, 12)), M_PI / 6, {50, 50, 0}};
  Building b;
  b.name = "slab";
  b.mesh = slab.mesh();
  const AlignedBox3d bbox = b.mesh.bounds();
  const AlignedBox3d region(Vector3d(30, 40, 0), Vector3d(80, 80, 20));
  const AltitudeCoverage at = measure_at_z({b}, {bbox}, region, 5.0, 0.05);
  const double slab_area = 200.0;
  const double bbox_area = bbox.sizes().x() * bbox.sizes().y();
  CHECK(at.region_m2 == Approx(2000.0));
  CHECK(at.solid_m2 == Approx(slab_area).epsilon(0.01));
  CHECK(at.blocked_m2 == Approx(bbox_area - slab_area).epsilon(0.01));
  CHECK(at.uncovered_m2 == 0.0);
  // Above the slab nothing is solid; an empty box list leaves the whole slab uncovered.
  CHECK(measure_at_z({b}, {bbox}, region, 13.0, 0.05).solid_m2 == 0.0);
  CHECK(measure_at_z({b}, std::vector<AlignedBox3d>{}, region, 5.0, 0.05).uncovered_fraction() ==
        Approx(1.0));
}

TEST_CASE("the measurement rasteriser: a hollow building's inside is enclosed, a courtyard free",
          "[world][cover]") {
  // courtyard_ring(): four closed bars around a 14 x 14 m courtyard, 15 m high, turned by 30
  // degrees. A closed roof slab over the whole ring (1 m on top) makes it a hollow building.
  const std::vector<Piece> ring = courtyard_ring();
  const Piece& bar = ring.front();
  const Piece roof{AlignedBox3d(Vector3d(0, 0, 15), Vector3d(30, 30, 16)), bar.angle, bar.offset};
  // Two roof halves with a 2 m slot between them: the inside sees the sky through the slot.
  const Piece west{AlignedBox3d(Vector3d(0, 0, 15), Vector3d(14, 30, 16)), bar.angle, bar.offset};
  const Piece east{AlignedBox3d(Vector3d(16, 0, 15), Vector3d(30, 30, 16)), bar.angle, bar.offset};
  auto building = [](std::vector<Piece> pieces) {
    Building b;
    b.name = "ring";
    b.mesh = union_mesh(pieces);
    return b;
  };
  const AlignedBox3d region(Vector3d(60, 40, 0), Vector3d(140, 120, 20));
  const std::vector<AlignedBox3d> none;
  const double courtyard = 14.0 * 14.0, walls = 30.0 * 30.0 - courtyard;
  const AltitudeCoverage open = measure_at_z({building(ring)}, none, region, 5.0, 0.05);
  CHECK(open.solid_m2 == Approx(walls).epsilon(0.01));
  CHECK(open.enclosed_m2 == 0.0);
  CHECK(open.free_air_m2 == Approx(80.0 * 80.0 - walls).epsilon(0.001));
  std::vector<Piece> hollow = ring;
  hollow.push_back(roof);
  const AltitudeCoverage closed = measure_at_z({building(hollow)}, none, region, 5.0, 0.05);
  CHECK(closed.solid_m2 == Approx(walls).epsilon(0.01));
  CHECK(closed.enclosed_m2 == Approx(courtyard).epsilon(0.01));
  CHECK(closed.free_air_m2 == Approx(80.0 * 80.0 - walls - courtyard).epsilon(0.001));
  // The bounding box blocks only the free air around the ring, not the enclosed inside.
  const AlignedBox3d bbox = building(hollow).mesh.bounds();
  const AltitudeCoverage boxed = measure_at_z({building(hollow)}, {bbox}, region, 5.0, 0.05);
  const double bbox_area = bbox.sizes().x() * bbox.sizes().y();
  CHECK(boxed.blocked_m2 == Approx(bbox_area - walls - courtyard).epsilon(0.01));
  // In the roof slab (the ring stands 2 m up: the slab is at 17..18 m) all is solid, nothing
  // enclosed; with a slot in the roof the inside is free air.
  const AltitudeCoverage in_roof = measure_at_z({building(hollow)}, none, region, 17.5, 0.05);
  CHECK(in_roof.solid_m2 == Approx(30.0 * 30.0).epsilon(0.01));
  CHECK(in_roof.enclosed_m2 == 0.0);
  std::vector<Piece> slotted = ring;
  slotted.push_back(west);
  slotted.push_back(east);
  CHECK(measure_at_z({building(slotted)}, none, region, 5.0, 0.05).enclosed_m2 == 0.0);
}
