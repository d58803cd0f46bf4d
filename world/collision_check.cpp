// Collision verification of the true continuous motion.
//
// Method (README text)
// --------------------
// Between samples k and k+1 the centre moves on the parabola p(tau) = p_k + v_k tau + a_k tau^2/2,
// tau in [0, dt]. On a sub-interval of length h its distance from the chord joining the
// sub-interval's end points is at most e = ||a_k|| h^2 / 8 (the deviation is a_k s (h - s) / 2),
// so the sphere of radius r swept along that piece of the parabola lies inside the capsule of
// the chord with radius r + e.
//
// Solids. A building is the solid its triangles allow, read by the rule the covers use
// (SolidRule, world/solidity.h: winding number, parity, or under an open surface the volume
// below its triangles down to its lowest point). Its boundary, solid_boundary(), is what FCL
// sees (internal/obstacle_index.cpp).
//
// Verdict. Each step starts as one chord; its capsule (radius r + e) is tested with fcl::collide
// against each building's solid boundary (one BVHModel<OBBRSS> per building; planner boxes as
// fcl::Box, queried in the box's own frame) behind a DynamicAABBTree broadphase over the
// buildings. A capsule that touches nothing proves its piece clear. A capsule that touches
// something is halved until e <= eps/2; a leaf that still touches is a contact. Hence:
//   - a real contact (the centre closer than r to the solid at some instant) is never missed;
//   - a contact is reported only if the centre comes within r + eps of the solid (chord within
//     r + eps/2, parabola within eps/2 of the chord): a false alarm needs a true clearance in
//     [0, eps).
// A piece whose capsule touches no boundary can still lie wholly inside a building, so its
// start is tested by the building's rule along the vertical ray (boxes: by their bounds).
//
// Time of first contact. The first piece's start when it lies inside the solid (a touching piece
// too: the walls between an open surface's prisms lie inside it); else, within the first leaf,
// bisection (to 1e-9 dt) on
// s -> "the capsule from p(tau0) to p(s), radius r + ||a|| (s - tau0)^2 / 8, touches the
// building": never later than the true first contact, earlier at most by the time the vehicle
// needs to close eps.
//
// Contacts. Consecutive touching (or wholly inside) pieces with the same building form one
// contact: step k, time t, building, witness point (the building's point nearest the centre at
// t) and depth, r minus the least signed centre-to-surface distance (negative inside) found by a
// golden-section search along the contact's span in each step: exact for convex closed
// buildings, an underestimate possible for concave ones and under open surfaces (the walls
// between their prisms count as surface).
//
// Minimum clearance (when collision free; otherwise it is minus the largest depth). Best-first
// branch and bound over pieces: a piece whose chord lies at distance d from the nearest
// building (fcl::distance of the chord's capsule through the broadphase) has a parabola
// clearance in [d - e - r, d + e - r]; steps start with the cheaper bound from bounding boxes.
// Pieces are refined in order of their lower bound until the smallest lower bound is within eps
// of the best upper bound, and that lower bound is reported: reported <= true minimum <=
// reported + eps, with (k, t, building, point) where the best upper bound was found. FCL's
// distance uses its own GJK (GST_INDEP, tolerance 1e-10): libccd's GJK returned distances
// 6e-3 m too large on random capsule-box cases and wrong ones for a bare segment square to a
// face; GST_INDEP agreed with the closed form to 1e-7 m on 24,000 random cases. A leaf whose
// capsule of radius r touches a surface after a clear verdict (a tangent flight) is measured
// again with a capsule of kThinProbe eps; a clear report's clearance is at least 0.
//
// Not fcl::continuousCollide: against meshes its conservative advancement crashes or misses and
// its naive solver misses corner clips (TOOLCHAIN.md); the capsule test is exact for a chord and
// costs a few microseconds. Cost: a 200-step verification of the Den Haag tile (41k triangles)
// takes 2-15 ms (bench/verify_bench), most of it in the clearance search.

