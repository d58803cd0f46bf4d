// uavrhc-ompl: the OMPL peer (issue 14). Plans a scene's query through the planner's inflated
// boxes with one of OMPL 1.5.2's asymptotically optimal planners for a set time, times the
// geometric path under the vehicle's per-axis limits, verifies it against the real triangles
// and writes trajectory.csv, steps.csv and summary.json in `uavrhc run`'s formats.
//
// Time parametrisation: the vehicle stops at every waypoint. Each segment (length L, unit
// direction d) is flown with constant accelerations held over whole steps of the scene's dt:
// +alpha d for n_a steps, coast for m - n_a steps, -alpha d for n_a steps, where
// alpha = L / (dt^2 n_a m), speed limit s_v = v_max / max_i |d_i| (alpha n_a dt <= s_v) and
// acceleration limit s_a = a_max / max_i |d_i| (alpha <= s_a): the fewest steps n_a + m over
// n_a. Velocity and acceleration stay parallel to d, so the exact motion between samples stays
// on the segment (no corner is cut) and every axis respects v_max and a_max.
#include <fmt/format.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/LBTRRT.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/sst/SST.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/internal/verification_json.h"
#include "app/names.h"
#include "app/ompl_args.h"
#include "app/output_stage.h"
#include "app/report.h"
#include "app/sweep.h"
#include "planner/cost.h"
#include "planner/scene.h"
#include "world/collision_check.h"
#include "world/error.h"
#include "world/file_io.h"
#include "world/obstacle_boxes.h"
#include "world/trajectory.h"

namespace fs = std::filesystem;
namespace ob = ompl::base;
namespace og = ompl::geometric;
using namespace uavrhc;

namespace {

// The planner's boxes, axis-aligned or turned about the vertical: every test below runs in the
// box's own frame, where it is axis-aligned.
using Box = TurnedBox;

Eigen::Vector3d point_of(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1], v->values[2]};
}

bool inside_closed(const Eigen::Vector3d& p, const Box& b) { return b.contains(p); }

// First parameter t in [0, 1] where p + t (q - p) meets the closed box (slabs), or none.
std::optional<double> segment_entry(const Eigen::Vector3d& world_p, const Eigen::Vector3d& world_q,
                                    const Box& turned) {
  const Eigen::AlignedBox3d& b = turned.local();
  const Eigen::Vector3d p = turned.to_local(world_p), q = turned.to_local(world_q);
  double t0 = 0, t1 = 1;
  const Eigen::Vector3d d = q - p;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) {
      if (p[i] < b.min()[i] || p[i] > b.max()[i]) return std::nullopt;
      continue;
    }
    double a = (b.min()[i] - p[i]) / d[i], c = (b.max()[i] - p[i]) / d[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
    if (t0 > t1) return std::nullopt;
  }
  return t0;
}

// Valid: inside the map, outside every inflated box (exact point tests).
class BoxValidity : public ob::StateValidityChecker {
 public:
  BoxValidity(const ob::SpaceInformationPtr& si, const std::vector<Box>* boxes)
      : ob::StateValidityChecker(si), boxes_(boxes) {}
  bool isValid(const ob::State* s) const override {
    if (!si_->satisfiesBounds(s)) return false;
    const Eigen::Vector3d p = point_of(s);
    for (const Box& b : *boxes_) {
      if (inside_closed(p, b)) return false;
    }
    return true;
  }

 private:
  const std::vector<Box>* boxes_;
};

// Exact segment-against-box motion checks (no sampling resolution to tune or to miss a
// corner): the map is convex, so valid end points keep the segment inside it.
class BoxMotion : public ob::MotionValidator {
 public:
  BoxMotion(const ob::SpaceInformationPtr& si, const std::vector<Box>* boxes)
      : ob::MotionValidator(si), boxes_(boxes) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    if (!si_->isValid(s2)) {
      ++invalid_;
      return false;
    }
    const Eigen::Vector3d p = point_of(s1), q = point_of(s2);
    for (const Box& b : *boxes_) {
      if (segment_entry(p, q, b)) {
        ++invalid_;
        return false;
      }
    }
    ++valid_;
    return true;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const Eigen::Vector3d p = point_of(s1), q = point_of(s2);
    double first = 2.0;
    for (const Box& b : *boxes_) {
      if (const auto t = segment_entry(p, q, b)) first = std::min(first, *t);
    }
    if (first > 1.0 && si_->isValid(s2)) {
      ++valid_;
      return true;
    }
    const double t = std::max(0.0, std::min(first, 1.0) - 1e-6);
    if (last_valid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, t, last_valid.first);
    last_valid.second = t;
    ++invalid_;
    return false;
  }

 private:
  const std::vector<Box>* boxes_;
};

