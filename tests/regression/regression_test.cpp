// Collision-verified regression tests (issue 4): every scene in scenes/ is planned with `full`,
// `adaptive` and fixed N in {8, 14}, and what was flown is verified against the real building
// triangles (and, as a second check, against the planner's raw boxes).
//
// - `segments` avoidance (the default): every trajectory must be collision free; a failure
//   names the contact (scene, strategy, k, t, building, depth).
// - `samples` avoidance (the paper's): the chords between clear samples may cut a corner. The
//   number of contacts per run is asserted exactly (kSamplesContacts): the evidence for the
//   default.
//
// A run that does not reach the goal is verified all the same: what was flown must be clear.
#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "planner/planner.h"
#include "planner/scene.h"
#include "planner/strategy.h"
#include "skip.h"
#include "world/collision_check.h"
#include "world/obstacle_boxes.h"

using namespace uavrhc;
namespace fs = std::filesystem;

namespace {

const fs::path kScenesDir = UAVRHC_SCENES_DIR;
const fs::path kCitiesData = fs::path(UAVRHC_SHARED_DATA_DIR) / "cities";

// The strategies every scene is planned with, in table order.
const char* const kStrategies[] = {"full", "adaptive", "fixed_N8", "fixed_N14"};
constexpr int kStrategyCount = 4;

const StrategySpec kSpecs[] = {{"full"}, {"adaptive"}, {"fixed", 8}, {"fixed", 14}};

// Contacts against the real triangles with `samples` avoidance, per strategy (kStrategies
// order): the evidence for the default `segments`. Obtained by running the `samples` cases of
// this binary (`regression_test "[samples]"`, the table and contact list it prints) with CBC
// at threads = 1. Only runs whose solves were all proven optimal are recorded and compared: a
// solve stopped at its time limit depends on the machine's speed (kNotRecorded, and such a run
// is reported with a WARN instead). A planner change that changes a trajectory changes these
// numbers and fails the case: re-measure and explain the change.
constexpr int kNotRecorded = -1;  // a solve hit its time limit when the counts were taken

struct KnownScene {
  const char* file;     // relative to scenes/
  double time_limit_s;  // per-solve limit for this test (0: the scene's own)
  int samples_contacts[kStrategyCount];
};

const KnownScene kKnownScenes[] = {
    {"paper_scene_one.json", 0.0, {3, 3, 3, 3}},
    {"paper_scene_two.json", 0.0, {7, 6, 4, 5}},
    // Not recorded: full and adaptive stop at the time limit (5 s per solve here).
    {"cities/fuerth.json", 5.0, {kNotRecorded, kNotRecorded, 4, 4}},
    // Adaptive: 1 (was 2) since plans end at rest and N shrinks one step at a time (issue 10).
    {"cities/gazebo_block.json", 5.0, {2, 1, 2, 2}},
    // Delft (146 boxes, one per building): most solves stop at the 5 s limit, so no count is
    // asserted; the segments runs are still verified (any feasible plan keeps its chords clear).
    {"cities/delft.json", 5.0, {kNotRecorded, kNotRecorded, kNotRecorded, kNotRecorded}},
    // Den Haag (838 boxes): even P(0, 8) finds no solution within 5 s, so a run takes minutes:
    // hidden cases ([.slow], run them by name) until the planner is fast enough for the CI
    // budget. Counts not recorded.
    {"cities/denhaag.json", 5.0, {kNotRecorded, kNotRecorded, kNotRecorded, kNotRecorded}},
};

const KnownScene* find_known(const std::string& relative) {
  for (const KnownScene& s : kKnownScenes) {
    if (relative == s.file) return &s;
  }
  return nullptr;
}

// scenes/*.json and scenes/cities/*.json, as paths relative to scenes/, sorted.
std::vector<std::string> scene_files() {
  std::vector<std::string> out;
  for (const fs::path& dir : {kScenesDir, kScenesDir / "cities"}) {
    if (!fs::is_directory(dir)) continue;
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file() && e.path().extension() == ".json") {
        out.push_back(fs::relative(e.path(), kScenesDir).generic_string());
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool is_city(const std::string& relative) { return relative.rfind("cities/", 0) == 0; }

std::string describe(const Contact& c) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(4) << "k = " << c.k << ", t = " << c.t << " s, building '"
    << c.obstacle << "', depth " << c.depth << " m, witness (" << c.point.x() << ", " << c.point.y()
    << ", " << c.point.z() << ")" << (c.inside ? ", centre inside" : "");
  return s.str();
}

std::string describe_contacts(const VerificationReport& report, std::size_t max_listed = 10) {
  std::ostringstream s;
  s << report.contacts.size() << " contact(s)";
  for (std::size_t i = 0; i < report.contacts.size() && i < max_listed; ++i) {
    s << "\n    " << describe(report.contacts[i]);
  }
  if (report.contacts.size() > max_listed) s << "\n    ...";
  return s.str();
}

struct Outcome {
  std::string strategy;
  RunResult result;
  VerificationReport real;   // against the building triangles
  VerificationReport boxes;  // against the planner's raw (uninflated) boxes
  int solves_at_limit = 0;   // solves that stopped at the time limit
  double plan_s = 0.0;
  double verify_s = 0.0;
};

struct SceneRuns {
  Scene scene;
  std::vector<Outcome> outcomes;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Loads the scene, sets the avoidance, plans every strategy and verifies each flown trajectory.
SceneRuns plan_and_verify(const std::string& relative, Avoidance avoidance, double time_limit_s) {
  SceneRuns runs;
  Scene& scene = runs.scene;
  scene = load_scene(kScenesDir / relative);
  scene.planner.avoidance = avoidance;  // before extraction: the inflation depends on it
  if (time_limit_s > 0.0) scene.planner.time_limit_s = time_limit_s;
  const ObstacleSet obstacles = extract_obstacles(scene);
  validate_query(scene, obstacles);

  const CollisionChecker real_checker(scene.world.buildings);
  const CollisionChecker box_checker = raw_box_checker(obstacles.boxes);
  VerificationOptions vo;
  vo.radius = scene.mission.vehicle.radius;
  vo.max_contacts = 1000000;  // count every contact, not only the first hundred

  for (int i = 0; i < kStrategyCount; ++i) {
    Outcome o;
    o.strategy = kStrategies[i];
    auto t0 = std::chrono::steady_clock::now();
    o.result = run_strategy(kSpecs[i], scene, obstacles);
    o.plan_s = seconds_since(t0);
    for (const SolveRecord& r : o.result.solves) {
      if (r.status == SolveStatus::kFeasibleTimeLimit ||
          r.status == SolveStatus::kNoSolutionTimeLimit) {
        ++o.solves_at_limit;
      }
    }
    t0 = std::chrono::steady_clock::now();
    o.real = real_checker.verify(o.result.trajectory, vo);
    o.boxes = box_checker.verify(o.result.trajectory, vo);
    o.verify_s = seconds_since(t0);
    // Progress on stdout: the city scenes take minutes.
    std::cout << "  [" << relative << ", " << to_string(avoidance) << "] " << o.strategy
              << ": planned in " << std::fixed << std::setprecision(1) << o.plan_s << " s ("
              << o.result.solves_count() << " solves, " << o.solves_at_limit
              << " at the time limit), " << o.real.contacts.size() << " contact(s)\n"
              << std::flush;
    runs.outcomes.push_back(std::move(o));
  }
  return runs;
}

void print_table(const std::string& relative, Avoidance avoidance, const SceneRuns& runs) {
  std::ostringstream s;
  s << "\n"
    << relative << " (" << runs.scene.world.buildings.size() << " buildings), "
    << to_string(avoidance) << " avoidance, time limit "
    << (runs.outcomes.empty() ? 0.0
                              : runs.outcomes.front().result.settings.time_limit_s.value_or(0))
    << " s/solve\n";
  s << "  strategy   reached  M    solves at_limit  contacts(real) contacts(boxes)  "
       "min_clear_m  plan_s  verify_s\n";
  for (const Outcome& o : runs.outcomes) {
    s << "  " << std::left << std::setw(10) << o.strategy << " " << std::setw(8)
      << (o.result.reached ? "yes" : "no") << " " << std::setw(4)
      << (o.result.arrival_step ? std::to_string(*o.result.arrival_step) : "-") << " " << std::right
      << std::setw(6) << o.result.solves_count() << " " << std::setw(8) << o.solves_at_limit << " "
      << std::setw(15) << o.real.contacts.size() << " " << std::setw(15) << o.boxes.contacts.size()
      << "  " << std::fixed << std::setprecision(3) << std::setw(11) << o.real.min_clearance_m
      << " " << std::setprecision(1) << std::setw(7) << o.plan_s << " " << std::setprecision(2)
      << std::setw(9) << o.verify_s << "\n";
  }
  std::cout << s.str() << std::flush;
}

// What holds for every flown trajectory, whatever the avoidance: it starts at the start state
// and obeys the dynamics between samples, so the verified parabolas are the motion flown.
void check_flown(const std::string& context, const Scene& scene, const Outcome& o) {
  INFO(context);
  REQUIRE(!o.result.trajectory.empty());
  CHECK((o.result.trajectory.samples.front().position - scene.mission.start.position).norm() <
        1e-9);
  double max_error = 0.0;
  CHECK(o.result.trajectory.first_dynamics_violation(1e-6, &max_error) == -1);
}

// Returns false when a city scene's data is missing, after marking the test case skipped
// (ctest shows it as skipped; under UAVRHC_REQUIRE_DATA=1 it fails).
bool data_present(const std::string& relative) {
  if (is_city(relative) && !fs::is_directory(kCitiesData)) {
    uavrhc::test::skip(relative + ": city data not found at " + kCitiesData.string());
    return false;
  }
  return true;
}

void check_segments(const std::string& relative, double time_limit_s) {
  if (!data_present(relative)) return;
  const SceneRuns runs = plan_and_verify(relative, Avoidance::kSegments, time_limit_s);
  print_table(relative, Avoidance::kSegments, runs);
  for (const Outcome& o : runs.outcomes) {
    const std::string context = relative + ", strategy " + o.strategy + ", segments avoidance (" +
                                (o.result.reached ? "reached" : "not reached: " + o.result.reason) +
                                ")";
    check_flown(context, runs.scene, o);
    {
      INFO(context << "\n  against the real triangles: " << describe_contacts(o.real));
      CHECK(o.real.collision_free);
    }
    {
      INFO(context << "\n  against the planner's raw boxes: " << describe_contacts(o.boxes));
      CHECK(o.boxes.collision_free);
    }
  }
}

struct SamplesCount {
  int contacts = 0;           // contacts with the real triangles
  bool deterministic = true;  // no solve stopped at its time limit
};

// Verifies the `samples` runs and returns their contacts with the real triangles per strategy.
std::vector<SamplesCount> count_samples(const std::string& relative, double time_limit_s) {
  const SceneRuns runs = plan_and_verify(relative, Avoidance::kSamples, time_limit_s);
  print_table(relative, Avoidance::kSamples, runs);
  std::vector<SamplesCount> counts;
  int cut = 0;
  int total = 0;
  for (const Outcome& o : runs.outcomes) {
    check_flown(relative + ", strategy " + o.strategy + ", samples avoidance", runs.scene, o);
    for (const Contact& c : o.real.contacts) {
      std::cout << "    " << o.strategy << ": " << describe(c) << "\n";
    }
    counts.push_back({static_cast<int>(o.real.contacts.size()), o.solves_at_limit == 0});
    cut += o.real.collision_free ? 0 : 1;
    total += static_cast<int>(o.real.contacts.size());
  }
  std::cout << "  " << relative << ", samples: " << cut << " of " << runs.outcomes.size()
            << " trajectories cut a corner, " << total << " contact(s) in all\n"
            << std::flush;
  return counts;
}

void check_samples(const std::string& relative) {
  if (!data_present(relative)) return;
  const KnownScene* known = find_known(relative);
  REQUIRE(known != nullptr);
  const std::vector<SamplesCount> counts = count_samples(relative, known->time_limit_s);
  REQUIRE(counts.size() == static_cast<std::size_t>(kStrategyCount));
  for (int i = 0; i < kStrategyCount; ++i) {
    const int expected = known->samples_contacts[i];
    const std::string context = relative + ", strategy " + kStrategies[i] + ", samples avoidance";
    if (!counts[i].deterministic) {
      // A solve stopped at its time limit: what was flown depends on the machine's speed.
      WARN(context << ": a solve stopped at its time limit, the count (" << counts[i].contacts
                   << ") is not compared with the recorded one (" << expected << ")");
    } else if (expected == kNotRecorded) {
      WARN(context << ": every solve optimal here, but no count is recorded (a solve hit the "
                   << "limit when the counts were taken); found " << counts[i].contacts);
    } else {
      INFO(context << ": contacts with the real triangles");
      CHECK(counts[i].contacts == expected);
    }
  }
}

void check_segments_known(const std::string& relative) {
  const KnownScene* known = find_known(relative);
  REQUIRE(known != nullptr);
  check_segments(relative, known->time_limit_s);
}

}  // namespace

// One case per scene and avoidance mode: ctest runs them in parallel.
TEST_CASE("paper_scene_one: segments runs are collision free", "[regression][segments]") {
  check_segments_known("paper_scene_one.json");
}
TEST_CASE("paper_scene_one: samples runs cut corners as recorded", "[regression][samples]") {
  check_samples("paper_scene_one.json");
}
TEST_CASE("paper_scene_two: segments runs are collision free", "[regression][segments]") {
  check_segments_known("paper_scene_two.json");
}
TEST_CASE("paper_scene_two: samples runs cut corners as recorded", "[regression][samples]") {
  check_samples("paper_scene_two.json");
}
TEST_CASE("delft: segments runs are collision free", "[regression][segments][city]") {
  check_segments_known("cities/delft.json");
}
TEST_CASE("delft: samples runs cut corners as recorded", "[regression][samples][city]") {
  check_samples("cities/delft.json");
}
TEST_CASE("denhaag: segments runs are collision free", "[regression][segments][city]") {
  check_segments_known("cities/denhaag.json");
}
TEST_CASE("denhaag: samples runs cut corners as recorded", "[regression][samples][city]") {
  check_samples("cities/denhaag.json");
}
TEST_CASE("fuerth: segments runs are collision free", "[regression][segments][city]") {
  check_segments_known("cities/fuerth.json");
}
TEST_CASE("fuerth: samples runs cut corners as recorded", "[regression][samples][city]") {
  check_samples("cities/fuerth.json");
}
TEST_CASE("gazebo_block: segments runs are collision free", "[regression][segments][city]") {
  check_segments_known("cities/gazebo_block.json");
}
TEST_CASE("gazebo_block: samples runs cut corners as recorded", "[regression][samples][city]") {
  check_samples("cities/gazebo_block.json");
}

// The scene folder is enumerated: every listed scene must still exist, and a scene file added
// to scenes/ without its own case above is planned and verified here (segments: must be
// collision free; samples: the count is printed, to be recorded in kKnownScenes).
TEST_CASE("every scene file in scenes/ is verified", "[regression][coverage]") {
  const std::vector<std::string> files = scene_files();
  for (const KnownScene& known : kKnownScenes) {
    INFO("scene listed in the regression test but missing: " << (kScenesDir / known.file));
    CHECK(std::find(files.begin(), files.end(), known.file) != files.end());
  }
  for (const std::string& relative : files) {
    if (find_known(relative) != nullptr) continue;
    // The street-level tiles have their own cases (street_test.cpp).
    if (relative.size() > 12 && relative.compare(relative.size() - 12, 12, "_street.json") == 0) {
      continue;
    }
    WARN("scene " << relative << " has no case of its own in regression_test.cpp: verified here; "
                  << "add it to kKnownScenes with its samples counts");
    check_segments(relative, 0.0);
    if (data_present(relative)) count_samples(relative, 0.0);
  }
}