#include "world/collision_check.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <unordered_map>
#include <utility>

#include "world/error.h"
#include "world/internal/obstacle_index.h"
#include "world/parabola.h"

namespace uavrhc {
namespace {

constexpr double kMaxCoordinate = 1e7;              // m
constexpr double kMaxTrajectorySpeed = 1e5;         // m/s
constexpr double kMaxTrajectoryAcceleration = 1e6;  // m/s^2

using Vec3 = Eigen::Vector3d;
using internal::Nearest;
using internal::ObstacleIndex;

constexpr double kInf = std::numeric_limits<double>::infinity();
// The clearance search's second probe, in units of the tolerance: a capsule of 1 um at the
// default 1 mm (FCL's own GJK, GST_INDEP, agreed with the closed form to 1e-7 m).
constexpr double kThinProbe = 1e-3;

/// One step of the motion, parametrised by the fraction f = tau / dt in [0, 1].
struct Step {
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  Vec3 a = Vec3::Zero();
  double t0 = 0.0;
  double dt = 1.0;

  Vec3 at(double f) const { return parabola_position(p, v, a, f * dt); }
  double deviation(double f0, double f1) const {
    const double h = (f1 - f0) * dt;
    return a.norm() * h * h / 8.0;
  }
  double time(double f) const { return t0 + f * dt; }
};

/// A piece of a step, [f0, f1] as fractions of dt (dyadic, so ends of neighbours compare equal).
struct Piece {
  int k = 0;
  double f0 = 0.0;
  double f1 = 1.0;
  bool inside = false;  // touches no surface, centre inside (else: a touching leaf)
};

struct Episode {
  int obstacle = -1;
  std::vector<Piece> pieces;
};

bool continues(const Piece& last, const Piece& next) {
  return (last.k == next.k && last.f1 == next.f0) ||
         (last.f1 == 1.0 && next.f0 == 0.0 && next.k == last.k + 1);
}

}  // namespace

struct CollisionChecker::Impl {
  ObstacleIndex index;