ob::PlannerPtr make_planner(const std::string& name, const ob::SpaceInformationPtr& si) {
  if (name == "rrtstar") return std::make_shared<og::RRTstar>(si);
  if (name == "informed_rrtstar") return std::make_shared<og::InformedRRTstar>(si);
  if (name == "bitstar") return std::make_shared<og::BITstar>(si);
  if (name == "abitstar") return std::make_shared<og::ABITstar>(si);
  if (name == "aitstar") return std::make_shared<og::AITstar>(si);
  if (name == "prmstar") return std::make_shared<og::PRMstar>(si);
  if (name == "lazyprmstar") return std::make_shared<og::LazyPRMstar>(si);
  if (name == "fmt") return std::make_shared<og::FMT>(si);
  if (name == "lbtrrt") return std::make_shared<og::LBTRRT>(si);
  if (name == "sst") return std::make_shared<og::SST>(si);
  throw Error(fmt::format("--planner: unknown planner '{}'", name));
}

// Rest-to-rest over one segment in whole steps (see the file comment). Appends the samples
// after `from` (excluded) up to `to` (included, at rest).
void fly_segment(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const Vehicle& vehicle,
                 double dt, std::vector<TrajectorySample>* samples) {
  const double length = (to - from).norm();
  if (length <= 0) return;
  const Eigen::Vector3d d = (to - from) / length;
  const double dmax = d.cwiseAbs().maxCoeff();
  const double sv = vehicle.v_max / dmax * (1 - 1e-9);
  const double sa = vehicle.a_max / dmax * (1 - 1e-9);
  const auto ceil_div = [](double x) { return std::max(1.0, std::ceil(x - 1e-9)); };
  long best_na = 0, best_m = 0;
  for (long na = 1; best_na == 0 || na < best_na + best_m; ++na) {
    const long m = static_cast<long>(
        std::max({ceil_div(length / (sv * dt)), ceil_div(length / (sa * dt * dt * na)),
                  static_cast<double>(na)}));
    if (best_na == 0 || na + m < best_na + best_m) {
      best_na = na;
      best_m = m;
    }
    if (na > 100000) break;
  }
  const double alpha = length / (dt * dt * best_na * best_m);
  double s = 0, v = 0;  // along the segment
  const long total = best_na + best_m;
  for (long i = 0; i < total; ++i) {
    const double a = i < best_na ? alpha : (i < best_m ? 0.0 : -alpha);
    samples->back().acceleration = a * d;
    s += v * dt + 0.5 * a * dt * dt;
    v += a * dt;
    TrajectorySample next;
    next.k = samples->back().k + 1;
    next.t = next.k * dt;
    next.position = i + 1 == total ? to : Eigen::Vector3d(from + s * d);
    next.velocity = i + 1 == total ? Eigen::Vector3d::Zero() : Eigen::Vector3d(v * d);
    samples->push_back(next);
  }
}

// The scene, refused unless uavrhc-ompl can time its paths: per-axis limits, rest to rest.
Scene load_rest_to_rest_scene(const fs::path& scene_file, const std::optional<fs::path>& patch) {
  Scene scene =
      patch ? app::load_named_scene(scene_file, *patch) : app::load_named_scene(scene_file);
  if (scene.mission.vehicle.limit_norm != LimitNorm::kInf) {
    throw Error(
        fmt::format("{}: /vehicle/limit_norm: uavrhc-ompl times paths under per-axis "
                    "limits only (\"inf\")",
                    scene_file.string()));
  }
  if (scene.mission.start.velocity.norm() != 0 || scene.mission.goal.velocity.norm() != 0) {
    throw Error(
        fmt::format("{}: /start/velocity, /goal/velocity: uavrhc-ompl flies rest to "
                    "rest (both must be [0, 0, 0])",
                    scene_file.string()));
  }
  return scene;
}