  /// The verdict's pieces that touch or lie inside a building, grouped into episodes.
  std::vector<Episode> find_episodes(const std::vector<Step>& steps, double r,
                                     double leaf_deviation, int* chords_checked) const;
  /// The nearest building to the chord's capsule of radius `radius`; when even that
  /// intersects a surface, distance 0 (the centre line is within `radius` of it) with the
  /// building's point nearest the chord's middle.
  Nearest nearest_to_chord(const Vec3& a, const Vec3& b, double radius) const;
  /// Sets the report's minimum clearance of a collision-free motion (obstacles present).
  void search_min_clearance(const std::vector<Step>& steps, double r, double eps,
                            VerificationReport* report) const;
};

CollisionChecker::CollisionChecker(const std::vector<Building>& buildings)
    : impl_(std::make_unique<Impl>()) {
  for (const Building& building : buildings) {
    if (building.mesh.empty()) continue;
    for (const auto& tri : building.mesh.triangles) {
      for (int index : tri) {
        if (index < 0 || index >= static_cast<int>(building.mesh.vertices.size())) {
          throw Error(fmt::format(
              "collision check: building '{}' has a triangle index {} outside its {} vertices",
              building.name, index, building.mesh.vertices.size()));
        }
      }
    }
    for (std::size_t v = 0; v < building.mesh.vertices.size(); ++v) {
      // Checked before FCL sees them: NaN vertices crashed its AABB tree and hid triangles.
      if (!(building.mesh.vertices[v].cwiseAbs().maxCoeff() <= kMaxCoordinate)) {
        throw Error(fmt::format(
            "collision check: building '{}' vertex {} is ({}, {}, {}): "
            "expected finite coordinates within +-{:g} m",
            building.name, v, building.mesh.vertices[v].x(), building.mesh.vertices[v].y(),
            building.mesh.vertices[v].z(), kMaxCoordinate));
      }
    }
    impl_->index.add_mesh(building.name, building.mesh);
  }
  impl_->index.finish();
}

CollisionChecker::CollisionChecker(const std::vector<Eigen::AlignedBox3d>& boxes,
                                   const std::vector<std::string>& names)
    : CollisionChecker(std::vector<TurnedBox>(boxes.begin(), boxes.end()), names) {}

CollisionChecker::CollisionChecker(const std::vector<TurnedBox>& turned,
                                   const std::vector<std::string>& names)
    : impl_(std::make_unique<Impl>()) {
  const std::vector<TurnedBox>& boxes = turned;
  if (boxes.size() != names.size()) {
    throw Error(fmt::format("collision check: {} boxes but {} names (expected one name a box)",
                            boxes.size(), names.size()));
  }
  for (size_t i = 0; i < boxes.size(); ++i) {
    const Eigen::AlignedBox3d& box = boxes[i].local();
    if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite()) {
      throw Error(
          fmt::format("collision check: box '{}' is empty or not finite (expected min <= "
                      "max, finite)",
                      names[i]));
    }
    if (!boxes[i].axis_aligned()) {
      // A turned box: its closed 12-triangle mesh in the world frame.
      TriangleMesh mesh = box_mesh(box);
      for (Vec3& v : mesh.vertices) v = boxes[i].to_world(v);
      impl_->index.add_mesh(names[i], mesh);
      continue;
    }
    impl_->index.add_box(names[i], box);
  }
  impl_->index.finish();
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

namespace {

// --- Input checks. ----------------------------------------------------------------------------

void check_verify_inputs(const Trajectory& trajectory, const VerificationOptions& options) {
  if (trajectory.empty()) throw Error("collision check: the trajectory has no samples");
  if (!(trajectory.dt > 0.0) || !std::isfinite(trajectory.dt)) {
    throw Error(fmt::format("collision check: trajectory dt is {} (expected a positive number)",
                            trajectory.dt));
  }
  if (!(options.radius >= 0.0) || !std::isfinite(options.radius)) {
    throw Error(fmt::format("collision check: radius is {} (expected >= 0)", options.radius));
  }
  if (!(options.tolerance > 0.0) || !std::isfinite(options.tolerance)) {
    throw Error(fmt::format("collision check: tolerance is {} (expected > 0)", options.tolerance));
  }
  for (const TrajectorySample& s : trajectory.samples) {
    if (!s.position.allFinite() || !s.velocity.allFinite() || !s.acceleration.allFinite()) {
      throw Error(fmt::format("collision check: trajectory sample k = {} is not finite", s.k));
    }
    // Beyond these the capsule arithmetic loses the precision of the verdict (a 1e18 m/s
    // trajectory through a wall was "collision free").
    if (!(s.position.cwiseAbs().maxCoeff() <= kMaxCoordinate) ||
        !(s.velocity.cwiseAbs().maxCoeff() <= kMaxTrajectorySpeed) ||
        !(s.acceleration.cwiseAbs().maxCoeff() <= kMaxTrajectoryAcceleration)) {
      throw Error(
          fmt::format("collision check: trajectory sample k = {} lies beyond +-{:g} m, "
                      "+-{:g} m/s or +-{:g} m/s^2",
                      s.k, kMaxCoordinate, kMaxTrajectorySpeed, kMaxTrajectoryAcceleration));
    }
  }
}

/// The steps of the motion: a single sample is a motionless sphere; otherwise one Step per
/// consecutive pair of samples.
std::vector<Step> trajectory_steps(const Trajectory& trajectory) {
  std::vector<Step> steps;
  const int step_count = std::max(1, trajectory.steps());
  for (int k = 0; k < step_count; ++k) {
    const TrajectorySample& s = trajectory.samples[k];
    Step step;
    step.p = s.position;
    step.t0 = s.t;
    step.dt = trajectory.dt;
    if (trajectory.steps() > 0) {
      step.v = s.velocity;
      step.a = s.acceleration;
    }
    steps.push_back(step);
  }
  return steps;
}

// --- Contacts: first contact time, witness, depth. ------------------------------------------

/// The deepest point of all contacts: the clearance of a trajectory in collision.
struct Deepest {
  double signed_distance = kInf;
  int k = 0;
  double t = 0.0;
  Vec3 point = Vec3::Zero();
  int obstacle = -1;
};

struct ContactsFound {
  std::vector<Contact> contacts;  // sorted by time, then building
  bool all_at_start = true;       // every episode starts at the trajectory's start
  Deepest deepest;
};

/// The fraction of dt at which the episode's first piece first touches the obstacle:
/// bisection on the capsule from the piece's start (never later than the true first contact).
double first_contact_fraction(const ObstacleIndex& index, int obstacle, const Step& step,
                              const Piece& first, double r) {
  // Inside from the piece's start (it may touch a surface inside the solid too: the walls
  // between an open surface's prisms, solid_boundary()): the contact starts there.
  if (first.inside || index.is_inside(obstacle, step.at(first.f0))) return first.f0;
  auto touches_until = [&](double f) {
    return index.touches(obstacle,
                         {step.at(first.f0), step.at(f), r + step.deviation(first.f0, f)});
  };
  if (touches_until(first.f0)) return first.f0;
  double lo = first.f0;
  double hi = first.f1;
  while ((hi - lo) > 1e-9) {
    const double mid = 0.5 * (lo + hi);
    (touches_until(mid) ? hi : lo) = mid;
  }
  return hi;
}

/// The least signed centre-to-surface distance (negative inside) over the episode, sampled at
/// its first contact, at the ends of its span in each step and at a golden-section minimum
/// within each span. Sets `contact->inside` and lowers `deepest`.
double least_signed_distance(const ObstacleIndex& index, int obstacle,
                             const std::vector<Step>& steps, const Episode& episode,
                             double f_contact, Contact* contact, Deepest* deepest) {
  double least = kInf;
  auto consider = [&](double signed_distance, int k, double f, const Vec3& point) {
    if (signed_distance < least) least = signed_distance;
    if (signed_distance < deepest->signed_distance) {
      *deepest = {signed_distance, k, steps[k].time(f), point, obstacle};
    }
  };
  auto sample = [&](int k, double f) {
    const Vec3 x = steps[k].at(f);
    const Nearest n = index.point_distance(obstacle, x);
    const bool in = index.is_inside(obstacle, x);
    contact->inside = contact->inside || in;
    consider(in ? -n.distance : n.distance, k, f, n.point);
  };
  sample(episode.pieces.front().k, f_contact);
  // Per step, over the span of the episode's pieces in it: the ends, and a golden-section
  // search for the deepest point (the signed distance to a convex building is convex along a
  // line, so this is exact for convex buildings and nearly straight pieces; a sample
  // otherwise).
  for (size_t i = 0; i < episode.pieces.size();) {
    const int k = episode.pieces[i].k;
    const double span_lo = episode.pieces[i].f0;
    double span_hi = episode.pieces[i].f1;
    for (; i < episode.pieces.size() && episode.pieces[i].k == k; ++i) {
      contact->inside = contact->inside || episode.pieces[i].inside;
      span_hi = episode.pieces[i].f1;
    }
    sample(k, span_lo);
    sample(k, span_hi);
    constexpr double kGolden = 0.6180339887498949;
    auto signed_at = [&](double f) {
      const Vec3 x = steps[k].at(f);
      const double d = index.point_distance(obstacle, x).distance;
      return index.is_inside(obstacle, x) ? -d : d;
    };
    double lo = span_lo, hi = span_hi;
    double x1 = hi - kGolden * (hi - lo), x2 = lo + kGolden * (hi - lo);
    double v1 = signed_at(x1), v2 = signed_at(x2);
    for (int iteration = 0; iteration < 40; ++iteration) {
      if (v1 < v2) {
        hi = x2, x2 = x1, v2 = v1, x1 = hi - kGolden * (hi - lo), v1 = signed_at(x1);
      } else {
        lo = x1, x1 = x2, v1 = v2, x2 = lo + kGolden * (hi - lo), v2 = signed_at(x2);
      }
    }
    sample(k, v1 < v2 ? x1 : x2);
  }
  return least;
}

/// One contact per episode (at most `max_contacts` listed; every episode counts for
/// `all_at_start`, the listed ones for the deepest point).
ContactsFound describe_contacts(const ObstacleIndex& index, const std::vector<Step>& steps,
                                const std::vector<Episode>& episodes, double r, double start_time,
                                int max_contacts) {
  ContactsFound found;
  for (const Episode& episode : episodes) {
    const int obstacle = episode.obstacle;
    const Piece& first = episode.pieces.front();
    const Step& step = steps[first.k];
    const double f_contact = first_contact_fraction(index, obstacle, step, first, r);
    const bool at_start = first.k == 0 && f_contact == 0.0;
    found.all_at_start = found.all_at_start && at_start;
    // Past the listing limit an episode only counts for all_at_start, except that the first one
    // is always measured, so that a collision has a deepest point even with max_contacts <= 0.
    const bool listed = static_cast<int>(found.contacts.size()) < max_contacts;
    if (!listed && found.deepest.obstacle >= 0) continue;

    Contact contact;
    contact.k = first.k;
    contact.t = at_start ? start_time : step.time(f_contact);
    contact.obstacle = index.name(obstacle);
    contact.rule = index.rule(obstacle);
    const Vec3 centre = step.at(f_contact);
    contact.point = index.point_distance(obstacle, centre).point;
    const double least =
        least_signed_distance(index, obstacle, steps, episode, f_contact, &contact, &found.deepest);
    contact.depth = r - least;
    if (listed) found.contacts.push_back(contact);
  }
  std::stable_sort(found.contacts.begin(), found.contacts.end(),
                   [](const Contact& a, const Contact& b) {
                     return a.t < b.t || (a.t == b.t && a.obstacle < b.obstacle);
                   });
  return found;
}

/// A piece of the clearance search with a lower bound on its clearance.
struct ClearanceNode {
  double lower;
  int k;
  double f0;
  double f1;
  bool exact;  // lower from the chord's distance (else from bounding boxes only)
  bool operator>(const ClearanceNode& o) const {
    return lower > o.lower || (lower == o.lower && (k > o.k || (k == o.k && f0 > o.f0)));
  }
};

}  // namespace

// --- Verdict: every piece whose swept sphere touches or lies inside a building. ------------

std::vector<Episode> CollisionChecker::Impl::find_episodes(const std::vector<Step>& steps, double r,
                                                           double leaf_deviation,
                                                           int* chords_checked) const {
  std::vector<Episode> episodes;
  std::unordered_map<int, int> open_episode;  // obstacle -> its latest episode
  auto add_piece = [&](int obstacle, const Piece& piece) {
    auto it = open_episode.find(obstacle);
    if (it != open_episode.end() && continues(episodes[it->second].pieces.back(), piece)) {
      episodes[it->second].pieces.push_back(piece);
      return;
    }
    open_episode[obstacle] = static_cast<int>(episodes.size());
    episodes.push_back({obstacle, {piece}});
  };
  std::vector<int> hits;
  std::vector<int> inside;
  // Explicit stack, right half pushed first, so pieces come out in time order.
  for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
    const Step& step = steps[k];
    std::vector<std::pair<double, double>> stack = {{0.0, 1.0}};
    while (!stack.empty()) {
      const auto [f0, f1] = stack.back();
      stack.pop_back();
      const double deviation = step.deviation(f0, f1);
      const Vec3 p0 = step.at(f0);
      index.touched({p0, step.at(f1), r + deviation}, &hits);
      ++*chords_checked;
      if (!hits.empty() && deviation > leaf_deviation) {
        const double fm = 0.5 * (f0 + f1);
        stack.push_back({fm, f1});
        stack.push_back({f0, fm});
        continue;
      }
      for (int i : hits) add_piece(i, {k, f0, f1, false});
      // Touching no surface of a building, the piece is wholly inside it or wholly outside.
      index.containing(p0, &inside);
      for (int i : inside) {
        if (!std::binary_search(hits.begin(), hits.end(), i)) add_piece(i, {k, f0, f1, true});
      }
    }
  }
  return episodes;
}

// --- Minimum clearance: best-first branch and bound over pieces. ----------------------------

Nearest CollisionChecker::Impl::nearest_to_chord(const Vec3& a, const Vec3& b,
                                                 double radius) const {
  Nearest n = index.nearest({a, b, radius});
  if (n.obstacle >= 0 && n.distance < 0.0) {
    n.point = index.point_distance(n.obstacle, 0.5 * (a + b)).point;
    n.distance = 0.0;
  }
  return n;
}

void CollisionChecker::Impl::search_min_clearance(const std::vector<Step>& steps, double r,
                                                  double eps, VerificationReport* report) const {
  const double leaf_deviation = 0.5 * eps;
  // Chord distances are measured with a capsule of this radius, added back: libccd's GJK
  // returns wrong (too large) distances for a bare segment square to a face.
  const double probe = r > 0.0 ? r : 0.5 * eps;
  std::priority_queue<ClearanceNode, std::vector<ClearanceNode>, std::greater<ClearanceNode>> queue;
  double best_upper = kInf;
  auto evaluate = [&](int k, double f0, double f1) {
    const Step& step = steps[k];
    const Vec3 a = step.at(f0);
    const Vec3 b = step.at(f1);
    const double deviation = step.deviation(f0, f1);
    double used = probe;
    Nearest n = index.nearest({a, b, probe});
    if (n.obstacle < 0) return;  // nothing in reach (cannot happen with obstacles present)
    if (n.distance < 0.0 && deviation <= leaf_deviation) {
      // A leaf within `probe` of a surface after a clear verdict: the centre passes at about r
      // (a tangent flight). Measured again with a thin capsule, so that the leaf gets its
      // distance and its building (it stopped the search at -r, near no building, before).
      used = kThinProbe * eps;
      n = nearest_to_chord(a, b, used);
    }
    if (n.distance < 0.0) {  // the chord is within `used` of a surface: a lower bound only
      queue.push({-r - deviation, k, f0, f1, true});
      return;
    }
    n.distance += used;  // centre line to surface
    const double upper = n.distance + deviation - r;
    if (upper < best_upper) {
      best_upper = upper;
      const Vec3 ab = b - a;
      const double u = ab.squaredNorm() > 0.0
                           ? std::clamp((n.point - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0)
                           : 0.0;
      report->min_clearance_k = k;
      report->min_clearance_t = step.time(f0 + u * (f1 - f0));
      report->min_clearance_obstacle = index.name(n.obstacle);
      report->min_clearance_point = n.point;
    }
    queue.push({n.distance - deviation - r, k, f0, f1, true});
  };
  // Whole steps start with the cheap bound (box to box), so steps far from every building never
  // need an exact distance.
  for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
    const Step& step = steps[k];
    const double aabb = index.aabb_distance({step.at(0.0), step.at(1.0), probe});
    queue.push({aabb + probe - step.deviation(0.0, 1.0) - r, k, 0.0, 1.0, false});
  }
  double lower_bound = kInf;
  while (!queue.empty()) {
    const ClearanceNode node = queue.top();
    queue.pop();
    if (node.lower >= best_upper - eps) {
      lower_bound = node.lower;
      break;
    }
    if (!node.exact) {
      evaluate(node.k, node.f0, node.f1);
      continue;
    }
    // A leaf always stops the search: its bounds are at most eps apart (one that crosses a
    // surface cannot occur after a clear verdict; its bound is then reported as it is).
    if (steps[node.k].deviation(node.f0, node.f1) <= leaf_deviation) {
      lower_bound = node.lower;
      break;
    }
    const double fm = 0.5 * (node.f0 + node.f1);
    evaluate(node.k, node.f0, fm);
    evaluate(node.k, fm, node.f1);
  }
  // Collision free: the sphere never meets a building (no real contact is missed), so the true
  // clearance is at least 0 and a negative lower bound is raised to it.
  report->min_clearance_m = std::max(0.0, std::min(lower_bound, best_upper));
}