// What OMPL's planner gave: its path's waypoints (the start first; the goal last when exact).
struct OmplPlan {
  bool exact = false;
  std::string status_text;
  std::vector<Eigen::Vector3d> waypoints;
  double geometric_length = 0;
  double plan_s = 0, cpu_s = 0;
  unsigned vertices = 0;  // of the planner's graph
};

OmplPlan plan_with_ompl(const Scene& scene, const std::vector<Box>& boxes,
                        const std::string& planner_name, double time_s) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int i = 0; i < 3; ++i) {
    bounds.setLow(i, scene.world.map.min()[i]);
    bounds.setHigh(i, scene.world.map.max()[i]);
  }
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<BoxValidity>(si, &boxes));
  si->setMotionValidator(std::make_shared<BoxMotion>(si, &boxes));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
  for (int i = 0; i < 3; ++i) {
    start[i] = scene.mission.start.position[i];
    goal[i] = scene.mission.goal.position[i];
  }
  pdef->setStartAndGoalStates(start, goal, scene.planner.goal_tol_position);
  // Threshold 0: never "good enough", so every planner uses its whole time.
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  objective->setCostThreshold(ob::Cost(0.0));
  pdef->setOptimizationObjective(objective);
  ob::PlannerPtr planner = make_planner(planner_name, si);
  planner->setProblemDefinition(pdef);

  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  planner->setup();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(time_s));
  const double plan_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  ob::PlannerData data(si);
  planner->getPlannerData(data);

  OmplPlan out;
  out.plan_s = plan_s;
  out.cpu_s = cpu_s;
  out.vertices = data.numVertices();
  out.exact = status == ob::PlannerStatus::EXACT_SOLUTION;
  out.waypoints = {scene.mission.start.position};
  if (status == ob::PlannerStatus::EXACT_SOLUTION ||
      status == ob::PlannerStatus::APPROXIMATE_SOLUTION) {
    const auto& path = *pdef->getSolutionPath()->as<og::PathGeometric>();
    out.geometric_length = path.length();
    for (std::size_t i = 1; i < path.getStateCount(); ++i) {
      out.waypoints.push_back(point_of(path.getState(i)));
    }
    // The goal region's tolerance: end exactly at the goal (the last segment stays within
    // goal_tol_position of a valid one).
    if (out.exact) out.waypoints.back() = scene.mission.goal.position;
  }
  out.status_text = out.exact ? "exact_solution"
                    : status == ob::PlannerStatus::APPROXIMATE_SOLUTION
                        ? "approximate_solution"
                        : std::string(status.asString());
  return out;
}

// The waypoints flown rest to rest, segment by segment, in whole steps.
Trajectory fly_waypoints(const Scene& scene, const std::vector<Eigen::Vector3d>& waypoints) {
  Trajectory trajectory;
  trajectory.dt = scene.planner.dt;
  TrajectorySample first;
  first.position = scene.mission.start.position;
  trajectory.samples.push_back(first);
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    fly_segment(waypoints[i - 1], waypoints[i], scene.mission.vehicle, scene.planner.dt,
                &trajectory.samples);
  }
  return trajectory;
}

// summary.json of an OMPL run: the fields a sweep reads as for `uavrhc run`, and OMPL's own.
std::string ompl_summary_json(const Scene& scene, const Trajectory& trajectory,
                              const OmplPlan& plan, const std::string& planner_name, double time_s,
                              std::uint64_t seed, const VerificationReport& v) {
  nlohmann::ordered_json j;
  j["scene"] = scene.world.name;
  j["scene_file"] = scene.world.file.string();
  j["strategy"] = "ompl";
  j["horizon"] = nullptr;
  j["reached"] = plan.exact;
  j["arrival_step"] = plan.exact ? nlohmann::ordered_json(trajectory.steps()) : nullptr;
  j["cost"] = trajectory_cost(trajectory, scene.mission.goal, scene.planner.weights);
  j["solves"] = 1;
  j["total_solve_s"] = plan.plan_s;
  j["mean_solve_s"] = plan.plan_s;
  j["max_solve_s"] = plan.plan_s;
  j["planner"] = planner_name;
  j["planning_time_s"] = time_s;
  j["planner_status"] = plan.status_text;
  j["seed"] = seed;
  j["path_length_m"] = plan.geometric_length;
  j["waypoints"] = plan.waypoints.size();
  j["planner_vertices"] = plan.vertices;
  j["reason"] =
      plan.exact ? "" : "OMPL found no exact solution in " + fmt::format("{:g} s", time_s);
  j["dt"] = scene.planner.dt;
  j["limit_norm"] = to_string(scene.mission.vehicle.limit_norm);
  j["timing"] = "rest-to-rest per segment, constant acceleration per step (uavrhc-ompl)";
  j["verification"] = app::verification_json(v);
  return j.dump(2) + "\n";
}