VerificationReport CollisionChecker::verify(const Trajectory& trajectory,
                                            const VerificationOptions& options) const {
  check_verify_inputs(trajectory, options);
  const Impl& impl = *impl_;
  const double r = options.radius;
  const double eps = options.tolerance;
  const std::vector<Step> steps = trajectory_steps(trajectory);

  VerificationReport report;
  for (int i = 0; i < impl.index.size(); ++i) {
    const SolidRule rule = impl.index.rule(i);
    ++(rule == SolidRule::kWinding  ? report.solids_winding
       : rule == SolidRule::kParity ? report.solids_parity
                                    : report.solids_open);
  }
  const std::vector<Episode> episodes =
      impl.find_episodes(steps, r, 0.5 * eps, &report.chords_checked);
  ContactsFound found = describe_contacts(impl.index, steps, episodes, r,
                                          trajectory.samples.front().t, options.max_contacts);
  report.collision_free = episodes.empty();
  report.touches_only_at_start = !episodes.empty() && found.all_at_start;
  report.contacts = std::move(found.contacts);

  if (!report.collision_free) {
    const Deepest& deepest = found.deepest;
    report.min_clearance_m = deepest.signed_distance - r;
    report.min_clearance_k = deepest.k;
    report.min_clearance_t = deepest.t;
    report.min_clearance_obstacle = impl.index.name(deepest.obstacle);
    report.min_clearance_point = deepest.point;
    return report;
  }
  if (!options.compute_clearance) return report;
  if (impl.index.empty()) {
    report.min_clearance_m = kInf;
    return report;
  }
  impl.search_min_clearance(steps, r, eps, &report);
  return report;
}

void check_flight_limits(const Trajectory& trajectory, const FlightLimits& limits,
                         VerificationReport* report) {
  const std::optional<std::string> violation = first_limit_violation(trajectory, limits);
  report->within_limits = !violation;
  report->limit_violation = violation.value_or("");
}

std::string solids_note(const VerificationReport& report) {
  if (report.solids_parity == 0 && report.solids_open == 0) return "";
  std::string note = fmt::format("solids as the covers read them: {} closed (winding number)",
                                 report.solids_winding);
  if (report.solids_parity > 0) {
    note += fmt::format(", {} closed but inconsistently wound (ray parity)", report.solids_parity);
  }
  if (report.solids_open > 0) {
    note +=
        fmt::format(", {} open surface{} (the volume under {} triangles)", report.solids_open,
                    report.solids_open == 1 ? "" : "s", report.solids_open == 1 ? "its" : "their");
  }
  return note;
}

CollisionChecker raw_box_checker(const std::vector<ObstacleBox>& boxes) {
  std::vector<TurnedBox> raw;
  std::vector<std::string> names;
  raw.reserve(boxes.size());
  names.reserve(boxes.size());
  for (const ObstacleBox& b : boxes) {
    raw.push_back(b.raw);
    names.push_back(b.building);
  }
  return CollisionChecker(raw, names);
}

}  // namespace uavrhc