int run(const fs::path& scene_file, const std::optional<fs::path>& patch,
        const std::string& planner_name, double time_s, std::uint64_t seed, const fs::path& out,
        bool quiet, bool verbose) {
  // Before any OMPL object exists: every sampler derives its seed from this one.
  ompl::RNG::setSeed(seed);
  ompl::msg::setLogLevel(verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_ERROR);
  const Scene scene = load_rest_to_rest_scene(scene_file, patch);
  const ObstacleSet obstacles = extract_obstacles(scene);
  validate_query(scene, obstacles);
  std::vector<Box> boxes;
  for (const ObstacleBox& b : obstacles.boxes) boxes.push_back(b.inflated);
  // The folder is this run's, and every output name free, before planning (as `uavrhc run`).
  const FolderLock lock(out);
  app::require_outcome_targets(out);
  const OmplPlan plan = plan_with_ompl(scene, boxes, planner_name, time_s);
  const Trajectory trajectory = fly_waypoints(scene, plan.waypoints);
  const CollisionChecker checker(scene.world.buildings);
  VerificationOptions vo;
  vo.radius = scene.mission.vehicle.radius;
  VerificationReport v = checker.verify(trajectory, vo);
  check_flight_limits(trajectory, {scene.world.map, scene.mission.vehicle.v_max, false}, &v);
  const std::string steps =
      app::steps_csv_header() + "\n" +
      fmt::format("0,0,{},0,0,{},{:.10g},{:.6f},{},0,0,0,{:.6f}\n", boxes.size(), plan.status_text,
                  plan.geometric_length, plan.plan_s, plan.vertices, plan.cpu_s);
  const std::string summary =
      ompl_summary_json(scene, trajectory, plan, planner_name, time_s, seed, v);
  app::output_stage("writing the outcome into " + out.string(), [&] {
    write_trajectory_csv(out / "trajectory.csv", trajectory);
    write_file_atomically(out / "steps.csv", steps);
    write_file_atomically(out / "summary.json", summary);
  });
  if (!quiet) {
    std::cout << fmt::format(
        "{} {}: {} in {:.2f} s; path {:.1f} m, {} waypoints; arrival {}; {}; outputs in {}\n",
        scene.world.name, planner_name, plan.status_text, plan.plan_s, plan.geometric_length,
        plan.waypoints.size(),
        plan.exact ? fmt::format("step {} (t = {:g} s)", trajectory.steps(),
                                 trajectory.steps() * scene.planner.dt)
                   : "none",
        v.collision_free && v.within_limits ? "collision free, within limits"
                                            : "VERIFICATION FAILED",
        out.string());
  }
  return plan.exact && v.collision_free && v.within_limits ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  remove_temporary_files_on_signal();
  CLI::App cli{"uavrhc-ompl: the scene's query planned by OMPL through the planner's boxes"};
  app::OmplArgs a;
  app::add_ompl_options(&cli, &a);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    cli.exit(e);
    return 2;
  }
  // As uavrhc: 2 bad input; 1 a failed run, an output that could not be written after planning,
  // an internal error (not a diagnosis of the input).
  try {
    app::require_utf8_arguments(argc, argv);
    return run(a.scene_file, a.patch ? std::optional<fs::path>(*a.patch) : std::nullopt, a.planner,
               a.time_s, a.seed, a.out, a.quiet, a.verbose);
  } catch (const app::OutputFailure& e) {
    std::cerr << "uavrhc-ompl: output failed: " << e.what() << "\n";
    return 1;
  } catch (const Error& e) {
    std::cerr << "uavrhc-ompl: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "uavrhc-ompl: internal error: " << e.what() << "\n";
    return 1;
  }
}
